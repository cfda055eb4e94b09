"""Asymmetric quantifiers against brute force judged by the evaluator that reads the AST.

The specs of `strategies.quantifier_specs` make the elements of a set differ (`f[a]` beside
`f[j]`, `j == b`, `held(x, y) := f[x] & !f[y]`, literal subsets), nest quantifiers, and put them
under temporal operators and temporal operators under them, so that an expansion dropping an
element or swapping arguments changes answers. For each spec and bound, every trace is judged by
`certify.source_eval` (the source's semantics) and by the evaluator of the expanded program;
the two must agree on every trace, and the solver's answer must be the brute-force one.
"""

from __future__ import annotations

import itertools

from hypothesis import given
from hypothesis import strategies as st
from strategies import examples, quantifier_specs

from cosmop_lang.certify.evaluate import Evaluator
from cosmop_lang.certify.source_eval import first_violation
from cosmop_lang.certify.source_program import read_program
from cosmop_lang.compiler import load_program, solve


def _expanded_holds(program, values, bound: int) -> bool:
    evaluator = Evaluator(values, bound, {})
    return all(evaluator.truth(c.formula)[0] for c in program.constraints)


@examples(120)
@given(text=quantifier_specs(), bound=st.integers(0, 2))
def test_asymmetric_quantifiers_agree_with_brute_force_over_the_source(text: str,
                                                                      bound: int) -> None:
    program = load_program(text)
    prog = read_program(program.modules)
    keys = [(v.name, index) for v in prog.vars.values() for index in v.instances]
    assert len(keys) <= 3
    width = bound + 1
    satisfiable = False
    for bits in itertools.product((False, True), repeat=len(keys) * width):
        values = {key: list(bits[i * width:(i + 1) * width]) for i, key in enumerate(keys)}
        holds = first_violation(prog, values, bound) is None
        assert holds == _expanded_holds(program, values, bound), values
        satisfiable = satisfiable or holds
    assert solve(program, bound).status == ("sat" if satisfiable else "unsat")
