"""Type rules: int, real, bool and enums; linearity of products and divisions.

Types are strings: 'bool', 'int', 'real' or 'enum:NAME'. The expander asks these functions for
the type of every core node it builds and gets a located `TypeError_` when a rule is broken.
"""

from __future__ import annotations

from ..errors import TypeError_
from ..source import Span

NUMERIC = ("int", "real")


def describe(t: str) -> str:
    if t.startswith("enum:"):
        return f"a value of enum `{t[5:]}`"
    return {"bool": "a formula (bool)", "int": "an int term", "real": "a real term"}.get(t, t)


def text_of(span: Span | None) -> str:
    if span is None:
        return "this"
    text = span.source.text[span.start : span.end]
    if len(text) > 40:
        text = text[:37] + "..."
    return f"`{' '.join(text.split())}`"


def expect_bool(t: str, span: Span | None, context: str = "") -> None:
    if t != "bool":
        where = f" {context}" if context else ""
        raise TypeError_(
            f"expected a formula (bool){where}, but {text_of(span)} is {describe(t)}",
            span,
            hint="compare it, e.g. `c > 0`" if t in NUMERIC else None,
        )


def expect_numeric(t: str, span: Span | None, context: str = "") -> None:
    if t not in NUMERIC:
        where = f" {context}" if context else ""
        hint = None
        if t == "bool":
            hint = "booleans are formulas: combine them with & | -> <->, not arithmetic"
        raise TypeError_(
            f"expected a number (int or real){where}, but {text_of(span)} is {describe(t)}",
            span, hint=hint,
        )


def join_numeric(a: str, b: str) -> str:
    """Mixed int and real gives real."""
    return "int" if a == b == "int" else "real"


def comparison(op: str, lt: str, rt: str, lspan: Span | None, rspan: Span | None, span: Span | None) -> None:
    """Check `l op r`; raise a `TypeError_` naming the offending side."""
    if lt == "bool" or rt == "bool":
        bad = lspan if lt == "bool" else rspan
        raise TypeError_(
            f"{text_of(bad)} is a formula (bool) and cannot be compared with `{op}`",
            bad, hint="compare booleans with `<->` (and `!(a <-> b)` for difference)",
        )
    if lt.startswith("enum:") or rt.startswith("enum:"):
        if op not in ("==", "!="):
            bad = lspan if lt.startswith("enum:") else rspan
            raise TypeError_(f"enum values are compared with == and != only, not `{op}`", bad)
        if lt != rt:
            bad = rspan if lt.startswith("enum:") else lspan
            raise TypeError_(
                f"cannot compare {describe(lt)} with {describe(rt)}", bad if bad else span,
            )
        return
    expect_numeric(lt, lspan)
    expect_numeric(rt, rspan)
