"""Bounded temporal lowering: each core node to its value at every instant 0..K.

A formula node becomes a list of K+1 Boolean terms; U, S, R, T, W, M, F, G, O, H use the usual
fixpoint recurrences ([φ U ψ]_k = ψ_k ∨ (φ_k ∧ [φ U ψ]_{k+1}), ending at K), so the encoding is
linear in |φ|·K and shared subterms become one `define-fun` per instant. A term node becomes
K+1 values (`Value`): a linear form (`Lin`), a `MinMax`, `Abs` or `Ite` structure (split at the
comparison that uses it), or `Strength.STRONG`/`Strength.WEAK` when a shift on the way leaves
[0, K] (the first such shift from the atom down decides, as docs/language.md says). Nodes are
visited children first, with an explicit stack, so depth is no limit. The interval operators
(`F[a,b]`, `φ U[a,b] ψ`, ...) are lowered by `temporal.windows`.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from ..checks.symbols import SymbolTable
from ..errors import InternalError, ResourceError, TypeError_
from ..ir.nodes import INTERVAL_TEMPORAL, Node, walk_postorder
from ..ir.types import BOOL, Type
from ..smt.terms import Lin, Term, TermBuilder, lin_add, lin_atom, lin_const, lin_scale


class Strength(enum.Enum):
    """The value of a term at an instant where one of its shifts leaves [0, K]."""

    #: a strong shift (`next`, `prev`) left the trace: the atom over it is false
    STRONG = "strong"
    #: a weak shift (`wnext`, `wprev`) left the trace: the atom over it is true
    WEAK = "weak"


STRONG = Strength.STRONG
WEAK = Strength.WEAK


@dataclass(slots=True)
class MinMax:
    """`min(left, right)` or `max(left, right)`, kept whole so that a comparison with it splits
    into a conjunction or disjunction of comparisons (no ite)."""

    kind: str  # 'min' | 'max'
    left: Value
    right: Value


@dataclass(slots=True)
class Abs:
    """`abs(arg)`, made an ite over `arg >= 0` where it is used."""

    arg: Value


@dataclass(slots=True)
class Ite:
    """`ite(cond, then, otherwise)` over a Boolean term at one instant."""

    cond: Term
    then: Value
    otherwise: Value


#: a term's value at one instant (a formula's value is a `Term`)
Value = Lin | MinMax | Abs | Ite | Strength
#: what `Lowering.at` gives per instant: a Boolean `Term` for a formula, a `Value` for a term
#: (one memo holds both, and each rule knows which its children are: typed loosely on purpose)
Lowered = Any

_SHIFT_OFFSET = {"next": 1, "prev": -1, "wnext": 1, "wprev": -1}


def symbol_name(var: str, index: tuple[str, ...], k: int) -> str:
    """The SMT symbol of variable `var[index]` at instant k, e.g. `carried.b1@3`."""
    base = var if not index else var + "." + ".".join(index)
    return f"{base}@{k}"


class Lowering:
    """Lowers core nodes of one program for bound K into terms of one `TermBuilder`."""

    def __init__(self, table: SymbolTable, types: object, bound: int,
                 builder: TermBuilder | None = None, max_terms: int | None = None) -> None:
        """`types` is ignored (the nodes carry their types); it stays for the callers that
        still pass `program.types`."""
        self.table = table
        self.K = bound
        self.b = builder or TermBuilder()
        self._memo: dict[int, list[Lowered]] = {}
        #: stop early (ResourceError) once the encoding holds more terms than this
        self.max_terms = max_terms
        self.enum_index = {
            m: i for e in table.enums.values() for i, m in enumerate(e.members)
        }

    # ---- symbols ----
    def sort_of(self, vtype: Type) -> str:
        return vtype.sort

    def declarations(self) -> list[tuple[str, str]]:
        """Every state variable at every instant, in a stable order."""
        decls = []
        for info in self.table.vars.values():
            sort = self.sort_of(info.type)
            for index in info.instances():
                for k in range(self.K + 1):
                    decls.append((symbol_name(info.name, index, k), sort))
        return decls

    def domain_constraints(self) -> list[Term]:
        """Enum variables range over their members' indices."""
        out = []
        for info in self.table.vars.values():
            if info.type.enum_name is None:
                continue
            n = len(self.table.enums[info.type.enum_name].members)
            for index in info.instances():
                for k in range(self.K + 1):
                    v = lin_atom(self.b.avar(symbol_name(info.name, index, k), "Int"))
                    out.append(self.b.cmp(">=", v))
                    out.append(self.b.cmp("<=", lin_add(v, lin_const(n - 1), -1)))
        return out

    # ---- the lowering ----
    def at(self, node: Node) -> list[Lowered]:
        """The values of `node` at instants 0..K (memoised per node)."""
        memo = self._memo
        if id(node) in memo:
            return memo[id(node)]
        for n in walk_postorder(node):
            if id(n) in memo:
                continue
            rule = _RULES.get(n.op)
            if rule is None:
                raise InternalError(f"internal: no lowering rule for the core node `{n.op}`")
            memo[id(n)] = rule(self, n)
            if self.max_terms is not None and len(self.b) > self.max_terms:
                raise ResourceError(
                    f"the encoding grew past the limit of {self.max_terms:,} terms "
                    f"({len(self.b):,} so far at bound {self.K}); raise it with --max-terms N "
                    "or lower the bound")
        return memo[id(node)]

    def _kids(self, n: Node) -> list[list[Lowered]]:
        return [self._memo[id(a)] for a in n.args]

    # formulas
    def _bool(self, n: Node) -> list[Term]:
        return [self.b.const(n.attr)] * (self.K + 1)

    def _var(self, n: Node) -> list[Lowered]:
        name, index = n.attr
        t = n.type
        if t is None:
            raise InternalError(f"internal: the variable {name} has no type")
        if t == BOOL:
            return [self.b.bvar(symbol_name(name, index, k)) for k in range(self.K + 1)]
        sort = t.sort
        return [lin_atom(self.b.avar(symbol_name(name, index, k), sort)) for k in range(self.K + 1)]

    def _not(self, n: Node) -> list[Term]:
        (a,) = self._kids(n)
        return [self.b.not_(x) for x in a]

    def _and(self, n: Node) -> list[Term]:
        kids = self._kids(n)
        return [self.b.and_([c[k] for c in kids]) for k in range(self.K + 1)]

    def _or(self, n: Node) -> list[Term]:
        kids = self._kids(n)
        return [self.b.or_([c[k] for c in kids]) for k in range(self.K + 1)]

    def _implies(self, n: Node) -> list[Term]:
        a, c = self._kids(n)
        return [self.b.implies(x, y) for x, y in zip(a, c)]

    def _iff(self, n: Node) -> list[Term]:
        a, c = self._kids(n)
        return [self.b.iff(x, y) for x, y in zip(a, c)]

    def _last0(self, n: Node) -> list[Term]:
        return [self.b.false] * self.K + [self.b.true]

    def _lastf(self, n: Node) -> list[Term]:
        (a,) = self._kids(n)
        return [a[self.K]] * (self.K + 1)

    def _next(self, n: Node) -> list[Term]:
        (a,) = self._kids(n)
        end = self.b.true if n.op == "wX" else self.b.false
        return a[1:] + [end]

    def _prev(self, n: Node) -> list[Term]:
        (a,) = self._kids(n)
        start = self.b.true if n.op == "Z" else self.b.false
        return [start] + a[:-1]

    def _future(self, n: Node) -> list[Term]:
        """F G U W R M: computed from K down to 0."""
        b, K = self.b, self.K
        kids = self._kids(n)
        out: list[Term] = [b.false] * (K + 1)
        op = n.op
        if op in ("F", "G"):
            (a,) = kids
            join = b.or2 if op == "F" else b.and2
            out[K] = a[K]
            for k in range(K - 1, -1, -1):
                out[k] = join(a[k], out[k + 1])
            return out
        phi, psi = kids
        if op == "U":
            out[K] = psi[K]
        elif op == "W":
            out[K] = b.or2(psi[K], phi[K])
        elif op in ("R", "M"):
            out[K] = psi[K] if op == "R" else b.and2(phi[K], psi[K])
        for k in range(K - 1, -1, -1):
            if op in ("U", "W"):
                out[k] = b.or2(psi[k], b.and2(phi[k], out[k + 1]))
            else:  # R and M share the step: psi & (phi | next)
                out[k] = b.and2(psi[k], b.or2(phi[k], out[k + 1]))
        return out

    def _past(self, n: Node) -> list[Term]:
        """O H S T: computed from 0 up to K."""
        b, K = self.b, self.K
        kids = self._kids(n)
        out: list[Term] = [b.false] * (K + 1)
        op = n.op
        if op in ("O", "H"):
            (a,) = kids
            join = b.or2 if op == "O" else b.and2
            out[0] = a[0]
            for k in range(1, K + 1):
                out[k] = join(a[k], out[k - 1])
            return out
        phi, psi = kids
        out[0] = psi[0]
        for k in range(1, K + 1):
            if op == "S":
                out[k] = b.or2(psi[k], b.and2(phi[k], out[k - 1]))
            else:  # T
                out[k] = b.and2(psi[k], b.or2(phi[k], out[k - 1]))
        return out

    def _window(self, n: Node) -> list[Term]:
        """F[a,b] G[a,b] U[a,b] R[a,b] O[a,b] H[a,b] S[a,b] T[a,b]: `temporal.windows`, over
        the positions of `word_positions`."""
        from .windows import lower_window

        return lower_window(self.b, self.word_positions(), n, self._kids(n))

    def word_positions(self) -> Any:
        """The positions of the word a window may look at (`temporal.windows.WordPositions`:
        0..K under finite semantics)."""
        from .windows import WordPositions

        return WordPositions(self.K)

    # terms
    def _num(self, n: Node) -> list[Value]:
        return [lin_const(n.attr)] * (self.K + 1)

    def _member(self, n: Node) -> list[Value]:
        return [lin_const(self.enum_index[n.attr[1]])] * (self.K + 1)

    def _shift(self, n: Node) -> list[Value]:
        (a,) = self._kids(n)
        off = _SHIFT_OFFSET[n.attr]
        marker = STRONG if n.attr in ("next", "prev") else WEAK
        K = self.K
        return [a[k + off] if 0 <= k + off <= K else marker for k in range(K + 1)]

    def _arith(self, n: Node) -> list[Value]:
        kids = self._kids(n)
        op = n.op
        out: list[Value] = []
        for k in range(self.K + 1):
            vals = [c[k] for c in kids]
            status = _status(vals)
            if status is not None:
                out.append(status)
                continue
            if op == "neg":
                out.append(lin_scale(self.materialize(vals[0]), -1))
            elif op in ("add", "sub"):
                out.append(lin_add(self.materialize(vals[0]), self.materialize(vals[1]),
                                   1 if op == "add" else -1))
            elif op == "mul":
                a, c = (self.materialize(v) for v in vals)
                if not a[1]:
                    out.append(lin_scale(c, a[0]))
                else:
                    out.append(lin_scale(a, c[0]))
            elif op == "div":
                a, c = (self.materialize(v) for v in vals)
                if c[0] == 0:
                    raise TypeError_("division by zero", n.args[1].span)
                out.append(lin_scale(a, Fraction(1) / Fraction(c[0])))
            elif op == "abs":  # min max abs: kept structured for the comparison to split
                out.append(Abs(vals[0]))
            else:
                out.append(MinMax(op, vals[0], vals[1]))
        return out

    def _ite(self, n: Node) -> list[Value]:
        cond, a, c = self._kids(n)
        out: list[Value] = []
        for k in range(self.K + 1):
            status = _status([a[k], c[k]])
            out.append(status if status is not None else Ite(cond[k], a[k], c[k]))
        return out

    def materialize(self, v: Value) -> Lin:
        """A structured min/max/abs/ite value as a linear form over an `ite` atom."""
        if isinstance(v, tuple):
            return v  # a linear form already
        b = self.b
        if isinstance(v, Ite):
            return b.aite(v.cond, self.materialize(v.then), self.materialize(v.otherwise))
        if isinstance(v, Abs):
            x = self.materialize(v.arg)
            return b.aite(b.cmp(">=", x), x, lin_scale(x, -1))
        if isinstance(v, MinMax):
            x, y = self.materialize(v.left), self.materialize(v.right)
            diff = lin_add(x, y, -1)
            cond = b.cmp(">=", diff) if v.kind == "max" else b.cmp("<=", diff)
            return b.aite(cond, x, y)
        raise InternalError(f"internal: {v!r} is not a term value")

    def _cmp(self, n: Node) -> list[Term]:
        a, c = self._kids(n)
        rel: str = n.attr
        out: list[Term] = []
        for k in range(self.K + 1):
            status = _status([a[k], c[k]])
            if status is not None:
                out.append(self.b.const(status == WEAK))
            else:
                out.append(self.compare(rel, a[k], c[k]))
        return out

    def compare(self, rel: str, x: Value, y: Value) -> Term:
        """`x rel y`; an inequality with min/max on one side splits into a conjunction or
        disjunction (max(a, b) <= c is a <= c & b <= c), with no ite."""
        b = self.b
        if rel in (">", ">="):
            return self.compare({">": "<", ">=": "<="}[rel], y, x)
        if rel in ("<", "<="):
            for side, val in ((0, x), (1, y)):
                if isinstance(val, MinMax):
                    p, q = val.left, val.right
                    # x <= max(p,q) is an or; x <= min(p,q) an and; mirrored on the left
                    conj = (val.kind == "max") == (side == 0)
                    if side == 0:
                        parts = [self.compare(rel, p, y), self.compare(rel, q, y)]
                    else:
                        parts = [self.compare(rel, x, p), self.compare(rel, x, q)]
                    return b.and_(parts) if conj else b.or_(parts)
        diff = lin_add(self.materialize(x), self.materialize(y), -1)
        return b.cmp({"==": "=", "!=": "!="}.get(rel, rel), diff)


def _status(vals: list[Lowered]) -> Strength | None:
    """STRONG if any value is STRONG, else WEAK if any is WEAK, else None."""
    weak = False
    for v in vals:
        if v is STRONG:
            return STRONG
        if v is WEAK:
            weak = True
    return WEAK if weak else None


_RULES: dict[str, Callable[[Lowering, Node], list[Lowered]]] = {
    "bool": Lowering._bool,
    "var": Lowering._var,
    "not": Lowering._not,
    "and": Lowering._and,
    "or": Lowering._or,
    "implies": Lowering._implies,
    "iff": Lowering._iff,
    "last0": Lowering._last0,
    "lastf": Lowering._lastf,
    "X": Lowering._next,
    "wX": Lowering._next,
    "Y": Lowering._prev,
    "Z": Lowering._prev,
    **{op: Lowering._future for op in ("F", "G", "U", "W", "R", "M")},
    **{op: Lowering._past for op in ("O", "H", "S", "T")},
    **{op: Lowering._window for op in INTERVAL_TEMPORAL},
    "num": Lowering._num,
    "member": Lowering._member,
    "shift": Lowering._shift,
    **{op: Lowering._arith for op in ("neg", "add", "sub", "mul", "div", "min", "max", "abs")},
    "ite": Lowering._ite,
    "cmp": Lowering._cmp,
}
