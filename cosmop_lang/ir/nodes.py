"""IR nodes: one small immutable `Node` class for formulas and terms, with s-expression reprs.

A node is an operator name (`op`), a tuple of child nodes (`args`), an operator-specific payload
(`attr`: a name, a number, a relation), the `span` it came from and, on core nodes, its `type`
(an `ir.types.Type`, set by the expander; None on surface nodes). The same class serves the
surface AST (names, calls, quantifiers, chains) and the core IR after expansion (variables,
numbers, comparisons); `SURFACE_OPS` and `CORE_OPS` list which operators each stage may hold
(the tests check that the expander's, the lowering's and the certifier's rule tables cover
exactly these).
Nodes compare by identity; `Interner` hash-conses core nodes so equal subtrees written at one
place of the source (a definition inlined twice, a quantifier's body unrolled) are shared, while
equal subtrees written at two places stay two nodes, each with its own span.
"""

from __future__ import annotations

from collections.abc import Iterator
from fractions import Fraction
from typing import Any

from ..source import Span
from .types import BOOL, Type

#: unary temporal operators on formulas
UNARY_TEMPORAL = frozenset({"X", "wX", "Y", "Z", "F", "G", "O", "H"})
#: binary temporal operators on formulas
BINARY_TEMPORAL = frozenset({"U", "W", "R", "M", "S", "T"})
#: interval operators (`F[a,b] φ`, `φ U[a,b] ψ`): on the surface their args are (a, b, operands),
#: in the core (operands) with `attr` = (a, b), two naturals a <= b
INTERVAL_UNARY = frozenset({"F[]", "G[]", "O[]", "H[]"})
INTERVAL_BINARY = frozenset({"U[]", "R[]", "S[]", "T[]"})
INTERVAL_TEMPORAL = INTERVAL_UNARY | INTERVAL_BINARY
#: the interval operators that look into the past
INTERVAL_PAST = frozenset({"O[]", "H[]", "S[]", "T[]"})
BOOL_CONNECTIVES = frozenset({"not", "and", "or", "implies", "iff"})
ARITH_OPS = frozenset({"neg", "add", "sub", "mul", "div", "min", "max", "abs", "ite"})
SHIFTS = frozenset({"next", "prev", "wnext", "wprev"})
RELATIONS = ("==", "!=", "<", "<=", ">", ">=")

CORE_OPS = (
    frozenset({"bool", "num", "var", "member", "cmp", "last0", "lastf", "shift"})
    | UNARY_TEMPORAL
    | BINARY_TEMPORAL
    | INTERVAL_TEMPORAL
    | BOOL_CONNECTIVES
    | ARITH_OPS
)
#: what the parser builds: names, calls (definitions and min/max/abs/ite), fields, indices,
#: quantifiers and relation chains, besides the operators that stay as they are
SURFACE_OPS = (
    frozenset({"name", "call", "field", "index", "forall", "exists", "chain",
               "num", "bool", "last0", "lastf", "shift", "neg", "add", "sub", "mul", "div"})
    | UNARY_TEMPORAL
    | BINARY_TEMPORAL
    | INTERVAL_TEMPORAL
    | BOOL_CONNECTIVES
)


class Node:
    """An immutable IR node; see the module docstring."""

    __slots__ = ("args", "attr", "op", "span", "type")

    op: str
    args: tuple[Node, ...]
    attr: Any
    span: Span | None
    type: Type | None

    def __init__(
        self, op: str, args: tuple[Node, ...] = (), attr: Any = None, span: Span | None = None,
        type: Type | None = None,
    ) -> None:
        setattr_ = object.__setattr__
        setattr_(self, "op", op)
        setattr_(self, "args", args)
        setattr_(self, "attr", attr)
        setattr_(self, "span", span)
        setattr_(self, "type", type)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("IR nodes are immutable")

    def __repr__(self) -> str:
        return to_sexpr(self)


def _atom_text(node: Node) -> str:
    a = node.attr
    if node.op == "num":
        return str(a) if isinstance(a, Fraction) else repr(a)
    if node.op == "bool":
        return "true" if a else "false"
    if node.op == "name":
        return str(a)
    if node.op == "var":
        name, index = a
        return f"{name}[{','.join(index)}]" if index else name
    if node.op == "member":
        return str(a[1])
    return node.op


def to_sexpr(root: Node, with_spans: bool = False, with_types: bool = False) -> str:
    """The node as an s-expression, e.g. `(U p (cmp <= c 3))`; iterative, so depth is no limit.

    `with_spans` adds each node's `@LINE:COL`; `with_types` adds `:TYPE` to each term that is
    not a formula (`(add:int c:int 1:int)`)."""
    out: list[str] = []
    stack: list[Any] = [root]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            out.append(item)
            continue
        node: Node = item
        typed = f":{node.type!r}" if with_types and node.type is not None and node.type != BOOL else ""
        if not node.args and node.op in ("num", "bool", "name", "var", "member", "last0"):
            out.append(_atom_text(node) + typed)
            continue
        head = node.op + typed
        if node.attr is not None and node.op not in ("num", "bool"):
            attr = node.attr
            if isinstance(attr, tuple):
                attr = " ".join(map(str, attr))
            head = f"{head} {attr}"
        if with_spans and node.span is not None:
            head = f"{head} @{node.span.line}:{node.span.column}"
        out.append("(" + head)
        stack.append(")")
        for child in reversed(node.args):
            stack.append(child)
            stack.append(" ")
    return "".join(out)


def walk_postorder(root: Node) -> Iterator[Node]:
    """Every distinct node reachable from `root` (by identity), children before parents."""
    seen: set[int] = set()
    stack: list[tuple[Node, bool]] = [(root, False)]
    while stack:
        node, expanded = stack.pop()
        if expanded:
            yield node
            continue
        if id(node) in seen:
            continue
        seen.add(id(node))
        stack.append((node, True))
        for child in reversed(node.args):
            if id(child) not in seen:
                stack.append((child, False))


class Interner:
    """Hash-consing for core nodes: `make` returns the existing node for an equal (op, attr, args)
    made from the same source span, so that a node's span is where that occurrence was written
    (sharing structure across specs is fine, sharing locations is not). Number leaves are the
    exception: one node per value, whatever its span, since no message or core piece shows a
    core number's location (errors about numbers are raised before the node is made), and one
    per occurrence cost the 81-room compile 3% more."""

    def __init__(self) -> None:
        self._table: dict[tuple[Any, ...], Node] = {}

    def make(self, op: str, args: tuple[Node, ...] = (), attr: Any = None, span: Span | None = None,
             type: Type | None = None) -> Node:
        """The node (op, args, attr) at `span`; its type follows from (op, args, attr), so equal
        keys have one type. Spans compare by identity: one per source occurrence."""
        key = (op, attr, tuple(map(id, args)), None if op == "num" else span)
        node = self._table.get(key)
        if node is None:
            node = Node(op, args, attr, span, type)
            self._table[key] = node
        return node

    def __len__(self) -> int:
        return len(self._table)
