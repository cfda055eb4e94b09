"""Trusting an answer of the solve path: what is checked after the solver answered, and how.

Sat: the trace is certified twice by `certify.program.certify` (on the expanded program, and
from the source by `certify.source_eval`); here the plan is compared with the plan the
certifier's side reads from the trace. Unsat (each unsat bound of a search too): with step
constraints, the compiler's encoding is solved again without the step invariants (a sat answer
then is exit 4 naming the invariants), and the answer is re-decided by `certify.unsat_check`
on the plain encoding with a second solver. `verify_result` records it in `result.verified`.

Modes (`SolveRequest.verify`): `all` checks every unsat bound; `sat` and `none` check none
(sat answers are certified in every mode); `auto`, the CLI's default, checks an unsat bound
when the program is small by the size rule `unsat_check.encoding_size(...) <= AUTO_LIMIT`
(variable instances x instants x pieces, derived from the measurements in docs/benchmarks.md;
never a timer).
"""

from __future__ import annotations

from ..errors import CertificationError, UsageError
from ..ir.constraints import Program
from .encoding import Encoding
from .request import SolveRequest, SolveResult, normalize_timeout

MODES = ("auto", "none", "sat", "all")
#: the default rule checks an unsat answer when `encoding_size` is at most this (see the docs)
AUTO_LIMIT = 4_000
DEFAULT_TIMEOUT = 60.0
#: statuses from weakest to strongest, for the summary of several bounds
_STRENGTH = ("skipped", "no second solver", "timeout", "checked")


def verify_result(program: Program, request: SolveRequest, result: SolveResult) -> None:
    """Check the answer as `request.verify` says; set `result.verified` (or raise, exit 4)."""
    from ..certify.source_eval import check_plan, derive_plan
    from ..certify.source_program import read_program
    from ..certify.unsat_check import check_unsat, encoding_size

    mode = request.verify
    if mode not in MODES:
        raise UsageError(f"verify takes auto, none, sat or all, not {mode!r}")
    timeout = normalize_timeout(request.verify_timeout)
    prog = read_program(program.modules, program.scene, program.overrides)
    verified: dict[str, str] = {"sat": "certified"}
    if result.states is not None:
        check_plan(derive_plan(prog, result.states.values, result.states.bound,
                               result.states.loop), result.plan)
    if result.search is not None:
        bounds = [r for r in result.search if r["status"] == "unsat"]
    elif result.status == "unsat":
        bounds = [{"bound": result.bound, "winner": result.winner}]
    else:
        bounds = []
    statuses = []
    for entry in bounds:
        K = entry["bound"]
        # (a lasso answer is re-decided once per loop index: K+1 problems)
        size = encoding_size(prog, K) * (K + 1 if program.infinite else 1)
        if mode in ("none", "sat") or (mode == "auto" and size > AUTO_LIMIT):
            status = "skipped"
        else:
            answered = entry.get("winner") or result.backend
            check_without_invariants(program, K, result.backend, timeout, request.max_terms)
            turns = None
            if program.infinite:  # every loop index, the past written out as the certifier does
                from ..certify.lasso import past_turns

                turns = past_turns([c.formula for c in program.constraints])
            status = check_unsat(program.modules, program.scene, program.overrides, K,
                                 [answered], timeout, answered_by=answered, turns=turns)
        if result.search is not None:
            entry["verified"] = status
        statuses.append(status)
    if statuses:
        verified["unsat"] = min(statuses, key=lambda s: _STRENGTH.index(s.split(":")[0]))
    result.verified = verified


def check_without_invariants(program: Program, K: int, backend: str, timeout: float | None,
                             max_terms: int) -> None:
    """An unsat reached with the step invariants must be unsat without them too."""
    from ..backends.registry import get_backend

    if not program.table.primitives and not program.table.frames:
        return  # no step constraints: no invariants were asserted
    compiled = Encoding(program, max_terms=max_terms).problem(K, invariants=False)
    answer, _ = get_backend(backend).solve(compiled.problem, timeout)
    if answer.status != "sat":
        return
    raise CertificationError(
        f"unsat check failed: the step invariants (temporal.reach) are wrong: {backend} "
        f"answered unsat within bound {K} with them and sat without them. This is a bug in "
        "cosmop-lang, please report it with the input files")
