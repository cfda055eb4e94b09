"""Text to Lark parse tree: the grammar loaded once, syntax errors turned into located messages."""

from __future__ import annotations

from functools import cache
from typing import Any

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from ..errors import SyntaxError_
from ..resources import data_dir
from ..source import Source

KEYWORDS = frozenset(
    ["X", "wX", "Y", "Z", "F", "G", "O", "H", "U", "W", "R", "M", "S", "T", "not", "and", "or", "implies", "iff", "eventually", "always", "once", "historically", "until", "since", "release", "true", "false", "last", "next", "prev", "wnext", "wprev", "min", "max", "abs", "ite", "forall", "exists", "in", "var", "const", "set", "enum", "def", "spec", "bound", "bool", "int", "real", "import", "scene", "primitive", "frame", "init"]
)

_TERMINAL_WORDS = {
    "NAME": "a name",
    "NUMBER": "a number",
    "$END": "end of input",
}


@cache
def grammar_parser() -> Lark:
    """The LALR parser for `grammar/cltl.lark`, built once per process."""
    text = (data_dir("grammar") / "cltl.lark").read_text(encoding="utf-8")
    options = {"parser": "lalr", "propagate_positions": True, "maybe_placeholders": True}
    try:
        # the LALR tables are cached in the temp folder (keyed by the grammar's hash): building
        # them takes longer than the whole compile of most specs
        parser = Lark(text, cache=True, **options)
    except OSError:
        parser = Lark(text, **options)
    _skip_unit_reductions(parser)
    return parser


def _skip_unit_reductions(parser: Lark) -> None:
    """Make the reductions through the precedence chain (`?sum: product`, ...) free.

    Every operand climbs about ten such unit rules; for each, Lark's position propagation
    recomputes the meta of the very child it hands back, to the same values, and that was a
    third of the time of parsing a 100 kB line (profiled). A unit rule reducing a tree now
    returns it as it is; anything else keeps Lark's callback. Lark internals: if they are not
    where this looks, parsing stays as it was.
    """
    try:
        callbacks = parser.parser.parser.parser.callbacks
    except AttributeError:
        return
    for rule, callback in list(callbacks.items()):
        options = rule.options
        if (options.expand1 and not rule.alias and len(rule.expansion) == 1
                and not rule.expansion[0].is_term and not rule.expansion[0].name.startswith("_")
                and not options.empty_indices):
            callbacks[rule] = _unit_reduction(callback)


def _unit_reduction(full: Any) -> Any:
    def reduce(children: list[Any]) -> Any:
        child = children[0]
        return child if isinstance(child, Tree) else full(children)

    return reduce


def parse_tree(source: Source) -> Tree:
    """Parse a whole file into a Lark tree, or raise a located `SyntaxError_`."""
    parser = grammar_parser()
    try:
        return parser.parse(source.text)
    except UnexpectedInput as e:
        error = _syntax_error(source, e, parser)
        earlier = _misused_keyword(source, parser, error.spans[0].start if error.spans else 0)
        raise (earlier or error) from None


_DECL_WORDS = {"var", "const", "set", "enum", "def", "scene", "import", "primitive"}
_TYPE_WORDS = {"bool", "int", "real"}


def _misused_keyword(source: Source, parser: Lark, before: int) -> SyntaxError_ | None:
    """A reserved word where a declaration wants a name or a type, before offset `before`.

    Lark's contextual lexer accepts a keyword where only a name fits (`var X: bool`), so the
    parse fails later, at a use; the real mistake is the declaration, reported here instead.
    """
    try:
        tokens = list(parser.lex(source.text[:before]))
    except Exception:  # noqa: BLE001 - a text that does not even lex: keep the parser's error
        return None
    for i, tok in enumerate(tokens[:-1]):
        nxt = tokens[i + 1]
        word = str(nxt)
        if str(tok) in _DECL_WORDS and word in KEYWORDS:
            return SyntaxError_(
                f"`{word}` is a reserved word and cannot be used as a name",
                source.span(nxt.start_pos, nxt.end_pos), hint="choose another name")
        if (str(tok) == ":" and i >= 2 and word in KEYWORDS and word not in _TYPE_WORDS
                and any(str(t) == "var" for t in tokens[max(0, i - 8):i])
                and not any(str(t) in (":=", "spec") for t in tokens[max(0, i - 8):i])):
            return SyntaxError_(
                f"unexpected `{word}`; expected a type (bool, int, real or an enum name)",
                source.span(nxt.start_pos, nxt.end_pos))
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


def _syntax_error(source: Source, e: UnexpectedInput, parser: Lark) -> SyntaxError_:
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
        expected = _expected_text(acceptable, parser)
        hint = None
        if value in KEYWORDS and "NAME" in acceptable:
            hint = f"`{value}` is a reserved word; choose another name"
        return SyntaxError_(f"unexpected `{value}`; expected {expected}", span, hint=hint)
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
