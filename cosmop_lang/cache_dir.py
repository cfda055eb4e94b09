"""The folder where cosmop-lang keeps what it computes once and reads back (parse tables, the
help text): `$COSMOP_CACHE_DIR`, else `$XDG_CACHE_HOME/cosmop-lang`, else `~/.cache/cosmop-lang`.
Only `os`: the console script asks for it before anything else is imported."""

from __future__ import annotations

import os


def cache_dir() -> str | None:
    """The cache folder's path (it may not exist yet), or None without a home folder."""
    explicit = os.environ.get("COSMOP_CACHE_DIR")
    if explicit:
        return explicit
    base = os.environ.get("XDG_CACHE_HOME")
    if base:
        return os.path.join(base, "cosmop-lang")
    home = os.path.expanduser("~")
    if home == "~":  # no home folder
        return None
    return os.path.join(home, ".cache", "cosmop-lang")
