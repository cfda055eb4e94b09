"""The pipeline's lower-level functions, for callers that drive the stages themselves.

    program = load_program(Path("task.cltl"), scene)   # parse, check, expand (passes.load)
    compiled = compile_problem(program, bound=10)      # the SMT-LIB problem of one bound
    result = solve(program, bound=10, backend="z3")    # solve and certify (pipeline.solve)
    certify(program, result.states)                    # the semantic check (certify.program)

`cosmop_lang.solve` and friends (`cosmop_lang.api`) are the public API built on these.
"""

from __future__ import annotations

from .certify.program import certify
from .deep import deep
from .ir.constraints import Constraint, Program
from .passes.load import MAX_BOUND, check_bound, load_modules, load_program, resolve_bound
from .pipeline.encoding import MAX_TERMS, CompiledProblem, Encoding, logic_for
from .pipeline.request import SolveRequest, SolveResult, normalize_timeout
from .pipeline.solve import solve as solve_request

__all__ = [
    "MAX_BOUND", "MAX_TERMS", "CompiledProblem", "Constraint", "Encoding", "Program",
    "SolveRequest", "SolveResult", "certify", "check_bound", "compile_problem", "load_modules",
    "load_program", "logic_for", "normalize_timeout", "resolve_bound", "solve",
]


@deep
def compile_problem(program: Program, bound: int | None = None, named: bool = False,
                    max_terms: int = MAX_TERMS, invariants: bool = True) -> CompiledProblem:
    """The SMT-LIB problem of one bound (the program's by default), step invariants included
    unless `named` (selectors per constraint, for unsat cores) or `invariants=False`."""
    K = resolve_bound(program, bound)
    return Encoding(program, max_terms=max_terms).problem(K, named=named, invariants=invariants)


def solve(program: Program, bound: int | None = None, backend: str | None = None,
          timeout: float | None = None, max_terms: int = MAX_TERMS) -> SolveResult:
    """Solve at one bound (the program's by default); a sat answer comes back certified."""
    return solve_request(program, SolveRequest(bound=bound, backend=backend, timeout=timeout,
                                               max_terms=max_terms))
