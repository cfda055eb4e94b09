"""Backend names -> backends: the fixed ones, plus `smtlib:CMD` and `portfolio:A,B,...` families.

Building a backend imports nothing heavy; each imports its solver only when a session opens.
"""

from __future__ import annotations

from collections.abc import Callable

from ..backend_names import DEFAULT_BACKEND, FALLBACK_BACKEND
from ..backend_names import FAMILIES as _FAMILIES
from ..errors import UsageError
from .base import Backend

__all__ = ["DEFAULT_BACKEND", "FALLBACK_BACKEND", "all_backends", "default_backend",
           "get_backend", "known_names"]


def default_backend() -> str:
    """The backend used when none is named: yices if it works here, else z3."""
    try:
        if get_backend(DEFAULT_BACKEND).is_installed():
            return DEFAULT_BACKEND
    except Exception:  # noqa: BLE001, S110 - a broken yices must not break the default
        pass
    return FALLBACK_BACKEND


def _z3() -> Backend:
    from .z3_native import Z3Backend

    return Z3Backend()


def _cvc5() -> Backend:
    from .cvc5_native import Cvc5Backend

    return Cvc5Backend()


def _yices() -> Backend:
    from .yices_binary import YicesBackend

    return YicesBackend()


def _pysmt(solver: str) -> Callable[[], Backend]:
    def make() -> Backend:
        from .pysmt_solvers import PysmtBackend

        return PysmtBackend(solver)

    return make


def _smtlib(command: str) -> Backend:
    from .smtlib_pipe import SmtLibBackend

    return SmtLibBackend(command)


def _portfolio(members: str | None) -> Backend:
    from .portfolio import PortfolioBackend

    if members is None:
        return PortfolioBackend()
    return PortfolioBackend([m.strip() for m in members.split(",") if m.strip()])


_FIXED: dict[str, Callable[[], Backend]] = {
    "z3": _z3,
    "cvc5": _cvc5,
    "yices": _yices,
    "pysmt:z3": _pysmt("z3"),
    "pysmt:cvc5": _pysmt("cvc5"),
    "pysmt:yices": _pysmt("yices"),
    "portfolio": lambda: _portfolio(None),
}

#: binaries worth listing as `smtlib:` examples (shown whether or not they are installed)
EXAMPLE_SMTLIB_COMMANDS = ("z3 -in", "yices-smt2 --incremental")


def known_names() -> list[str]:
    """Every fixed backend name and the example `smtlib:` ones."""
    return [*_FIXED, *(f"smtlib:{c}" for c in EXAMPLE_SMTLIB_COMMANDS)]


def get_backend(name: str) -> Backend:
    """The backend called `name`; an unknown name is a UsageError that lists the known ones."""
    name = name.strip()
    if name in _FIXED:
        return _FIXED[name]()
    if name.startswith("smtlib:"):
        return _smtlib(name[len("smtlib:"):])
    if name.startswith("portfolio:"):
        return _portfolio(name[len("portfolio:"):])
    raise UsageError(
        f"unknown backend {name!r}",
        hint="known backends: " + ", ".join(_FIXED) + "; and the families " + _FAMILIES,
    )


def all_backends() -> list[Backend]:
    """One instance of every known backend (installed or not), in listing order."""
    return [get_backend(n) for n in known_names()]
