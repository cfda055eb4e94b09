"""Bounded lowering of the interval operators F[a,b] G[a,b] U[a,b] R[a,b] and their past twins.

With w = b - a, each one is a mandatory stretch of a instants followed by a chain over the
window, written at every instant i (docs/language.md, "Time windows"):

    [F[a,b] φ]_i   = ⋁ φ_j for j in [i+a, i+b]             G[a,b] its dual (⋀, true if empty)
    [φ U[a,b] ψ]_i = (⋀ φ_k, i <= k < i+a) ∧ B(i+a, w)      B(m, 0) = ψ_m,
                                                            B(m, v) = ψ_m ∨ (φ_m ∧ B(m+1, v-1))
    [O[a,b] φ]_i   = ⋁ φ_j for j in [i-b, i-a]             H[a,b] its dual
    [φ S[a,b] ψ]_i = (⋀ φ_k, i-a < k <= i) ∧ P(i-a, w)      P(m, v) = ψ_m ∨ (φ_m ∧ P(m-1, v-1))

R and T are the duals (φ R[a,b] ψ = ¬(¬φ U[a,b] ¬ψ)), written directly with ∧/∨ swapped.
A position outside the word (`WordPositions.at` gives None) ends a chain: under finite
semantics j > K or j < 0, so a window that starts past K makes F and U false and G and R true,
and a past window is clipped at 0. Cost per operator: 2 · (K+1) · (min(b, K) + 1) terms at
most, linear in K times the window width (hash-consing shares the chains cut at K). `past_depth` is what a past window asks of an unrolling
of the past (b instants back).
"""

from __future__ import annotations

from collections.abc import Callable

from ..errors import InternalError
from ..ir.nodes import INTERVAL_PAST, Node
from ..smt.terms import Term, TermBuilder


class WordPositions:
    """The positions of the word a lowering sees: instant j of a row, or None outside it.

    Finite semantics: positions 0..K. (An infinite word maps j > K into its loop here.)"""

    def __init__(self, bound: int) -> None:
        self.K = bound

    def at(self, row: list[Term], j: int) -> Term | None:
        return row[j] if 0 <= j <= self.K else None


def past_depth(node: Node) -> int:
    """How far back a node's own window looks: b for O[a,b] H[a,b] S[a,b] T[a,b], else 0."""
    if node.op in INTERVAL_PAST:
        return int(node.attr[1])
    return 0


def lower_window(b: TermBuilder, word: WordPositions, node: Node, kids: list[list[Term]]
                 ) -> list[Term]:
    """The values of an interval operator node at instants 0..K, from its operands' rows."""
    lo, hi = node.attr
    op = node.op
    rule = _WINDOW_RULES.get(op)
    if rule is None:
        raise InternalError(f"internal: no lowering rule for the interval operator `{op}`")
    return [rule(b, word, kids, i, lo, hi) for i in range(word.K + 1)]


def _reach(b: TermBuilder, word: WordPositions, row: list[Term], i: int, lo: int, hi: int,
           step: int, any_: bool) -> Term:
    """⋁ (or ⋀) of row at i + step·j for j in [lo, hi], positions outside left out."""
    parts = []
    for j in range(lo, hi + 1):
        x = word.at(row, i + step * j)
        if x is None:
            break
        parts.append(x)
    return b.or_(parts) if any_ else b.and_(parts)


def _f(b: TermBuilder, word: WordPositions, kids: list[list[Term]], i: int, lo: int,
       hi: int) -> Term:
    return _reach(b, word, kids[0], i, lo, hi, 1, True)


def _g(b: TermBuilder, word: WordPositions, kids: list[list[Term]], i: int, lo: int,
       hi: int) -> Term:
    return _reach(b, word, kids[0], i, lo, hi, 1, False)


def _o(b: TermBuilder, word: WordPositions, kids: list[list[Term]], i: int, lo: int,
       hi: int) -> Term:
    return _reach(b, word, kids[0], i, lo, hi, -1, True)


def _h(b: TermBuilder, word: WordPositions, kids: list[list[Term]], i: int, lo: int,
       hi: int) -> Term:
    return _reach(b, word, kids[0], i, lo, hi, -1, False)


def _chain(b: TermBuilder, word: WordPositions, phi: list[Term], psi: list[Term], i: int,
           lo: int, hi: int, step: int, dual: bool) -> Term:
    """U (step 1) or S (step -1), or their duals R and T: the stretch of `lo` instants of φ,
    then the chain over the window, built from its far end inwards."""
    first = i + step * lo
    if word.at(psi, first) is None:
        return b.const(dual)  # the window starts outside the word
    ends = [first + step * v for v in range(hi - lo + 1)]
    ends = [m for m in ends if word.at(psi, m) is not None]
    join, meet = (b.and2, b.or2) if dual else (b.or2, b.and2)
    acc = _inside(word.at(psi, ends[-1]))
    for m in reversed(ends[:-1]):
        acc = join(_inside(word.at(psi, m)), meet(_inside(word.at(phi, m)), acc))
    stretch = [_inside(word.at(phi, i + step * k)) for k in range(lo)]
    if dual:  # ¬(⋀ ¬φ) = ⋁ φ over the stretch
        return b.or2(b.or_(stretch), acc) if stretch else acc
    return b.and2(b.and_(stretch), acc) if stretch else acc


def _inside(x: Term | None) -> Term:
    """A position the caller knows is in the word."""
    if x is None:
        raise InternalError("internal: a window's chain left the word")
    return x


def _u(b: TermBuilder, word: WordPositions, kids: list[list[Term]], i: int, lo: int,
       hi: int) -> Term:
    return _chain(b, word, kids[0], kids[1], i, lo, hi, 1, False)


def _r(b: TermBuilder, word: WordPositions, kids: list[list[Term]], i: int, lo: int,
       hi: int) -> Term:
    return _chain(b, word, kids[0], kids[1], i, lo, hi, 1, True)


def _s(b: TermBuilder, word: WordPositions, kids: list[list[Term]], i: int, lo: int,
       hi: int) -> Term:
    return _chain(b, word, kids[0], kids[1], i, lo, hi, -1, False)


def _t(b: TermBuilder, word: WordPositions, kids: list[list[Term]], i: int, lo: int,
       hi: int) -> Term:
    return _chain(b, word, kids[0], kids[1], i, lo, hi, -1, True)


_Rule = Callable[[TermBuilder, WordPositions, list[list[Term]], int, int, int], Term]
_WINDOW_RULES: dict[str, _Rule] = {"F[]": _f, "G[]": _g, "O[]": _o, "H[]": _h,
                                   "U[]": _u, "R[]": _r, "S[]": _s, "T[]": _t}
