"""Solver backends: a problem as SMT-LIB2 text in, a status and Python values out.

`get_backend(name)` picks one (`z3`, `cvc5`, `yices`, `pysmt:*`, `smtlib:CMD`, `portfolio`);
`base` fixes the interface. Importing this package puts the yices import hook in place, so
pysmt's solver discovery never crashes on a yices library it cannot load.
"""

from . import yices_loader
from .base import Backend, CheckResult, Session, SmtProblem
from .registry import DEFAULT_BACKEND, all_backends, get_backend

yices_loader.install()

__all__ = [
    "DEFAULT_BACKEND",
    "Backend",
    "CheckResult",
    "Session",
    "SmtProblem",
    "all_backends",
    "get_backend",
]
