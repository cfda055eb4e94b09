"""Locating the data files that ship with the package: the grammar, stdlib and examples.

In a wheel they live under `cosmop_lang/_data/`; in a source checkout (editable install, tests)
they are the top-level `grammar/`, `stdlib/` and `examples/` folders.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

_PKG = Path(__file__).resolve().parent


@cache
def data_dir(name: str) -> Path:
    """The folder `name` (grammar, stdlib or examples), wherever this install keeps it."""
    for candidate in (_PKG / "_data" / name, _PKG.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"cosmop-lang data folder {name!r} is missing from this install")
