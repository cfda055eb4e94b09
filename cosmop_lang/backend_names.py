"""The names of the solver backends and the default, as plain data: the CLI's `--backend` help
is written from them at start-up without importing the `backends` package or any solver.

`backends.registry` maps these names to backends (a test checks both lists agree).
"""

from __future__ import annotations

#: the default: deterministic, and the fastest on our benchmark (docs/benchmarks.md); when it is
#: not installed, `backends.registry.default_backend()` falls back to z3
DEFAULT_BACKEND = "yices"
FALLBACK_BACKEND = "z3"

#: every backend with a fixed name, in listing order
FIXED_NAMES = ("z3", "cvc5", "yices", "pysmt:z3", "pysmt:cvc5", "pysmt:yices", "portfolio")

#: the backends built from a parameter
FAMILIES = "smtlib:CMD (e.g. 'smtlib:z3 -in'), portfolio:A,B,..."


def backend_help() -> str:
    """The help text of every `--backend` option."""
    others = [n for n in FIXED_NAMES if n != DEFAULT_BACKEND]
    return (f"solver [default: {DEFAULT_BACKEND}, else {FALLBACK_BACKEND}]: {DEFAULT_BACKEND}, "
            f"{', '.join(others)}, smtlib:CMD for any SMT-LIB2 binary, or portfolio:A,B; "
            "`cosmopc backends` lists what works here")
