"""Lassos for the certifiers: the loop unrolled as often as the past operators look back.

A lasso of bound K with loop l is the word s0..sK (sl..sK)^ω. Future operators are judged on it
directly (the evaluators know the loop); the past is not periodic from the first turn of the
loop, so the states are first written out as a longer lasso, s0..sK followed by `turns` more
copies of sl..sK, whose last state is followed by the start of its last copy. On that word a
formula of past depth d (nested past operators on a path; a past window [a, b] counts b) is
periodic on the last copy once `turns` >= d, so every value at 0..K is the infinite word's. The
depth is counted here, on its own, not taken from the encoding.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..ir.nodes import Node, walk_postorder

#: how many turns of the loop each operator looks back beyond its operands: 1 for a plain past
#: operator or a backward shift; a past window [a, b] adds b, since a loop may have length 1
TURNS_STEP: dict[str, Callable[[Node], int]] = {
    **{op: (lambda n: 1) for op in ("Y", "Z", "O", "H", "S", "T")},
    "shift": lambda n: 1 if n.attr in ("prev", "wprev") else 0,
    **{op: (lambda n: int(n.attr[1])) for op in ("O[]", "H[]", "S[]", "T[]")},
}


def past_turns(formulas: list[Node]) -> int:
    """How many turns of the loop the formulas' past can look back, plus one (at least 1)."""
    depth: dict[int, int] = {}
    most = 0
    for root in formulas:
        for n in walk_postorder(root):
            if id(n) in depth:
                continue
            step = TURNS_STEP.get(n.op)
            depth[id(n)] = max((depth[id(a)] for a in n.args), default=0) + (
                step(n) if step is not None else 0)
            most = max(most, depth[id(n)])
    return most + 1


def unroll(values: dict[Any, list[Any]], bound: int, loop: int, turns: int
           ) -> tuple[dict[Any, list[Any]], int, int]:
    """The lasso's states written out with `turns` more copies of the loop: the values, the
    new last instant, and the instant that follows it."""
    length = bound - loop + 1
    out = {key: row + row[loop:] * turns for key, row in values.items()}
    last = bound + turns * length
    return out, last, last - length + 1
