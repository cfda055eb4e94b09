"""Expansion: surface AST to core IR, typed as it is built.

Names are resolved (variables, constants, enum members, set elements, scene fields),
definitions are inlined, finite quantifiers unrolled, relation chains split, constants folded
exactly (as `Fraction`s). Every core node carries its type (`Node.type`); each rule that can be
broken raises a located error (`checks.types`). Core nodes are hash-consed, so unrolled
quantifiers and repeated definitions share their common parts.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from ..checks import types as T
from ..checks.symbols import SymbolTable, VarInfo, resolve_set, suggest
from ..checks.windows import check_window, window_bound
from ..errors import InputError, InternalError, NameError_, TypeError_
from ..ir import program as P
from ..ir.nodes import (
    BINARY_TEMPORAL,
    INTERVAL_TEMPORAL,
    UNARY_TEMPORAL,
    Interner,
    Node,
    walk_postorder,
)
from ..ir.types import BOOL, INT, REAL, Type, enum_type, join_numeric
from ..scene.model import Scene
from ..source import Span
from ..syntax.foreign import foreign_word_hint
from ..syntax.numbers import MAX_DIGITS, too_large

Value = Any  # a core Node, an Elem, or a Rec


@dataclass(frozen=True)
class Elem:
    """A set element bound in a quantifier (with its scene record, if any)."""

    name: str
    set_name: str
    record: Any = None


@dataclass(frozen=True)
class Rec:
    """A scene structure reached by field access: the scene, its workspace, a point, ..."""

    value: Any
    path: str


_POINT_FIELDS = {2: ("x", "y"), 3: ("x", "y", "heading")}
_RECORD_FIELDS: dict[type, tuple[str, ...]] = {}


def _record_fields(kind: type) -> tuple[str, ...]:
    """The fields a scene record of this class offers (its dataclass fields but name, limits)."""
    found = _RECORD_FIELDS.get(kind)
    if found is None:
        found = _RECORD_FIELDS[kind] = tuple(
            f for f in getattr(kind, "__dataclass_fields__", {}) if f not in ("name", "limits"))
    return found


#: the type of the implicit enum of primitive instances (passes.primitives)
_ACTION = enum_type("Action")

_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}


class Expander:
    """Expands surface nodes of one program into typed core nodes."""

    def __init__(self, table: SymbolTable, overrides: dict[str, Fraction] | None = None) -> None:
        self.table = table
        #: `--const NAME=VALUE` values that replace the declared ones
        self.overrides = dict(overrides or {})
        self.nodes = Interner()
        self._const_values: dict[str, Node] = {}
        self._const_busy: set[str] = set()
        self._def_stack: list[str] = []
        #: per definition being inlined: parameter -> the argument at the call (for messages)
        self._call_args: list[dict[str, Node]] = []
        #: conjunctions made by `forall`: id -> [(label "o = o1", instance body)], for --explain
        self.quantified: dict[int, list[tuple[str, Node]]] = {}

    # ---- node construction ----
    def mk(self, op: str, args: tuple[Node, ...], attr: Any, span: Span | None, typ: Type) -> Node:
        return self.nodes.make(op, args, attr, span, typ)

    def num(self, value: Fraction, span: Span | None) -> Node:
        if type(value) is not Fraction:
            value = Fraction(value)
        if too_large(value):  # checked at each fold: `A * A` chains stop here, not in bignums
            raise InputError(f"the exact value of {T.text_of(span)} has more than {MAX_DIGITS} "
                             "digits, more than cosmop-lang computes with", span)
        return self.mk("num", (), value, span, INT if value.denominator == 1 else REAL)

    def boolean(self, value: bool, span: Span | None) -> Node:
        return self.mk("bool", (), bool(value), span, BOOL)

    def element(self, name: str) -> Elem:
        """The declared set element `name`, with its set and (for scene sets) its record."""
        set_name = self.table.elements[name]
        return Elem(name, set_name, self.table.sets[set_name].records.get(name))

    @property
    def types(self) -> None:
        """Deprecated: types live on the nodes (`Node.type`). Kept (None) so that callers that
        still pass `program.types` to `Lowering`, which ignores it, keep working."""
        return None

    def type_of(self, node: Node) -> Type:
        t = node.type
        if t is None:
            raise InternalError(f"internal: the {node.op} node {node!r} has no type")
        return t

    def var_node(self, info: VarInfo, index: tuple[str, ...], span: Span | None) -> Node:
        return self.mk("var", (), (info.name, index), span, info.type)

    # ---- entry points ----
    def formula(self, node: Node, env: dict[str, Value] | None = None, context: str = "") -> Node:
        """Expand a node that must be a formula."""
        result = self.core(node, env or {})
        T.expect_bool(self.type_of(result), node.span, context)
        return result

    def constant(self, node: Node, what: str) -> Fraction:
        """Expand a node that must be a constant number (a bound, a const)."""
        result = self.core(node, {})
        if result.op != "num":
            raise TypeError_(f"{what} must be a constant number, not {T.text_of(node.span)}", node.span)
        return result.attr

    def core(self, node: Node, env: dict[str, Value]) -> Node:
        """Expand a node whose value must be a core node (a term or formula)."""
        value = self.expand(node, env)
        return self.as_core(value, node.span)

    def as_core(self, value: Value, span: Span | None) -> Node:
        if isinstance(value, Node):
            return value
        if isinstance(value, Elem):
            raise TypeError_(
                f"{T.text_of(span)} is the set element `{value.name}`, not a term or formula; "
                "use it as an index (`v[{0}]`), compare it (`{0} == ...`) or take a field".format(
                    value.name), span)
        if isinstance(value, Rec):
            raise TypeError_(
                f"{T.text_of(span)} is the scene entry `{value.path}`, not a number; take one of "
                f"its fields{self._fields_hint(value)}", span)
        raise InternalError(f"internal: {T.text_of(span)} expanded to {value!r}, not a term or "
                            "formula", span)  # pragma: no cover

    # ---- the expansion proper ----
    def expand(self, node: Node, env: dict[str, Value]) -> Value:
        handler = _HANDLERS.get(node.op)
        if handler is None:
            raise InternalError(f"internal: no expansion rule for `{node.op}`", node.span)
        return handler(self, node, env)

    def _name(self, node: Node, env: dict[str, Value]) -> Value:
        name: str = node.attr
        if name in env:
            return env[name]
        t = self.table
        if name in t.vars:
            info = t.vars[name]
            if info.index_sets:
                raise TypeError_(
                    f"`{name}` is indexed by {', '.join(info.index_set_names)}; write "
                    f"`{name}[...]`", node.span)
            return self.var_node(info, (), node.span)
        if name in t.consts:
            return self._const(name, node.span)
        if name in t.members:
            return self.mk("member", (), (t.members[name], name), node.span, enum_type(t.members[name]))
        if name in t.elements:
            return self.element(name)
        if name in t.defs:
            d = t.defs[name]
            if d.params:
                raise TypeError_(
                    f"definition `{name}` takes {len(d.params)} argument(s): write "
                    f"`{name}({', '.join(d.params)})`", node.span)
            return self._inline(d, (), node.span)
        if name in t.scenes:
            _decl, scene = t.scenes[name]
            if scene is None:
                raise t.missing_scene(name, node.span)
            return Rec(scene, name)
        if name in t.sets:
            raise TypeError_(f"`{name}` is a set; quantify over it (`forall x in {name}: ...`)",
                             node.span)
        if name in t.enums:
            raise TypeError_(f"`{name}` is an enum type, not a value", node.span)
        prim = next((p for p in t.primitives if p.name == name), None)
        if prim is not None:
            if prim.bindings:
                raise TypeError_(
                    f"primitive `{name}` is indexed by {len(prim.bindings)} element(s): write "
                    f"`{name}[...]`", node.span)
            return self.mk("member", (), ("Action", name), node.span, _ACTION)
        candidates = list(env) + t.all_names()
        raise NameError_(f"unknown name `{name}`{suggest(name, candidates)}", node.span)

    def named_constant(self, name: str, span: Span | None = None) -> Fraction | None:
        """The value of the declared constant `name` (after overrides); None when it is not a
        number (a constant may stand for a formula). Checks its declaration on first use."""
        node = self._const(name, span)
        return node.attr if node.op == "num" else None

    def _const(self, name: str, span: Span | None) -> Node:
        if name in self._const_values:
            value = self._const_values[name]
            return self.num(value.attr, span) if value.op == "num" else value
        decl = self.table.consts[name]
        if name in self.overrides:
            self._const_values[name] = self.num(self.overrides[name], decl.span)
            return self.num(self.overrides[name], span)
        if name in self._const_busy:
            raise NameError_(f"constant `{name}` is defined in terms of itself", decl.span)
        self._const_busy.add(name)
        try:
            value = self.core(decl.value, {})
        finally:
            self._const_busy.discard(name)
        if value.op not in ("num", "bool"):
            raise TypeError_(
                f"constant `{name}` must have a value known at compile time, but "
                f"{T.text_of(decl.value.span)} depends on variables; use `def` for that",
                decl.value.span)
        self._const_values[name] = value
        return self.num(value.attr, span) if value.op == "num" else value

    def _inline(self, d: P.DefDecl, args: tuple[Value, ...], span: Span | None,
                arg_nodes: tuple[Node, ...] = ()) -> Value:
        if d.name in self._def_stack:
            cycle = " -> ".join(self._def_stack[self._def_stack.index(d.name):] + [d.name])
            raise NameError_(f"recursive definition: {cycle}", d.span)
        self._def_stack.append(d.name)
        self._call_args.append(dict(zip(d.params or (), arg_nodes)))
        try:
            env = dict(zip(d.params or (), args))
            return self.expand(d.body, env)
        finally:
            self._def_stack.pop()
            self._call_args.pop()

    def origin(self, node: Node) -> Node:
        """Where a parameter's value came from: the argument at the (outermost) call."""
        depth = len(self._call_args)
        while node.op == "name" and depth > 0 and node.attr in self._call_args[depth - 1]:
            node = self._call_args[depth - 1][node.attr]
            depth -= 1
        return node

    def _call(self, node: Node, env: dict[str, Value]) -> Value:
        name: str = node.attr
        if name in ("min", "max", "abs", "ite"):
            return self._builtin(node, env)
        d = self.table.defs.get(name)
        if d is None:
            if name in self.table.vars or name in self.table.consts:
                raise TypeError_(f"`{name}` is not a definition and cannot be called", node.span)
            raise NameError_(
                f"unknown definition `{name}`{suggest(name, list(self.table.defs))}", node.span,
                hint=foreign_word_hint(name))
        want = len(d.params or ())
        if len(node.args) != want:
            raise TypeError_(
                f"definition `{name}` takes {want} argument(s), but {len(node.args)} were given",
                node.span)
        args = tuple(self.expand(a, env) for a in node.args)
        return self._inline(d, args, node.span, node.args)

    def _builtin(self, node: Node, env: dict[str, Value]) -> Node:
        name: str = node.attr
        arity = {"min": 2, "max": 2, "abs": 1, "ite": 3}[name]
        if len(node.args) != arity:
            raise TypeError_(f"`{name}` takes {arity} argument(s), but {len(node.args)} were given",
                             node.span)
        if name == "ite":
            cond = self.core(node.args[0], env)
            T.expect_bool(self.type_of(cond), node.args[0].span, "as the condition of `ite`")
            a = self.core(node.args[1], env)
            b = self.core(node.args[2], env)
            ta, tb = self.type_of(a), self.type_of(b)
            T.expect_numeric(ta, node.args[1].span, "in a branch of `ite`")
            T.expect_numeric(tb, node.args[2].span, "in a branch of `ite`")
            if cond.op == "bool":
                return a if cond.attr else b
            return self.mk("ite", (cond, a, b), None, node.span, join_numeric(ta, tb))
        args = tuple(self.core(a, env) for a in node.args)
        for a, src in zip(args, node.args):
            T.expect_numeric(self.type_of(a), src.span, f"as an argument of `{name}`")
        if all(a.op == "num" for a in args):
            vals = [a.attr for a in args]
            return self.num({"min": min, "max": max, "abs": lambda v: abs(v)}[name](*vals), node.span)
        typ = self.type_of(args[0]) if name == "abs" else join_numeric(*map(self.type_of, args))
        return self.mk(name, args, None, node.span, typ)

    def _field(self, node: Node, env: dict[str, Value]) -> Value:
        base = self.expand(node.args[0], env)
        fname: str = node.attr
        if isinstance(base, Elem):
            if base.record is None:
                raise TypeError_(f"set element `{base.name}` has no fields", node.span)
            obj, path = base.record, base.name
        elif isinstance(base, Rec):
            obj, path = base.value, base.path
        else:
            raise TypeError_(f"{T.text_of(node.args[0].span)} has no field `{fname}`", node.span)
        return self._field_of(obj, path, fname, node.span)

    def _field_of(self, obj: Any, path: str, fname: str, span: Span | None) -> Value:
        if isinstance(obj, tuple):
            names = _POINT_FIELDS.get(len(obj), ())
            if fname not in names:
                raise NameError_(f"`{path}` has fields {', '.join(names)}; not `{fname}`", span)
            return self.num(obj[names.index(fname)], span)
        full = f"{path}.{fname}"
        is_scene = isinstance(obj, Scene)
        if is_scene and fname in ("obstacles", "doors", "objects"):
            raise TypeError_(f"`{full}` is a set; quantify over it (`forall x in {full}: ...`)", span)
        fields = _record_fields(type(obj))
        if is_scene:
            fields = ("workspace", "agent", "robot", "obstacles", "doors", "objects")
        if fname not in fields:
            raise NameError_(
                f"`{path}` has no field `{fname}`; its fields are {', '.join(fields)}", span)
        value = getattr(obj, fname)
        if isinstance(value, bool):
            return self.boolean(value, span)
        if isinstance(value, (int, Fraction)):
            return self.num(Fraction(value), span)
        if isinstance(value, float):
            return self.num(Fraction(str(value)), span)
        return Rec(value, full)

    def _fields_hint(self, rec: Rec) -> str:
        obj = rec.value
        if isinstance(obj, tuple):
            return " (" + ", ".join(f"`{rec.path}.{f}`" for f in _POINT_FIELDS.get(len(obj), ())) + ")"
        fields = [f for f in getattr(obj, "__dataclass_fields__", {}) if f not in ("name", "limits")]
        return " (" + ", ".join(f"`{rec.path}.{f}`" for f in fields) + ")" if fields else ""

    def _index(self, node: Node, env: dict[str, Value]) -> Node:
        base, *idx = node.args
        if base.op == "name" and any(p.name == base.attr for p in self.table.primitives):
            return self._action_member(node, env)
        if base.op != "name" or base.attr not in self.table.vars:
            raise TypeError_(f"only indexed variables take an index; {T.text_of(base.span)} is not one",
                             base.span)
        info = self.table.vars[base.attr]
        if not info.index_sets:
            raise TypeError_(f"variable `{info.name}` is not indexed", node.span)
        if len(idx) != len(info.index_sets):
            raise TypeError_(
                f"`{info.name}` takes {len(info.index_sets)} index(es), but {len(idx)} were given",
                node.span)
        keys: list[str] = []
        for sub, elems, set_name in zip(idx, info.index_sets, info.index_set_names):
            value = self.expand(sub, env)
            where = self.origin(sub)
            if not isinstance(value, Elem):
                raise TypeError_(
                    f"an index of `{info.name}` must be an element of {set_name}, not "
                    f"{T.text_of(where.span)}", [where.span, sub.span] if where is not sub
                    else sub.span)
            if value.name not in elems:
                raise TypeError_(
                    f"index `{value.name}` is outside the set {set_name} of `{info.name}`",
                    [where.span, sub.span] if where is not sub else sub.span)
            keys.append(value.name)
        return self.var_node(info, tuple(keys), node.span)

    def _action_member(self, node: Node, env: dict[str, Value]) -> Node:
        """`Push[d1]`: the member of the implicit enum `Action` for a primitive instance."""
        base, *idx = node.args
        prim = next(p for p in self.table.primitives if p.name == base.attr)
        if len(idx) != len(prim.bindings):
            raise TypeError_(
                f"primitive `{prim.name}` takes {len(prim.bindings)} index(es), but {len(idx)} "
                "were given", node.span)
        keys = []
        for sub, binding in zip(idx, prim.bindings):
            value = self.expand(sub, env)
            allowed = resolve_set(self.table, binding.set).elements
            if not isinstance(value, Elem) or value.name not in allowed:
                raise TypeError_(
                    f"an index of primitive `{prim.name}` must be an element of "
                    f"{'.'.join(binding.set.path) or 'its set'}, not {T.text_of(sub.span)}",
                    sub.span)
            keys.append(value.name)
        member = f"{prim.name}[{', '.join(keys)}]"
        return self.mk("member", (), ("Action", member), node.span, _ACTION)

    def _quantifier(self, node: Node, env: dict[str, Value]) -> Node:
        bindings: tuple[P.Binding, ...] = node.attr
        domains: list[list[Elem]] = []
        for b in bindings:
            info = resolve_set(self.table, b.set)
            domains.append([self.element(e) for e in info.elements])
        parts: list[Node] = []
        labels: list[tuple[str, Node]] = []
        is_forall = node.op == "forall"
        for combo in itertools.product(*domains):
            inner = dict(env)
            for b, elem in zip(bindings, combo):
                inner[b.name] = elem
            body = self.formula(node.args[0], inner, "as the body of a quantifier")
            if body.op == "bool":
                if body.attr != is_forall:
                    return self.boolean(not is_forall, node.span)
                continue
            parts.append(body)
            labels.append((", ".join(f"{b.name} = {e.name}" for b, e in zip(bindings, combo)), body))
        result = self.connective("and" if is_forall else "or", parts, node.span)
        if is_forall and result.op == "and":
            self.quantified.setdefault(id(result), labels)
        return result

    def connective(self, op: str, parts: list[Node], span: Span | None) -> Node:
        """n-ary and/or with constant folding and duplicate removal."""
        unit = op == "and"
        out: list[Node] = []
        seen: set[int] = set()
        for p in parts:
            if p.op == "bool":
                if p.attr != unit:
                    return self.boolean(not unit, span)
                continue
            if id(p) not in seen:
                seen.add(id(p))
                out.append(p)
        if not out:
            return self.boolean(unit, span)
        if len(out) == 1:
            return out[0]
        return self.mk(op, tuple(out), None, span, BOOL)

    def _bool_op(self, node: Node, env: dict[str, Value]) -> Node:
        op = node.op
        args = [self.formula(a, env, f"as an operand of `{_OP_TEXT.get(op, op)}`") for a in node.args]
        if op in ("and", "or"):
            return self.connective(op, args, node.span)
        if op == "not":
            (a,) = args
            if a.op == "bool":
                return self.boolean(not a.attr, node.span)
            if a.op == "not":
                return a.args[0]
            return self.mk("not", (a,), None, node.span, BOOL)
        a, b = args
        if op == "implies":
            if a.op == "bool":
                return b if a.attr else self.boolean(True, node.span)
            if b.op == "bool" and b.attr:
                return b
        return self.mk(op, (a, b), None, node.span, BOOL)

    def _temporal(self, node: Node, env: dict[str, Value]) -> Node:
        args = tuple(self.formula(a, env, f"as an operand of `{node.op}`") for a in node.args)
        return self.mk(node.op, args, None, node.span, BOOL)

    def _window(self, node: Node, env: dict[str, Value]) -> Node:
        """`F[a,b] φ` (surface args a, b, φ) to the core node (φ) with attr (a, b)."""
        lo_node, hi_node, *operands = node.args
        word = node.op[:-2]
        lo = window_bound(self.core(lo_node, env), self.origin(lo_node), "start")
        hi = window_bound(self.core(hi_node, env), self.origin(hi_node), "end")
        check_window(lo, hi, lo_node, hi_node, word)
        args = tuple(self.formula(a, env, f"as an operand of `{word}[{lo},{hi}]`")
                     for a in operands)
        return self.mk(node.op, args, (lo, hi), node.span, BOOL)

    def _lastf(self, node: Node, env: dict[str, Value]) -> Node:
        arg = self.formula(node.args[0], env, "as the argument of `last`")
        return self.mk("lastf", (arg,), None, node.span, BOOL)

    def _leaf(self, node: Node, env: dict[str, Value]) -> Node:
        if node.op == "num":
            return self.num(node.attr, node.span)
        if node.op == "bool":
            return self.boolean(node.attr, node.span)
        return self.mk("last0", (), None, node.span, BOOL)

    def _shift(self, node: Node, env: dict[str, Value]) -> Node:
        arg = self.core(node.args[0], env)
        t = self.type_of(arg)
        if t == BOOL:
            word = {"next": "X", "prev": "Y", "wnext": "wX", "wprev": "Z"}[node.attr]
            raise TypeError_(
                f"`{node.attr}` shifts int, real and enum terms; {T.text_of(node.args[0].span)} is "
                f"a formula: use `{word}` for formulas", node.span)
        return self.mk("shift", (arg,), node.attr, node.span, t)

    def _arith(self, node: Node, env: dict[str, Value]) -> Node:
        op = node.op
        args = tuple(self.core(a, env) for a in node.args)
        sym = _OP_TEXT.get(op, op)
        for a, src in zip(args, node.args):
            T.expect_numeric(self.type_of(a), src.span, f"as an operand of `{sym}`")
        if op == "neg":
            (a,) = args
            if a.op == "num":
                return self.num(-a.attr, node.span)
            return self.mk("neg", args, None, node.span, self.type_of(a))
        a, b = args
        if op == "div":
            if not _is_constant_valued(b):
                raise TypeError_(
                    f"this term is not linear: {T.text_of(node.span)} divides by the non-constant "
                    f"{T.text_of(node.args[1].span)}; divide by a constant only", node.span)
            if _constant_value(b) == 0:
                raise TypeError_("division by zero", node.args[1].span)
            if a.op == "num" and b.op == "num":
                return self.num(a.attr / b.attr, node.span)
            return self.mk("div", args, None, node.span, REAL)
        if op == "mul" and not (_is_constant_valued(a) or _is_constant_valued(b)):
            raise TypeError_(
                f"this term is not linear: {T.text_of(node.span)} multiplies two variable terms; "
                "multiply by a constant, or introduce a variable constrained by linear bounds",
                node.span)
        if a.op == "num" and b.op == "num":
            value = {"add": a.attr + b.attr, "sub": a.attr - b.attr, "mul": a.attr * b.attr}[op]
            return self.num(value, node.span)
        return self.mk(op, args, None, node.span, join_numeric(self.type_of(a), self.type_of(b)))

    def _chain(self, node: Node, env: dict[str, Value]) -> Node:
        ops: tuple[str, ...] = node.attr
        ups = {"<", "<="}
        downs = {">", ">="}
        if len(ops) > 1 and not (all(o in ups for o in ops) or all(o in downs for o in ops)):
            raise TypeError_(
                f"a chain of relations must keep one direction (all `<`/`<=` or all `>`/`>=`), "
                f"not `{' '.join(ops)}`", node.span)
        values = [self.expand(a, env) for a in node.args]
        parts = [
            self.compare(op, values[i], values[i + 1], node.args[i], node.args[i + 1], node.span)
            for i, op in enumerate(ops)
        ]
        return self.connective("and", parts, node.span)

    def compare(self, op: str, lv: Value, rv: Value, lsrc: Node, rsrc: Node, span: Span | None) -> Node:
        """One comparison `l op r`, folded when both sides are known at compile time."""
        if isinstance(lv, Elem) or isinstance(rv, Elem):
            if not (isinstance(lv, Elem) and isinstance(rv, Elem)):
                bad = rsrc if isinstance(lv, Elem) else lsrc
                raise TypeError_(f"a set element can only be compared with another set element, "
                                 f"not {T.text_of(bad.span)}", bad.span)
            if op not in ("==", "!="):
                raise TypeError_(f"set elements are compared with == and != only, not `{op}`", span)
            return self.boolean((lv.name == rv.name) == (op == "=="), span)
        left, right = self.as_core(lv, lsrc.span), self.as_core(rv, rsrc.span)
        T.comparison(op, self.type_of(left), self.type_of(right), lsrc.span, rsrc.span, span)
        if left.op == right.op == "num":
            a, b = left.attr, right.attr
            return self.boolean(_REL[op](a, b), span)
        if left.op == right.op == "member":
            return self.boolean((left.attr == right.attr) == (op == "=="), span)
        return self.mk("cmp", (left, right), op, span, BOOL)


def _is_constant_valued(node: Node) -> bool:
    """No variable inside (shifts of constants still count as constant-valued)."""
    stack = [node]
    while stack:
        n = stack.pop()
        if n.op == "var":
            return False
        stack.extend(n.args)
    return True


def _constant_value(node: Node) -> Fraction | None:
    """The value of a constant-valued term, shifts ignored (None if it has none: an `ite`)."""
    out: dict[int, Fraction | None] = {}
    for n in walk_postorder(node):
        vals = [out[id(a)] for a in n.args]
        if n.op == "num":
            out[id(n)] = n.attr
        elif n.op == "shift" or (n.op in _FOLD and None not in vals):
            out[id(n)] = vals[0] if n.op == "shift" else _FOLD[n.op](*vals)
        else:
            out[id(n)] = None
    return out[id(node)]


_FOLD: dict[str, Callable[..., Fraction]] = {
    "neg": lambda a: -a, "add": lambda a, b: a + b, "sub": lambda a, b: a - b,
    "mul": lambda a, b: a * b, "min": min, "max": max, "abs": abs,
    "div": lambda a, b: a / b if b != 0 else None,
}


_REL: dict[str, Callable[[Fraction, Fraction], bool]] = {
    "==": lambda a, b: a == b, "!=": lambda a, b: a != b, "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
}
_OP_TEXT = {"and": "&", "or": "|", "not": "!", "implies": "->", "iff": "<->", "add": "+",
            "sub": "-", "mul": "*", "div": "/", "neg": "-"}

_HANDLERS: dict[str, Callable[[Expander, Node, dict[str, Value]], Value]] = {
    "name": Expander._name,
    "call": Expander._call,
    "field": Expander._field,
    "index": Expander._index,
    "forall": Expander._quantifier,
    "exists": Expander._quantifier,
    "chain": Expander._chain,
    "num": Expander._leaf,
    "bool": Expander._leaf,
    "last0": Expander._leaf,
    "lastf": Expander._lastf,
    "shift": Expander._shift,
    **{op: Expander._bool_op for op in ("not", "and", "or", "implies", "iff")},
    **{op: Expander._temporal for op in UNARY_TEMPORAL | BINARY_TEMPORAL},
    **{op: Expander._window for op in INTERVAL_TEMPORAL},
    **{op: Expander._arith for op in ("neg", "add", "sub", "mul", "div")},
}
