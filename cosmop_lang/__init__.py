"""cosmop-lang: a compiler for CLTLB(D) task specifications for mobile robots (CoSMoP).

The pipeline: text -> parse tree -> IR -> checks/expansion -> temporal lowering -> SMT backend
-> model -> trace/plan -> certification. Everything the `cosmopc` CLI does is reachable here:

    program = load_program(Path("task.cltl"), scene)   # parse, check, expand
    compiled = compile_problem(program, bound=10)      # lower to SMT-LIB (compiled.problem)
    outcome = solve(program, bound=10, backend="z3")   # solve and certify
"""

from typing import Any

__version__ = "0.1.0"

_EXPORTS = {
    "CompiledProblem": "compiler", "Program": "compiler", "SolveOutcome": "compiler",
    "certify": "compiler", "compile_problem": "compiler", "load_program": "compiler",
    "solve": "compiler", "CosmopError": "errors", "Trace": "model.trace",
    "parse_module": "syntax.build",
}

__all__ = [
    "CompiledProblem", "CosmopError", "Program", "SolveOutcome", "Trace", "__version__", "certify",
    "compile_problem", "load_program", "parse_module", "solve",
]


def __getattr__(name: str) -> Any:
    """The public API, imported on first use (so `cosmopc --help` starts fast)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'cosmop_lang' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(f".{module}", __name__), name)
