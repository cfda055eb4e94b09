"""`--bound auto`: the smallest K with a trace, found by an upward, incremental scan.

Satisfiability is not monotone in K, so every K from `min_bound` up is tried in turn and each one
below the answer is proved unsat. One solver session serves the whole scan: the encoding of
bound K is added under a selector literal `_end{K}` ("the last instant is K") and checked
under that assumption. State variables and every term that does not depend on K (most of a
primitive's step constraints) are shared between bounds, so what the solver learned about them
carries over.
"""

from __future__ import annotations

import time
from typing import Any

from .backends.base import Session
from .compiler import Program, SolveOutcome, certify, logic_for, lower_constraints
from .deep import deep
from .errors import UsageError
from .model.trace import Trace
from .smt.terms import SmtPrinter, TermBuilder
from .temporal.lower import Lowering


class IncrementalEncoder:
    """Adds the encoding of successive bounds to one session, sharing terms between them."""

    def __init__(self, program: Program, session: Session, max_terms: int | None = None,
                 max_bound: int = 100) -> None:
        self.program = program
        self.max_bound = max_bound
        #: the step invariants' boxes (temporal.reach), computed once for all bounds
        self._reach: Any = False
        self._invariants_sent = 0
        self._preamble_sent = False
        self.max_terms = max_terms
        self.session = session
        self.builder = TermBuilder()
        self.printer = SmtPrinter()
        self._declared: set[str] = set()
        self._sent_defs = 0
        self._sent_preamble = 0

    def declarations_upto(self, K: int) -> list[tuple[str, str]]:
        """The symbols of bound K not declared to the session yet."""
        lowering = Lowering(self.program.table, self.program.types, K, self.builder)
        new = [(n, sort) for n, sort in lowering.declarations() if n not in self._declared]
        self._declared.update(n for n, _ in new)
        return new

    def _invariants(self, lowering: Lowering, K: int) -> tuple[str, list[str]]:
        """`define-fun _invN` for the instants not defined yet, and the names for 0..K."""
        from .temporal.reach import invariant_preamble, invariant_texts, reachable

        if self._reach is False:
            self._reach = reachable(self.program, lowering, max(K, self.max_bound))
        if self._reach is None:
            return "", []
        texts = invariant_texts(self._reach, K)
        preamble = ""
        if not self._preamble_sent:
            preamble = invariant_preamble(self._reach, K)
            self._preamble_sent = preamble != ""
        defs = preamble + "".join(f"(define-fun _inv{k} () Bool {texts[k]})\n"
                       for k in range(self._invariants_sent, len(texts)))
        self._invariants_sent = max(self._invariants_sent, len(texts))
        return defs, [f"_inv{k}" for k in range(len(texts))]

    def add_bound(self, K: int) -> tuple[str, Lowering]:
        """Add the encoding of bound K guarded by its selector; return the selector."""
        lowering = Lowering(self.program.table, self.program.types, K, self.builder,
                            self.max_terms)
        selector = f"_end{K}"
        b = self.builder
        sel = b.bvar(selector)
        roots = [term for _, term in lower_constraints(self.program, lowering,
                                                       combine_steps=True)]
        guarded = [b.implies(sel, b.and_(roots))]
        domain = lowering.domain_constraints()
        self.printer.count(guarded + domain)
        asserts = "".join(f"(assert {self.printer.text(t)})\n" for t in guarded + domain
                          if t is not b.true)
        defs = "".join(b.preamble[self._sent_preamble:] + self.printer.defs[self._sent_defs:])
        self._sent_defs = len(self.printer.defs)
        self._sent_preamble = len(b.preamble)
        inv_defs, inv_names = self._invariants(lowering, K)
        if inv_names:
            held = inv_names[0] if len(inv_names) == 1 else f"(and {' '.join(inv_names)})"
            asserts += f"(assert (=> {selector} {held}))\n"
        decls = self.declarations_upto(K) + [(selector, "Bool")]
        self.session.add(decls, defs + inv_defs + asserts)
        return selector, lowering


@deep
def smallest_bound(program: Program, min_bound: int = 0, max_bound: int = 100, *,
                   backend: str | None = None, timeout: float | None = None,
                   max_terms: int | None = None) -> SolveOutcome:
    """Scan K = min_bound..max_bound; the first sat K comes back with its certified trace."""
    from .backends.registry import default_backend, get_backend

    backend = backend or default_backend()
    from .compiler import MAX_TERMS, check_bound, normalize_timeout

    timeout = normalize_timeout(timeout)

    min_bound, max_bound = check_bound(min_bound), check_bound(max_bound)
    if min_bound > max_bound:
        raise UsageError(f"--min-bound {min_bound} is above --max-bound {max_bound}")
    solver = get_backend(backend)
    tried: list[dict[str, Any]] = []
    start = time.perf_counter()
    compile_s = solve_s = 0.0
    deadline = None if timeout is None else start + timeout
    with solver.open(logic_for(program.table, program)) as session:
        encoder = IncrementalEncoder(program, session, max_terms or MAX_TERMS, max_bound)
        for K in range(min_bound, max_bound + 1):
            t0 = time.perf_counter()
            selector, _ = encoder.add_bound(K)
            t1 = time.perf_counter()
            left = None if deadline is None else max(0.001, deadline - t1)
            result = session.check([selector], left)
            t2 = time.perf_counter()
            compile_s += t1 - t0
            solve_s += t2 - t1
            tried.append({"bound": K, "status": result.status, "seconds": round(t2 - t0, 6)})
            winner = getattr(result, "winner", "") or ""
            if winner:
                tried[-1]["winner"] = winner  # another solver answered (a portfolio, a rescue)
            if result.status == "unknown":
                return _outcome("unknown", K, backend, None, tried, compile_s, solve_s,
                                result.reason, winner)
            if result.status == "sat":
                lowering = Lowering(program.table, program.types, K, encoder.builder)
                symbols = lowering.declarations()
                values = session.values(symbols) if symbols else {}
                trace = Trace.from_model(program.table, K, values)
                certify(program, trace)
                return _outcome("sat", K, backend, trace, tried, compile_s, solve_s,
                                winner=winner)
    last = tried[-1].get("winner", "") if tried else ""
    return _outcome("unsat", max_bound, backend, None, tried, compile_s, solve_s, winner=last)


def _outcome(status: str, K: int, backend: str, trace: Trace | None, tried: list[dict[str, Any]],
             compile_s: float, solve_s: float, reason: str = "", winner: str = ""
             ) -> SolveOutcome:
    outcome = SolveOutcome(status, K, backend, trace, reason,
                           {"compile_s": compile_s, "solve_s": solve_s})
    outcome.extra["search"] = tried
    if winner:
        outcome.extra["winner"] = winner
    return outcome
