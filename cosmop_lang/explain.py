"""`solve --explain`: why there is no plan, as a small unsat core over named pieces of the source.

The constraints (each spec line, init line, primitive instance, frame condition) are split at
their top-level conjunctions, and a conjunction made by a `forall` splits into one piece per
element ("primitive GoTo, o = o2"), so the core can name the scene elements involved. Each
piece is guarded by a selector literal; the solver's unsat core over the selectors is then
shrunk by deletion until every piece in it is needed.
"""

from __future__ import annotations

import dataclasses

from .compiler import Constraint, Program, compile_problem
from .ir.nodes import Node


def split_pieces(program: Program) -> list[Constraint]:
    """Finer constraints: conjuncts of each constraint, per element where a forall made them."""
    quantified = program.expander.quantified
    pieces: list[Constraint] = []
    for c in program.constraints:
        guard, body = None, c.formula
        if body.op == "implies" and body.args[0].op == "cmp" and c.instants == "steps":
            guard, body = body.args
        for label, part in _conjuncts(body, quantified):
            name = c.name if not label else f"{c.name}, {label}"
            formula = part if guard is None else program.expander.mk(
                "implies", (guard, part), None, c.span, "bool")
            span = part.span or c.span
            pieces.append(Constraint(name, span, formula, c.instants))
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


def unsat_core(program: Program, bound: int, backend: str,
               timeout: float | None = None) -> list[Constraint] | None:
    """A minimal set of pieces that is unsat within bound K (None when the whole is not unsat)."""
    from .backends.registry import get_backend
    from .compiler import normalize_timeout

    timeout = normalize_timeout(timeout)

    pieces = split_pieces(program)
    fine = dataclasses.replace(program, constraints=pieces)
    compiled = compile_problem(fine, bound, named=True)
    selectors = compiled.problem.selectors
    by_selector = dict(zip(selectors, pieces))
    solver = get_backend(backend)
    with solver.open(compiled.problem.logic) as session:
        session.add(compiled.problem.declarations, compiled.problem.body)
        result = session.check(selectors, timeout)
        if result.status != "unsat":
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


def explain_unsat(program: Program, bound: int, backend: str, timeout: float | None = None) -> str:
    """The text `--explain` prints on stderr."""
    core = unsat_core(program, bound, backend, timeout)
    if core is None:
        return "explain: the pieces together are not unsat (timeout or unknown); no core"
    lines = [f"explain: these {len(core)} pieces cannot hold together within bound {bound}:"]
    for piece in core:
        where = piece.span.location() if piece.span is not None else program.source.name
        lines.append(f"{where}: note: {piece.name}")
        if piece.span is not None:
            lines.append(piece.span.snippet())
    return "\n".join(lines)
