"""The table behind `cosmopc backends`: each backend, whether it is there, and whether it works.

"Working" means a tiny real solve gave the right answer and value, not just that a module or
binary was found.
"""

from __future__ import annotations

from typing import Any

from ..errors import CosmopError
from .base import Backend, SmtProblem
from .registry import all_backends, default_backend

_PROBE = SmtProblem("QF_LIA", [("x", "Int")], "(assert (and (> x 1) (< x 3)))\n")


def probe(backend: Backend, timeout: float = 20.0) -> str | None:
    """None when `backend` solves x in (1, 3) as x = 2, else what went wrong."""
    try:
        result, values = backend.solve(_PROBE, timeout)
    except CosmopError as exc:
        return exc.message
    except Exception as exc:  # noqa: BLE001 - the listing must survive any broken solver
        return f"{type(exc).__name__}: {exc}"
    if result.status != "sat" or values.get("x") != 2:
        return f"wrong answer: {result.status} {values} {result.reason}".strip()
    return None


def backend_table(*, check_working: bool = True) -> list[dict[str, Any]]:
    """One row per known backend.

    Keys: name, default (whether a solve without --backend uses it), installed, working,
    version, logics, description, and problem (why it does not work, None when it does).
    """
    default = default_backend()
    rows = []
    for backend in all_backends():
        installed = backend.is_installed()
        problem = probe(backend) if installed and check_working else None
        rows.append({
            "name": backend.name,
            "default": backend.name == default,
            "installed": installed,
            "working": installed and check_working and problem is None,
            "version": backend.version() if installed else None,
            "logics": sorted(backend.logics),
            "description": backend.description,
            "problem": problem if installed else "not installed",
        })
    return rows


def listing_text(rows: list[dict[str, Any]]) -> str:
    """The rows of `backend_table` as a text table with a header; the default is marked."""
    table = [["backend", "state", "version", "logics"]]
    for r in rows:
        state = "ok" if r.get("working") else ("installed" if r.get("installed") else "missing")
        name = r["name"] + (" (default)" if r.get("default") else "")
        table.append([name, state, r.get("version") or "-", ",".join(r.get("logics", []))])
    widths = [max(len(row[i]) for row in table) for i in range(3)]
    lines = ["  ".join([*(c.ljust(w) for c, w in zip(row, widths)), row[3]]).rstrip()
             for row in table]
    lines.append("ok: a test problem solved right here; the default is used without --backend")
    return "\n".join(lines)
