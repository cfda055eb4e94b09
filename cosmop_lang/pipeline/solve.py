"""The one solve path: `solve(program, request) -> SolveResult`.

A request names a fixed bound or a search range; the strategy for it (`fixed_bound`,
`smallest_bound`) runs the backend on the program's `Encoding`, decodes the model, certifies it
(`certify`) and reads the plan; an unsat answer with `explain` gets its core
(`pipeline.explain`). Every command that solves, and the Python API, comes through here.
"""

from __future__ import annotations

import time
from typing import Any

from .. import limits
from ..backends.registry import default_backend, get_backend
from ..certify.program import certify
from ..deep import deep
from ..errors import UsageError
from ..ir.constraints import Program
from ..model.plan import extract_plan
from ..passes.load import check_bound, resolve_bound
from .encoding import Encoding
from .request import SolveRequest, SolveResult, normalize_timeout


@deep
def solve(program: Program, request: SolveRequest | None = None) -> SolveResult:
    """Answer `request` for `program`: a sat answer comes back certified, with its plan."""
    request = request or SolveRequest()
    backend = request.backend or default_backend()
    if request.search is not None:
        result = smallest_bound(program, request, backend)
    else:
        result = fixed_bound(program, request, backend)
    if result.states is not None:
        result.plan = extract_plan(program, result.states)
    elif result.status == "unsat" and request.explain:
        from .explain import explain

        start = time.perf_counter()
        result.explanation = explain(program, result.bound, backend,
                                     normalize_timeout(request.timeout), request.max_terms)
        result.timings["explain_s"] = time.perf_counter() - start
    from .verify import verify_result

    verify_result(program, request, result)
    if not program.infinite:  # the finite-trace trap: G F φ, F G φ (also in JSON, for the API)
        from ..passes.semantics import finite_trap_warnings

        result.warnings.extend(f"{span.location()}: {message}" if span is not None else message
                               for span, message in finite_trap_warnings(program.constraints))
    return result


def _certified(program: Program, encoding: Encoding, K: int, model: dict[str, Any],
               result: SolveResult) -> None:
    """Decode a model of bound K into `result.states`, certified."""
    trace = encoding.decode(K, model)
    start = time.perf_counter()
    certify(program, trace)
    result.timings["certify_s"] = time.perf_counter() - start
    result.states = trace


def fixed_bound(program: Program, request: SolveRequest, backend: str) -> SolveResult:
    """Solve at one bound K (the request's, else the program's)."""
    timeout = normalize_timeout(request.timeout)
    K = resolve_bound(program, request.bound)
    encoding = Encoding(program, max_terms=request.max_terms)
    compiled = encoding.problem(K, invariants=False)
    solver = get_backend(backend)
    start = time.perf_counter()
    problem = compiled.problem
    with solver.open(problem.logic) as session:
        # the solver reads the problem (a pipe: in a thread) while the invariants are computed
        session.add(problem.declarations, problem.body)
        t0 = time.perf_counter()
        session.add([], encoding.invariants(compiled.lowering, K))
        invariants_s = time.perf_counter() - t0
        answer = session.check((), limits.cap(timeout))  # (the run's --timeout too)
        model = session.values(problem.declarations) if answer.status == "sat" else {}
    solve_s = time.perf_counter() - start - invariants_s
    result = SolveResult(answer.status, K, backend, answer.winner or "", answer.reason,
                         timings={"compile_s": compiled.seconds + invariants_s,
                                  "solve_s": solve_s}, program=program)
    if answer.status == "sat":
        _certified(program, encoding, K, model, result)
    return result


def smallest_bound(program: Program, request: SolveRequest, backend: str) -> SolveResult:
    """The smallest K in the request's range with a trace, by an upward, incremental scan.

    Satisfiability is not monotone in K, so every K from the first up is tried in turn and each
    one below the answer is proved unsat. One session serves the whole scan: the encoding of
    bound K is added under its selector `_end{K}` and checked under that assumption; state
    variables and the terms that do not depend on K are shared between bounds, so what the
    solver learned about them carries over. The timeout covers the whole scan."""
    assert request.search is not None
    low, high = (check_bound(k) for k in request.search)
    if low > high:
        raise UsageError(f"the search's first bound {low} is above its last {high}")
    timeout = normalize_timeout(request.timeout)
    solver = get_backend(backend)
    encoding = Encoding(program, max_terms=request.max_terms)
    tried: list[dict[str, Any]] = []
    start = time.perf_counter()
    compile_s = solve_s = 0.0
    deadline = None if timeout is None else start + timeout
    result = SolveResult("unsat", high, backend, search=tried, program=program)
    with solver.open(encoding.logic) as session:
        for K in range(low, high + 1):
            t0 = time.perf_counter()
            selector = encoding.add_bound(session, K, reach_upto=high)
            t1 = time.perf_counter()
            left = None if deadline is None else max(0.001, deadline - t1)
            answer = session.check([selector], limits.cap(left))  # (the run's --timeout too)
            t2 = time.perf_counter()
            compile_s += t1 - t0
            solve_s += t2 - t1
            tried.append({"bound": K, "status": answer.status, "seconds": round(t2 - t0, 6)})
            if answer.winner:
                tried[-1]["winner"] = answer.winner  # another solver answered
            result.winner = answer.winner or ""
            if answer.status != "unsat":
                result.status, result.bound, result.reason = answer.status, K, answer.reason
                if answer.status == "sat":
                    symbols = encoding.declarations(K)
                    model = session.values(symbols) if symbols else {}
                    result.timings = {"compile_s": compile_s, "solve_s": solve_s}
                    _certified(program, encoding, K, model, result)
                break
    result.timings = {"compile_s": compile_s, "solve_s": solve_s, **result.timings}
    return result
