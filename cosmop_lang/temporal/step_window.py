"""One step of the bound search's encoding, lowered once and printed as text with its instants
left open: `{0}` is instant k, `{1}` instant k+1; the step is one `define-fun` over the symbols of the two
instants, and each new instant is its application, `call.format(k, k+1)`.

Every formula node but a state variable or a constant gets one Boolean symbol per instant,
`_lo@N@k` (two `@`: never a state variable's name), defined at k+1 from its children (at k+1,
and at k for the past operators); a future operator's symbol at k is defined by its recurrence
(`temporal.incremental`) and its end at K, asserted under `_end{K}`. Terms stay expressions of
the state variables inside the definitions of the comparisons over them; a comparison over a
term that reads the next instant (`next(c) == c + 1`) is ended like a future operator: defined
at k from k and k+1, and at K with the shift out of the trace. So the text of an
instant is a fixed template, and growing the search by one bound costs one `str.format`, not
a lowering of the formula: what the solver gets is the same per instant, in symbols. A term that
reaches two instants away (`prev(prev(x))`, `next(next(x))`, `prev(next(x))` at k) does not fit
the window:
`StepWindow` raises `NotWindowed` and the search lowers instant by instant instead.
"""

from __future__ import annotations

from ..checks.symbols import SymbolTable
from ..ir.nodes import Node
from ..ir.types import BOOL
from ..smt.terms import SmtPrinter, Term, TermBuilder, lin_atom
from .incremental import _ENDED, POINTWISE, _Pointwise
from .lower import STRONG, WEAK, Lowered, symbol_name

_PAST_OPS = frozenset({"Y", "Z", "O", "H", "S", "T"})
#: placeholders of the two instants of the window
_A, _B = "{0}", "{1}"


class NotWindowed(Exception):
    """A node whose value at k+1 reads an instant before k."""


class StepWindow:
    """The texts of one program's formulas (see the module docstring): `first` (instant 0's
    definitions and the initial constraints), `step` (k >= 1: the definitions at k, the
    recurrences at k-1 and the step constraints at k-1), `ends` (under the selector)."""

    def __init__(self, table: SymbolTable, order: list[Node], initial: list[Node],
                 every: list[Node]) -> None:
        self.b = TermBuilder()
        self.order = order
        #: the formula nodes (Boolean), by id: asked of every node in every window
        self._formulas = {id(n) for n in order if n.type == BOOL}
        #: symbol name templates of the formula nodes that get one per instant
        self.symbols: list[str] = []
        self._names: dict[int, str] = {}
        uses: dict[int, int] = {}
        for n in order:
            for a in n.args:
                uses[id(a)] = uses.get(id(a), 0) + 1
        for r in (*initial, *every):
            uses[id(r)] = uses.get(id(r), 0) + 2  # a constraint's value is asserted: named
        #: the connectives and comparisons used once: written into their parent, no symbol
        #: (unless their value at k reads instant k-1, as `prev(c) > 0` does)
        self._inline: set[int] = set()
        #: the comparisons over a term that reads instant k+1 (`next(c) > c`): ended like the
        #: future operators (their step at k, their end at K with the shift out of the trace)
        self._forward: set[int] = set()
        reads_back: dict[int, bool] = {}
        self._ahead: dict[int, bool] = {}
        for n in order:
            back = (n.op == "shift" and n.attr in ("prev", "wprev")) or any(
                reads_back[id(a)] for a in n.args)
            ahead = (n.op == "shift" and n.attr in ("next", "wnext")) or any(
                self._ahead[id(a)] for a in n.args)
            if id(n) in self._formulas and n.op not in ("var", "bool"):
                if ahead and n.op not in _ENDED:
                    self._forward.add(id(n))
                elif (not back and n.op not in _ENDED and n.op not in _PAST_OPS
                        and uses.get(id(n), 0) == 1):
                    self._inline.add(id(n))
                if id(n) not in self._inline:
                    back = ahead = False  # a symbol: its parents read it, not what it reads
            reads_back[id(n)] = back
            self._ahead[id(n)] = ahead
        for i, n in enumerate(order):
            if id(n) in self._formulas and n.op not in ("var", "bool") and id(n) not in self._inline:
                self._names[id(n)] = f"_lo@{i}@"
                self.symbols.append(f"_lo@{i}@{{0}}")
        self.table = table
        b = self.b
        first = self._window(True)
        general = self._window(False)
        printer = SmtPrinter(inline_all=True)
        self.first = self._text(printer, first[0] + [first[1][id(r)][1] for r in initial])
        self.first_ends = self._ends_text(printer, first[2])
        if _A in self.first or _A in self.first_ends:
            raise NotWindowed("instant 0 reads the instant before")
        # the step and the ends as macros over their symbols, applied per instant: the solver
        # reads the body once, and each instant is a list of names
        step_define, step_call = self._macro("_win_step", general[0] + [
            general[1][id(r)][0] for r in every])
        ends_define, ends_call = self._macro("_win_end", [b.iff(s, v) for s, v in general[2]])
        #: the `define-fun`s the step and the ends use (sent once, before them)
        self.macros = step_define + ends_define
        self.step = f"(assert {step_call})\n" if step_call else ""
        self.ends = f"(assert (=> {{2}} {ends_call}))\n" if ends_call else ""
        #: the terms of one window: what an instant adds to the encoding's size
        self.size = len(self.b)

    def _sym(self, n: Node, at: str) -> Term:
        return self.b.bvar(self._names[id(n)] + at)

    def _window(self, first: bool) -> tuple[list[Term], dict[int, list[Lowered]],
                                            list[tuple[Term, Term]]]:
        """The definitions, the values at (k, k+1) per node, the ends (symbol, value) at k+1;
        with `first`, k+1 is instant 0 (no k)."""
        b = self.b
        values: dict[int, list[Lowered]] = {}
        point = _Pointwise(self.table, b, values)
        known = POINTWISE | _ENDED | _PAST_OPS | {"var", "shift"}
        defs: list[Term] = []
        ends: list[tuple[Term, Term]] = []
        for n in self.order:
            op = n.op
            if op not in known:
                raise NotWindowed(f"the operator `{op}` is not lowered in a step window")
            kids = [values[id(a)] for a in n.args]
            if op == "var":
                vals = [self._var(n, _A), self._var(n, _B)]
            elif op == "bool":
                vals = [b.const(n.attr)] * 2
            elif op in _ENDED:
                vals = [self._sym(n, _A), self._sym(n, _B)]
                if not first:
                    defs.append(b.iff(vals[0], self._boolean(_step(b, op, kids, vals[1]), op)))
                ends.append((vals[1], self._boolean(_end(b, op, kids), op)))
            elif id(n) in self._forward:
                vals = [self._sym(n, _A), self._sym(n, _B)]
                values[id(n)] = vals
                if not first:
                    point.k = 0  # at k, k+1 in the trace
                    defs.append(b.iff(vals[0], self._boolean(_RULES_AT(point, n), op)))
                point.k = 1  # at k+1 the last instant: a forward shift leaves the trace
                ends.append((vals[1], self._boolean(_RULES_AT(point, n), op)))
            elif id(n) in self._inline:
                vals = [None, None]
                for slot in (0, 1):
                    point.k = slot
                    vals[slot] = _RULES_AT(point, n)
                    if not isinstance(vals[slot], Term):
                        raise NotWindowed(f"the formula `{op}` has a value that is not a term")
            elif id(n) in self._formulas:
                vals = [self._sym(n, _A), self._sym(n, _B)]
                if op in _PAST_OPS:
                    value = _past(b, op, kids, vals[0], first)
                else:
                    point.k = 1
                    value = _RULES_AT(point, n)
                if not isinstance(value, Term):
                    raise NotWindowed(f"the formula `{op}` has a value that is not a term")
                defs.append(b.iff(vals[1], value))
            else:  # a term: an expression of the state variables
                vals = [None, None]
                if op == "shift" and n.attr in ("next", "wnext"):
                    if self._ahead[id(n.args[0])]:
                        raise NotWindowed("a term reads two instants ahead")
                    vals[0] = kids[0][1]
                    vals[1] = STRONG if n.attr == "next" else WEAK  # (k+1 as the last instant)
                elif op == "shift":
                    marker = STRONG if n.attr == "prev" else WEAK
                    vals[1] = marker if first else kids[0][0]
                    vals[0] = _Unknown  # instant k-1: only a node of instant k+1 may use it
                else:
                    for slot in (0, 1):
                        if any(kid[slot] is _Unknown for kid in kids):
                            vals[slot] = _Unknown
                            continue
                        point.k = slot
                        vals[slot] = _RULES_AT(point, n)
                if vals[1] is _Unknown:
                    raise NotWindowed("a term reads two instants back")
            values[id(n)] = vals
        return defs, values, ends

    @staticmethod
    def _boolean(value: Lowered, op: str) -> Term:
        if not isinstance(value, Term):
            raise NotWindowed(f"the formula `{op}` has a value that is not a term")
        return value

    def _var(self, n: Node, at: str) -> Lowered:
        name, index = n.attr
        if n.type == BOOL:
            return self.b.bvar(symbol_name(name, index, at))  # type: ignore[arg-type]
        return lin_atom(self.b.avar(symbol_name(name, index, at), n.type.sort))  # type: ignore[arg-type,union-attr]

    def _text(self, printer: SmtPrinter, terms: list[Term]) -> str:
        out = []
        for t in terms:
            if t is self.b.true:
                continue
            if isinstance(t, Term) and t.sort == "Bool":
                out.append(f"(assert {printer.text(t)})\n")
            else:  # pragma: no cover - a formula's value is Boolean
                raise NotWindowed("a constraint that is not Boolean")
        return "".join(out)

    def _macro(self, name: str, terms: list[Term]) -> tuple[str, str]:
        """(`define-fun` of the conjunction of `terms` over its symbols, its application to
        them with the instants left open), or ("", constant) when it has no symbol."""
        from .templates import _symbols

        for t in terms:
            if not isinstance(t, Term) or t.sort != "Bool":
                raise NotWindowed("a constraint that is not Boolean")
        body = self.b.and_(terms)
        if body is self.b.true:
            return "", ""
        symbols = _symbols(body)
        if not symbols:
            return "", body.op  # true or false
        names = sorted(symbols)
        rename = {sym: f"p{i}" for i, sym in enumerate(names)}
        text = SmtPrinter(rename=rename, inline_all=True).text(body)
        params = " ".join(f"(p{i} {symbols[sym]})" for i, sym in enumerate(names))
        return (f"(define-fun {name} ({params}) Bool {text})\n",
                f"({name} {' '.join(names)})")

    def _ends_text(self, printer: SmtPrinter, ends: list[tuple[Term, Term]]) -> str:
        """`(and ...)` of the ends, with the selector's name left to fill (`{2}`)."""
        parts = [printer.text(self.b.iff(s, v)) for s, v in ends]
        parts = [p for p in parts if p != "true"]
        if not parts:
            return ""
        body = parts[0] if len(parts) == 1 else f"(and {' '.join(parts)})"
        return f"(assert (=> {{2}} {body}))\n"


class _UnknownValue:
    """The value of a term at instant k-1 in the window: out of reach."""


_Unknown = _UnknownValue()


def _RULES_AT(point: _Pointwise, n: Node) -> Lowered:
    from .lower import _RULES

    if any(v is _Unknown for a in n.args for v in point.values[id(a)][point.k:point.k + 1]):
        raise NotWindowed("a term reads two instants back")
    return _RULES[n.op](point, n)[0]


def _past(b: TermBuilder, op: str, kids: list[list[Lowered]], own_a: Term, first: bool) -> Term:
    """Y Z O H S T at k+1 from k (or at instant 0)."""
    if op in ("Y", "Z"):
        if first:
            return b.true if op == "Z" else b.false
        return kids[0][0]  # type: ignore[no-any-return]
    if op in ("O", "H"):
        if first:
            return kids[0][1]  # type: ignore[no-any-return]
        join = b.or2 if op == "O" else b.and2
        return join(kids[0][1], own_a)
    phi, psi = kids
    if first:
        return psi[1]  # type: ignore[no-any-return]
    if op == "S":
        return b.or2(psi[1], b.and2(phi[1], own_a))
    return b.and2(psi[1], b.or2(phi[1], own_a))


def _step(b: TermBuilder, op: str, kids: list[list[Lowered]], own_b: Term) -> Term:
    """A future operator at k, k+1 existing (`temporal.incremental`'s recurrences)."""
    if op in ("X", "wX"):
        return kids[0][1]  # type: ignore[no-any-return]
    if op == "F":
        return b.or2(kids[0][0], own_b)
    if op == "G":
        return b.and2(kids[0][0], own_b)
    if op == "last0":
        return b.false
    if op == "lastf":
        return own_b
    phi, psi = kids
    if op in ("U", "W"):
        return b.or2(psi[0], b.and2(phi[0], own_b))
    return b.and2(psi[0], b.or2(phi[0], own_b))  # R, M


def _end(b: TermBuilder, op: str, kids: list[list[Lowered]]) -> Term:
    """A future operator at k+1 when k+1 is the last instant."""
    if op == "X":
        return b.false
    if op == "wX":
        return b.true
    if op in ("F", "G", "lastf"):
        return kids[0][1]  # type: ignore[no-any-return]
    if op == "last0":
        return b.true
    phi, psi = kids
    if op in ("U", "R"):
        return psi[1]  # type: ignore[no-any-return]
    if op == "W":
        return b.or2(psi[1], phi[1])
    return b.and2(phi[1], psi[1])  # M
