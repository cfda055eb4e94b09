"""Lark's syntax errors as located messages: what came, what the grammar would take there, and a
hint for spellings from other tools (`&&`, `[]`, `Always`, ...) naming the cosmop-lang one."""

from __future__ import annotations

import re

from lark import Lark, Token
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from ..errors import SyntaxError_
from ..source import Source
from .foreign import NOT_EQUAL, SYMBOLS, WORDS
from .parser import reserved_words, statement_words

_TERMINAL_WORDS = {
    "NAME": "a name",
    "NUMBER": "a number",
    "$END": "end of input",
}

_WORD_BEFORE = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\s*\Z")
_WORD_AT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_BOX = re.compile(r"\[[ \t]*\]")


def syntax_error(source: Source, e: UnexpectedInput, parser: Lark) -> SyntaxError_:
    """The located error for Lark's `e` on `source`, with a hint where one helps."""
    error = _plain_error(source, e, parser)
    if error.spans and error.hint is None:
        foreign = _foreign_spelling(source, error.spans[0].start)
        if foreign is not None:
            start, spelling, hint = foreign
            return SyntaxError_(f"`{spelling}` is not cosmop-lang syntax",
                                source.span(start, start + len(spelling)), hint=hint)
    return error


def _foreign_spelling(source: Source, at: int) -> tuple[int, str, str] | None:
    """(offset, spelling, hint) of a spelling from another tool at or just before offset `at`,
    where the parse failed: Lark reads `&&` as `&` `&` and fails at the second one."""
    text = source.text
    for spelling in ("<=>", "&&", "||", "=>", "<>"):
        for start in range(max(0, at - len(spelling) + 1), at + 1):
            if text.startswith(spelling, start):
                if spelling == "<>" and start < at:  # after an operand: `c <> 0`
                    return start, spelling, NOT_EQUAL
                return start, spelling, SYMBOLS[spelling]
    box = _BOX.match(text, at)
    if box is not None:
        return at, box.group(), SYMBOLS["[]"]
    if text.startswith("~", at):
        return at, "~", SYMBOLS["~"]
    here = _WORD_AT.match(text, at)
    if here is not None and here.group() in WORDS:
        return at, here.group(), WORDS[here.group()]
    before = _WORD_BEFORE.search(text, max(0, at - 40), at)
    if before is not None and before.group(1) in WORDS:
        return before.start(1), before.group(1), WORDS[before.group(1)]
    return None


def _describe_terminal(name: str, parser: Lark) -> str:
    if name in _TERMINAL_WORDS:
        return _TERMINAL_WORDS[name]
    try:
        term = parser.get_terminal(name)
    except KeyError:
        return name
    pattern = term.pattern
    if pattern.type == "str":
        return f"`{pattern.value}`"
    return name.lower()


def _expected_text(expected: set[str] | frozenset[str], parser: Lark) -> str:
    words = sorted({_describe_terminal(t, parser) for t in expected})
    # a long list of operators after a complete operand says little: summarise it
    if len(words) > 8:
        if "`&`" in words or "`+`" in words:
            return "an operator (such as `&`, `U` or `+`), `)` or the next statement"
        if "a name" in words or "a number" in words:
            return "a formula or term (a name, a number, `(`, or an operator such as `!` or `F`)"
        return ", ".join(words[:8]) + ", ..."
    if len(words) == 1:
        return words[0]
    return ", ".join(words[:-1]) + " or " + words[-1]


def _plain_error(source: Source, e: UnexpectedInput, parser: Lark) -> SyntaxError_:
    text = source.text
    if isinstance(e, UnexpectedToken):
        tok: Token = e.token
        if tok.type == "$END":
            start = len(text.rstrip()) if text.strip() else 0
            span = source.span(max(0, start - 1), start) if start else source.span(0, 0)
            msg = f"unexpected end of input; expected {_expected_text(e.expected, parser)}"
            return SyntaxError_(msg, span)
        start = tok.start_pos if tok.start_pos is not None else 0
        if text.startswith("/*", start):
            return SyntaxError_("unterminated block comment `/*`", source.span(start, start + 2))
        span = source.span(start, tok.end_pos if tok.end_pos is not None else start + 1)
        value = str(tok)
        try:
            acceptable = set(e.interactive_parser.accepts()) or set(e.expected)
        except Exception:  # noqa: BLE001 - fall back to Lark's merged lookahead
            acceptable = set(e.expected)
        if value in reserved_words(parser) and "NAME" in acceptable:
            if "`bool`" in {_describe_terminal(t, parser) for t in acceptable}:
                return SyntaxError_(
                    f"unexpected `{value}`; expected a type (bool, int, real or an enum name)",
                    span)
            line_start = text.rfind("\n", 0, start) + 1
            if text[line_start:start].strip() or value not in statement_words(parser):
                return SyntaxError_(
                    f"`{value}` is a reserved word and cannot be used as a name", span,
                    hint="choose another name")
        expected = _expected_text(acceptable, parser)
        return SyntaxError_(f"unexpected `{value}`; expected {expected}", span)
    if isinstance(e, UnexpectedCharacters):
        pos = e.pos_in_stream
        ch = text[pos] if pos < len(text) else ""
        span = source.span(pos, pos + 1)
        if text.startswith("/*", pos):
            return SyntaxError_("unterminated block comment `/*`", span)
        shown = ch if ch.isprintable() else f"U+{ord(ch):04X}"
        return SyntaxError_(f"unexpected character `{shown}`", span)
    if isinstance(e, UnexpectedEOF):
        start = len(text)
        return SyntaxError_("unexpected end of input", source.span(max(0, start - 1), start))
    return SyntaxError_(str(e).splitlines()[0], source.span(0, 0))
