"""Where the grammar's text is, and the folder where its compiled forms are kept (Lark's cache
file and the plain tables): nothing here imports Lark, so a parse that goes well never does."""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

from ..resources import data_dir

#: how the grammar is compiled (`syntax.parser.OPTIONS`), as part of the tables' key
OPTIONS_KEY = "parser=lalr lexer=GrammarLexer keep_all_tokens maybe_placeholders"


@cache
def grammar_text() -> str:
    """The text of `grammar/cltl.lark`."""
    return (data_dir("grammar") / "cltl.lark").read_text(encoding="utf-8")


def cache_folder() -> Path | None:
    """`$COSMOP_CACHE_DIR`, else `$XDG_CACHE_HOME/cosmop-lang`, else `~/.cache/cosmop-lang`."""
    explicit = os.environ.get("COSMOP_CACHE_DIR")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME")
    if base:
        return Path(base) / "cosmop-lang"
    try:
        return Path.home() / ".cache" / "cosmop-lang"
    except RuntimeError:  # no home folder
        return None
