"""What `cosmopc solve` prints: the trace table or JSON, plans, the bound search, explanations."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from .. import exitcodes
from ..compiler import Program, SolveOutcome, solve
from ..errors import UsageError
from ..model.trace import Trace, dumps, text_value


def trace_table(trace: Trace) -> str:
    """One row per instant, one column per variable instance."""
    columns: list[tuple[str, tuple[str, tuple[str, ...]]]] = []
    for info in trace.table.vars.values():
        for index in info.instances():
            label = info.name if not index else f"{info.name}[{','.join(index)}]"
            columns.append((label, (info.name, index)))
    header = ["k"] + [c for c, _ in columns]
    rows = [header]
    for k in range(trace.bound + 1):
        rows.append([str(k)] + [text_value(trace.values[key][k]) for _, key in columns])
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    lines = ["  ".join(cell.rjust(w) for cell, w in zip(r, widths)).rstrip() for r in rows]
    return "\n".join(lines)


def outcome_json(outcome: SolveOutcome, plan: list[dict[str, Any]] | None) -> dict[str, Any]:
    data: dict[str, Any] = {
        "status": outcome.status,
        "bound": outcome.bound,
        "backend": outcome.backend,
    }
    if outcome.reason:
        data["reason"] = outcome.reason
    data.update(outcome.extra)
    if outcome.trace is not None:
        data["trace"] = outcome.trace.to_json()
    if plan is not None:
        data["plan"] = plan
    data["timings"] = {k: round(v, 6) for k, v in outcome.timings.items()}
    return data


def run_solve(program: Program, bound: int | str | None, *, backend: str | None,
              timeout: float | None, fmt: str, min_bound: int = 0, max_bound: int = 100,
              plan_out: Path | None = None, explain: bool = False,
              plot: Path | None = None, max_terms: int | None = None,
              load_s: float | None = None) -> int:
    """Solve, print, and return the exit code of the outcome."""
    from ..backends.registry import default_backend

    backend = backend or default_backend()
    if bound == "auto":
        from ..search import smallest_bound

        outcome = smallest_bound(program, min_bound, max_bound, backend=backend, timeout=timeout,
                                 max_terms=max_terms)
    else:
        from ..compiler import MAX_TERMS

        outcome = solve(program, bound, backend=backend, timeout=timeout,  # type: ignore[arg-type]
                        max_terms=max_terms or MAX_TERMS)
    if load_s is not None:
        # parsing, checking and expanding the spec and its scene (before `compile_s`)
        outcome.timings = {"parse_s": load_s, **outcome.timings}
    plan = None
    if outcome.trace is not None:
        from ..model.plan import extract_plan

        plan = extract_plan(program, outcome.trace)
    if fmt == "json":
        print(dumps(outcome_json(outcome, plan), indent=1))
    else:
        print_text(outcome, plan)
    if outcome.status == "unsat" and explain:
        from ..explain import explain_unsat

        sys.stderr.write(explain_unsat(program, outcome.bound, backend, timeout) + "\n")
    if plan is not None and plan_out is not None:
        from ..model.plan import save_plan

        save_plan(program, outcome.trace, plan, plan_out)  # type: ignore[arg-type]
    if plan is not None and plot is not None:
        from ..model.plan import plot_program_plan

        plot_program_plan(program, outcome.trace, plan, plot)  # type: ignore[arg-type]
    elif plot is not None and outcome.status == "sat":
        raise UsageError("--plot draws plans: the spec has no primitives")
    return {"sat": exitcodes.SUCCESS, "unsat": exitcodes.UNSAT}.get(outcome.status, exitcodes.UNKNOWN)


def print_text(outcome: SolveOutcome, plan: list[dict[str, Any]] | None) -> None:
    if "search" in outcome.extra:
        tried = ", ".join(f"{r['bound']}:{r['status']}" for r in outcome.extra["search"])
        print(f"bound search: {tried}")
    if outcome.status == "sat":
        winner = outcome.extra.get("winner")
        answered = f"{outcome.backend}, answered by {winner}" if winner else outcome.backend
        print(f"sat within bound {outcome.bound} ({answered})")
        if plan is not None:
            from ..model.plan import plan_text

            print(plan_text(plan))
        else:
            assert outcome.trace is not None
            print(trace_table(outcome.trace))
    elif outcome.status == "unsat":
        print(f"unsat: no trace within bound {outcome.bound}")
    else:
        why = f" ({outcome.reason})" if outcome.reason else ""
        print(f"unknown{why}: the solver gave no answer within bound {outcome.bound}")
