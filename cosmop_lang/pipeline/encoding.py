"""The encoding: a program lowered into SMT-LIB, bound by bound, and the way back from a model.

`Encoding` is the one owner of the map (variable, index, instant) -> solver symbol: it declares
the symbols, prints the problem of a fixed bound (`problem`) or adds the bounds of a search to a
session one at a time under `_end{K}` selectors (`add_bound`), and reads a model back into a
`Trace` (`decode`). Nothing else names solver symbols.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from ..backends.base import Session, SmtProblem
from ..errors import InternalError
from ..ir.constraints import Constraint, Program
from ..ir.nodes import walk_postorder
from ..ir.types import INT, REAL
from ..model.trace import Trace
from ..smt.terms import SmtPrinter, Term, TermBuilder
from ..temporal.lasso import LassoLowering, loop_index
from ..temporal.lower import Lowering, symbol_name

#: default limit on the number of distinct SMT terms an encoding may build
MAX_TERMS = 20_000_000


def logic_for(program: Program) -> str:
    """The SMT logic: by the variables' types, and the sorts of the spec's terms (a real-valued
    term of an int-only spec, an int-valued one such as `ite(q, 3, 1)` of a spec without int
    variables: yices-smt2 knows no `Int` under QF_LRA)."""
    kinds = {v.type.kind for v in program.table.vars.values()}
    has_int = "int" in kinds or "enum" in kinds
    has_real = "real" in kinds
    if not (has_int and has_real):
        term_int, term_real = _term_sorts(program)
        has_int, has_real = has_int or term_int, has_real or term_real
    if has_int and has_real:
        return "QF_LIRA"
    if has_real:
        return "QF_LRA"
    if has_int:
        return "QF_LIA"
    return "QF_UF"


def _term_sorts(program: Program) -> tuple[bool, bool]:
    """Whether a non-constant term is int-valued, and whether one is real-valued
    (`ite(p, c, 0.5)`, `c / 2`)."""
    has_int = has_real = False
    for c in program.constraints:
        for n in walk_postorder(c.formula):
            if n.op != "num":
                has_int = has_int or n.type == INT
                has_real = has_real or n.type == REAL
    return has_int, has_real


def make_lowering(program: Program, K: int, builder: TermBuilder | None = None,
                  max_terms: int | None = None) -> Lowering:
    """The lowering of bound K: over traces 0..K, or over lassos under infinite semantics."""
    kind = LassoLowering if program.infinite else Lowering
    return kind(program.table, program.types, K, builder, max_terms)


def step_count(lowering: Lowering) -> int:
    """How many steps the constraints on steps cover: K on a trace, K+1 on a lasso (the last
    one from state K back to state l)."""
    return lowering.K + 1 if isinstance(lowering, LassoLowering) else lowering.K


def lower_constraints(constraints: Iterable[Constraint], lowering: Lowering, *,
                      combine_steps: bool = False) -> list[tuple[Constraint, Term]]:
    """Each constraint as one Boolean term: at instant 0, or conjoined over steps 0..K-1.

    With `combine_steps`, the step-local constraints (temporal.templates) become one template,
    a transition relation applied once per step, and one entry "the step constraints"."""
    from ..temporal.templates import templates_of

    b = lowering.b
    templates = templates_of(b)
    out = []
    local: list[Constraint] = []
    lasso = isinstance(lowering, LassoLowering)
    steps_n = step_count(lowering)
    for c in constraints:
        if c.instants == "initial":
            out.append((c, lowering.at(c.formula)[0]))
        elif templates.is_local(c.formula):
            if combine_steps:
                local.append(c)
                continue
            steps = [templates.apply(lowering, c.formula, k) for k in range(lowering.K)]
            if lasso:
                steps.append(_closing_step(lowering, templates, [c.formula]))
            out.append((c, b.and_(steps)))
        else:
            out.append((c, b.and_(lowering.at(c.formula)[:steps_n])))
    if local:
        formulas = [c.formula for c in local]
        steps = [templates.apply_all(lowering, formulas, k) for k in range(lowering.K)]
        if lasso:
            steps.append(_closing_step(lowering, templates, formulas))
        out.append((Constraint("the step constraints", None, b.true, "steps"), b.and_(steps)))
    return out


def _closing_step(lowering: Lowering, templates: Any, formulas: list[Any]) -> Term:
    """The step from state K back to state l of a lasso: for each j, "if the loop goes back
    to j, the step template holds from state K to state j"."""
    assert isinstance(lowering, LassoLowering)
    b, K = lowering.b, lowering.K
    return b.and_([b.implies(lowering.loop[j], templates.apply_all_to(lowering, formulas, K, j))
                   for j in range(K + 1)])


@dataclass
class CompiledProblem:
    """The problem of one fixed bound, with what made it (for tests and `--explain`)."""

    program: Program
    bound: int
    problem: SmtProblem
    lowering: Lowering
    #: the assertion roots per constraint (named mode: one per selector)
    roots: list[tuple[Constraint, Term]] = field(default_factory=list)
    seconds: float = 0.0


class Encoding:
    """One program's SMT encoding: symbols, problem text per bound, and model decoding."""

    def __init__(self, program: Program, *, max_terms: int = MAX_TERMS,
                 constraints: list[Constraint] | None = None) -> None:
        self.program = program
        #: the constraints encoded (the program's, or finer pieces for `--explain`)
        self.constraints = program.constraints if constraints is None else constraints
        self.max_terms = max_terms
        self.logic = logic_for(program)
        self.builder = TermBuilder()
        self.printer = SmtPrinter()
        # what an incremental session has been sent so far
        self._declared: set[str] = set()
        self._sent_defs = 0
        self._sent_preamble = 0
        self._reach: Any = False
        self._reach_upto = 0
        self._invariants_sent = 0
        self._invariant_preamble_sent = False
        #: the instant-by-instant scan (pipeline.incremental), False where it does not apply
        self._scan: Any = None

    # ---- symbols ----
    def lowering(self, K: int) -> Lowering:
        """A lowering of bound K that shares this encoding's terms."""
        return make_lowering(self.program, K, self.builder, self.max_terms)

    def declarations(self, K: int) -> list[tuple[str, str]]:
        """Every state variable at every instant 0..K, in a stable order."""
        return make_lowering(self.program, K, self.builder).declarations()

    def decode(self, K: int, model: dict[str, Any]) -> Trace:
        """The trace of a model of bound K (values keyed by solver symbol), with its loop index
        under infinite semantics."""
        trace = Trace.from_model(self.program.table, K,
                                 lambda var, index, k: model[symbol_name(var, index, k)])
        if self.program.infinite:
            trace.loop = loop_index(K, lambda name: _true(model.get(name)))
        return trace

    # ---- one fixed bound ----
    def problem(self, K: int, *, named: bool = False, invariants: bool = True
                ) -> CompiledProblem:
        """The whole problem of bound K. With `named`, each constraint is guarded by a selector
        symbol (for unsat cores) and the step invariants are left out, so that a core names the
        pieces it needs."""
        start = time.perf_counter()
        builder, printer = TermBuilder(), SmtPrinter()  # a problem of its own, text and all
        lowering = make_lowering(self.program, K, builder, self.max_terms)
        roots = lower_constraints(self.constraints, lowering, combine_steps=not named)
        selectors: list[str] = []
        asserted: list[Term] = []
        for i, (_, term) in enumerate(roots):
            if named:
                sel = builder.bvar(f"_sel{i}")
                selectors.append(f"_sel{i}")
                asserted.append(builder.implies(sel, term))
            else:
                asserted.append(term)
        asserted.extend(lowering.domain_constraints())
        printer.count(asserted)
        body_parts = [f"(assert {printer.text(t)})\n" for t in asserted if t is not builder.true]
        decls = lowering.declarations() + [(s, "Bool") for s in selectors]
        if invariants and not named:
            body_parts.append(self.invariants(lowering, K))
        body = "".join(builder.preamble) + "".join(printer.defs) + "".join(body_parts)
        problem = SmtProblem(self.logic, decls, body, selectors)
        return CompiledProblem(self.program, K, problem, lowering, roots,
                               time.perf_counter() - start)

    def invariants(self, lowering: Lowering, K: int) -> str:
        """The step invariants (temporal.reach) of bound K: "state k lies in one of the boxes
        reachable at k", for k = 0..K, as `assert`s after the `define-fun`s they share."""
        from ..temporal.reach import invariant_preamble, invariant_texts, reachable

        reach = reachable(self.constraints, lowering, K)
        if reach is None:
            return ""
        texts = invariant_texts(reach, K)
        return invariant_preamble(reach, K) + "".join(f"(assert {t})\n" for t in texts)

    # ---- bound by bound, in one session ----
    def add_bound(self, session: Session, K: int, *, reach_upto: int = 100) -> str:
        """Add the encoding of bound K to `session`, guarded by the selector `_end{K}` ("the
        last instant is K"), sharing every term sent for earlier bounds; return the selector.

        The step invariants' boxes are computed once, up to `reach_upto`. Bounds added in
        increasing order extend one encoding instant by instant (`pipeline.incremental`) where
        the program allows it; otherwise each bound is lowered whole, sharing its terms."""
        if self._scan is None:
            from .incremental import InstantScan

            self._scan = InstantScan.make(self) or False
        if self._scan:
            if K <= self._scan.last:
                # what the scan asserted for the instants past K would hold at bound K too
                raise InternalError(f"internal: bound {K} added after bound "
                                    f"{self._scan.last} to one session")
            return self._scan.add_bound(session, K, reach_upto)  # type: ignore[no-any-return]
        lowering = self.lowering(K)
        selector = f"_end{K}"
        b = self.builder
        sel = b.bvar(selector)
        roots = [t for _, t in lower_constraints(self.constraints, lowering, combine_steps=True)]
        guarded = [b.implies(sel, b.and_(roots))]
        domain = lowering.domain_constraints()
        self.printer.count(guarded + domain)
        asserts = "".join(f"(assert {self.printer.text(t)})\n" for t in guarded + domain
                          if t is not b.true)
        defs = "".join(b.preamble[self._sent_preamble:] + self.printer.defs[self._sent_defs:])
        self._sent_defs = len(self.printer.defs)
        self._sent_preamble = len(b.preamble)
        inv_defs, inv_names = self._invariant_macros(lowering, K, reach_upto)
        if inv_names:
            held = inv_names[0] if len(inv_names) == 1 else f"(and {' '.join(inv_names)})"
            asserts += f"(assert (=> {selector} {held}))\n"
        decls = [(n, s) for n, s in lowering.declarations() if n not in self._declared]
        self._declared.update(n for n, _ in decls)
        session.add(decls + [(selector, "Bool")], defs + inv_defs + asserts)
        return selector

    def _invariant_macros(self, lowering: Lowering, K: int, reach_upto: int
                          ) -> tuple[str, list[str]]:
        """`define-fun _invN` for the instants not defined yet, and the names for 0..K."""
        from ..temporal.reach import invariant_preamble, invariant_texts, reachable

        if self._reach is False:
            self._reach = reachable(self.constraints, lowering, max(K, reach_upto))
        if self._reach is None:
            return "", []
        texts = invariant_texts(self._reach, K)
        preamble = ""
        if not self._invariant_preamble_sent:
            preamble = invariant_preamble(self._reach, K)
            self._invariant_preamble_sent = preamble != ""
        defs = preamble + "".join(f"(define-fun _inv{k} () Bool {texts[k]})\n"
                                  for k in range(self._invariants_sent, len(texts)))
        self._invariants_sent = max(self._invariants_sent, len(texts))
        return defs, [f"_inv{k}" for k in range(len(texts))]


def _true(value: Any) -> bool:
    """A solver's Boolean value (a bool, or the text `true`)."""
    return value is True or (isinstance(value, str) and value.strip() == "true")
