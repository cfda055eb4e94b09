"""The semantics of docs/language.md read straight from the AST, over an algebra of values.

`Interpreter` walks the surface AST the parser built (names, calls, fields, indices,
quantifiers, chains, shifts) with its own handling of every construct: a definition is a macro
whose parameters are bound to the argument expressions in the caller's scope (`Thunk`), a body
sees only its parameters and the global names; `forall`/`exists` range over a set's elements in
order; a relation chain is the conjunction of its links; scene fields are read from the scene;
constants take their `--const` value. A formula becomes a row of truth values, one per instant
0..K, and a term a row of values with, per instant, the verdict of the shift rule (§8): 2 when
a strong shift on some path is the first to leave [0, K], 1 for a weak one, 0 when every path
stays inside. Temporal operators follow their definitions: φ U ψ at k is "ψ at some i ≥ k and φ
on [k, i)", φ S ψ its mirror, the others through U and S as the table of §7 defines them.

The same walk serves two algebras: `certify.source_eval` runs it on a trace's concrete values
(Python bools and numbers), `certify.source_smt` on SMT-LIB terms (a plain unrolled encoding).
Compile-time folding matters to the semantics in one place only, `ite` with a constant
condition (one branch, so the other branch's shifts do not judge the atom); `FRow.const` and
`TRow.const` track what the language folds (§10) for that.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Protocol

from ..errors import CertificationError
from ..ir import program as P
from ..ir.nodes import Node
from .source_program import ACTION_ENUM, Elem, Rec, SourceProgram

#: shift verdicts (the shift rule of §8): no shift leaves the trace, a weak one does, a strong one
INSIDE, WEAK, STRONG = 0, 1, 2
_POINT_FIELDS = {2: ("x", "y"), 3: ("x", "y", "heading")}
_SCENE_FIELDS = ("workspace", "agent", "robot", "obstacles", "doors", "objects")


class Algebra(Protocol):
    """The operations on values the interpreter needs (bools, numbers, their SMT terms)."""

    def var(self, key: tuple[str, tuple[str, ...]], k: int) -> Any: ...
    def and_(self, xs: list[Any]) -> Any: ...
    def or_(self, xs: list[Any]) -> Any: ...
    def not_(self, x: Any) -> Any: ...
    def implies(self, a: Any, b: Any) -> Any: ...
    def iff(self, a: Any, b: Any) -> Any: ...
    def rel(self, op: str, a: Any, b: Any) -> Any: ...
    def arith(self, op: str, args: list[Any]) -> Any: ...
    def ite(self, c: Any, a: Any, b: Any) -> Any: ...
    def until(self, phi: list[Any], psi: list[Any]) -> list[Any]: ...
    def since(self, phi: list[Any], psi: list[Any]) -> list[Any]: ...


def until_by_definition(alg: Algebra, phi: list[Any], psi: list[Any]) -> list[Any]:
    """φ U ψ at each k, unrolled from the definition: ψ at some i in [k, K] and φ at every j
    in [k, i) (a disjunction over i, each with its conjunction of φ)"""
    K, out = len(psi) - 1, []
    for k in range(K + 1):
        held, options = True, []
        for i in range(k, K + 1):
            options.append(alg.and_([held, psi[i]]))
            held = alg.and_([held, phi[i]])
        out.append(alg.or_(options))
    return out


def since_by_definition(alg: Algebra, phi: list[Any], psi: list[Any]) -> list[Any]:
    """φ S ψ at each k: ψ at some i in [0, k] and φ at every j in (i, k]."""
    out = []
    for k in range(len(psi)):
        held, options = True, []
        for i in range(k, -1, -1):
            options.append(alg.and_([held, psi[i]]))
            held = alg.and_([held, phi[i]])
        out.append(alg.or_(options))
    return out


@dataclass(frozen=True)
class Thunk:
    """A definition's argument: the expression and the scope of the call."""

    node: Node
    env: dict[str, Any]
    key: tuple[Any, ...]


@dataclass
class FRow:
    """A formula: its truth at each instant, and its value when the language folds it."""

    rows: list[Any]
    const: bool | None = None


@dataclass
class TRow:
    """A term: its value and shift verdict at each instant; its folded value, if any."""

    values: list[Any]
    verdict: list[int]
    const: Any = None
    enum: bool = False


def _env_key(env: dict[str, Any]) -> tuple[Any, ...]:
    out = []
    for name in sorted(env):
        v = env[name]
        if isinstance(v, Elem):
            out.append((name, "e", v.name))
        elif isinstance(v, Rec):
            out.append((name, "r", v.path))
        else:
            out.append((name, "t", v.key))
    return tuple(out)


_REL: dict[str, Callable[[Any, Any], bool]] = {
    "==": lambda a, b: a == b, "!=": lambda a, b: a != b, "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
}
_FOLD: dict[str, Callable[..., Any]] = {
    "neg": lambda a: -a, "add": lambda a, b: a + b, "sub": lambda a, b: a - b,
    "mul": lambda a, b: a * b, "div": lambda a, b: Fraction(a) / b, "min": min, "max": max,
    "abs": abs,
}


class Interpreter:
    """Rows of formulas and terms of one program for bound K, over one algebra."""

    def __init__(self, prog: SourceProgram, bound: int, alg: Algebra,
                 loop: int | None = None) -> None:
        """With `loop`, the instants 0..bound are a lasso whose last instant is followed by
        `loop` (infinite semantics, its past unrolled by `certify.lasso`)."""
        self.prog = prog
        self.K = bound
        self.loop = loop
        self.alg = alg
        self._memo: dict[tuple[Any, ...], Any] = {}
        self._consts: dict[str, Any] = {}

    # ---- entry points ----
    def formula(self, node: Node, env: dict[str, Any] | None = None) -> FRow:
        value = self.ev(node, env or {})
        if not isinstance(value, FRow):
            raise CertificationError(f"certification: expected a formula at {_where(node)}",
                                     node.span)
        return value

    def ev(self, node: Node, env: dict[str, Any]) -> Any:
        key = (id(node), _env_key(env))
        found = self._memo.get(key)
        if found is None:
            rule = _RULES.get(node.op)
            if rule is None:
                raise CertificationError(
                    f"certification: no rule for `{node.op}` at {_where(node)}", node.span)
            found = rule(self, node, env)
            self._memo[key] = found
        return found

    # ---- rows ----
    def _instants(self) -> range:
        return range(self.K + 1)

    def const_formula(self, value: bool) -> FRow:
        return FRow([bool(value)] * (self.K + 1), bool(value))

    def const_term(self, value: Any, enum: bool = False) -> TRow:
        return TRow([value] * (self.K + 1), [INSIDE] * (self.K + 1), value, enum)

    def _term(self, node: Node, env: dict[str, Any]) -> TRow:
        value = self.ev(node, env)
        if not isinstance(value, TRow):
            raise CertificationError(f"certification: expected a term at {_where(node)}",
                                     node.span)
        return value

    # ---- names ----
    def r_name(self, node: Node, env: dict[str, Any]) -> Any:
        name: str = node.attr
        if name in env:
            bound = env[name]
            return self.ev(bound.node, bound.env) if isinstance(bound, Thunk) else bound
        prog = self.prog
        if name in prog.vars:
            return self.variable(name, ())
        if name in prog.consts:
            return self.constant(name)
        if name in prog.members:
            return self.member(name)
        if name in prog.elements:
            return prog.elements[name]
        if name in prog.defs:
            return self.ev(prog.defs[name].body, {})
        if name in prog.scenes:
            scene = prog.scenes[name]
            if scene is None:
                raise CertificationError(f"certification: no scene for `{name}`", node.span)
            return Rec(scene, name)
        raise CertificationError(f"certification: unknown name `{name}` at {_where(node)}",
                                 node.span)

    def variable(self, name: str, index: tuple[str, ...]) -> FRow | TRow:
        var = self.prog.vars[name]
        row = [self.alg.var((name, index), k) for k in self._instants()]
        if var.type == "bool":
            return FRow(row)
        return TRow(row, [INSIDE] * (self.K + 1), None, var.type in self.prog.enums)

    def member(self, name: str) -> TRow:
        enum = self.prog.members[name]
        return self.const_term(self.prog.enums[enum].index(name), enum=True)

    def constant(self, name: str) -> FRow | TRow:
        if name not in self._consts:
            if name in self.prog.overrides:
                self._consts[name] = self.const_term(self.prog.overrides[name])
            else:
                value = self.ev(self.prog.consts[name].value, {})
                if not (isinstance(value, (FRow, TRow)) and value.const is not None):
                    raise CertificationError(f"certification: constant `{name}` has no value",
                                             self.prog.consts[name].span)
                self._consts[name] = value
        return self._consts[name]

    def r_call(self, node: Node, env: dict[str, Any]) -> Any:
        name: str = node.attr
        if name in _BUILTINS:
            return _BUILTINS[name](self, node, env)
        d: P.DefDecl = self.prog.defs[name]
        inner = {}
        for param, arg in zip(d.params or (), node.args):
            key = (id(arg), _env_key(env))
            inner[param] = Thunk(arg, env, key)
        return self.ev(d.body, inner)

    def r_index(self, node: Node, env: dict[str, Any]) -> Any:
        base, *subs = node.args
        names = []
        for sub in subs:
            elem = self.ev(sub, env)
            if not isinstance(elem, Elem):
                raise CertificationError(f"certification: index is not an element at "
                                         f"{_where(sub)}", sub.span)
            names.append(elem.name)
        if base.attr in self.prog.primitives:
            return self.member(f"{base.attr}[{', '.join(names)}]")
        return self.variable(base.attr, tuple(names))

    def r_field(self, node: Node, env: dict[str, Any]) -> Any:
        base = self.ev(node.args[0], env)
        fname: str = node.attr
        if isinstance(base, Elem):
            obj, path = base.record, base.name
        elif isinstance(base, Rec):
            obj, path = base.value, base.path
        else:
            raise CertificationError(f"certification: no field `{fname}` at {_where(node)}",
                                     node.span)
        if isinstance(obj, tuple):
            names = _POINT_FIELDS.get(len(obj), ())
            value = obj[names.index(fname)]
        else:
            allowed = _SCENE_FIELDS if path in self.prog.scenes else tuple(
                f for f in getattr(obj, "__dataclass_fields__", {}) if f not in ("name", "limits"))
            if fname not in allowed:
                raise CertificationError(f"certification: `{path}` has no field `{fname}`",
                                         node.span)
            value = getattr(obj, fname)
        if isinstance(value, bool):
            return self.const_formula(value)
        if isinstance(value, (int, Fraction)):
            return self.const_term(Fraction(value))
        if isinstance(value, float):
            return self.const_term(Fraction(str(value)))
        return Rec(value, f"{path}.{fname}")

    # ---- leaves ----
    def r_num(self, node: Node, env: dict[str, Any]) -> TRow:
        return self.const_term(Fraction(node.attr))

    def r_bool(self, node: Node, env: dict[str, Any]) -> FRow:
        return self.const_formula(bool(node.attr))

    def r_last0(self, node: Node, env: dict[str, Any]) -> FRow:
        if self.loop is not None:
            raise CertificationError("certification: `last` on a lasso", node.span)
        return FRow([k == self.K for k in self._instants()])

    # ---- quantifiers and chains ----
    def r_quantifier(self, node: Node, env: dict[str, Any]) -> FRow:
        bindings: tuple[P.Binding, ...] = node.attr
        domains = [self.prog.set_elements(b.set) for b in bindings]
        bodies = []
        for combo in itertools.product(*domains):
            inner = dict(env)
            inner.update((b.name, e) for b, e in zip(bindings, combo))
            bodies.append(self.formula(node.args[0], inner))
        return self._connective("and" if node.op == "forall" else "or", bodies)

    def _connective(self, op: str, parts: list[FRow]) -> FRow:
        unit = op == "and"
        const: bool | None
        if any(p.const is (not unit) for p in parts):
            const = not unit
        elif all(p.const is unit for p in parts):
            const = unit
        else:
            const = None
        if const is not None:
            return self.const_formula(const)
        combine = self.alg.and_ if unit else self.alg.or_
        return FRow([combine([p.rows[k] for p in parts]) for k in self._instants()])

    def r_chain(self, node: Node, env: dict[str, Any]) -> FRow:
        values = [self.ev(a, env) for a in node.args]
        links = [self.compare(op, values[i], values[i + 1], node)
                 for i, op in enumerate(node.attr)]
        return self._connective("and", links)

    def compare(self, op: str, left: Any, right: Any, node: Node) -> FRow:
        """One link `left op right`, judged at every instant by the shift rule."""
        if isinstance(left, Elem) and isinstance(right, Elem):
            return self.const_formula((left.name == right.name) == (op == "=="))
        if not (isinstance(left, TRow) and isinstance(right, TRow)):
            raise CertificationError(f"certification: cannot compare at {_where(node)}",
                                     node.span)
        if left.const is not None and right.const is not None:
            return self.const_formula(_REL[op](left.const, right.const))
        rows = []
        for k in self._instants():
            verdict = max(left.verdict[k], right.verdict[k])
            if verdict == STRONG:
                rows.append(False)
            elif verdict == WEAK:
                rows.append(True)
            else:
                rows.append(self.alg.rel(op, left.values[k], right.values[k]))
        return FRow(rows)

    # ---- connectives ----
    def r_not(self, node: Node, env: dict[str, Any]) -> FRow:
        a = self.formula(node.args[0], env)
        if a.const is not None:
            return self.const_formula(not a.const)
        return FRow([self.alg.not_(x) for x in a.rows])

    def r_andor(self, node: Node, env: dict[str, Any]) -> FRow:
        return self._connective(node.op, [self.formula(a, env) for a in node.args])

    def r_implies(self, node: Node, env: dict[str, Any]) -> FRow:
        a, b = (self.formula(x, env) for x in node.args)
        if a.const is not None:
            return b if a.const else self.const_formula(True)
        if b.const is True:
            return b
        return FRow([self.alg.implies(x, y) for x, y in zip(a.rows, b.rows)])

    def r_iff(self, node: Node, env: dict[str, Any]) -> FRow:
        a, b = (self.formula(x, env) for x in node.args)
        return FRow([self.alg.iff(x, y) for x, y in zip(a.rows, b.rows)])

    # ---- temporal operators, from their definitions (§7) ----
    def _until(self, phi: list[Any], psi: list[Any]) -> list[Any]:
        """φ U ψ at k: ψ at some i in [k, K] and φ at every j in [k, i); on a lasso, along
        the word from k (one more turn of the loop holds every witness)."""
        if self.loop is not None:
            n = len(psi)
            return self.alg.until(phi + phi[self.loop:], psi + psi[self.loop:])[:n]
        return self.alg.until(phi, psi)

    def _since(self, phi: list[Any], psi: list[Any]) -> list[Any]:
        """φ S ψ at k: ψ at some i in [0, k] and φ at every j in (i, k]."""
        return self.alg.since(phi, psi)

    def _neg(self, row: list[Any]) -> list[Any]:
        return [self.alg.not_(x) for x in row]

    def r_temporal(self, node: Node, env: dict[str, Any]) -> FRow:
        args = [self.formula(a, env).rows for a in node.args]
        K, alg, op = self.K, self.alg, node.op
        true = [True] * (K + 1)
        ks = self._instants()
        if op in ("X", "wX") and self.loop is not None:  # X and wX coincide on a lasso
            row = [alg.and_([args[0][k + 1 if k < K else self.loop]]) for k in ks]
        elif op == "X":
            row = [k < K and alg.and_([args[0][k + 1]]) for k in ks]
        elif op == "wX":
            row = [k == K or alg.or_([args[0][k + 1]]) for k in ks]
        elif op == "Y":
            row = [k > 0 and alg.and_([args[0][k - 1]]) for k in ks]
        elif op == "Z":
            row = [k == 0 or alg.or_([args[0][k - 1]]) for k in ks]
        elif op == "U":
            row = self._until(args[0], args[1])
        elif op == "S":
            row = self._since(args[0], args[1])
        elif op == "F":
            row = self._until(true, args[0])
        elif op == "G":  # G φ = !F!φ
            row = self._neg(self._until(true, self._neg(args[0])))
        elif op == "O":
            row = self._since(true, args[0])
        elif op == "H":  # H φ = !O!φ
            row = self._neg(self._since(true, self._neg(args[0])))
        elif op == "R":  # φ R ψ = !(!φ U !ψ)
            row = self._neg(self._until(self._neg(args[0]), self._neg(args[1])))
        elif op == "W":  # φ W ψ = (φ U ψ) | G φ
            until = self._until(args[0], args[1])
            always = self._neg(self._until(true, self._neg(args[0])))
            row = [alg.or_([u, g]) for u, g in zip(until, always)]
        elif op == "M":  # φ M ψ = ψ U (φ & ψ)
            row = self._until(args[1], [alg.and_([a, b]) for a, b in zip(args[0], args[1])])
        elif op == "T":  # φ T ψ = !(!φ S !ψ)
            row = self._neg(self._since(self._neg(args[0]), self._neg(args[1])))
        elif op == "lastf" and self.loop is not None:
            raise CertificationError("certification: `last(φ)` on a lasso", node.span)
        elif op == "lastf":  # last(φ) = F(last & φ)
            row = self._until(true, [alg.and_([k == K, args[0][k]]) for k in ks])
        else:  # pragma: no cover - the rule table lists only the operators above
            raise CertificationError(f"certification: no rule for `{op}`", node.span)
        return FRow(row)

    # ---- interval operators, from their definitions ("Time windows") ----
    def _window_bounds(self, node: Node, env: dict[str, Any]) -> tuple[int, int]:
        bounds = []
        for arg in node.args[:2]:
            value = self._term(arg, env).const
            if value is None or Fraction(value).denominator != 1 or value < 0:
                raise CertificationError(
                    f"certification: the window bound at {_where(arg)} is not a natural "
                    "number", arg.span)
            bounds.append(int(value))
        return bounds[0], bounds[1]

    def r_window(self, node: Node, env: dict[str, Any]) -> FRow:
        """F[a,b] G[a,b] U[a,b] R[a,b] at k look at the instants j in [k+a, k+b] with j <= K;
        O[a,b] H[a,b] S[a,b] T[a,b] at those in [k-b, k-a] with j >= 0."""
        a, b = self._window_bounds(node, env)
        rows = [self.formula(x, env).rows for x in node.args[2:]]
        alg, K, op = self.alg, self.K, node.op[:-2]
        if op in ("G", "H", "R", "T"):  # the duals: G[a,b] φ = !F[a,b] !φ, φ R ψ = !(!φ U !ψ)
            rows = [self._neg(r) for r in rows]
        out = []
        loop = self.loop
        if loop is not None:  # a lasso: a future window reads past K in the loop
            rows = [r + r[loop:] * (b // (K - loop + 1) + 1) for r in rows]
        for k in self._instants():
            if op in ("F", "G", "U", "R"):
                window = range(k + a, (k + b if loop is not None else min(k + b, K)) + 1)
            else:
                window = range(max(k - b, 0), k - a + 1)
            if op in ("F", "G", "O", "H"):
                value = alg.or_([rows[0][j] for j in window])
            elif op in ("U", "R"):  # ψ at j and φ at every i with k <= i < j
                value = alg.or_([alg.and_([rows[1][j], *(rows[0][i] for i in range(k, j))])
                                 for j in window])
            else:  # S, T: ψ at j and φ at every i with j < i <= k
                value = alg.or_([alg.and_([rows[1][j], *(rows[0][i] for i in range(j + 1, k + 1))])
                                 for j in window])
            out.append(alg.not_(value) if op in ("G", "H", "R", "T") else value)
        return FRow(out)

    # ---- terms ----
    def r_shift(self, node: Node, env: dict[str, Any]) -> TRow:
        t = self._term(node.args[0], env)
        step = 1 if node.attr in ("next", "wnext") else -1
        leaving = STRONG if node.attr in ("next", "prev") else WEAK
        values, verdict = [], []
        for i in self._instants():
            j = i + step
            if j == self.K + 1 and self.loop is not None:
                j = self.loop
            if 0 <= j <= self.K:
                values.append(t.values[j])
                verdict.append(t.verdict[j])
            else:
                values.append(None)
                verdict.append(leaving)
        return TRow(values, verdict, None, t.enum)  # shifts are never folded

    def _combine(self, op: str, terms: list[TRow]) -> TRow:
        if all(t.const is not None for t in terms):
            return self.const_term(_FOLD[op](*(t.const for t in terms)))
        values, verdict = [], []
        for i in self._instants():
            v = max(t.verdict[i] for t in terms)
            verdict.append(v)
            vals = [t.values[i] for t in terms]
            values.append(None if v != INSIDE or None in vals else self.alg.arith(op, vals))
        return TRow(values, verdict)

    def r_arith(self, node: Node, env: dict[str, Any]) -> TRow:
        return self._combine(node.op, [self._term(a, env) for a in node.args])

    def b_minmaxabs(self, node: Node, env: dict[str, Any]) -> TRow:
        return self._combine(node.attr, [self._term(a, env) for a in node.args])

    def b_ite(self, node: Node, env: dict[str, Any]) -> TRow:
        cond = self.formula(node.args[0], env)
        a, b = self._term(node.args[1], env), self._term(node.args[2], env)
        if cond.const is not None:  # folded at compile time: only the chosen branch is there
            return a if cond.const else b
        values, verdict = [], []
        for i in self._instants():
            v = max(a.verdict[i], b.verdict[i])
            verdict.append(v)
            ok = v == INSIDE and a.values[i] is not None and b.values[i] is not None
            values.append(self.alg.ite(cond.rows[i], a.values[i], b.values[i]) if ok else None)
        return TRow(values, verdict)


def _where(node: Node) -> str:
    return node.span.location() if node.span is not None else "?"


_BUILTINS: dict[str, Callable[[Interpreter, Node, dict[str, Any]], Any]] = {
    "min": Interpreter.b_minmaxabs, "max": Interpreter.b_minmaxabs,
    "abs": Interpreter.b_minmaxabs, "ite": Interpreter.b_ite,
}
_RULES: dict[str, Callable[[Interpreter, Node, dict[str, Any]], Any]] = {
    "name": Interpreter.r_name, "call": Interpreter.r_call, "index": Interpreter.r_index,
    "field": Interpreter.r_field, "num": Interpreter.r_num, "bool": Interpreter.r_bool,
    "last0": Interpreter.r_last0, "forall": Interpreter.r_quantifier,
    "exists": Interpreter.r_quantifier, "chain": Interpreter.r_chain, "not": Interpreter.r_not,
    "and": Interpreter.r_andor, "or": Interpreter.r_andor, "implies": Interpreter.r_implies,
    "iff": Interpreter.r_iff, "shift": Interpreter.r_shift,
    **{op: Interpreter.r_temporal
       for op in ("X", "wX", "Y", "Z", "U", "S", "F", "G", "O", "H", "R", "W", "M", "T",
                  "lastf")},
    **{op: Interpreter.r_arith for op in ("neg", "add", "sub", "mul", "div")},
    **{op + "[]": Interpreter.r_window for op in ("F", "G", "U", "R", "O", "H", "S", "T")},
}

__all__ = ["ACTION_ENUM", "FRow", "Interpreter", "TRow", "Thunk", "since_by_definition",
           "until_by_definition"]
