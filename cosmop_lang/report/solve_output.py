"""How a solve's answer is shown: the text report (trace table or plan) and the explanation.

Rendering only: the answer comes from `pipeline.solve`, and its JSON document from
`SolveResult.to_json`.
"""

from __future__ import annotations

from ..model.trace import Trace, text_value
from ..pipeline.request import Explanation, SolveResult


def trace_table(trace: Trace) -> str:
    """One row per instant, one column per variable instance."""
    columns = trace.columns()
    rows = [["k"] + [label for label, _ in columns]]
    for k in range(trace.bound + 1):
        rows.append([str(k)] + [text_value(trace.values[key][k]) for _, key in columns])
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(cell.rjust(w) for cell, w in zip(r, widths)).rstrip() for r in rows]
    if trace.loop is not None:  # a lasso: mark where the loop starts and where it closes
        K, loop = trace.bound, trace.loop
        lines[1 + loop] += "  <- loop"
        lines[1 + K] += f"  -> back to {loop}" if K != loop else " (and again, forever)"
    return "\n".join(lines)


def result_text(result: SolveResult) -> str:
    """What `cosmopc solve` prints on stdout."""
    lines = []
    if result.search is not None:
        tried = ", ".join(f"{r['bound']}:{r['status']}" for r in result.search)
        lines.append(f"bound search: {tried}")
    if result.status == "sat":
        lines.append(f"sat within bound {result.bound} ({result.answered_by})")
        if result.loop is not None:
            lines.append(f"a lasso: states 0..{result.bound}, then {result.loop}..{result.bound} "
                         "again forever")
        if result.plan is not None:
            from ..model.plan import plan_text

            lines.append(plan_text(result.plan, result.states))
            if result.loop is not None:
                lines.append(f"step {result.bound + 1} goes back to state {result.loop}: steps "
                             f"{result.loop + 1}..{result.bound + 1} are the loop")
        else:
            assert result.states is not None
            lines.append(trace_table(result.states))
    elif result.status == "unsat":
        lines.append(f"unsat: no trace within bound {result.bound}")
    else:
        why = f" ({result.reason})" if result.reason else ""
        lines.append(f"unknown{why}: the solver gave no answer within bound {result.bound}")
    return "\n".join(lines)


def explanation_text(explanation: Explanation) -> str:
    """The text `--explain` prints on stderr: the user's pieces with their source lines, then
    the library's by name; and whether a larger bound would do."""
    if explanation.core is None:
        return "explain: the pieces together are not unsat (timeout or unknown); no core"
    core = explanation.core
    n = len(core)
    pieces = "this piece" if n == 1 else f"these {n} pieces"
    lines = [f"explain: {pieces} cannot hold together within bound {explanation.bound}:"]
    library = [p for p in core if p.origin == "library"]
    for piece in core:
        if piece.origin != "spec":
            continue
        where = f"{piece.file}:{piece.line}:{piece.column}" if piece.file else "?"
        lines.append(f"{where}: note: {piece.label}")
        if piece.snippet:
            lines.append(piece.snippet)
    if library:
        names = ", ".join(p.label for p in library)
        lines.append(f"and from the library: {names}")
    if explanation.sat_at is not None:
        lines.append(f"explain: these pieces hold together within bound {explanation.sat_at}: "
                     f"the bound {explanation.bound} is too short")
    return "\n".join(lines)
