"""Lark parse tree to the surface AST: declarations (`ir.program`) holding expression `Node`s.

The expression walk is iterative (an explicit stack), so parentheses nested thousands deep and
100 kB lines are no problem; chains of `&` and `|` become one n-ary node. Reserved words used as
names are rejected here, because Lark's contextual lexer would accept them where only a name fits.
"""

from __future__ import annotations

from typing import Any

from lark import Token, Tree

from ..errors import InputError, SyntaxError_
from ..ir import program as P
from ..ir.nodes import Node
from ..source import Source, Span
from .numbers import MAX_DIGITS, NumberTooLarge, parse_exact
from .parser import KEYWORDS, parse_tree

_WORD_OPS = {
    "not": "not", "!": "not", "eventually": "F", "always": "G", "once": "O",
    "historically": "H", "until": "U", "since": "S", "release": "R",
    "&": "and", "and": "and", "|": "or", "or": "or", "->": "implies", "implies": "implies",
    "<->": "iff", "iff": "iff", "+": "add", "-": "sub", "*": "mul", "/": "div",
}


def parse_module(source: Source) -> P.Module:
    """Parse a source file into its declarations."""
    tree = parse_tree(source)
    builder = _Builder(source)
    return P.Module(source, [builder.decl(child) for child in tree.children])


class _Builder:
    def __init__(self, source: Source) -> None:
        self.source = source

    # ---- spans ----
    def span(self, item: Tree | Token) -> Span:
        if isinstance(item, Token):
            start = item.start_pos or 0
            return self.source.span(start, item.end_pos if item.end_pos is not None else start)
        meta = item.meta
        if getattr(meta, "empty", True):
            return self.source.span(0, 0)
        return self.source.span(meta.start_pos, meta.end_pos)

    def name(self, tree: Tree) -> tuple[str, Span]:
        tok = tree.children[0]
        text = str(tok)
        span = self.span(tok)
        if text in KEYWORDS:
            raise SyntaxError_(
                f"`{text}` is a reserved word and cannot be used as a name", span,
                hint="choose another name",
            )
        return text, span

    def set_ref(self, tree: Tree) -> P.SetRef:
        parts = [self.name(c) for c in tree.children]
        return P.SetRef(tuple(p for p, _ in parts), self.span(tree))

    def binding(self, tree: Tree) -> P.Binding:
        name, nspan = self.name(tree.children[0])
        if tree.data == "binding_literal":
            elems = [self.name(c) for c in tree.children[1:] if c is not None]
            ref = P.SetRef(
                (), self.span(tree), tuple(e for e, _ in elems), tuple(s for _, s in elems)
            )
            return P.Binding(name, nspan, ref)
        return P.Binding(name, nspan, self.set_ref(tree.children[1]))

    # ---- declarations ----
    def decl(self, tree: Tree) -> P.Decl:
        kind = tree.data
        ch = tree.children
        span = self.span(tree)
        if kind == "var_decl":
            name, nspan = self.name(ch[0])
            sets: tuple[P.SetRef, ...] = ()
            if ch[1] is not None:
                sets = tuple(self.set_ref(c) for c in ch[1].children)
            type_tree = ch[2]
            first = type_tree.children[0]
            if isinstance(first, Tree):
                type_name, tspan = self.name(first)
            else:
                type_name, tspan = str(first), self.span(first)
            return P.VarDecl(name, nspan, type_name, tspan, sets)
        if kind == "const_decl":
            name, nspan = self.name(ch[0])
            return P.ConstDecl(name, nspan, self.expr(ch[1]))
        if kind in ("set_decl", "enum_decl"):
            name, nspan = self.name(ch[0])
            items = [self.name(c) for c in ch[1:] if c is not None]
            cls = P.SetDecl if kind == "set_decl" else P.EnumDecl
            return cls(name, nspan, tuple(i for i, _ in items), tuple(s for _, s in items))
        if kind == "bound_decl":
            return P.BoundDecl(span, self.expr(ch[0]))
        if kind == "def_decl":
            name, nspan = self.name(ch[0])
            params: tuple[str, ...] | None = None
            pspans: tuple[Span, ...] = ()
            if ch[1] is not None:
                ps = [self.name(c) for c in ch[1].children if c is not None]
                params, pspans = tuple(p for p, _ in ps), tuple(s for _, s in ps)
            return P.DefDecl(name, nspan, params, pspans, self.expr(ch[2]))
        if kind == "spec_decl":
            return P.SpecDecl(span, self.expr(ch[0]))
        if kind == "import_decl":
            name, nspan = self.name(ch[0])
            return P.ImportDecl(name, nspan)
        if kind == "scene_decl":
            name, nspan = self.name(ch[0])
            return P.SceneDecl(name, nspan)
        if kind == "primitive_decl":
            name, nspan = self.name(ch[0])
            bindings: tuple[P.Binding, ...] = ()
            if ch[1] is not None:
                bindings = tuple(self.binding(b) for b in ch[1].children)
            return P.PrimitiveDecl(name, nspan, bindings, self.expr(ch[2]))
        if kind == "frame_decl":
            return P.FrameDecl(span, self.expr(ch[0]))
        if kind == "init_decl":
            return P.InitDecl(span, self.expr(ch[0]))
        raise SyntaxError_(f"unknown statement {kind}", span)  # pragma: no cover - grammar bug

    # ---- expressions (iterative) ----
    def expr(self, root: Tree | Token) -> Node:
        done: dict[int, Any] = {}
        stack: list[tuple[Any, bool]] = [(root, False)]
        while stack:
            item, ready = stack.pop()
            if isinstance(item, Token) or item is None:
                continue
            if not ready:
                stack.append((item, True))
                for child in self._expr_children(item):
                    stack.append((child, False))
                continue
            done[id(item)] = self._expr_node(item, done)
        return done[id(root)]

    def _expr_children(self, tree: Tree) -> list[Any]:
        kind = tree.data
        if kind in ("name", "binding", "binding_literal", "set_ref"):
            return []
        if kind == "binary" and self._assoc_op(tree) in ("and", "or"):
            return self._assoc_operands(tree, self._assoc_op(tree))
        if kind == "quantifier":
            return [tree.children[-1]]
        return [c for c in tree.children if isinstance(c, Tree) and not c.data.endswith("_op")
]

    def _assoc_op(self, tree: Tree) -> str | None:
        if tree.data != "binary":
            return None
        return _WORD_OPS.get(str(tree.children[1].children[0]))

    def _assoc_operands(self, tree: Tree, op: str) -> list[Any]:
        """Operands of a chain `a & b & c ...` (left-assoc in the grammar), left to right."""
        operands: list[Any] = []
        node = tree
        while isinstance(node, Tree) and self._assoc_op(node) == op:
            operands.append(node.children[2])
            node = node.children[0]
        operands.append(node)
        operands.reverse()
        return operands

    def _expr_node(self, tree: Tree, done: dict[int, Any]) -> Node:
        kind = tree.data
        ch = tree.children
        span = self.span(tree)

        def sub(t: Any) -> Node:
            return done[id(t)]

        if kind == "name":
            text, nspan = self.name(tree)
            return Node("name", (), text, nspan)
        if kind == "number":
            try:
                value = parse_exact(str(ch[0]))
            except NumberTooLarge:
                raise InputError(
                    f"this number has more than {MAX_DIGITS} digits, more than cosmop-lang "
                    "computes with exactly", span) from None
            return Node("num", (), value, span)
        if kind == "true":
            return Node("bool", (), True, span)
        if kind == "false":
            return Node("bool", (), False, span)
        if kind == "last0":
            return Node("last0", (), None, span)
        if kind == "last":
            return Node("lastf", (sub(ch[-1]),), None, span)
        if kind == "negate":
            return Node("neg", (sub(ch[0]),), None, span)
        if kind == "unary":
            word = str(ch[0].children[0])
            return Node(_WORD_OPS.get(word, word), (sub(ch[1]),), None, span)
        if kind == "binary":
            word = str(ch[1].children[0])
            op = _WORD_OPS.get(word, word)
            if op in ("and", "or"):
                operands = tuple(sub(t) for t in self._assoc_operands(tree, op))
                return Node(op, operands, None, span)
            return Node(op, (sub(ch[0]), sub(ch[2])), None, span)
        if kind == "chain":
            operands = tuple(sub(t) for t in ch[0::2])
            ops = tuple(str(t.children[0]) for t in ch[1::2])
            return Node("chain", operands, ops, span)
        if kind == "shift":
            return Node("shift", (sub(ch[1]),), str(ch[0].children[0]), span)
        if kind == "builtin":
            args = tuple(sub(t) for t in ch[1:] if t is not None)
            return Node("call", args, str(ch[0].children[0]), span)
        if kind == "call":
            name, _ = self.name(ch[0])
            args = tuple(sub(t) for t in ch[1:] if t is not None)
            return Node("call", args, name, span)
        if kind == "field":
            fname, _ = self.name(ch[1])
            return Node("field", (sub(ch[0]),), fname, span)
        if kind == "index":
            return Node("index", tuple(sub(t) for t in ch), None, span)
        if kind == "quantifier":
            quant = str(ch[0].children[0])
            bindings = tuple(self.binding(b) for b in ch[1:-1])
            return Node(quant, (sub(ch[-1]),), bindings, span)
        raise SyntaxError_(f"unsupported syntax {kind}", span)  # pragma: no cover
