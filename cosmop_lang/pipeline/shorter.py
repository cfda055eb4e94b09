"""Whether a trace found at a fixed bound has a shorter one inside it ("a smaller bound would do").

A plan padded to its bound comes back to a state it was in before: it waits, or pushes a door
back and forth. Cutting such a detour out (the instants from the first visit of the state to
just before its return; the trace goes on from the return, whose state is the same) gives a
shorter trace. It is a trace of the program only if the source program's semantics say so: the
cut trace is judged by the certifier's evaluator (`certify.source_eval`), never assumed. So the
answer is exact where it is given, and costs an evaluation or a few, no solver call.
"""

from __future__ import annotations

from typing import Any

from ..certify.source_eval import first_violation, trace_values
from ..certify.source_program import ACTION, read_program
from ..deep import deep
from ..ir.constraints import Program
from ..model.trace import Trace

#: how many cut traces are judged at most (the cut of every detour, then single detours)
TRIES = 4

Key = tuple[str, tuple[str, ...]]


@deep
def shorter_bound(program: Program, trace: Trace) -> int | None:
    """A bound below `trace.bound` at which a cut of `trace` is a trace of the program (the
    smallest found), or None if no cut tried is one."""
    keys = [k for k in trace.values if k[0] != ACTION]
    if not keys or trace.bound < 1 or trace.loop is not None:
        return None  # (a lasso's cut would move its loop: not tried)
    states = [tuple(trace.values[k][i] for k in keys) for i in range(trace.bound + 1)]
    detours = _detours(states)
    if not detours:
        return None
    prog = read_program(program.modules, program.scene, program.overrides)
    candidates = [detours] + [[d] for d in detours[:TRIES - 1]]
    for cut in candidates:
        kept = _kept(trace.bound, cut)
        bound = len(kept) - 1
        values = {key: [row[i] for i in kept] for key, row in trace.values.items()}
        try:
            numeric = trace_values(prog, values, bound)
        except Exception:  # noqa: BLE001, S112 - a cut the checker cannot read is no answer
            continue
        if first_violation(prog, numeric, bound) is None:
            return bound
    return None


def _detours(states: list[tuple[Any, ...]]) -> list[tuple[int, int]]:
    """Loop erasure: the disjoint spans [i, j) of instants from a state's first visit to just
    before its return, scanning forward (the last instant is never cut)."""
    out: list[tuple[int, int]] = []
    first: dict[tuple[Any, ...], int] = {}
    path: list[int] = []
    for j, state in enumerate(states):
        if state in first:
            i = first[state]
            # erase the loop: every instant visited since i leaves the path
            while path and path[-1] >= i:
                first.pop(states[path.pop()], None)
            while out and out[-1][0] >= i:
                out.pop()
            out.append((i, j))
        first[state] = j
        path.append(j)
    return out


def _kept(bound: int, cut: list[tuple[int, int]]) -> list[int]:
    dropped = {k for i, j in cut for k in range(i, j)}
    return [k for k in range(bound + 1) if k not in dropped]
