"""Lasso lowering (infinite semantics): each core node's value on a lasso with K+1 states.

A model at bound K is states 0..K and a loop index l (0 <= l <= K), chosen by the solver through
the symbols `_loop{j}@{K}`, "l >= j" for j = 1..K (each implies the one before: a ladder, so "l
== j" is one conjunction and exactly one holds, with K constraints); the successor of K is l and
the word is s0..sK (sl..sK)^ω. Future operators see the loop directly. Past operators do not: on
a lasso they become periodic only after the loop has been gone round as often as the formula
looks back (Latvala, Biere, Heljanko, Junttila, "Simple is better", 2005). So every node gets
D+1 copies of its values at 0..K, D its past depth (`past_depth`): copy 0 is the word's first
K+1 positions, copy d > 0 the loop part of its d-th unrolling (positions below l of such a copy
are never read). Moves between copies: the successor of (K, d) is (l, min(d+1, D)), the
predecessor of (l, d) for d > 0 is (K, d-1). A child is read at copy min(d, its D). In copy D
the future operators close the loop on themselves; their fixpoint is found in two passes: first
with the value after K set to the fixpoint's start (false for F U M, true for G R W), then with
it set to the first pass's value at l (one traversal of the loop holds every witness). All of it
is linear in |φ|·K·(D+1).

A term whose shift may leave the word (a `prev` at position 0, reached through a loop selection)
is a `Guarded` value: strong and weak conditions with the value used when neither holds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..errors import InternalError, ResourceError, TypeError_
from ..ir.nodes import INTERVAL_PAST, INTERVAL_TEMPORAL, Node, walk_postorder
from ..smt.terms import Lin, Term, lin_add, lin_const, lin_scale
from .lower import STRONG, WEAK, Ite, Lowering, Strength, _status

#: what each operator adds to the past depth of its operands (in loop copies). A past window
#: [a, b] (O[a,b], H[a,b], S[a,b], T[a,b]) can look back b steps, more than the loop is long, so
#: it adds b (a loop may have length 1); a plain past operator looks back at most one loop.
PAST_DEPTH_STEP: dict[str, int] = {op: 1 for op in ("Y", "Z", "O", "H", "S", "T")}
_SHIFT_DEPTH = {"prev": 1, "wprev": 1}
_FUTURE = frozenset({"F", "G", "U", "W", "R", "M"})
_LEAST = frozenset({"F", "U", "M"})  # least fixpoints (the others are greatest)


def past_depth_step(n: Node) -> int:
    """How many loop copies `n` needs beyond those of its operands: 1 for a plain past
    operator or a backward shift (`PAST_DEPTH_STEP`), b for a past window [a, b]
    (`temporal.windows.past_depth`)."""
    if n.op == "shift":
        return _SHIFT_DEPTH.get(n.attr, 0)
    if n.op in INTERVAL_PAST:
        from .windows import past_depth as window_depth

        return window_depth(n)
    return PAST_DEPTH_STEP.get(n.op, 0)


def past_depth(root: Node, memo: dict[int, int] | None = None) -> int:
    """The past depth of a formula or term: the most `past_depth_step`s on a path down."""
    memo = {} if memo is None else memo
    for n in walk_postorder(root):
        if id(n) not in memo:
            memo[id(n)] = max((memo[id(a)] for a in n.args), default=0) + past_depth_step(n)
    return memo[id(root)]


def loop_symbol(j: int, K: int) -> str:
    """The symbol "the loop goes back to state j or later" of bound K (j = 1..K)."""
    return f"_loop{j}@{K}"


def loop_index(K: int, value: Callable[[str], bool]) -> int:
    """The loop index of a model, from the value of each `loop_symbol` of bound K."""
    return sum(1 for j in range(1, K + 1) if value(loop_symbol(j, K)))


@dataclass(slots=True)
class Guarded:
    """A term value that is STRONG where `strong` holds, else WEAK where `weak` holds, else
    `value` (a shift that leaves the word on some loop choices, not on others)."""

    strong: Term
    weak: Term
    value: Any  # a lower.Value without markers


class LassoLowering(Lowering):
    """Lowers core nodes of one program for bound K over lassos (see the module docstring)."""

    infinite = True

    def __init__(self, table: Any, types: object, bound: int, builder: Any = None,
                 max_terms: int | None = None) -> None:
        super().__init__(table, types, bound, builder, max_terms)
        K = self.K
        b = self.b
        #: "l >= j" for j = 0..K+1, and from them "l == j" for j = 0..K
        self.at_least = [b.true] + [b.bvar(loop_symbol(j, K)) for j in range(1, K + 1)] + [b.false]
        self.loop = [b.and2(self.at_least[j], b.not_(self.at_least[j + 1]))
                     for j in range(K + 1)]
        #: node id -> its copies (each the values at 0..K)
        self._copies: dict[int, list[list[Any]]] = {}
        self._depth: dict[int, int] = {}
        self._d = 0  # the copy a pointwise rule is computing

    # ---- symbols ----
    def declarations(self) -> list[tuple[str, str]]:
        return super().declarations() + [(loop_symbol(j, self.K), "Bool")
                                         for j in range(1, self.K + 1)]

    def loop_constraint(self) -> Term:
        """The ladder: "l >= j+1" implies "l >= j" (so exactly one "l == j" holds)."""
        b = self.b
        return b.and_([b.implies(self.at_least[j + 1], self.at_least[j])
                       for j in range(1, self.K)])

    def domain_constraints(self) -> list[Term]:
        return super().domain_constraints() + [self.loop_constraint()]

    # ---- the lowering ----
    def at(self, node: Node) -> list[Any]:
        """The values of `node` at the word's positions 0..K (copy 0)."""
        return self.copies(node)[0]

    def copies(self, node: Node) -> list[list[Any]]:
        memo = self._copies
        if id(node) in memo:
            return memo[id(node)]
        for n in walk_postorder(node):
            if id(n) in memo:
                continue
            D = max((self._depth[id(a)] for a in n.args), default=0) + past_depth_step(n)
            self._depth[id(n)] = D
            rule = _LASSO_RULES.get(n.op)
            if rule is not None:
                memo[id(n)] = rule(self, n, D)
            elif n.op in ("last0", "lastf"):
                raise InternalError("internal: `last` reached the lasso lowering")
            else:  # pointwise: the finite rule on each copy
                finite = _POINTWISE.get(n.op)
                if finite is None:
                    raise InternalError(f"internal: no lasso rule for the core node `{n.op}`")
                out = []
                for d in range(D + 1):
                    self._d = d
                    out.append(finite(self, n))
                self._d = 0
                memo[id(n)] = out
            self._memo[id(n)] = memo[id(n)][0]
            if self.max_terms is not None and len(self.b) > self.max_terms:
                raise ResourceError(
                    f"the encoding grew past the limit of {self.max_terms:,} terms "
                    f"({len(self.b):,} so far at bound {self.K}); raise it with --max-terms N "
                    "or lower the bound")
        return memo[id(node)]

    def child(self, n: Node, i: int, d: int) -> list[Any]:
        """Operand i of `n` at copy d (clipped to the operand's last copy)."""
        cp = self._copies[id(n.args[i])]
        return cp[min(d, len(cp) - 1)]

    def _kids(self, n: Node) -> list[list[Any]]:
        return [self.child(n, i, self._d) for i in range(len(n.args))]

    # ---- moving along the lasso ----
    def select_bool(self, row: list[Term]) -> Term:
        """The value at state l: the OR over j of (loop_j & row[j])."""
        b = self.b
        return b.or_([b.and2(s, v) for s, v in zip(self.loop, row)])

    def select_value(self, row: list[Any]) -> Any:
        """A term's value at state l."""
        out = row[self.K]
        for j in range(self.K - 1, -1, -1):
            out = self.choose(self.loop[j], row[j], out)
        return out

    def choose(self, cond: Term, a: Any, c: Any) -> Any:
        """ite(cond, a, c) over term values, markers included."""
        b = self.b
        if cond is b.true:
            return a
        if cond is b.false:
            return c
        if isinstance(a, Strength) and a is c:
            return a
        if not any(isinstance(v, (Strength, Guarded)) for v in (a, c)):
            return Ite(cond, a, c)
        ga, gc = self.guard(a), self.guard(c)
        strong = self._bite(cond, ga.strong, gc.strong)
        weak = self._bite(cond, ga.weak, gc.weak)
        return self._guarded(strong, weak, Ite(cond, ga.value, gc.value))

    def _bite(self, c: Term, x: Term, y: Term) -> Term:
        b = self.b
        return b.or2(b.and2(c, x), b.and2(b.not_(c), y))

    def guard(self, v: Any) -> Guarded:
        b = self.b
        if isinstance(v, Guarded):
            return v
        if v is STRONG:
            return Guarded(b.true, b.false, lin_const(0))
        if v is WEAK:
            return Guarded(b.false, b.true, lin_const(0))
        return Guarded(b.false, b.false, v)

    def _guarded(self, strong: Term, weak: Term, value: Any) -> Any:
        b = self.b
        if strong is b.true:
            return STRONG
        if strong is b.false and weak is b.true:
            return WEAK
        if strong is b.false and weak is b.false:
            return value
        return Guarded(strong, weak, value)

    def pred_bool(self, cur: list[Term], prev_copy: list[Term] | None, i: int,
                  start: Term) -> Term:
        """The value at the predecessor of position i of a copy whose values so far are `cur`
        (positions < i), with `prev_copy` the copy before (None in copy 0, where position 0
        has no predecessor and gets `start`)."""
        if prev_copy is None:
            return start if i == 0 else cur[i - 1]
        if i == 0:
            return prev_copy[self.K]
        return self._bite(self.loop[i], prev_copy[self.K], cur[i - 1])

    # ---- rules ----
    def _l_next(self, n: Node, D: int) -> list[list[Term]]:
        out = []
        for d in range(D + 1):
            a = self.child(n, 0, d)
            after = self.select_bool(self.child(n, 0, min(d + 1, D)))
            out.append(a[1:] + [after])
        return out

    def _l_prev(self, n: Node, D: int) -> list[list[Term]]:
        start = self.b.true if n.op == "Z" else self.b.false
        out: list[list[Term]] = []
        for d in range(D + 1):
            a = self.child(n, 0, d)
            prev_a = self.child(n, 0, d - 1) if d > 0 else None
            out.append([self.pred_bool(a, prev_a, i, start) for i in range(self.K + 1)])
        return out

    # ---- windows: F[a,b] G[a,b] U[a,b] R[a,b] O[a,b] H[a,b] S[a,b] T[a,b] ----
    def shifted_forward(self, copies: list[list[Term]], D: int) -> list[list[Term]]:
        """X of a formula given by its copies (D+1 of them): the next position, after K the
        loop's state in the next copy."""
        last = len(copies) - 1
        return [copies[min(d, last)][1:] + [self.select_bool(copies[min(d + 1, last)])]
                for d in range(D + 1)]

    def shifted_back(self, copies: list[list[Term]], start: Term) -> list[list[Term]]:
        """Y (start false) or Z (start true) of a formula given by its copies: one copy more."""
        out = []
        for d in range(len(copies) + 1):
            a = copies[min(d, len(copies) - 1)]
            prev = copies[min(d - 1, len(copies) - 1)] if d > 0 else None
            out.append([self.pred_bool(a, prev, i, start) for i in range(self.K + 1)])
        return out

    def _l_window(self, n: Node, D: int) -> list[list[Term]]:
        """An interval operator on a lasso, from its definition (docs/language.md, "Time
        windows") over the positions of the infinite word: the operands shifted m = 0..b
        positions (X^m, or Y^m for a past window, false outside the word), combined at each
        copy. G, R, H and T are the duals of F, U, O and S (a window never leaves an infinite
        word forward; a past one is clipped at 0 by the false positions). Cost: b shifted rows
        per operand, (b + 1) copies each for a past window."""
        b_, op = self.b, n.op[:-2]
        lo, hi = n.attr
        dual = op in ("G", "R", "H", "T")
        kids = [self._copies[id(a)] for a in n.args]
        if dual:
            kids = [[[b_.not_(x) for x in row] for row in cp] for cp in kids]
        chains: list[list[list[list[Term]]]] = []  # per operand: shift m -> copies
        for cp in kids:
            chain = [cp]
            for _ in range(hi):
                chain.append(self.shifted_back(chain[-1], b_.false) if op in ("O", "H", "S", "T")
                             else self.shifted_forward(chain[-1], D))
            chains.append(chain)

        def at(operand: int, m: int, d: int) -> list[Term]:
            cp = chains[operand][m]
            return cp[min(d, len(cp) - 1)]

        out = []
        for d in range(D + 1):
            row = []
            for i in range(self.K + 1):
                if op in ("F", "G", "O", "H"):
                    v = b_.or_([at(0, m, d)[i] for m in range(lo, hi + 1)])
                else:  # U R S T: a stretch of lo positions of φ, then the chain over the window
                    acc = at(1, hi, d)[i]
                    for m in range(hi - 1, lo - 1, -1):
                        acc = b_.or2(at(1, m, d)[i], b_.and2(at(0, m, d)[i], acc))
                    v = b_.and_([at(0, m, d)[i] for m in range(lo)] + [acc])
                row.append(b_.not_(v) if dual else v)
            out.append(row)
        return out

    def _l_past(self, n: Node, D: int) -> list[list[Term]]:
        """O H S T, copy by copy from 0 up, each from position 0 up."""
        b, K, op = self.b, self.K, n.op
        out: list[list[Term]] = []
        for d in range(D + 1):
            prev = out[d - 1] if d > 0 else None
            row: list[Term] = []
            if op in ("O", "H"):
                a = self.child(n, 0, d)
                join = b.or2 if op == "O" else b.and2
                start = b.false if op == "O" else b.true
                for i in range(K + 1):
                    row.append(join(a[i], self.pred_bool(row, prev, i, start)))
            else:
                phi, psi = self.child(n, 0, d), self.child(n, 1, d)
                for i in range(K + 1):
                    before = self.pred_bool(row, prev, i, b.false if op == "S" else b.true)
                    if op == "S":
                        row.append(b.or2(psi[i], b.and2(phi[i], before)))
                    else:
                        row.append(b.and2(psi[i], b.or2(phi[i], before)))
            out.append(row)
        return out

    def _l_future(self, n: Node, D: int) -> list[list[Term]]:
        """F G U W R M, copy by copy from D down, each from K down."""
        b, op = self.b, n.op
        out: list[list[Term]] = [[]] * (D + 1)
        for d in range(D, -1, -1):
            kids = [self.child(n, i, d) for i in range(len(n.args))]
            if d < D:
                out[d] = self._future_pass(op, kids, self.select_bool(out[d + 1]))
            else:  # the loop closes on this copy: two passes
                first = self._future_pass(op, kids, b.const(op not in _LEAST))
                out[d] = self._future_pass(op, kids, self.select_bool(first))
        return out

    def _future_pass(self, op: str, kids: list[list[Term]], after: Term) -> list[Term]:
        """The recurrence of `op` from K down to 0, with `after` the value after K."""
        b, K = self.b, self.K
        row: list[Term] = [b.false] * (K + 1)
        nxt = after
        for k in range(K, -1, -1):
            if op == "F":
                v = b.or2(kids[0][k], nxt)
            elif op == "G":
                v = b.and2(kids[0][k], nxt)
            elif op in ("U", "W"):
                v = b.or2(kids[1][k], b.and2(kids[0][k], nxt))
            else:  # R M: psi & (phi | next)
                v = b.and2(kids[1][k], b.or2(kids[0][k], nxt))
            row[k] = v
            nxt = v
        return row

    def _l_shift(self, n: Node, D: int) -> list[list[Any]]:
        K = self.K
        out: list[list[Any]] = []
        forward = n.attr in ("next", "wnext")
        marker = STRONG if n.attr in ("next", "prev") else WEAK
        for d in range(D + 1):
            a = self.child(n, 0, d)
            if forward:
                out.append(a[1:] + [self.select_value(self.child(n, 0, min(d + 1, D)))])
                continue
            if d == 0:
                out.append([marker] + a[:-1])
                continue
            prev = self.child(n, 0, d - 1)
            out.append([prev[K]] + [self.choose(self.loop[i], prev[K], a[i - 1])
                                    for i in range(1, K + 1)])
        return out

    # term rules that meet guarded values: the finite rule where there are none
    def _arith(self, n: Node) -> list[Any]:
        kids = self._kids(n)
        if not _any_guarded(kids):
            return super()._arith(n)
        out = []
        for k in range(self.K + 1):
            vals = [c[k] for c in kids]
            status = _status(vals)
            if status is not None:
                out.append(status)
                continue
            gs = [self.guard(v) for v in vals]
            value = self._arith_value(n, [g.value for g in gs])
            out.append(self._guarded(self.b.or_([g.strong for g in gs]),
                                     self.b.or_([g.weak for g in gs]), value))
        return out

    def _arith_value(self, n: Node, vals: list[Any]) -> Any:
        """One instant of `_arith` over values without markers (as the finite rule does it)."""
        from .lower import Abs, MinMax

        op = n.op
        if op == "neg":
            return lin_scale(self.materialize(vals[0]), -1)
        if op in ("add", "sub"):
            return lin_add(self.materialize(vals[0]), self.materialize(vals[1]),
                           1 if op == "add" else -1)
        if op == "mul":
            a, c = (self.materialize(v) for v in vals)
            return lin_scale(c, a[0]) if not a[1] else lin_scale(a, c[0])
        if op == "div":
            from fractions import Fraction

            a, c = (self.materialize(v) for v in vals)
            if c[0] == 0:
                raise TypeError_("division by zero", n.args[1].span)
            return lin_scale(a, Fraction(1) / Fraction(c[0]))
        if op == "abs":
            return Abs(vals[0])
        return MinMax(op, vals[0], vals[1])

    def _ite(self, n: Node) -> list[Any]:
        cond, a, c = self._kids(n)
        if not _any_guarded([a, c]):
            return super()._ite(n)
        out = []
        for k in range(self.K + 1):
            status = _status([a[k], c[k]])
            if status is not None:
                out.append(status)
                continue
            ga, gc = self.guard(a[k]), self.guard(c[k])
            out.append(self._guarded(self.b.or2(ga.strong, gc.strong),
                                     self.b.or2(ga.weak, gc.weak),
                                     Ite(cond[k], ga.value, gc.value)))
        return out

    def _cmp(self, n: Node) -> list[Term]:
        a, c = self._kids(n)
        if not _any_guarded([a, c]):
            return super()._cmp(n)
        b = self.b
        out = []
        for k in range(self.K + 1):
            status = _status([a[k], c[k]])
            if status is not None:
                out.append(b.const(status == WEAK))
                continue
            ga, gc = self.guard(a[k]), self.guard(c[k])
            strong = b.or2(ga.strong, gc.strong)
            weak = b.or2(ga.weak, gc.weak)
            out.append(b.and2(b.not_(strong),
                              b.or2(weak, self.compare(n.attr, ga.value, gc.value))))
        return out

    def materialize(self, v: Any) -> Lin:
        if isinstance(v, Guarded):  # pragma: no cover - comparisons split guards first
            raise InternalError("internal: a guarded value reached materialize")
        return super().materialize(v)


def _any_guarded(rows: list[list[Any]]) -> bool:
    return any(isinstance(v, Guarded) for row in rows for v in row)


_LASSO_RULES: dict[str, Callable[[LassoLowering, Node, int], list[list[Any]]]] = {
    "X": LassoLowering._l_next, "wX": LassoLowering._l_next,
    "Y": LassoLowering._l_prev, "Z": LassoLowering._l_prev,
    **{op: LassoLowering._l_past for op in ("O", "H", "S", "T")},
    **{op: LassoLowering._l_future for op in _FUTURE},
    "shift": LassoLowering._l_shift,
    **{op: LassoLowering._l_window for op in INTERVAL_TEMPORAL},
}


#: the operators whose value at a position depends on that position only (the finite rule,
#: copy by copy); a temporal operator not in `_LASSO_RULES` has no lasso rule and is an error
_POINTWISE_OPS = ("bool", "var", "not", "and", "or", "implies", "iff", "num", "member", "cmp",
                  "ite", "neg", "add", "sub", "mul", "div", "min", "max", "abs")


def _pointwise_rules() -> dict[str, Callable[[Any, Node], list[Any]]]:
    from .lower import _RULES

    rules: dict[str, Callable[[Any, Node], list[Any]]] = {op: _RULES[op]
                                                          for op in _POINTWISE_OPS}
    rules["cmp"] = LassoLowering._cmp
    rules["ite"] = LassoLowering._ite
    for op in ("neg", "add", "sub", "mul", "div", "min", "max", "abs"):
        rules[op] = LassoLowering._arith
    return rules


_POINTWISE = _pointwise_rules()
