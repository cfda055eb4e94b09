"""The grammar's lexer: Lark's basic lexer rules, one regular expression, one match per token.

The terminals come from `grammar/cltl.lark` as Lark compiled them (`LexerConf`), ordered as
Lark's basic lexer orders them (priority, then the longest possible match first); a string
terminal that a regular one matches whole (`until` and NAME) is found as that terminal and
retyped by its text, as Lark's basic lexer does. What differs is only the cost: Lark's lexer
spends four times the time per token (line counting, callbacks), a third of a parse.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from typing import Any

from lark.common import LexerConf
from lark.exceptions import UnexpectedCharacters
from lark.lexer import Lexer, Token


class _Token(Token):
    """A Lark `Token` that knows its offsets only: line and column are never read (spans are
    made of offsets), and not setting them is a tenth of a parse."""

    __slots__ = ()
    line = column = end_line = end_column = None  # type: ignore[assignment]


def _token(kind: str, value: str, start: int, end: int) -> Token:
    token = str.__new__(_Token, value)
    token.type, token.value, token.start_pos, token.end_pos = kind, value, start, end
    return token


class GrammarLexer(Lexer):
    """A Lark `Lexer` (the `lexer=` option) for the terminals of one grammar."""

    #: Lark's interface for a custom lexer: `lex(lexer_state, parser_state)` on a text slice
    __future_interface__ = 2

    def __init__(self, conf: LexerConf) -> None:
        terminals = list(conf.terminals)
        flags = conf.g_regex_flags or 0
        regular = [t for t in terminals if t.pattern.type == "re"]
        #: a word's terminal, by its text, for each string terminal a regular one matches whole
        self.words: dict[str, str] = {}
        #: the regular terminals that can match such a word
        self.retyped: set[str] = set()
        kept = []
        for term in terminals:
            if term.pattern.type == "str" and not term.pattern.flags:
                owner = next((r for r in regular if not r.pattern.flags and re.fullmatch(
                    r.pattern.to_regexp(), term.pattern.value, flags)), None)
                if owner is not None:
                    self.words[term.pattern.value] = term.name
                    self.retyped.add(owner.name)
                    continue
            kept.append(term)
        kept.sort(key=lambda t: (-t.priority, -t.pattern.max_width, -len(t.pattern.value), t.name))
        self.pattern = re.compile(
            "|".join(f"(?P<{t.name}>{t.pattern.to_regexp()})" for t in kept), flags)
        self.ignore = frozenset(conf.ignore)
        self.names = {t.name: t for t in terminals}

    def lex(self, lexer_state: Any, parser_state: Any) -> Iterator[Token]:
        whole = lexer_state.text
        text: str = whole.text
        pos: int = whole.start
        end: int = whole.end
        match = self.pattern.match
        ignore, retyped, words = self.ignore, self.retyped, self.words
        while pos < end:
            found = match(text, pos, end)
            if found is None:
                line = text.count("\n", 0, pos) + 1
                column = pos - text.rfind("\n", 0, pos)
                raise UnexpectedCharacters(text, pos, line, column, state=parser_state,
                                           terminals_by_name=self.names)
            kind = found.lastgroup
            stop = found.end()
            if kind not in ignore:
                value = found.group()
                if kind in retyped:
                    kind = words.get(value, kind)
                yield _token(kind, value, pos, stop)
            pos = stop
