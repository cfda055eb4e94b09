"""Per-step templates: a step constraint lowered once, then applied to each step's symbols.

A primitive's or frame's formula that looks no further than the next state (no past operators,
no temporal operators but one level of `X`/`wX`, shifts `next`/`wnext` at depth one) has the same
shape at every step k < K, where its shifts never leave the trace. It is lowered once on a
two-state window into a `define-fun` with the current and next state as parameters, and each
step asserts one application of it: O(|φ| + K) Python work instead of O(|φ| · K). Solvers
expand the macro, so the problem they see is the same.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..ir.nodes import BINARY_TEMPORAL, INTERVAL_TEMPORAL, UNARY_TEMPORAL, Node, walk_postorder
from ..smt.terms import SmtPrinter, Term, TermBuilder

if TYPE_CHECKING:
    from .lower import Lowering

_FORWARD = {"next": 1, "wnext": 1, "X": 1, "wX": 1}
_BACKWARD = {"prev", "wprev", "Y", "Z"}


def is_step_local(formula: Node) -> bool:
    """Whether the formula's value at a step k < K depends on states k and k+1 only, and
    exactly as on a two-state window (no shift leaves the window where it stays in the trace)."""
    depth: dict[int, int] = {}
    for n in walk_postorder(formula):
        op = n.op
        if op in _BACKWARD or op in ("last0", "lastf"):
            return False
        if op in UNARY_TEMPORAL and op not in _FORWARD or op in BINARY_TEMPORAL \
                or op in INTERVAL_TEMPORAL:
            return False
        inner = max((depth[id(a)] for a in n.args), default=0)
        d = inner + (1 if op in _FORWARD or (op == "shift" and n.attr in _FORWARD) else 0)
        if op == "shift" and n.attr not in _FORWARD:
            return False
        if d > 1:
            return False
        depth[id(n)] = d
    return True


def templates_of(builder: TermBuilder) -> Templates:
    """The templates kept with a builder (one set per problem, shared across bounds)."""
    found = getattr(builder, "_templates", None)
    if found is None:
        found = Templates(builder)
        builder._templates = found  # type: ignore[attr-defined]
    return found


#: a template: its macro name, its parameters (variable, index, offset from the step) in order,
#: or the constant its body is (then no macro)
_Made = tuple[str, tuple[tuple[str, tuple[str, ...], int], ...], "Term | None"]


class Templates:
    """The templates of one problem, defined once in the builder's preamble."""

    def __init__(self, builder: TermBuilder) -> None:
        self.builder = builder
        #: every template's body is lowered on this one two-state window (K = 1)
        self.window_builder = TermBuilder()
        self._window: Lowering | None = None
        self._local: dict[int, bool] = {}
        self._applied: dict[tuple[int, int], Term] = {}
        #: per tuple of formulas (by id): the template that holds their conjunction
        self._made: dict[tuple[int, ...], _Made] = {}
        #: per (parameter list, step): the symbols a template is applied to
        self._args: dict[tuple, tuple[str, ...]] = {}

    def is_local(self, formula: Node) -> bool:
        """`is_step_local`, remembered per formula (the bound scan asks once per bound)."""
        found = self._local.get(id(formula))
        if found is None:
            found = self._local[id(formula)] = is_step_local(formula)
        return found

    def apply(self, lowering: Lowering, formula: Node, k: int) -> Term:
        """The formula at step k, as an application of its template."""
        key = (id(formula), k)
        term = self._applied.get(key)
        if term is None:
            term = self._applied[key] = self._apply(lowering, formula, k)
        return term

    def apply_all(self, lowering: Lowering, formulas: list[Node], k: int) -> Term:
        """The conjunction of the formulas at step k, as one application of one template that
        holds them all (a transition relation: one call per step instead of one per formula)."""
        return self._call(self._template(lowering, formulas), k)

    def apply_all_to(self, lowering: Lowering, formulas: list[Node], k: int, successor: int
                     ) -> Term:
        """The conjunction at step k with state `successor` as the next state (the step of a
        lasso from state K back to its loop state)."""
        name, params, constant = self._template(lowering, formulas)
        if constant is not None:
            return constant
        from .lower import symbol_name

        args = tuple(symbol_name(var, index, k if offset == 0 else successor)
                     for var, index, offset in params)
        return self.builder.call(name, args)

    def _apply(self, lowering: Lowering, formula: Node, k: int) -> Term:
        return self._call(self._template(lowering, [formula]), k)

    def _template(self, lowering: Lowering, formulas: list[Node]) -> _Made:
        key = tuple(id(f) for f in formulas)
        made = self._made.get(key)
        if made is None:
            window = self.window(lowering)
            body = self.window_builder.and_([window.at(f)[0] for f in formulas])
            made = self._made[key] = self._define(lowering, body)
        return made

    def _call(self, made: _Made, k: int) -> Term:
        name, params, constant = made
        if constant is not None:
            return constant
        # primitives of one kind share their parameter lists: build each list's names once
        key = (params, k)
        args = self._args.get(key)
        if args is None:
            from .lower import symbol_name

            args = tuple(symbol_name(var, index, k + offset) for var, index, offset in params)
            self._args[key] = args
        return self.builder.call(name, args)

    def window(self, lowering: Lowering) -> Lowering:
        """The two-state window the bodies are lowered on (shared with temporal.reach)."""
        if self._window is None:
            from .lower import Lowering

            self._window = Lowering(lowering.table, None, 1, self.window_builder)
        return self._window

    def _define(self, lowering: Lowering, body: Term) -> _Made:
        """A `define-fun` for `body` (a term on the window), or the constant it is."""
        if body.op in ("true", "false"):
            return "", (), self.builder.const(body.op == "true")
        symbols = _symbols(body)
        params: list[tuple[str, tuple[str, ...], int]] = []
        rename: dict[str, str] = {}
        decls = []
        for i, (sym, sort) in enumerate(sorted(symbols.items())):
            base, _, instant = sym.rpartition("@")
            var, index = _split_base(lowering, base)
            pname = f"p{i}"
            rename[sym] = pname
            params.append((var, index, int(instant)))
            decls.append(f"({pname} {sort})")
        name = f"_step{len(self._made)}"  # (the templates made before this one)
        printer = SmtPrinter(rename=rename, inline_all=True)
        text = printer.text(body)
        self.builder.preamble.append(f"(define-fun {name} ({' '.join(decls)}) Bool {text})\n")
        return name, tuple(params), None


def _symbols(root: Term) -> dict[str, str]:
    out: dict[str, str] = {}
    seen: set[int] = set()
    stack = [root]
    while stack:
        t = stack.pop()
        if t.id in seen:
            continue
        seen.add(t.id)
        if t.op in ("bvar", "avar"):
            out[t.args[0]] = t.sort
            continue
        if t.op in ("not", "and", "or", "iff"):
            stack.extend(t.args)
        elif t.op == "cmp":
            stack.extend(a for a, _ in t.args[2])
        elif t.op == "aite":
            cond, a, b = t.args
            stack.append(cond)
            stack.extend(x for x, _ in a[1])
            stack.extend(x for x, _ in b[1])
    return out


def _split_base(lowering: Lowering, base: str) -> tuple[str, tuple[str, ...]]:
    """`carried.b1` -> ('carried', ('b1',)), using the declared variables."""
    if base in lowering.table.vars:
        return base, ()
    name, *index = base.split(".")
    return name, tuple(index)
