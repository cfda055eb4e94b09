"""The LALR parser of `grammar/cltl.lark`, its tables cached on disk, and what the grammar says
about words: the reserved words and the words that begin a statement.

The tables take longer to build than most specs take to compile, so they are kept in the user's
cache folder under a name made of the hash of the grammar, the Lark version and the options: a
changed grammar gets new tables. Lark writes the file in place, so it is read and written under
a lock: parallel runs never read half a file. The lexer is Lark's basic one: a reserved word is always
a keyword token, so a reserved word where a name belongs is a syntax error at that very word.
"""

from __future__ import annotations

import hashlib
import re
import sys
from functools import cache
from pathlib import Path
from typing import Any

from lark import Lark, Transformer

from .grammar_source import cache_folder, grammar_text
from .lexer import GrammarLexer

#: how the grammar is compiled: every token stays in the children (the builder makes spans of
#: the first and the last), `[x]` gives None when absent (`grammar_source.OPTIONS_KEY` names it)
OPTIONS: dict[str, Any] = {
    "parser": "lalr", "lexer": GrammarLexer, "keep_all_tokens": True, "maybe_placeholders": True,
}


def build_parser(transformer: Transformer | None = None, text: str | None = None) -> Lark:
    """The LALR parser of the grammar (or of the grammar `text`), with `transformer` run at
    each reduction (no tree is built then), from cached tables when they are there."""
    import lark

    text = grammar_text() if text is None else text
    key = hashlib.sha256(
        f"{text}\0{lark.__version__}\0{sorted(OPTIONS.items())}\0{sys.version_info[:2]}".encode()
    ).hexdigest()[:24]
    folder = _cache_folder()
    if folder is not None:
        path = folder / f"cltl-{key}.lark"
        try:
            folder.mkdir(parents=True, exist_ok=True)
            with open(folder / f".cltl-{key}.lock", "ab") as lock:
                _lock(lock)
                return Lark(text, cache=str(path), transformer=transformer, **OPTIONS)
        except OSError:
            pass
    return Lark(text, transformer=transformer, **OPTIONS)


def _lock(file: Any) -> None:
    """Hold `file` locked until it is closed: Lark writes its cache file in place, so one
    process at a time reads or writes it (a reader never sees half a file)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no lock
        return
    fcntl.flock(file.fileno(), fcntl.LOCK_EX)


def _cache_folder() -> Path | None:
    return cache_folder()


@cache
def reserved_words(parser: Lark) -> frozenset[str]:
    """The reserved words: every word the grammar spells out (`X`, `until`, `var`, `bool`...)."""
    return frozenset(
        t.pattern.value for t in parser.terminals
        if t.pattern.type == "str" and _WORD.fullmatch(t.pattern.value)
    )


_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


@cache
def statement_words(parser: Lark) -> frozenset[str]:
    """The words that begin a statement (`var`, `spec`, ...): the first symbol of each
    alternative of the grammar's `stmt`."""
    rules = parser.rules
    kinds = {r.expansion[0].name for r in rules if r.origin.name == "stmt"}
    firsts = {r.expansion[0].name for r in rules if r.origin.name in kinds and r.expansion}
    return frozenset(
        t.pattern.value for t in parser.terminals if t.name in firsts and t.pattern.type == "str"
    )
