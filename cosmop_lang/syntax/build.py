"""Text to the surface AST: declarations (`ir.program`) holding expression `Node`s.

`AstBuilder` has one method per rule of `grammar/cltl.lark`, embedded in the LALR parser (the
plain tables' driver, `syntax.driver`, or Lark's own loop): each method runs when its rule is reduced and gets the values already built
for the rule's children (every token kept), so no parse tree is built and nothing recurses:
parentheses nested 100,000 deep are no problem. A node's span runs from its first to its last
token, parentheses around an operand included in its parent's span but not in its own; chains
of `&` and `|` become one n-ary node. Errors a method finds (a number too large) wait until the
whole text has parsed, so a syntax error is reported first, as the grammar finds it.
"""

from __future__ import annotations

import gc
import threading
from dataclasses import dataclass
from fractions import Fraction
from functools import cache
from typing import TYPE_CHECKING, Any

from ..errors import CosmopError, InputError
from ..ir import program as P
from ..ir.nodes import BINARY_TEMPORAL, INTERVAL_TEMPORAL, Node
from ..source import Source, Span
from .numbers import MAX_DIGITS, NumberTooLarge, parse_exact

if TYPE_CHECKING:
    from lark import Lark
    from lark.utils import TextSlice

    from .driver import Driver

_WORD_OPS = {
    "not": "not", "!": "not", "eventually": "F", "always": "G", "once": "O",
    "historically": "H", "until": "U", "since": "S", "release": "R",
    "&": "and", "and": "and", "|": "or", "or": "or", "->": "implies", "implies": "implies",
    "<->": "iff", "iff": "iff", "+": "add", "-": "sub", "*": "mul", "/": "div",
}


def parse_module(source: Source) -> P.Module:
    """Parse a source file into its declarations, or raise the first error, located."""
    decls, errors = parse_decls(source)
    if errors:
        raise errors[0]
    return P.Module(source, decls)


def parse_decls(source: Source, part: TextSlice | None = None,
                ) -> tuple[list[P.Decl], list[CosmopError]]:
    """The declarations of a text (or of the `part` of it given) and the errors found in them;
    a syntax error stops the parse (it is then the only error, and no declaration is returned).

    The plain tables' driver (`syntax.driver`) parses first; a text it does not take is parsed
    again by Lark, whose error is the one reported, so both ways give the same answers."""
    fast = _fast()
    if fast is not None:
        with _LOCK:
            driver, builder = fast
            builder.source, builder.errors = source, []
            collecting = gc.isenabled()
            gc.disable()  # see below
            try:
                if part is None:
                    decls = driver.parse(source.text)
                else:
                    decls = driver.parse(part.text, part.start, part.end)
                return decls, builder.errors
            except _not_parsed():
                pass
            finally:
                if collecting:
                    gc.enable()
                builder.errors, builder.source = [], None
    return _parse_with_lark(source, part)


def _parse_with_lark(source: Source, part: TextSlice | None,
                     ) -> tuple[list[P.Decl], list[CosmopError]]:
    from lark.exceptions import UnexpectedInput

    from .messages import syntax_error

    engine = _engine()
    with engine.lock:
        builder = engine.builder
        builder.source = source
        builder.errors = []
        collecting = gc.isenabled()
        # the parse allocates a few objects per character and frees none: the cyclic collector
        # would walk them all again and again (a third of the time of a 1 MB spec)
        gc.disable()
        try:
            decls = engine.parser.parse(source.text if part is None else part)
        except UnexpectedInput as e:
            return [], [syntax_error(source, e, engine.parser)]
        finally:
            if collecting:
                gc.enable()
            errors, builder.errors = builder.errors, []
            builder.source = None
    return decls, errors


def _not_parsed() -> type[Exception]:
    from .driver import NotParsed

    return NotParsed


#: one parse at a time on the driver's builder
_LOCK = threading.Lock()


@cache
def _fast() -> tuple[Driver, AstBuilder] | None:
    """The driver over the plain tables (made from Lark's on the first run), or None if the
    grammar needs Lark's own loop."""
    from .driver import Driver
    from .grammar_source import OPTIONS_KEY, cache_folder, grammar_text
    from .tables import build_tables, load_tables, save_tables

    builder = AstBuilder()
    grammar, folder = grammar_text(), cache_folder()
    tables = load_tables(grammar, OPTIONS_KEY, folder)
    if tables is None:
        tables = build_tables(_engine().parser, builder, grammar, OPTIONS_KEY)
        if tables is None:
            return None
        save_tables(tables, folder)
    return Driver(tables, builder), builder


@dataclass
class _Engine:
    parser: Lark
    builder: AstBuilder
    lock: threading.Lock


@cache
def _engine() -> _Engine:
    """Lark's parser of the grammar with the builder embedded (for errors, and the tables)."""
    from .parser import build_parser

    builder = AstBuilder()
    return _Engine(build_parser(builder), builder, threading.Lock())


class _Group:
    """An operand in parentheses: the node, and the extent of the parentheses (which count in
    the parent's span, not in the node's own)."""

    __slots__ = ("end", "inner", "start")

    def __init__(self, inner: Any, start: int, end: int) -> None:
        self.inner, self.start, self.end = inner, start, end


class _Chain:
    """`a & b & c ...` while it grows: one list appended to at each `&`, so a chain of n
    operands costs n, not n**2; it becomes one n-ary node where it is used."""

    __slots__ = ("end", "op", "operands", "start")

    def __init__(self, op: str, operands: list[Node], start: int, end: int) -> None:
        self.op, self.operands, self.start, self.end = op, operands, start, end


def _start(item: Any) -> int:
    if isinstance(item, Node):
        return item.span.start  # type: ignore[union-attr]
    return item.start_pos if isinstance(item, str) else item.start  # type: ignore[no-any-return]


def _end(item: Any) -> int:
    if isinstance(item, Node):
        return item.span.end  # type: ignore[union-attr]
    return item.end_pos if isinstance(item, str) else item.end  # type: ignore[no-any-return]


def _names(children: list[Any]) -> list[Node]:
    return [c for c in children if isinstance(c, Node)]


class AstBuilder:
    """One method per rule of the grammar (see the module docstring); `source` is the text
    being parsed, `errors` what the methods found in it. Lark takes it as its `transformer`
    (any object with the rules' methods); a token is a `str` with offsets, Lark's or the
    driver's."""

    def __init__(self) -> None:
        self.source: Source | None = None
        self.errors: list[CosmopError] = []

    # ---- values ----
    def span(self, start: int, end: int) -> Span:
        return Span(self.source, start, max(start, end))  # type: ignore[arg-type]

    def node(self, item: Any) -> Node:
        """The node of an operand: parentheses dropped, a growing chain closed."""
        if type(item) is _Group:
            item = item.inner
        if type(item) is _Chain:
            return Node(item.op, tuple(item.operands), None, self.span(item.start, item.end))
        return item  # type: ignore[no-any-return]

    # ---- names and sets ----
    def name(self, ch: list[Any]) -> Node:
        tok = ch[0]
        return Node("name", (), str(tok), self.span(tok.start_pos, tok.end_pos))

    def set_ref(self, ch: list[Any]) -> P.SetRef:
        names = _names(ch)
        return P.SetRef(tuple(n.attr for n in names), self.span(_start(ch[0]), _end(ch[-1])))

    def binding(self, ch: list[Any]) -> P.Binding:
        return P.Binding(ch[0].attr, ch[0].span, ch[2])

    def binding_literal(self, ch: list[Any]) -> P.Binding:
        elems = _names(ch[1:])
        ref = P.SetRef((), self.span(_start(ch[0]), _end(ch[-1])),
                       tuple(e.attr for e in elems), tuple(e.span for e in elems))
        return P.Binding(ch[0].attr, ch[0].span, ref)

    def index_sets(self, ch: list[Any]) -> tuple[P.SetRef, ...]:
        return tuple(c for c in ch if isinstance(c, P.SetRef))

    def params(self, ch: list[Any]) -> list[Node]:
        return _names(ch)

    def prim_params(self, ch: list[Any]) -> tuple[P.Binding, ...]:
        return tuple(c for c in ch if isinstance(c, P.Binding))

    def type_name(self, ch: list[Any]) -> tuple[str, Span]:
        first = ch[0]
        if isinstance(first, Node):
            return first.attr, first.span  # type: ignore[return-value]
        return str(first), self.span(first.start_pos, first.end_pos)

    # ---- statements ----
    def start(self, ch: list[Any]) -> list[P.Decl]:
        return ch

    def var_decl(self, ch: list[Any]) -> P.VarDecl:
        _, name, sets, _, (type_name, tspan) = ch
        return P.VarDecl(name.attr, name.span, type_name, tspan, sets or ())

    def const_decl(self, ch: list[Any]) -> P.ConstDecl:
        return P.ConstDecl(ch[1].attr, ch[1].span, self.node(ch[3]))

    def set_decl(self, ch: list[Any]) -> P.SetDecl:
        items = _names(ch[2:])
        return P.SetDecl(ch[1].attr, ch[1].span, tuple(i.attr for i in items),
                         tuple(i.span for i in items))

    def enum_decl(self, ch: list[Any]) -> P.EnumDecl:
        items = _names(ch[2:])
        return P.EnumDecl(ch[1].attr, ch[1].span, tuple(i.attr for i in items),
                          tuple(i.span for i in items))

    def bound_decl(self, ch: list[Any]) -> P.BoundDecl:
        return P.BoundDecl(self.span(ch[0].start_pos, _end(ch[1])), self.node(ch[1]))

    def semantics_decl(self, ch: list[Any]) -> P.SemanticsDecl:
        kind = ch[1]  # the word (`_semantics_kind` is inlined)
        return P.SemanticsDecl(self.span(ch[0].start_pos, kind.end_pos), str(kind))

    def def_decl(self, ch: list[Any]) -> P.DefDecl:
        _, name, params, _, body = ch
        names = None if params is None else tuple(p.attr for p in params)
        spans = () if params is None else tuple(p.span for p in params)
        return P.DefDecl(name.attr, name.span, names, spans, self.node(body))

    def spec_decl(self, ch: list[Any]) -> P.SpecDecl:
        return P.SpecDecl(self.span(ch[0].start_pos, _end(ch[1])), self.node(ch[1]))

    def import_decl(self, ch: list[Any]) -> P.ImportDecl:
        return P.ImportDecl(ch[1].attr, ch[1].span)

    def scene_decl(self, ch: list[Any]) -> P.SceneDecl:
        return P.SceneDecl(ch[1].attr, ch[1].span)

    def primitive_decl(self, ch: list[Any]) -> P.PrimitiveDecl:
        _, name, bindings, _, body = ch
        return P.PrimitiveDecl(name.attr, name.span, bindings or (), self.node(body))

    def frame_decl(self, ch: list[Any]) -> P.FrameDecl:
        return P.FrameDecl(self.span(ch[0].start_pos, _end(ch[1])), self.node(ch[1]))

    def init_decl(self, ch: list[Any]) -> P.InitDecl:
        return P.InitDecl(self.span(ch[0].start_pos, _end(ch[1])), self.node(ch[1]))

    def property_decl(self, ch: list[Any]) -> P.PropertyDecl:
        return P.PropertyDecl(ch[1].attr, ch[1].span, self.node(ch[3]))

    # ---- operators: the token itself ----
    def _token(self, ch: list[Any]) -> str:
        return ch[0]  # type: ignore[no-any-return]

    iff_op = imp_op = or_op = and_op = temp_op = un_op = rel_op = add_op = mul_op = _token
    quant_op = shift_op = builtin_op = _token

    # ---- formulas and terms ----
    def group(self, ch: list[Any]) -> _Group:
        """`( formula )`."""
        return _Group(ch[1].inner if type(ch[1]) is _Group else ch[1],
                      ch[0].start_pos, ch[2].end_pos)

    def binary(self, ch: list[Any]) -> Node | _Chain:
        left, tok, right = ch
        word = str(tok)
        op = _WORD_OPS.get(word, word)
        start, end = _start(left), _end(right)
        if op == "and" or op == "or":
            inner = left.inner if type(left) is _Group else left
            if type(inner) is _Chain and inner.op == op:
                inner.operands.append(self.node(right))
                inner.start, inner.end = start, end
                return inner
            return _Chain(op, [self.node(left), self.node(right)], start, end)
        return Node(op, (self.node(left), self.node(right)), None, self.span(start, end))

    def unary(self, ch: list[Any]) -> Node:
        tok, operand = ch
        word = str(tok)
        return Node(_WORD_OPS.get(word, word), (self.node(operand),), None,
                    self.span(tok.start_pos, _end(operand)))

    def interval(self, ch: list[Any]) -> tuple[Node, Node]:
        """`[a, b]`: the two bounds of a window, still expressions (constants, checked later)."""
        return self.node(ch[1]), self.node(ch[3])

    def _window_op(self, tok: str) -> str:
        """The interval operator of an operator token, e.g. `F` -> `F[]`; an operator that
        takes no window is an error (recorded; the parse goes on)."""
        op = _WORD_OPS.get(str(tok), str(tok))
        if op + "[]" not in INTERVAL_TEMPORAL:
            self.errors.append(InputError(
                f"`{tok}` takes no window [a, b]; only F, G, O, H, U, R, S and T do",
                self.span(tok.start_pos, tok.end_pos)))
            return "F[]" if op not in BINARY_TEMPORAL else "U[]"
        return op + "[]"

    def interval_unary(self, ch: list[Any]) -> Node:
        """`F[a, b] φ`: args (a, b, φ)."""
        tok, (lo, hi), operand = ch
        return Node(self._window_op(tok), (lo, hi, self.node(operand)), None,
                    self.span(tok.start_pos, _end(operand)))

    def interval_binary(self, ch: list[Any]) -> Node:
        """`φ U[a, b] ψ`: args (a, b, φ, ψ)."""
        left, tok, (lo, hi), right = ch
        return Node(self._window_op(tok), (lo, hi, self.node(left), self.node(right)), None,
                    self.span(_start(left), _end(right)))

    def negate(self, ch: list[Any]) -> Node:
        return Node("neg", (self.node(ch[1]),), None, self.span(ch[0].start_pos, _end(ch[1])))

    def chain(self, ch: list[Any]) -> Node:
        return Node("chain", tuple(self.node(t) for t in ch[0::2]),
                    tuple(str(t) for t in ch[1::2]), self.span(_start(ch[0]), _end(ch[-1])))

    def quantifier(self, ch: list[Any]) -> Node:
        bindings = tuple(c for c in ch[1:-1] if isinstance(c, P.Binding))
        return Node(str(ch[0]), (self.node(ch[-1]),), bindings,
                    self.span(ch[0].start_pos, _end(ch[-1])))

    def number(self, ch: list[Any]) -> Node:
        tok = ch[0]
        span = self.span(tok.start_pos, tok.end_pos)
        try:
            value = parse_exact(str(tok))
        except NumberTooLarge:
            self.errors.append(InputError(
                f"this number has more than {MAX_DIGITS} digits, more than cosmop-lang computes "
                "with exactly", span))
            value = Fraction(0)
        return Node("num", (), value, span)

    def true(self, ch: list[Any]) -> Node:
        return Node("bool", (), True, self.span(ch[0].start_pos, ch[0].end_pos))

    def false(self, ch: list[Any]) -> Node:
        return Node("bool", (), False, self.span(ch[0].start_pos, ch[0].end_pos))

    def last0(self, ch: list[Any]) -> Node:
        return Node("last0", (), None, self.span(ch[0].start_pos, ch[0].end_pos))

    def last(self, ch: list[Any]) -> Node:
        return Node("lastf", (self.node(ch[2]),), None,
                    self.span(ch[0].start_pos, ch[-1].end_pos))

    def shift(self, ch: list[Any]) -> Node:
        return Node("shift", (self.node(ch[2]),), str(ch[0]),
                    self.span(ch[0].start_pos, ch[-1].end_pos))

    def _arguments(self, ch: list[Any]) -> tuple[Node, ...]:
        return tuple(self.node(c) for c in ch[2:-1] if c is not None and not isinstance(c, str))

    def builtin(self, ch: list[Any]) -> Node:
        return Node("call", self._arguments(ch), str(ch[0]),
                    self.span(ch[0].start_pos, ch[-1].end_pos))

    def call(self, ch: list[Any]) -> Node:
        return Node("call", self._arguments(ch), ch[0].attr,
                    self.span(ch[0].span.start, ch[-1].end_pos))

    def field(self, ch: list[Any]) -> Node:
        path, _, name = ch
        return Node("field", (self.node(path),), name.attr,
                    self.span(_start(path), name.span.end))

    def index(self, ch: list[Any]) -> Node:
        items = (self.node(ch[0]), *(self.node(c) for c in ch[2:-1] if not isinstance(c, str)))
        return Node("index", items, None, self.span(_start(ch[0]), ch[-1].end_pos))
