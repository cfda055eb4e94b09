"""The rule for the window [a, b] of an interval operator: two natural numbers a <= b known at
compile time (literals or named constants, or arithmetic over them)."""

from __future__ import annotations

from fractions import Fraction

from ..errors import TypeError_
from ..ir.nodes import Node
from ..source import Span
from .types import text_of


def window_bound(value: Node, written: Node, which: str) -> int:
    """A window's start or end (`which`), expanded to `value` from the source node `written`."""
    if value.op != "num":
        raise TypeError_(
            f"the {which} of a window must be a constant natural number (a literal or a named "
            f"constant), but {text_of(written.span)} is not known at compile time", written.span)
    number: Fraction = value.attr
    if number.denominator != 1 or number < 0:
        raise TypeError_(
            f"the {which} of a window must be a natural number (0, 1, 2, ...), not "
            f"{text_of(written.span)} = {number}", written.span)
    return int(number)


def check_window(lo: int, hi: int, lo_node: Node, hi_node: Node, op: str) -> None:
    """a <= b, or a located error over the whole window."""
    if lo <= hi:
        return
    span = None
    if lo_node.span is not None and hi_node.span is not None:
        span = Span(lo_node.span.source, lo_node.span.start, hi_node.span.end)
    raise TypeError_(
        f"the window [{lo}, {hi}] of `{op}` is empty: its start {lo} is after its end {hi}; "
        f"write [{hi}, {lo}]", span)
