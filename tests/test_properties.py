"""Properties of random formulas of the core: solver answers against the semantics.

Each property runs a fixed, derandomized set of formulas (see conftest.py for the profiles):
(a) every sat trace passes certification; (b) Boolean formulas over small bounds agree with
brute force over all traces; (c) the in-process backends agree; (d) on a trace fixed in the
spec, the solver answers what the evaluator says; (e) word forms, layout and comments do not
change the compiled formula.
"""

from __future__ import annotations

import itertools
from fractions import Fraction
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import Spec, bool_specs, core_specs, examples, pieces, pinned_text, spaced, traces

from cosmop_lang.certify.evaluate import Evaluator
from cosmop_lang.compiler import Program, certify, load_program, solve
from cosmop_lang.ir.nodes import to_sexpr
from cosmop_lang.ir.types import BOOL


def installed_backends() -> list[str]:
    """The in-process and binary backends to compare, as far as they are installed."""
    from cosmop_lang.backends.registry import get_backend

    return [name for name in ("z3", "cvc5", "yices") if get_backend(name).is_installed()]


def evaluate_constraints(program: Program, values: dict[Any, list[Any]], bound: int) -> bool:
    """Whether every constraint of the program holds on the trace `values` (the semantics)."""
    enum_index = {m: i for e in program.table.enums.values() for i, m in enumerate(e.members)}
    evaluator = Evaluator(values, bound, enum_index)
    for c in program.constraints:
        truth = evaluator.truth(c.formula)
        instants = [0] if c.instants == "initial" else range(bound)
        if not all(truth[k] for k in instants):
            return False
    return True


def all_boolean_traces(program: Program, bound: int):
    """Every assignment of every Boolean variable instance at every instant 0..bound."""
    keys = [(info.name, index) for info in program.table.vars.values()
            for index in info.instances()]
    assert all(program.table.vars[name].type == BOOL for name, _ in keys)
    width = bound + 1
    for bits in itertools.product((False, True), repeat=len(keys) * width):
        yield {key: list(bits[i * width:(i + 1) * width]) for i, key in enumerate(keys)}


def trace_shape_matches(program: Program, trace_json: list[dict[str, Any]], bound: int) -> None:
    assert len(trace_json) == bound + 1
    for state in trace_json:
        assert set(state) == set(program.table.vars)
        for info in program.table.vars.values():
            if info.index_sets:
                assert set(state[info.name]) == set(info.index_sets[0])


# ---- (a) certification of every sat trace ----
@examples(160)
@given(spec=core_specs(), bound=st.integers(0, 4))
def test_every_sat_trace_passes_certification(spec: Spec, bound: int) -> None:
    program = load_program(spec.text)
    outcome = solve(program, bound)  # solve certifies before it returns...
    assert outcome.status in ("sat", "unsat")
    if outcome.status == "sat":
        assert outcome.trace is not None
        certify(program, outcome.states)  # ...and so does this, explicitly
        assert evaluate_constraints(program, outcome.states.numeric_values(), bound)
        trace_shape_matches(program, outcome.states.to_json(), bound)


# ---- (b) brute force over all traces ----
@examples(120)
@given(spec=bool_specs(max_vars=3), bound=st.integers(0, 3))
def test_boolean_satisfiability_agrees_with_brute_force(spec: Spec, bound: int) -> None:
    program = load_program(spec.text)
    negated = load_program(Spec(spec.signature, (f"!({spec.formulas[0]})",)).text)
    sat = negated_sat = False
    for values in all_boolean_traces(program, bound):
        sat = sat or evaluate_constraints(program, values, bound)
        negated_sat = negated_sat or evaluate_constraints(negated, values, bound)
        if sat and negated_sat:
            break
    assert solve(program, bound).status == ("sat" if sat else "unsat")
    assert solve(negated, bound).status == ("sat" if negated_sat else "unsat")


# ---- (c) backends agree ----
@pytest.mark.skipif(len(installed_backends()) < 2, reason="needs two installed backends")
@examples(100)
@given(spec=core_specs(max_depth=3), bound=st.integers(0, 3))
def test_backends_agree_on_satisfiability(spec: Spec, bound: int) -> None:
    program = load_program(spec.text)
    answers = {name: solve(program, bound, backend=name).status for name in installed_backends()}
    assert len(set(answers.values())) == 1, answers


# ---- (d) the encoding against the evaluator, on one fixed trace ----
@st.composite
def specs_with_traces(draw: Any) -> tuple[Spec, int, dict[Any, list[Any]]]:
    spec = draw(core_specs())
    bound = draw(st.integers(0, 3))
    return spec, bound, draw(traces(spec.signature, bound))


@examples(200)
@given(case=specs_with_traces())
def test_solver_agrees_with_evaluator_on_a_fixed_trace(case: tuple[Spec, int, dict]) -> None:
    spec, bound, values = case
    expected = evaluate_constraints(load_program(spec.text), values, bound)
    outcome = solve(load_program(pinned_text(spec, values)), bound)
    assert outcome.status == ("sat" if expected else "unsat")
    if expected:
        assert outcome.trace is not None
        got = outcome.states.numeric_values()
        assert {k: [Fraction(v) for v in row] for k, row in got.items()} == \
            {k: [Fraction(v) for v in row] for k, row in values.items()}


# ---- (e) surface forms ----
_WORDS = {"!": "not", "&": "and", "|": "or", "->": "implies", "<->": "iff", "F": "eventually",
          "G": "always", "O": "once", "H": "historically", "U": "until", "S": "since",
          "R": "release"}


def _swap_forms(text: str) -> str:
    """Each operator written in its other form (symbol <-> word), token by token."""
    back = {w: s for s, w in _WORDS.items()}
    out = []
    for token in text.replace("(", " ( ").replace(")", " ) ").split(" "):
        out.append(_WORDS.get(token, back.get(token, token)))
    return " ".join(out)


def _core(text: str) -> list[str]:
    return [to_sexpr(c.formula) for c in load_program(text).constraints]


@examples(100)
@given(spec=core_specs(), seed=st.integers(0, 1000))
def test_word_forms_layout_and_comments_do_not_change_the_formula(spec: Spec, seed: int) -> None:
    swapped = Spec(spec.signature, tuple(_swap_forms(f) for f in spec.formulas))
    assert _core(swapped.text) == _core(spec.text)
    assert _core(spaced(spec.text, seed)) == _core(spec.text)


# ---- (f) every derived operator is its definition, at every instant ----
#: (name, left side, right side) over subformulas A and B, from the semantics' definitions
IDENTITIES = [
    ("F", "F {A}", "true U {A}"),
    ("G", "G {A}", "!F !{A}"),
    ("O", "O {A}", "true S {A}"),
    ("H", "H {A}", "!O !{A}"),
    ("R", "{A} R {B}", "!(!{A} U !{B})"),
    ("W", "{A} W {B}", "({A} U {B}) | G {A}"),
    ("M", "{A} M {B}", "{B} U ({A} & {B})"),
    ("T", "{A} T {B}", "!(!{A} S !{B})"),
    ("last-of", "last({A})", "F(last & {A})"),
    ("wX", "wX {A}", "!X !{A}"),
    ("Z", "Z {A}", "!Y !{A}"),
    ("U-unfolds", "{A} U {B}", "{B} | ({A} & X({A} U {B}))"),
    ("S-unfolds", "{A} S {B}", "{B} | ({A} & Y({A} S {B}))"),
    ("last", "last", "!X true"),
]


def _instantiate(template: str, a: str, b: str) -> str:
    return template.format(A=f"({a})", B=f"({b})")


@examples(60)
@given(parts=pieces(3), identity=st.sampled_from(IDENTITIES), bound=st.integers(0, 4))
def test_derived_operators_equal_their_definitions(parts, identity, bound: int) -> None:
    _, left, right = identity
    a, b = parts.formulas
    claim = f"G(({_instantiate(left, a, b)}) <-> ({_instantiate(right, a, b)}))"
    # the solver finds no trace where the two sides differ at some instant...
    refuted = Spec(parts.signature, (f"!{claim}",))
    assert solve(load_program(refuted.text), bound).status == "unsat"


@examples(60)
@given(parts=pieces(3), identity=st.sampled_from(IDENTITIES), bound=st.integers(0, 3),
       data=st.data())
def test_the_evaluator_gives_derived_operators_their_definitions(parts, identity, bound: int,
                                                                  data) -> None:
    _, left, right = identity
    a, b = parts.formulas
    spec = Spec(parts.signature, (_instantiate(left, a, b), _instantiate(right, a, b)))
    program = load_program(spec.text)
    values = data.draw(traces(parts.signature, bound))
    enum_index: dict[str, int] = {}
    lhs, rhs = (Evaluator(values, bound, enum_index).truth(c.formula)
                for c in program.constraints)
    assert lhs == rhs


# ---- (g) a shift around both sides of an atom is the formula operator ----
SHIFT_IDENTITIES = [("next", "X"), ("wnext", "wX"), ("prev", "Y"), ("wprev", "Z")]


@examples(80)
@given(parts=pieces(3, arithmetic=True), shift=st.sampled_from(SHIFT_IDENTITIES),
       bound=st.integers(0, 3))
def test_shifting_both_sides_of_an_atom_is_the_formula_operator(parts, shift, bound: int) -> None:
    if not parts.atoms:
        return
    (left, rel, right), = parts.atoms
    term_op, formula_op = shift
    claim = (f"G(({term_op}({left}) {rel} {term_op}({right})) <-> "
             f"{formula_op}({left} {rel} {right}))")
    refuted = Spec(parts.signature, (f"!{claim}",))
    assert solve(load_program(refuted.text), bound).status == "unsat"


# ---- (h) the evaluator's whole-trace judgement of an atom is its instant-by-instant one ----
@examples(150)
@given(case=specs_with_traces())
def test_atoms_judged_over_the_whole_trace_equal_atoms_judged_per_instant(case) -> None:
    from cosmop_lang.ir.nodes import walk_postorder

    spec, bound, values = case
    program = load_program(spec.text)
    enum_index = {m: i for e in program.table.enums.values() for i, m in enumerate(e.members)}
    fast = Evaluator(values, bound, enum_index)
    slow = Evaluator(values, bound, enum_index)
    atoms = [n for c in program.constraints for n in walk_postorder(c.formula) if n.op == "cmp"]
    for n in atoms:
        assert fast.truth(n) == [slow.atom(n, k) for k in range(bound + 1)], to_sexpr(n)
