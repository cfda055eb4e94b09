"""Bound-by-bound lowering for the bound search: instant K+1 is added to the encoding of bound K,
and only the end of the trace is asserted under the bound's selector.

`temporal.lower` computes a node's values for one bound K; the future operators there read the
end of the trace (`F φ` at k is φ_k ∨ ... ∨ φ_K), so every bound lowers everything again. Here
each node whose value at k depends on K (X wX F G U W R M, `last`, `last(φ)`) gets a fresh
Boolean symbol per instant, defined by its recurrence, which does not depend on K:

    [F φ]_k ↔ φ_k ∨ [F φ]_{k+1}            for k < K   (asserted once instant k+1 exists)
    [F φ]_K ↔ φ_K                          under _end{K} ("the last instant is K")

and likewise [φ U ψ]_k ↔ ψ_k ∨ (φ_k ∧ [φ U ψ]_{k+1}), ending as ψ_K; R, M, W, G, X (false at K),
wX (true at K), `last` (true at K only), `last(φ)` (φ_K at every k). Every other node's value at
k is built from its children's values at k (and k-1 for the past operators), once. Under
_end{K} the symbols of instants 0..K equal what `temporal.lower` computes for bound K, so each
check answers as the fixed encoding of its bound does. Term-level forward shifts (`next(x)`,
`wnext(x)`, `last` of a term) depend on K in the terms themselves: a program with them is not
lowered here (`supports` says so) and the search lowers each bound whole, as before.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..checks.symbols import SymbolTable
from ..errors import ResourceError
from ..ir.nodes import Node, walk_postorder
from ..ir.types import BOOL
from ..smt.terms import Term, TermBuilder, lin_atom
from .lower import _RULES, Lowered, Lowering, symbol_name

#: the nodes whose value at k depends on the last instant K: one symbol per instant
_ENDED = frozenset({"X", "wX", "F", "G", "U", "W", "R", "M", "last0", "lastf"})
#: the nodes computed from the instant before
_PAST = frozenset({"Y", "Z", "O", "H", "S", "T"})
#: the nodes whose value at k is their children's at k, by `temporal.lower`'s rules; any other
#: operator (one added later, the interval operators) is not lowered here
POINTWISE = frozenset({"bool", "not", "and", "or", "implies", "iff", "num", "member", "neg",
                       "add", "sub", "mul", "div", "min", "max", "abs", "ite", "cmp"})


def supports(roots: list[Node]) -> bool:
    """Whether every node of these formulas lowers bound by bound here (operators it knows, no
    term-level forward shift, no `last` of a term)."""
    for root in roots:
        for n in walk_postorder(root):
            if n.op not in POINTWISE and n.op not in _ENDED and n.op not in _PAST \
                    and n.op not in ("var", "shift"):
                return False
            if n.op == "shift" and n.attr in ("next", "wnext"):
                return False
            if n.op == "lastf" and n.args[0].type != BOOL:
                return False
    return True


@dataclass
class Instant:
    """What adding one instant k gives: the assertions that hold for every bound >= k (`held`),
    those of "the last instant is k" (`at_end`), and the new symbols."""

    held: list[Term] = field(default_factory=list)
    at_end: list[Term] = field(default_factory=list)
    declarations: list[tuple[str, str]] = field(default_factory=list)


class _Pointwise(Lowering):
    """`temporal.lower`'s rules applied at one instant: a lowering of one instant whose children
    are read from the growing values at instant `k`."""

    def __init__(self, table: SymbolTable, builder: TermBuilder,
                 values: dict[int, list[Lowered]]) -> None:
        super().__init__(table, None, 0, builder)
        self.values = values
        self.k = 0

    def _kids(self, n: Node) -> list[list[Lowered]]:
        k = self.k
        return [[self.values[id(a)][k]] for a in n.args]


class IncrementalLowering:
    """The values of a program's formulas at instants 0, 1, 2, ... added one at a time."""

    def __init__(self, table: SymbolTable, builder: TermBuilder, roots: list[Node],
                 max_terms: int | None = None) -> None:
        self.table = table
        self.b = builder
        self.max_terms = max_terms
        #: the last instant added (-1: none yet)
        self.K = -1
        self.values: dict[int, list[Lowered]] = {}
        self._point = _Pointwise(table, builder, self.values)
        seen: set[int] = set()
        self.order: list[Node] = []
        for root in roots:
            for n in walk_postorder(root):
                if id(n) not in seen:
                    seen.add(id(n))
                    self.order.append(n)
        #: each ended node's number, for its symbols' names
        self._number = {id(n): i for i, n in enumerate(self.order) if n.op in _ENDED}

    def at(self, node: Node) -> list[Lowered]:
        """The values of `node` at the instants added so far."""
        return self.values[id(node)]

    def symbol(self, n: Node, k: int) -> str:
        """The symbol of an ended node at instant k: two `@`, so never a state variable's."""
        return f"_lo@{self._number[id(n)]}@{k}"

    def add_instant(self) -> Instant:
        """Add instant K+1: every node's value there, the recurrences of the ended nodes at K
        (now that K+1 exists), and their ends at K+1."""
        k = self.K + 1
        self.K = k
        b = self.b
        out = Instant()
        point = self._point
        point.k = k
        values = self.values
        for n in self.order:
            op = n.op
            if op in _ENDED:
                name = self.symbol(n, k)
                out.declarations.append((name, "Bool"))
                value: Lowered = b.bvar(name)
                mine = values.setdefault(id(n), [])
                mine.append(value)
                if k > 0:
                    out.held.append(b.iff(mine[k - 1], self._step(n, k - 1)))
                out.at_end.append(b.iff(value, self._end(n, k)))
                continue
            if op == "var":
                value = self._var(n, k)
            elif op in _PAST or (op == "shift" and n.attr in ("prev", "wprev")):
                value = self._past(n, k)
            else:
                rule = _RULES[op]
                value = rule(point, n)[0]
            values.setdefault(id(n), []).append(value)
        if self.max_terms is not None and len(b) > self.max_terms:
            raise ResourceError(
                f"the encoding grew past the limit of {self.max_terms:,} terms "
                f"({len(b):,} so far at bound {k}); raise it with --max-terms N "
                "or lower the bound")
        return out

    # ---- the rules that read other instants ----
    def _var(self, n: Node, k: int) -> Lowered:
        name, index = n.attr
        if n.type == BOOL:
            return self.b.bvar(symbol_name(name, index, k))
        return lin_atom(self.b.avar(symbol_name(name, index, k), n.type.sort))  # type: ignore[union-attr]

    def _past(self, n: Node, k: int) -> Lowered:
        """Y Z O H S T and the term shifts `prev`, `wprev`: from instant k-1."""
        b, op, values = self.b, n.op, self.values
        kids = [values[id(a)] for a in n.args]
        if op == "shift":
            from .lower import STRONG, WEAK

            marker = STRONG if n.attr == "prev" else WEAK
            return kids[0][k - 1] if k > 0 else marker
        if op in ("Y", "Z"):
            if k == 0:
                return b.true if op == "Z" else b.false
            return kids[0][k - 1]
        mine = values.get(id(n))
        if op in ("O", "H"):
            (a,) = kids
            if k == 0:
                return a[0]
            join = b.or2 if op == "O" else b.and2
            return join(a[k], mine[k - 1])  # type: ignore[index]
        phi, psi = kids
        if k == 0:
            return psi[0]
        if op == "S":
            return b.or2(psi[k], b.and2(phi[k], mine[k - 1]))  # type: ignore[index]
        return b.and2(psi[k], b.or2(phi[k], mine[k - 1]))  # type: ignore[index]

    def _step(self, n: Node, k: int) -> Term:
        """What an ended node is at k when k is not the last instant (k+1 exists)."""
        b, op = self.b, n.op
        mine = self.values[id(n)]
        kids = [self.values[id(a)] for a in n.args]
        nxt = mine[k + 1]
        if op in ("X", "wX"):
            return kids[0][k + 1]  # type: ignore[no-any-return]
        if op == "F":
            return b.or2(kids[0][k], nxt)
        if op == "G":
            return b.and2(kids[0][k], nxt)
        if op == "last0":
            return b.false
        if op == "lastf":
            return nxt  # type: ignore[no-any-return]
        phi, psi = kids
        if op in ("U", "W"):
            return b.or2(psi[k], b.and2(phi[k], nxt))
        return b.and2(psi[k], b.or2(phi[k], nxt))  # R, M

    def _end(self, n: Node, k: int) -> Term:
        """What an ended node is at k when k is the last instant."""
        b, op = self.b, n.op
        kids = [self.values[id(a)] for a in n.args]
        if op == "X":
            return b.false
        if op == "wX":
            return b.true
        if op in ("F", "G", "lastf"):
            return kids[0][k]  # type: ignore[no-any-return]
        if op == "last0":
            return b.true
        phi, psi = kids
        if op in ("U", "R"):
            return psi[k]  # type: ignore[no-any-return]
        if op == "W":
            return b.or2(psi[k], phi[k])
        return b.and2(phi[k], psi[k])  # M
