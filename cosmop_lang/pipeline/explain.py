"""Why there is no trace: a small unsat core over named pieces of the source (`explain`).

The constraints (each spec line, init line, primitive instance, frame condition) are split at
their top-level conjunctions, and a conjunction made by a `forall` splits into one piece per
element ("primitive GoTo, o = o2"), so the core can name the scene elements involved. Each
piece is guarded by a selector literal; the solver's unsat core over the selectors is then
shrunk by deletion until every piece in it is needed. When the same pieces hold together at a
larger bound (tried a few bounds up), the bound is the cause, and the explanation says where.
"""

from __future__ import annotations

import time

from ..backends.registry import get_backend
from ..ir.constraints import Constraint, Program
from ..ir.nodes import Node
from ..ir.types import BOOL
from .encoding import Encoding
from .request import Explanation, piece_of

#: how many larger bounds are tried to see whether the core is only a matter of the bound
BOUND_TRIES = 20


def split_pieces(program: Program) -> list[Constraint]:
    """Finer constraints: conjuncts of each constraint, per element where a forall made them."""
    pieces: list[Constraint] = []
    for c in program.constraints:
        guard, body = None, c.formula
        if body.op == "implies" and body.args[0].op == "cmp" and c.instants == "steps":
            guard, body = body.args
        for label, part in _conjuncts(body, program.quantified):
            name = c.name if not label else f"{c.name}, {label}"
            formula = part
            if guard is not None:
                formula = Node("implies", (guard, part), None, c.span, BOOL)
            pieces.append(Constraint(name, part.span or c.span, formula, c.instants))
    return pieces


def _conjuncts(node: Node, quantified: dict[int, list[tuple[str, Node]]]) -> list[tuple[str, Node]]:
    out: list[tuple[str, Node]] = []
    stack: list[tuple[str, Node]] = [("", node)]
    while stack:
        label, n = stack.pop()
        if n.op == "and":
            labels = quantified.get(id(n))
            if labels is not None and len(labels) == len(n.args):
                for sub_label, part in reversed(labels):
                    stack.append((f"{label}, {sub_label}" if label else sub_label, part))
            else:
                stack.extend((label, a) for a in reversed(n.args))
        else:
            out.append((label, n))
    return out


def unsat_core(program: Program, bound: int, backend: str, timeout: float | None = None,
               max_terms: int | None = None) -> list[Constraint] | None:
    """A minimal set of pieces that is unsat within bound K (None when the whole is not unsat)."""
    pieces = split_pieces(program)
    encoding = Encoding(program, constraints=pieces,
                        **({} if max_terms is None else {"max_terms": max_terms}))
    compiled = encoding.problem(bound, named=True)
    selectors = compiled.problem.selectors
    by_selector = dict(zip(selectors, pieces))
    with get_backend(backend).open(compiled.problem.logic) as session:
        session.add(compiled.problem.declarations, compiled.problem.body)
        if session.check(selectors, timeout).status != "unsat":
            return None
        core = [s for s in selectors if s in set(session.unsat_assumptions())]
        # deletion: drop each piece whose absence keeps the rest unsat
        i = 0
        while i < len(core):
            trial = core[:i] + core[i + 1:]
            if session.check(trial, timeout).status == "unsat":
                core = [s for s in trial if s in set(session.unsat_assumptions())] or trial
            else:
                i += 1
    return [by_selector[s] for s in core]


def sat_bound(program: Program, core: list[Constraint], bound: int, backend: str,
              timeout: float | None) -> int | None:
    """The smallest bound in bound+1..bound+BOUND_TRIES at which the core's pieces hold
    together (None: none there, or no answer within the time left)."""
    deadline = None if timeout is None else time.perf_counter() + timeout
    encoding = Encoding(program, constraints=core)
    with get_backend(backend).open(encoding.logic) as session:
        for K in range(bound + 1, bound + BOUND_TRIES + 1):
            selector = encoding.add_bound(session, K, reach_upto=bound + BOUND_TRIES)
            left = None if deadline is None else deadline - time.perf_counter()
            if left is not None and left <= 0:
                return None
            status = session.check([selector], left).status
            if status == "sat":
                return K
            if status == "unknown":
                return None
    return None


def explain(program: Program, bound: int, backend: str, timeout: float | None = None,
            max_terms: int | None = None) -> Explanation:
    """The explanation of an unsat answer at `bound`: the core, the user's pieces first."""
    core = unsat_core(program, bound, backend, timeout, max_terms)
    if core is None:
        return Explanation(bound, None)
    user_files = {program.source.name}
    pieces = [piece_of(c, user_files) for c in core]
    order = sorted(range(len(core)), key=lambda i: (pieces[i].origin != "spec", pieces[i].label))
    explanation = Explanation(bound, [pieces[i] for i in order])
    explanation.sat_at = sat_bound(program, [core[i] for i in order], bound, backend, timeout)
    return explanation

