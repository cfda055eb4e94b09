"""The bound search's encoding grown one instant at a time (`temporal.incremental`): bound K adds
to the session only instant K's symbols and assertions and, under its selector `_end{K}`, the
end of the trace at K; everything sent for the bounds below stays and is shared.

What each instant k sends: its state variables (and the range of each enum one); the initial
constraints at k = 0; for k >= 1 the constraints of every step at k-1 (the step templates'
application, or the formula's value at k-1) and the recurrences of the future operators at
k-1; under `_end{k}` the future operators' ends at k and the step invariants of 0..k
(`Encoding._invariant_macros`, as the whole-bound scan sends them).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..backends.base import Session
from ..errors import ResourceError
from ..ir.constraints import Constraint
from ..smt.terms import Term, lin_add, lin_atom, lin_const
from ..temporal.incremental import IncrementalLowering, supports
from ..temporal.lower import symbol_name
from ..temporal.step_window import NotWindowed, StepWindow
from ..temporal.templates import templates_of

if TYPE_CHECKING:
    from .encoding import Encoding


class InstantScan:
    """One program's search encoding, bound after bound (see the module docstring)."""

    def __init__(self, encoding: Encoding) -> None:
        self.encoding = encoding
        b = encoding.builder
        self.templates = templates_of(b)
        self.initial: list[Constraint] = []
        self.local: list[Constraint] = []
        self.every: list[Constraint] = []
        for c in encoding.constraints:
            if c.instants == "initial":
                self.initial.append(c)
            elif self.templates.is_local(c.formula):
                self.local.append(c)
            else:
                self.every.append(c)
        roots = [c.formula for c in self.initial + self.every]
        self.lowering = IncrementalLowering(encoding.program.table, b, roots,
                                            encoding.max_terms)
        #: the step's text with its instants left open, if the formulas fit a two-state window
        self.window: StepWindow | None = None
        try:
            self.window = StepWindow(encoding.program.table, self.lowering.order,
                                     [c.formula for c in self.initial],
                                     [c.formula for c in self.every])
        except NotWindowed:
            pass
        #: the last instant sent (-1: none)
        self.last = -1
        self._size = 0

    @staticmethod
    def make(encoding: Encoding) -> InstantScan | None:
        """The scan of the encoding's program, or None if it lowers neither as a step window
        nor instant by instant (`temporal.incremental.supports`), or if its traces are lassos
        (infinite semantics: the loop closes at K, so a bound is no prefix of the next): then
        each bound is whole."""
        if encoding.program.infinite:
            return None
        scan = InstantScan(encoding)
        if scan.window is None and not supports(
                [c.formula for c in scan.initial + scan.every]):
            return None
        return scan

    def add_bound(self, session: Session, K: int, reach_upto: int) -> str:
        """Add bound K (the instants up to K not sent yet, and the end at K) to `session`, under
        the selector `_end{K}`; return the selector."""
        enc = self.encoding
        b = enc.builder
        held: list[Term] = []
        ends: list[Term] = []
        decls: list[tuple[str, str]] = []
        texts: list[str] = []
        window = self.window
        if window is not None and self.last < 0:
            texts.append(window.macros)
        while self.last < K:
            self.last += 1
            k = self.last
            decls.extend(self._state(k, held))
            if window is not None:
                decls.extend((s.format(k), "Bool") for s in window.symbols)
                texts.append(window.first.format("", 0) if k == 0
                             else window.step.format(k - 1, k))
                self._size += window.size
            else:
                instant = self.lowering.add_instant()
                decls.extend(instant.declarations)
                held.extend(instant.held)
                if k == 0:
                    held.extend(self.lowering.at(c.formula)[0] for c in self.initial)
                else:
                    held.extend(self.lowering.at(c.formula)[k - 1] for c in self.every)
                if k == K:
                    ends = instant.at_end
            if k > 0 and self.local:
                held.append(self.templates.apply_all(
                    self.lowering, [c.formula for c in self.local], k - 1))  # type: ignore[arg-type]
        self._check_size(K)
        selector = f"_end{K}"
        sel = b.bvar(selector)
        roots = [t for t in held if t is not b.true]
        guarded = b.implies(sel, b.and_(ends))
        roots.append(guarded)
        enc.printer.count(roots)
        asserts = "".join(texts)
        asserts += "".join(f"(assert {enc.printer.text(t)})\n" for t in roots if t is not b.true)
        if window is not None:
            ends_text = window.first_ends if K == 0 else window.ends
            asserts += ends_text.format(K - 1, K, selector)
        defs = "".join(b.preamble[enc._sent_preamble:] + enc.printer.defs[enc._sent_defs:])
        enc._sent_defs = len(enc.printer.defs)
        enc._sent_preamble = len(b.preamble)
        inv_defs, inv_names = enc._invariant_macros(enc.lowering(K), K, reach_upto)
        if inv_names:
            inv = inv_names[0] if len(inv_names) == 1 else f"(and {' '.join(inv_names)})"
            asserts += f"(assert (=> {selector} {inv}))\n"
        decls = [(n, s) for n, s in decls if n not in enc._declared]
        enc._declared.update(n for n, _ in decls)
        session.add(decls + [(selector, "Bool")], defs + inv_defs + asserts)  # type: ignore[arg-type]
        return selector

    def _check_size(self, K: int) -> None:
        """The encoding's limit on its terms (`temporal.lower`'s message): the step window's
        terms once per instant, and the builder's."""
        limit = self.encoding.max_terms
        total = self._size + len(self.encoding.builder)
        if limit is not None and total > limit:
            raise ResourceError(
                f"the encoding grew past the limit of {limit:,} terms ({total:,} so far at "
                f"bound {K}); raise it with --max-terms N or lower the bound")

    def _state(self, k: int, held: list[Term]) -> list[tuple[str, str]]:
        """The state variables at instant k; the range of each enum one goes into `held`."""
        b = self.encoding.builder
        table = self.encoding.program.table
        decls = []
        for info in table.vars.values():
            sort = info.type.sort
            enum = info.type.enum_name
            for index in info.instances():
                name = symbol_name(info.name, index, k)
                decls.append((name, sort))
                if enum is not None:
                    n = len(table.enums[enum].members)
                    v = lin_atom(b.avar(name, "Int"))
                    held.append(b.cmp(">=", v))
                    held.append(b.cmp("<=", lin_add(v, lin_const(n - 1), -1)))
        return decls
