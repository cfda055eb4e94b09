"""How `cosmopc verify` shows its answer: one line per property, then each counterexample.

Rendering only: the verdicts come from `pipeline.properties`, the JSON document from
`VerifyResult.to_json`.
"""

from __future__ import annotations

from ..pipeline.properties import PropertyVerdict, VerifyResult
from .solve_output import trace_table


def _where(verdict: PropertyVerdict, result: VerifyResult) -> str:
    return f"every bound 0..{result.bound}" if result.scan else f"bound {result.bound}"


def verdict_line(verdict: PropertyVerdict, result: VerifyResult) -> str:
    """`property safe: holds at bound 5`, `property reach: violated at bound 3`, ..."""
    head = f"property {verdict.name}: "
    solved = verdict.result
    if verdict.status == "holds":
        checked = (solved.verified or {}).get("unsat", "")
        note = f" (unsat {checked.replace(':', ' by ')})" if checked.startswith("checked") else ""
        return head + f"holds at {_where(verdict, result)}{note}"
    if verdict.status == "violated":
        return head + f"violated at bound {solved.bound}"
    why = f" ({solved.reason})" if solved.reason else ""
    return head + f"unknown{why}: no answer at {_where(verdict, result)}"


def counterexample_text(verdict: PropertyVerdict) -> str:
    """The counterexample of a violated property: its plan, or its trace, as a table."""
    cex = verdict.counterexample
    assert cex is not None and cex.states is not None
    lines = [f"counterexample to {verdict.name} (bound {cex.bound}):"]
    if cex.plan is not None:
        from ..model.plan import plan_text

        lines.append(plan_text(cex.plan, cex.states))
    else:
        lines.append(trace_table(cex.states))
    return "\n".join(lines)


def verify_text(result: VerifyResult) -> str:
    """What `cosmopc verify` prints on stdout."""
    lines = [verdict_line(v, result) for v in result.properties]
    for verdict in result.properties:
        if verdict.counterexample is not None:
            lines.append("")
            lines.append(counterexample_text(verdict))
    return "\n".join(lines)


def vacuity_warning(result: VerifyResult, file: str) -> str | None:
    """The warning when the model has no trace at some bound checked (None when it has)."""
    if not result.vacuous:
        return None
    if result.scan:
        where = ", ".join(map(str, result.vacuous))
        at = f"at bound{'s' * (len(result.vacuous) > 1)} {where}"
    else:
        at = f"at bound {result.bound}"
    return (f"{file}: warning: the model (specs, init and primitives) has no trace {at}: every "
            "property holds there vacuously")
