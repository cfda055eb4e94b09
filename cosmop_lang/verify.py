"""Trusting an answer of `solve`: what is checked after the solver answered, and how.

Sat: the trace is certified twice inside `compiler.certify` (on the expanded program, and from
the source by `certify.source_eval`); here the plan printed is compared with the plan the
certifier's side reads from the trace. Unsat (each unsat bound of `--bound auto` too): with the
step invariants in play, the compiler's encoding is solved again without them (a sat answer
then is exit 4 naming the invariants), and the answer is re-decided by `certify.unsat_check`
on the plain encoding with a second solver. `verify_outcome` records it all in
`outcome.extra["verified"]`.

Modes: `all` checks every unsat bound; `sat` and `none` check none (sat answers are certified
in every mode); `auto`, the default, checks an unsat bound when the program is small by the
size rule `unsat_check.encoding_size(...) <= AUTO_LIMIT` (variable instances x instants x
pieces; derived from measurements in docs/benchmarks.md; never a timer).
"""

from __future__ import annotations

from typing import Any

from .compiler import Program, SolveOutcome, compile_problem, program_scene
from .errors import CertificationError

MODES = ("auto", "none", "sat", "all")
#: the default rule checks an unsat answer when `encoding_size` is at most this (see the docs)
AUTO_LIMIT = 4_000
DEFAULT_TIMEOUT = 60.0
#: statuses from weakest to strongest, for the summary of several bounds
_STRENGTH = ("skipped", "no second solver", "timeout", "checked")


def verify_outcome(program: Program, outcome: SolveOutcome, plan: list[dict[str, Any]] | None,
                   *, mode: str = "auto", timeout: float | None = DEFAULT_TIMEOUT) -> None:
    """Check the answer as the mode says; set `outcome.extra["verified"]` (or raise, exit 4)."""
    from .certify.source_eval import check_plan, derive_plan
    from .certify.source_program import read_program

    scene = program_scene(program)
    prog = read_program(program.modules, scene, program.expander.overrides)
    verified: dict[str, str] = {"sat": "certified"}
    if outcome.trace is not None:
        check_plan(derive_plan(prog, outcome.trace.values, outcome.trace.bound), plan)
    search = outcome.extra.get("search")
    if search is not None:
        bounds = [r for r in search if r["status"] == "unsat"]
    elif outcome.status == "unsat":
        bounds = [{"bound": outcome.bound, "winner": outcome.extra.get("winner", "")}]
    else:
        bounds = []
    statuses = []
    from .certify.unsat_check import encoding_size

    for entry in bounds:
        K = entry["bound"]
        if mode in ("none", "sat") or (mode == "auto" and encoding_size(prog, K) > AUTO_LIMIT):
            status = "skipped"
        else:
            answered = entry.get("winner") or outcome.backend
            check_without_invariants(program, K, outcome.backend, timeout)
            from .certify.unsat_check import check_unsat

            status = check_unsat(program.modules, scene, program.expander.overrides, K,
                                 [answered], timeout, answered_by=answered)
        if search is not None:
            entry["verified"] = status
        statuses.append(status)
    if statuses:
        verified["unsat"] = min(statuses, key=lambda s: _STRENGTH.index(s.split(":")[0]))
    outcome.extra["verified"] = verified


def check_without_invariants(program: Program, K: int, backend: str,
                             timeout: float | None) -> None:
    """An unsat reached with the step invariants must be unsat without them too."""
    from .backends.registry import get_backend

    if not program.table.primitives and not program.table.frames:
        return  # no step constraints: no invariants were asserted
    compiled = compile_problem(program, K, invariants=False)
    result, values = get_backend(backend).solve(compiled.problem, timeout)
    if result.status != "sat":
        return
    raise CertificationError(
        f"unsat check failed: the step invariants (temporal.reach) are wrong: {backend} "
        f"answered unsat within bound {K} with them and sat without them. This is a bug in "
        "cosmop-lang, please report it with the input files")
