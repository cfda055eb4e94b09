"""An evaluator of CLTLB(D) written from the semantics, never from the encoding.

Given a concrete trace (a value for every variable at every instant 0..K) it computes the truth
of a core formula at every instant by the definitions of docs/language.md: φ U ψ holds at k
when some i in [k, K] has ψ and φ holds on [k, i); F, G, R, W, M and their past twins are
expanded through their definitions in terms of U and S; an atom is judged by following every
path from it down through its shifts. It shares no code with `temporal.lower`. An operator it
has no rule for is an `InternalError`, never skipped.
"""

from __future__ import annotations

from collections.abc import Callable
from fractions import Fraction
from typing import Any

from ..errors import InternalError
from ..ir.nodes import Node, walk_postorder

Values = dict[tuple[str, tuple[str, ...]], list[Any]]


class Evaluator:
    """Truth values of core formulas over one concrete trace of length K+1."""

    def __init__(self, values: Values, bound: int, enum_index: dict[str, int],
                 loop: int | None = None) -> None:
        """With `loop`, the trace is a lasso: the successor of instant `bound` is `loop`
        (infinite semantics; `certify.lasso` unrolls the loop for the past first)."""
        self.values = values
        self.K = bound
        self.loop = loop
        self.enum_index = enum_index
        self._truth: dict[int, list[bool]] = {}
        #: per term (by id): its value at each instant (see `_term_row`)
        self._rows: dict[int, list[Any] | None] = {}

    def holds(self, formula: Node, k: int = 0) -> bool:
        return self.truth(formula)[k]

    def truth(self, formula: Node) -> list[bool]:
        """The truth value of `formula` at each instant 0..K."""
        memo = self._truth
        if id(formula) not in memo:
            for n in walk_postorder(formula):
                if id(n) in memo:
                    continue
                rule = _FORMULA_RULES.get(n.op)
                if rule is None:
                    if n.op in TERM_OPS:
                        continue  # a term: judged by the comparison above it
                    raise InternalError(f"internal: the certifier has no rule for `{n.op}`")
                memo[id(n)] = rule(self, n)
        return memo[id(formula)]

    # ---- formulas ----
    def _kid(self, n: Node, i: int = 0) -> list[bool]:
        return self._truth[id(n.args[i])]

    def _until(self, phi: list[bool], psi: list[bool], k: int) -> bool:
        if self.loop is not None:  # on a lasso: one more turn of the loop holds every witness
            phi, psi = phi + phi[self.loop:], psi + psi[self.loop:]
        return any(psi[i] and all(phi[j] for j in range(k, i)) for i in range(k, len(psi)))

    def _succ(self, k: int) -> int | None:
        """The instant after k: none after K on a trace, the loop's start on a lasso."""
        if k < self.K:
            return k + 1
        return self.loop

    def _since(self, phi: list[bool], psi: list[bool], k: int) -> bool:
        return any(psi[i] and all(phi[j] for j in range(i + 1, k + 1)) for i in range(k + 1))

    def _instants(self) -> range:
        return range(self.K + 1)

    def f_bool(self, n: Node) -> list[bool]:
        return [bool(n.attr)] * (self.K + 1)

    def f_var(self, n: Node) -> list[bool]:
        return [bool(v) for v in self.values[n.attr]]

    def f_not(self, n: Node) -> list[bool]:
        return [not v for v in self._kid(n)]

    def f_and(self, n: Node) -> list[bool]:
        kids = [self._truth[id(a)] for a in n.args]
        return [all(c[k] for c in kids) for k in self._instants()]

    def f_or(self, n: Node) -> list[bool]:
        kids = [self._truth[id(a)] for a in n.args]
        return [any(c[k] for c in kids) for k in self._instants()]

    def f_implies(self, n: Node) -> list[bool]:
        a, b = self._kid(n, 0), self._kid(n, 1)
        return [(not x) or y for x, y in zip(a, b)]

    def f_iff(self, n: Node) -> list[bool]:
        a, b = self._kid(n, 0), self._kid(n, 1)
        return [x == y for x, y in zip(a, b)]

    def f_last0(self, n: Node) -> list[bool]:
        if self.loop is not None:
            raise InternalError("internal: `last` on a lasso")
        return [k == self.K for k in self._instants()]

    def f_lastf(self, n: Node) -> list[bool]:
        # last(φ) = F(last & φ)
        if self.loop is not None:
            raise InternalError("internal: `last(φ)` on a lasso")
        a = self._kid(n)
        both = [k == self.K and a[k] for k in self._instants()]
        true = [True] * (self.K + 1)
        return [self._until(true, both, k) for k in self._instants()]

    def f_X(self, n: Node) -> list[bool]:
        a = self._kid(n)
        return [(j := self._succ(k)) is not None and a[j] for k in self._instants()]

    def f_wX(self, n: Node) -> list[bool]:
        a = self._kid(n)
        return [(j := self._succ(k)) is None or a[j] for k in self._instants()]

    def f_Y(self, n: Node) -> list[bool]:
        a = self._kid(n)
        return [k > 0 and a[k - 1] for k in self._instants()]

    def f_Z(self, n: Node) -> list[bool]:
        a = self._kid(n)
        return [k == 0 or a[k - 1] for k in self._instants()]

    def f_U(self, n: Node) -> list[bool]:
        phi, psi = self._kid(n, 0), self._kid(n, 1)
        return [self._until(phi, psi, k) for k in self._instants()]

    def f_S(self, n: Node) -> list[bool]:
        phi, psi = self._kid(n, 0), self._kid(n, 1)
        return [self._since(phi, psi, k) for k in self._instants()]

    def f_F(self, n: Node) -> list[bool]:
        true = [True] * (self.K + 1)
        return [self._until(true, self._kid(n), k) for k in self._instants()]

    def f_G(self, n: Node) -> list[bool]:  # G φ = !F!φ
        true = [True] * (self.K + 1)
        neg = [not v for v in self._kid(n)]
        return [not self._until(true, neg, k) for k in self._instants()]

    def f_O(self, n: Node) -> list[bool]:
        true = [True] * (self.K + 1)
        return [self._since(true, self._kid(n), k) for k in self._instants()]

    def f_H(self, n: Node) -> list[bool]:  # H φ = !O!φ
        true = [True] * (self.K + 1)
        neg = [not v for v in self._kid(n)]
        return [not self._since(true, neg, k) for k in self._instants()]

    def f_R(self, n: Node) -> list[bool]:  # φ R ψ = !(!φ U !ψ)
        nphi = [not v for v in self._kid(n, 0)]
        npsi = [not v for v in self._kid(n, 1)]
        return [not self._until(nphi, npsi, k) for k in self._instants()]

    def f_W(self, n: Node) -> list[bool]:  # φ W ψ = (φ U ψ) | G φ
        phi, psi = self._kid(n, 0), self._kid(n, 1)
        tail = phi[self.loop:] if self.loop is not None else []
        return [self._until(phi, psi, k) or all(phi[k:] + tail) for k in self._instants()]

    def f_M(self, n: Node) -> list[bool]:  # φ M ψ = ψ U (φ & ψ)
        phi, psi = self._kid(n, 0), self._kid(n, 1)
        both = [a and b for a, b in zip(phi, psi)]
        return [self._until(psi, both, k) for k in self._instants()]

    def f_T(self, n: Node) -> list[bool]:  # φ T ψ = !(!φ S !ψ)
        nphi = [not v for v in self._kid(n, 0)]
        npsi = [not v for v in self._kid(n, 1)]
        return [not self._since(nphi, npsi, k) for k in self._instants()]

    # ---- interval operators: each from its definition (docs/language.md, "Time windows") ----
    def _future_window(self, k: int, n: Node) -> range:
        """The instants j in [k+a, k+b] that the trace has (j <= K; on a lasso every j, read
        through `_word`)."""
        a, b = n.attr
        if self.loop is not None:
            return range(k + a, k + b + 1)
        return range(k + a, min(k + b, self.K) + 1)

    def _word(self, j: int) -> int:
        """The instant of the trace word position j is (past K on a lasso: in its loop)."""
        if self.loop is None or j <= self.K:
            return j
        return self.loop + (j - self.loop) % (self.K - self.loop + 1)

    def _past_window(self, k: int, n: Node) -> range:
        """The instants j in [k-b, k-a] that the trace has (j >= 0)."""
        a, b = n.attr
        return range(max(k - b, 0), k - a + 1)

    def _until_in(self, phi: list[bool], psi: list[bool], k: int, n: Node) -> bool:
        """Some j in the window with ψ at j and φ at every i with k <= i < j."""
        w = self._word
        return any(psi[w(j)] and all(phi[w(i)] for i in range(k, j))
                   for j in self._future_window(k, n))

    def _since_in(self, phi: list[bool], psi: list[bool], k: int, n: Node) -> bool:
        """Some j in the past window with ψ at j and φ at every i with j < i <= k."""
        return any(psi[j] and all(phi[i] for i in range(j + 1, k + 1))
                   for j in self._past_window(k, n))

    def f_Fw(self, n: Node) -> list[bool]:
        a, w = self._kid(n), self._word
        return [any(a[w(j)] for j in self._future_window(k, n)) for k in self._instants()]

    def f_Gw(self, n: Node) -> list[bool]:  # G[a,b] φ = !F[a,b] !φ
        a, w = self._kid(n), self._word
        return [not any(not a[w(j)] for j in self._future_window(k, n))
                for k in self._instants()]

    def f_Ow(self, n: Node) -> list[bool]:
        a = self._kid(n)
        return [any(a[j] for j in self._past_window(k, n)) for k in self._instants()]

    def f_Hw(self, n: Node) -> list[bool]:  # H[a,b] φ = !O[a,b] !φ
        a = self._kid(n)
        return [not any(not a[j] for j in self._past_window(k, n)) for k in self._instants()]

    def f_Uw(self, n: Node) -> list[bool]:
        phi, psi = self._kid(n, 0), self._kid(n, 1)
        return [self._until_in(phi, psi, k, n) for k in self._instants()]

    def f_Rw(self, n: Node) -> list[bool]:  # φ R[a,b] ψ = !(!φ U[a,b] !ψ)
        nphi = [not v for v in self._kid(n, 0)]
        npsi = [not v for v in self._kid(n, 1)]
        return [not self._until_in(nphi, npsi, k, n) for k in self._instants()]

    def f_Sw(self, n: Node) -> list[bool]:
        phi, psi = self._kid(n, 0), self._kid(n, 1)
        return [self._since_in(phi, psi, k, n) for k in self._instants()]

    def f_Tw(self, n: Node) -> list[bool]:  # φ T[a,b] ψ = !(!φ S[a,b] !ψ)
        nphi = [not v for v in self._kid(n, 0)]
        npsi = [not v for v in self._kid(n, 1)]
        return [not self._since_in(nphi, npsi, k, n) for k in self._instants()]

    def f_cmp(self, n: Node) -> list[bool]:
        left, right = (self._term_row(a) for a in n.args)
        if left is None or right is None:
            return [self.atom(n, k) for k in self._instants()]
        rel = _RELATIONS[n.attr]
        # an instant where a shift leaves the trace (None) is judged by the general path
        return [rel(a, b) if a is not None and b is not None else self.atom(n, k)
                for k, (a, b) in enumerate(zip(left, right))]

    def _term_row(self, root: Node) -> list[Any] | None:
        """The value of a term at every instant, None where one of its shifts leaves the trace;
        None for a term with an `ite` (judged instant by instant by `atom`)."""
        rows = self._rows
        if id(root) in rows:
            return rows[id(root)]
        K = self.K
        for t in walk_postorder(root):
            if id(t) in rows:
                continue
            op = t.op
            row: list[Any] | None
            if op == "num":
                row = [_exact(t.attr)] * (K + 1)
            elif op == "member":
                row = [self.enum_index[t.attr[1]]] * (K + 1)
            elif op == "var":
                row = [_exact(v) for v in self.values[t.attr]]
            elif op == "shift":
                inner = rows[id(t.args[0])]
                if inner is None:
                    row = None
                elif t.attr in ("next", "wnext"):
                    row = inner[1:] + [None if self.loop is None else inner[self.loop]]
                else:
                    row = [None] + inner[:-1]
            elif op in _ARITH and all(rows[id(a)] is not None for a in t.args):
                fn = _ARITH[op]
                row = [None if None in vals else fn(*vals)
                       for vals in zip(*(rows[id(a)] for a in t.args))]
            elif op == "ite" or op in _ARITH or op in _FORMULA_RULES:
                # an ite, arithmetic over one, or the formulas of an ite's condition: judged
                # instant by instant
                row = None
            else:
                raise InternalError(f"internal: the certifier has no rule for the term `{op}`")
            rows[id(t)] = row
        return rows[id(root)]

    # ---- atoms and terms ----
    def atom(self, n: Node, k: int) -> bool:
        """Judge the comparison `n` at instant k: first the shifts on every path, then values."""
        left, right = (self._leaf(a, k) for a in n.args)
        if left is not None and right is not None:
            return _RELATIONS[n.attr](left, right)
        strong = weak = False
        stack: list[tuple[Node, int]] = [(a, k) for a in n.args]
        while stack:
            t, i = stack.pop()
            if t.op == "shift":
                j = self._shifted(t, i)
                if j is None:
                    if t.attr in ("next", "prev"):
                        strong = True
                    else:
                        weak = True
                    continue
                stack.append((t.args[0], j))
            elif t.op == "ite":
                stack.append((t.args[1], i))
                stack.append((t.args[2], i))
            else:
                stack.extend((a, i) for a in t.args)
        if strong:
            return False
        if weak:
            return True
        left, right = (self.term(a, k) for a in n.args)
        return _RELATIONS[n.attr](left, right)

    def _leaf(self, t: Node, k: int) -> Any:
        """The value of a number, member, variable, or one shift of a variable that stays in
        the trace; None for anything else (judged by the general path)."""
        op = t.op
        if op == "num":
            return _exact(t.attr)
        if op == "var":
            return _exact(self.values[t.attr][k])
        if op == "member":
            return self.enum_index[t.attr[1]]
        if op == "shift" and t.args[0].op == "var":
            j = self._shifted(t, k)
            if j is not None:
                return _exact(self.values[t.args[0].attr][j])
        return None

    def term(self, root: Node, k: int) -> Fraction:
        """The value of a term whose shifts all stay inside the trace (iterative)."""
        out: dict[tuple[int, int], Fraction] = {}
        stack: list[tuple[Node, int, bool]] = [(root, k, False)]
        while stack:
            t, i, ready = stack.pop()
            key = (id(t), i)
            if key in out:
                continue
            if t.op == "shift":
                j = self._shifted(t, i)
                inner = (id(t.args[0]), j)
                if inner in out:
                    out[key] = out[inner]
                else:
                    stack.append((t, i, True))
                    stack.append((t.args[0], j, False))
                continue
            if t.op == "ite" and not ready:
                cond = self.truth(t.args[0])[i]
                branch = t.args[1] if cond else t.args[2]
                stack.append((t, i, True))
                stack.append((branch, i, False))
                continue
            kids = t.args if t.op != "ite" else ()
            if not ready and any((id(a), i) not in out for a in kids):
                stack.append((t, i, True))
                stack.extend((a, i, False) for a in kids)
                continue
            out[key] = self._term_value(t, i, out)
        return out[(id(root), k)]

    def _shifted(self, t: Node, i: int) -> int | Any:
        """The instant a shift at i reads; None when it leaves the trace."""
        if t.attr in ("next", "wnext"):
            return self._succ(i)
        return i - 1 if i > 0 else None

    def _term_value(self, t: Node, i: int, out: dict[tuple[int, int], Fraction]) -> Fraction:
        op = t.op
        if op == "num":
            return _exact(t.attr)
        if op == "var":
            return _exact(self.values[t.attr][i])
        if op == "member":
            return Fraction(self.enum_index[t.attr[1]])
        if op == "shift":
            j = self._shifted(t, i)
            return out[(id(t.args[0]), j)]
        if op == "ite":
            cond = self.truth(t.args[0])[i]
            return out[(id(t.args[1] if cond else t.args[2]), i)]
        fn = _ARITH.get(op)
        if fn is None:
            raise InternalError(f"internal: the certifier has no rule for the term `{op}`")
        return fn(*(out[(id(a), i)] for a in t.args))


def _exact(x: Any) -> Any:
    """An int stays an int (exact, and faster than a Fraction); anything else is a Fraction."""
    kind = type(x)
    return x if kind is int or kind is Fraction else Fraction(x)


_RELATIONS: dict[str, Callable[[Fraction, Fraction], bool]] = {
    "==": lambda a, b: a == b, "!=": lambda a, b: a != b, "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
}
_ARITH: dict[str, Callable[..., Fraction]] = {
    "neg": lambda a: -a, "add": lambda a, b: a + b, "sub": lambda a, b: a - b,
    "mul": lambda a, b: a * b, "div": lambda a, b: Fraction(a) / b, "min": min, "max": max,
    "abs": lambda a: abs(a),
}
_FORMULA_RULES: dict[str, Callable[[Evaluator, Node], list[bool]]] = {
    "bool": Evaluator.f_bool, "var": Evaluator.f_var, "not": Evaluator.f_not, "and": Evaluator.f_and,
    "or": Evaluator.f_or, "implies": Evaluator.f_implies, "iff": Evaluator.f_iff,
    "last0": Evaluator.f_last0, "lastf": Evaluator.f_lastf, "X": Evaluator.f_X,
    "wX": Evaluator.f_wX, "Y": Evaluator.f_Y, "Z": Evaluator.f_Z, "U": Evaluator.f_U,
    "S": Evaluator.f_S, "F": Evaluator.f_F, "G": Evaluator.f_G, "O": Evaluator.f_O,
    "H": Evaluator.f_H, "R": Evaluator.f_R, "W": Evaluator.f_W, "M": Evaluator.f_M,
    "T": Evaluator.f_T, "cmp": Evaluator.f_cmp,
    "F[]": Evaluator.f_Fw, "G[]": Evaluator.f_Gw, "O[]": Evaluator.f_Ow, "H[]": Evaluator.f_Hw,
    "U[]": Evaluator.f_Uw, "R[]": Evaluator.f_Rw, "S[]": Evaluator.f_Sw, "T[]": Evaluator.f_Tw,
}
#: the operators of terms (a `var` is a term or, when Boolean, a formula)
TERM_OPS = frozenset({"num", "member", "var", "shift", "ite"}) | frozenset(_ARITH)
