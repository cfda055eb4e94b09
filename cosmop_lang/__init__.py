"""cosmop-lang: a compiler for CLTLB(D) task specifications for mobile robots (CoSMoP).

The pipeline: text -> parse tree -> IR -> checks/expansion -> temporal lowering -> SMT backend
-> model -> trace/plan -> certification. Everything the `cosmopc` CLI does is reachable here:

    program = load_program(Path("task.cltl"), scene)   # parse, check, expand
    compiled = compile_problem(program, bound=10)      # lower to SMT-LIB (compiled.problem)
    outcome = solve(program, bound=10, backend="z3")   # solve and certify
"""

from .compiler import (
    CompiledProblem,
    Program,
    SolveOutcome,
    certify,
    compile_problem,
    load_program,
    solve,
)
from .errors import CosmopError
from .model.trace import Trace
from .syntax.build import parse_module

__version__ = "0.1.0"

__all__ = [
    "CompiledProblem", "CosmopError", "Program", "SolveOutcome", "Trace", "certify",
    "compile_problem", "load_program", "parse_module", "solve", "__version__",
]
