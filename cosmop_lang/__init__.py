"""cosmop-lang: a compiler for CLTLB(D) task specifications for mobile robots (CoSMoP).

    import cosmop_lang as cl
    r = cl.solve("task.cltl", scene="scene.toml", bound=24)   # or text="...", bound="auto"
    r.status, r.bound, r.trace, r.plan, r.to_json()
    prog = cl.load("task.cltl", scene="scene.toml"); prog.solve(bound=30)
    cl.compile(text="var p: bool\\nbound 3\\nspec F p")        # SMT-LIB2 text
    cl.check("task.cltl")                                     # a list of diagnostics
    cl.verify("task.cltl", bound=10)          # each `property`: holds, violated, unknown

The pipeline: text -> parse tree -> AST -> symbols/types -> expansion -> temporal lowering ->
SMT encoding -> backend -> model -> trace/plan -> certification (docs/api.md).

Layers, from the bottom (each part imports only the parts of the layers below it; checked by
benchmarks/import_graph.py):
  base: cache_dir, source, errors, exitcodes, start_signals, deep, procs, resources, outputs, safe_write, wording, backend_names, limits, streams, jsonlines
  ir: ir
  front: syntax, scene, examples, format
  files: imports
  names: checks
  expand: passes
  lower: temporal, smt
  solvers: backends
  models: model
  checking: certify
  solving: pipeline
  rendering: report
  execution: runtime
  commands: run, compiler, api, lsp
  campaigns: campaign
  package: __init__
  interface: cli_guard, cli_options, cli, cli_entry
"""

from __future__ import annotations

TYPE_CHECKING = False  # (not `typing`'s: importing typing is a third of `cosmopc --help`)
if TYPE_CHECKING:
    from typing import Any

__version__ = "0.1.0"

_EXPORTS = {
    "solve": "api", "load": "api", "compile": "api", "check": "api", "Diagnostic": "api",
    "Loaded": "api", "SolveResult": "pipeline.request", "SolveRequest": "pipeline.request",
    "Explanation": "pipeline.request", "CosmopError": "errors", "Trace": "model.trace",
    "Program": "ir.constraints", "load_program": "compiler", "compile_problem": "compiler",
    "certify": "compiler", "CompiledProblem": "compiler", "verify": "api",
    "VerifyResult": "pipeline.properties",
}

__all__ = [
    "CompiledProblem",
    "CosmopError",
    "Diagnostic",
    "Explanation",
    "Loaded",
    "Program",
    "SolveRequest",
    "SolveResult",
    "Trace",
    "VerifyResult",
    "__version__",
    "certify",
    "check",
    "compile",
    "compile_problem",
    "load",
    "load_program",
    "solve",
    "verify",
]


def __getattr__(name: str) -> Any:
    """The public API, imported on first use (so `cosmopc --help` starts fast)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'cosmop_lang' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(f".{module}", __name__), name)


def __dir__() -> list[str]:
    return __all__
