"""Where the grammar's text is, and the folder where its compiled forms are kept (Lark's cache
file and the plain tables): nothing here imports Lark, so a parse that goes well never does."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from ..cache_dir import cache_dir
from ..resources import data_dir

#: how the grammar is compiled (`syntax.parser.OPTIONS`), as part of the tables' key
OPTIONS_KEY = "parser=lalr lexer=GrammarLexer keep_all_tokens maybe_placeholders"


@cache
def grammar_text() -> str:
    """The text of `grammar/cltl.lark`."""
    return (data_dir("grammar") / "cltl.lark").read_text(encoding="utf-8")


def cache_folder() -> Path | None:
    """The cache folder (`cache_dir`) as a path."""
    folder = cache_dir()
    return None if folder is None else Path(folder)
