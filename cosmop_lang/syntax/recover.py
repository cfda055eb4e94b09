"""Every syntax error of a text, not only the first: the text is parsed statement by statement.

A statement begins with its word (`var`, `spec`, ... : the grammar's, see `statement_words`),
and those words are reserved, so outside comments each one begins a statement. Each stretch
from one such word to the next is parsed alone (a slice of the same text, so every offset and
span is the file's own); a stretch that ends too early is parsed again with the next word, so
its error reads as the whole-file parse would put it ("unexpected `spec`"). The first error is
always the one `parse_module` reports. For the language server's diagnostics.
"""

from __future__ import annotations

import itertools
import re
from functools import cache

from lark import Lark
from lark.utils import TextSlice

from ..errors import CosmopError, SyntaxError_
from ..ir import program as P
from ..source import Source
from .build import _engine, parse_decls
from .parser import statement_words


def parse_module_all(source: Source) -> tuple[P.Module | None, list[CosmopError]]:
    """The module and every error found, in the order of the text.

    With no error, the module holds every declaration. Otherwise it holds the declarations of
    the statements that parsed without error, or is None if none did.
    """
    decls, errors = parse_decls(source)
    if not errors:
        return P.Module(source, decls), []
    if not isinstance(errors[0], SyntaxError_):  # the text parsed: its errors are all there
        return P.Module(source, decls), errors
    kept: list[P.Decl] = []
    found: list[CosmopError] = []
    starts = statement_starts(source.text)
    if not starts or starts[0][0] > 0:
        starts.insert(0, (0, ""))
    bounds = [*starts, (len(source.text), "")]
    used_as_name = -1  # the offset of a statement word that the error before used as a name
    for (start, _), (end, word) in itertools.pairwise(bounds):
        chunk_decls, chunk_errors = _parse_slice(source, start, end)
        if chunk_errors and _ends_early(chunk_errors[0], source, end):
            _, chunk_errors = _parse_slice(source, start, end + len(word))
        if start == used_as_name:
            continue  # `var set: int`: no statement begins at `set`
        if chunk_errors:
            found.extend(chunk_errors)
            first = chunk_errors[0]
            if first.spans and first.spans[0].start == end and "reserved word" in first.message:
                used_as_name = end
        else:
            kept.extend(chunk_decls)
    found.sort(key=lambda e: e.spans[0].start if e.spans else -1)
    return (P.Module(source, kept) if kept else None), found


def _parse_slice(source: Source, start: int, end: int) -> tuple[list[P.Decl], list[CosmopError]]:
    if not source.text[start:end].strip():
        return [], []
    return parse_decls(source, TextSlice(source.text, start, end))


def _ends_early(error: CosmopError, source: Source, end: int) -> bool:
    """Whether the parse of a slice that stops before the text does failed at its end."""
    return end < len(source.text) and error.message.startswith("unexpected end of input")


def statement_starts(text: str) -> list[tuple[int, str]]:
    """(offset, word) of each statement word outside comments, in order."""
    scan, words = _scanner(_engine().parser)
    return [(m.start(), m.group("word")) for m in scan.finditer(text)
            if m.lastgroup == "word" and m.group("word") in words]


@cache
def _scanner(parser: Lark) -> tuple[re.Pattern[str], frozenset[str]]:
    """A pattern that steps over what the lexer ignores (comments, spaces), over whole words,
    and over any other character; and the statement words."""
    conf = parser.lexer_conf
    words = statement_words(parser)
    ignored = [t.pattern.to_regexp() for t in conf.terminals if t.name in conf.ignore]
    wordlike = [t.pattern.to_regexp() for t in conf.terminals
                if t.pattern.type == "re" and any(re.fullmatch(t.pattern.to_regexp(), w)
                                                  for w in words)]
    pattern = "|".join([*(f"(?:{p})" for p in ignored), f"(?P<word>{'|'.join(wordlike)})",
                        r"(?s:.)"])
    return re.compile(pattern), words

