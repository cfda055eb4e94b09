"""The semantics of the core on finite traces 0..K, by hand-checked answers.

Every case states a spec, a bound and the answer worked out by hand from docs/language.md (the
issue's semantics); the solver must give it, and a sat trace must pass certification (solve
certifies). Term shifts get the most cases: the first shift out of [0, K] on any path from the
atom decides, strong before weak.
"""

from __future__ import annotations

from fractions import Fraction

import pytest

from cosmop_lang.compiler import load_program, solve
from cosmop_lang.ir.nodes import to_sexpr

DECLS = """\
var p: bool
var q: bool
var s: bool
var c: int
var d: int
var r: real
enum Mode { Idle, Move, Grab }
enum Light { Red, Green }
var m: Mode
var n: Mode
var l: Light
set Objects = {b1, b2}
set Empty = {}
var carried[Objects]: bool
var at[Objects]: int
"""


def status(spec: str, bound: int) -> str:
    """The solver's answer for `spec` (one or more `spec` lines, or bare formula) at bound K."""
    text = spec if "spec " in spec else f"spec {spec}"
    return solve(load_program(DECLS + text), bound).status


def trace(spec: str, bound: int) -> list[dict]:
    """The JSON trace of a spec that must be sat."""
    text = spec if "spec " in spec else f"spec {spec}"
    outcome = solve(load_program(DECLS + text), bound)
    assert outcome.status == "sat", spec
    assert outcome.trace is not None
    return outcome.states.to_json()


def core(formula: str) -> str:
    """The core formula (s-expression) a spec line expands to."""
    (constraint,) = load_program(DECLS + f"spec {formula}").constraints
    return to_sexpr(constraint.formula)


def case(spec: str, bound: int, answer: str, why: str):
    return pytest.param(spec, bound, answer, id=why)


# ---- term shifts: strong and weak, first shift out of range decides ----
SHIFT_CASES = [
    case("G(next(c) > c)", 3, "unsat", "next-is-false-at-K-so-G-next-greater-is-unsat"),
    case("G(wnext(c) > c)", 3, "sat", "wnext-is-true-at-K-so-G-wnext-greater-is-sat"),
    case("G(wnext(c) > c)", 0, "sat", "wnext-at-K-0-is-true"),
    case("G(next(c) > c)", 0, "unsat", "next-at-K-0-is-false"),
    case("F(last & next(prev(c)) == c)", 3, "unsat",
         "next-prev-is-false-at-K-though-the-net-offset-is-0"),
    case("G(!last -> next(prev(c)) == c)", 3, "sat", "next-prev-is-the-identity-before-K"),
    case("G(c == 0) & F(last & wnext(prev(c)) > 2)", 3, "sat",
         "wnext-prev-is-true-at-K-whatever-the-values"),
    case("G(c == 0) & F(last & wnext(prev(c)) > 2)", 0, "sat", "wnext-prev-at-K-0-is-true"),
    case("F(last & next(3) > 0)", 3, "unsat", "a-shifted-constant-is-false-at-K"),
    case("G(!last -> next(3) > 0)", 3, "sat", "a-shifted-constant-is-its-value-before-K"),
    case("prev(c) == prev(c)", 2, "unsat", "prev-is-false-at-instant-0"),
    case("wprev(c) != wprev(c)", 2, "sat", "wprev-is-true-at-instant-0"),
    case("G(c == 0) & F(last & wnext(next(c)) > 0)", 2, "sat",
         "the-outer-weak-shift-leaves-first-and-decides-true"),
    case("F(last & next(wnext(c)) == next(wnext(c)))", 2, "unsat",
         "the-outer-strong-shift-leaves-first-and-decides-false"),
    case("G(c == 0) & X(last) & next(wnext(c)) > 0", 1, "sat",
         "an-inner-weak-shift-leaving-decides-true-one-step-before-K"),
    case("G(c == 0) & F(last & next(c) + wnext(c) > 0)", 2, "unsat",
         "strong-beats-weak-in-one-atom"),
    case("G(c == 0) & F(last & wnext(c) + next(c) > 0)", 2, "unsat",
         "strong-beats-weak-whatever-the-order"),
    case("G(c == 0) & F(last & !p & ite(p, next(c), c) == 0)", 2, "unsat",
         "both-branches-of-ite-are-judged-even-the-one-not-taken"),
    case("G(c == 0) & F(last & ite(p, wnext(c), c) > 100)", 2, "sat",
         "a-weak-shift-in-an-ite-branch-makes-the-atom-true-at-K"),
    case("G(c == 0) & F(last & next(prev(prev(c))) == c)", 3, "unsat",
         "nested-shifts-are-judged-from-the-outside-in"),
    case("G(c == 0) & X(X(prev(next(next(c))) == 5))", 3, "unsat",
         "prev-next-next-stays-in-range-two-before-K-and-is-evaluated"),
    case("c == 0 & X(c == 1) & X X(c == 2) & X X (prev(prev(c)) == 0)", 2, "sat",
         "prev-prev-reads-two-instants-back"),
    case("c == 0 & X(c == 1) & next(c) == 2", 1, "unsat", "next-reads-the-next-instant"),
    case("G(wnext(c) == c + 1) & c == 0 & F(c == 3)", 3, "sat", "wnext-counter-reaches-K"),
    case("G(wnext(c) == c + 1) & c == 0 & F(c == 4)", 3, "unsat",
         "wnext-counter-stops-at-K"),
    case("m == Idle & G(wnext(m) == m) & F(m == Grab)", 3, "unsat",
         "an-enum-kept-with-wnext-never-changes"),
    case("F(last & next(m) == m)", 2, "unsat", "next-of-an-enum-is-false-at-K"),
    case("G(wnext(m) != m)", 2, "sat", "wnext-of-an-enum-is-true-at-K"),
    case("c / 2 > 0 & G(next(1) * c == c)", 2, "unsat",
         "a-strong-shift-of-a-constant-factor-is-false-at-K"),
    case("last(prev(wnext(c)) == c + 1)", 3, "unsat",
         "no-shift-leaves-when-prev-undoes-wnext-before-K"),
    case("last(ite(next(c) > 0, 1, 2) == 2)", 3, "sat",
         "the-condition-of-ite-is-its-own-atom-false-at-K"),
    case("last(!(next(c) > 0) & !(next(c) <= 0))", 3, "sat",
         "an-atom-and-its-complement-are-both-false-at-K"),
    case("last(wnext(next(c)) == 5) & !last(Y(wnext(next(c)) == 5))", 3, "sat",
         "at-K-the-weak-shift-decides-one-before-the-strong-one"),
    case("G(c == 0) & F(last & next(ite(p, c, d)) == 0)", 2, "unsat",
         "a-shift-above-an-ite-leaves-first"),
    case("c == 0 & d == 1 & X(c == 5 & d == 6) & !p & X p & ite(p, next(c), next(d)) == 6",
         1, "sat", "the-ite-condition-is-judged-where-the-ite-stands"),
    case("c == 0 & d == 1 & X(c == 5 & d == 6) & !p & X p & next(ite(p, c, d)) == 5",
         1, "sat", "the-ite-condition-is-judged-after-the-shifts-above-it"),
]


@pytest.mark.parametrize("spec, bound, answer", SHIFT_CASES)
def test_term_shifts(spec: str, bound: int, answer: str) -> None:
    assert status(spec, bound) == answer


# ---- formula operators at the boundaries ----
OPERATOR_CASES = [
    case("X true", 0, "unsat", "X-is-false-at-K"),
    case("F(last & X true)", 3, "unsat", "X-is-false-at-K-of-a-longer-trace"),
    case("F(last & wX false)", 3, "sat", "wX-is-true-at-K"),
    case("wX false", 0, "sat", "wX-at-K-0-is-true"),
    case("p & X !p & X X p", 2, "sat", "X-reads-the-next-state"),
    case("Y true", 3, "unsat", "Y-is-false-at-0"),
    case("Z false", 3, "sat", "Z-is-true-at-0"),
    case("X(Y p) & !p", 2, "unsat", "Y-reads-the-previous-state"),
    case("X(Z p) & !p", 2, "unsat", "Z-reads-the-previous-state-after-0"),
    case("F p & G !p", 0, "unsat", "F-and-G-at-K-0"),
    case("G p & F !p", 4, "unsat", "G-and-F-are-duals"),
    case("F(last & !p) & G(p | last)", 2, "sat", "F-reaches-the-last-instant"),
    case("!q & !p & (p U q)", 3, "unsat", "U-needs-q-or-p-now"),
    case("G !q & (p U q)", 3, "unsat", "U-is-strong-q-must-come-within-K"),
    case("q & !p & (p U q)", 3, "sat", "U-holds-when-q-holds-now"),
    case("G p & G !q & (p W q)", 3, "sat", "W-holds-when-p-holds-to-K"),
    case("G !q & F !p & (p W q)", 3, "unsat", "W-without-q-needs-p-to-K"),
    case("(p U q) & X !p & X !q & !q", 2, "unsat", "U-needs-p-until-q"),
    case("G q & G !p & (p R q)", 3, "sat", "R-holds-when-q-holds-to-K"),
    case("!q & (p R q)", 3, "unsat", "R-needs-q-now"),
    case("q & p & X !q & (p R q)", 2, "sat", "R-is-released-by-p-and-q-together"),
    case("q & !p & X !q & (p R q)", 2, "unsat", "R-without-release-needs-q-next"),
    case("G !p & (p M q)", 3, "unsat", "M-is-strong-p-must-come"),
    case("G q & F p & (p M q)", 3, "sat", "M-holds-with-q-until-p-and-q"),
    case("F(last & !q) & F(last & !p) & G(!p) & (p M q)", 3, "unsat",
         "M-needs-p-and-q-within-K"),
    case("!q & (p S q)", 3, "unsat", "S-at-0-needs-q-at-0"),
    case("G !q & F(p S q)", 3, "unsat", "S-needs-q-in-the-past"),
    case("q & X !q & X p & X(p S q)", 2, "sat", "S-holds-after-q-with-p-since"),
    case("q & X !q & X !p & X(p S q)", 2, "unsat", "S-needs-p-at-every-instant-after-q"),
    case("!q & (p T q)", 3, "unsat", "T-at-0-needs-q-at-0"),
    case("q & G !p & X !q & X(p T q)", 2, "unsat", "T-needs-q-throughout-without-p"),
    case("q & X(p & !q) & X(p T q)", 2, "unsat", "T-needs-q-at-the-current-instant"),
    case("q & p & X q & X(p T q) & X X (!q)", 2, "sat", "T-is-released-by-p-and-q-in-the-past"),
    case("G q & G !p & F(last & (p T q))", 3, "sat", "T-holds-when-q-has-always-held"),
    case("H p & !p", 2, "unsat", "H-includes-the-current-instant"),
    case("X X (H p) & X !p", 2, "unsat", "H-covers-every-earlier-instant"),
    case("X X (O p) & G(last -> !p) & !X p & p", 2, "sat", "O-sees-instant-0"),
    case("X X (O p) & G !p", 2, "unsat", "O-needs-p-once"),
    case("last", 0, "sat", "last-holds-at-K-0"),
    case("last", 1, "unsat", "last-is-false-before-K"),
    case("F last & G(last -> p) & !p", 2, "sat", "last-holds-only-at-K"),
    case("last(p) & !p", 0, "unsat", "last-phi-at-K-0-is-phi-now"),
    case("last(p) & !p", 1, "sat", "last-phi-speaks-of-the-last-instant-not-now"),
    case("G(last(p)) & F(last & !p)", 2, "unsat", "last-phi-says-phi-at-K-from-every-instant"),
    case("X(last(p)) & G(last -> !p)", 2, "unsat", "last-phi-differs-from-last-and-phi"),
    case("last(last)", 3, "sat", "last-of-last-is-true"),
    case("last(X true)", 3, "unsat", "last-of-X-is-false"),
    case("forall j in Empty: false", 2, "sat", "forall-over-an-empty-set-is-true"),
    case("exists j in Empty: true", 2, "unsat", "exists-over-an-empty-set-is-false"),
    case("forall j in {}: false", 2, "sat", "forall-over-an-empty-literal-is-true"),
    case("(forall j in Objects: carried[j]) & !carried[b2]", 1, "unsat",
         "forall-covers-every-element"),
    case("(exists j in Objects: carried[j]) & !carried[b1]", 1, "sat",
         "exists-needs-one-element"),
    case("forall j in Objects, k in Objects: (j != k -> at[j] != at[k])", 0, "sat",
         "two-bindings-range-over-pairs"),
    case("(forall j in Objects, k in Objects: at[j] == at[k] + 1)", 0, "unsat",
         "two-bindings-include-equal-pairs"),
    case("exists j in {b2}: carried[j] & !carried[b2]", 0, "unsat",
         "a-literal-set-binds-its-elements"),
]


@pytest.mark.parametrize("spec, bound, answer", OPERATOR_CASES)
def test_formula_operators(spec: str, bound: int, answer: str) -> None:
    assert status(spec, bound) == answer


# ---- arithmetic, enums, chains ----
ARITH_CASES = [
    case("c == 3 & c / 2 == 1", 0, "unsat", "division-is-exact-never-integer-division"),
    case("c / 2 == 1.5", 0, "sat", "division-gives-a-real"),
    case("c / 2 == 0.7", 0, "unsat", "an-int-divided-exactly-cannot-be-any-real"),
    case("r == 0.1 + 0.2 & r == 0.3", 0, "sat", "decimals-are-exact"),
    case("3 * c == 1", 0, "unsat", "int-variables-are-integers"),
    case("3 * r == 1", 0, "sat", "real-variables-are-rationals"),
    case("abs(c) == 3 & c > 0 & c != 3", 0, "unsat", "abs-of-a-positive-is-itself"),
    case("abs(c) == 3 & c < 0", 0, "sat", "abs-of-a-negative"),
    case("min(c, d) > 5 & c + d == 11", 0, "unsat", "min-bounds-both"),
    case("max(c, d) < 0 & c + d == 0 - 1", 0, "unsat", "max-bounds-both"),
    case("max(c, d) > 5 & c <= 5 & d <= 5", 0, "unsat", "max-is-one-of-them"),
    case("ite(p, c, d) == 1 & p & c == 2", 0, "unsat", "ite-takes-the-then-branch"),
    case("ite(p, c, d) == 1 & !p & d == 1", 0, "sat", "ite-takes-the-else-branch"),
    case("c == 0 -3 & c + 3 != 0", 0, "unsat", "minus-between-numbers-is-subtraction"),
    case("c == -3 & c + 3 != 0", 0, "unsat", "a-leading-minus-is-unary"),
    case("- c * 2 == 4 & c != 0 - 2", 0, "unsat", "unary-minus-binds-tighter-than-times"),
    case("1 <= c <= 2 & c != 1 & c != 2", 0, "unsat", "a-chain-is-a-conjunction"),
    case("3 < c < 5 & c != 4", 0, "unsat", "a-strict-chain"),
    case("2 >= c > 0 & c != 1 & c != 2", 0, "unsat", "a-descending-chain"),
    case("0 <= c < d <= 1", 0, "sat", "a-three-relation-chain"),
    case("0 <= c < d < 1", 0, "unsat", "a-three-relation-chain-is-strict-where-it-says"),
    case("c + r == 0.5 & c == 1 & r != 0 - 0.5", 0, "unsat", "int-plus-real-is-real"),
    case("m == Move & m != Move", 0, "unsat", "enum-equality-and-difference"),
    case("m == Move & n == Move & m != n", 0, "unsat", "enum-variables-compare-by-value"),
    case("G(m != Idle) & G(m != Move) & G(m != Grab)", 1, "unsat",
         "an-enum-variable-is-always-a-member"),
    case("l != Red & l != Green", 0, "unsat", "each-enum-has-its-own-members"),
    case("Idle == Move", 0, "unsat", "distinct-members-differ"),
    case("m == Move & X(m == Grab) & next(m) == Grab & wprev(m) == Idle", 1, "sat",
         "enum-shifts"),
    case("G(at[b1] == at[b2] + 1) & at[b2] == 0 & at[b1] != 1", 0, "unsat",
         "indexed-int-variables"),
]


@pytest.mark.parametrize("spec, bound, answer", ARITH_CASES)
def test_arithmetic_enums_and_chains(spec: str, bound: int, answer: str) -> None:
    assert status(spec, bound) == answer


# ---- precedence and associativity, as the core formulas they parse to ----
PRECEDENCE_CASES = [
    ("p | q & s", "(or p (and q s))"),
    ("p -> q -> s", "(implies p (implies q s))"),
    ("p <-> q -> s", "(iff p (implies q s))"),
    ("p | q -> s", "(implies (or p q) s)"),
    ("p U q U s", "(U p (U q s))"),
    ("p S q T s", "(S p (T q s))"),
    ("p W q R s", "(W p (R q s))"),
    ("p M q since s", "(M p (S q s))"),
    ("!p U q", "(U (not p) q)"),
    ("F p & q", "(and (F p) q)"),
    ("p & q U s", "(and p (U q s))"),
    ("X c > 0", "(X (cmp > c 0))"),
    ("not p and q or s", "(or (and (not p) q) s)"),
    ("!c == d", "(not (cmp == c d))"),
    ("- c * 2 > 0", "(cmp > (mul (neg c) 2) 0)"),
    ("c + d * 2 > 0", "(cmp > (add c (mul d 2)) 0)"),
    ("c - d - 1 > 0", "(cmp > (sub (sub c d) 1) 0)"),
    ("F G p", "(F (G p))"),
    ("wX Z p", "(wX (Z p))"),
    ("eventually always once historically p", "(F (G (O (H p))))"),
    ("p until q release s", "(U p (R q s))"),
    ("p implies q iff s", "(iff (implies p q) s)"),
    ("p & forall j in Objects: carried[j] | q",
     "(and p (and (or carried[b1] q) (or carried[b2] q)))"),
]


@pytest.mark.parametrize("formula, expected", PRECEDENCE_CASES, ids=[c[0] for c in PRECEDENCE_CASES])
def test_precedence_and_associativity(formula: str, expected: str) -> None:
    assert core(formula) == expected


def test_reserved_letters_are_whole_words_only() -> None:
    program = load_program("var Xp: bool\nvar p: bool\nspec Xp & X p & Fq\nvar Fq: bool\n")
    assert to_sexpr(program.constraints[0].formula) == "(and Xp (X p) Fq)"


def test_a_spec_may_span_lines_and_carry_comments() -> None:
    assert core("p /* a\nblock */ &\n // a line comment\n q") == "(and p q)"


def test_spec_lines_are_conjoined_at_instant_0() -> None:
    assert status("spec p\nspec X !p\nspec !X X p", 2) == "sat"
    assert status("spec p\nspec !p", 2) == "unsat"


def test_a_quantifier_body_extends_as_far_right_as_possible() -> None:
    assert core("forall j in Objects: carried[j] & p") == \
        "(and (and carried[b1] p) (and carried[b2] p))"


# ---- definitions ----
def test_a_definition_with_parameters_is_inlined_with_its_arguments() -> None:
    text = "def inside(lo, hi) := lo <= c & c <= hi\nspec inside(2, 3) & c != 2"
    assert trace(text, 0)[0]["c"] == 3


def test_a_definition_argument_may_be_a_formula() -> None:
    text = "def after(a, b) := a -> X b\nspec p & after(p, q) & X !q"
    assert status(text, 1) == "unsat"


def test_a_definition_argument_may_be_a_shifted_term() -> None:
    text = "def step(t) := t == c + 1\nspec G(!last -> step(next(c))) & c == 0 & F(c >= 3)"
    assert status(text, 3) == "sat"
    assert status(text, 2) == "unsat"


def test_a_definition_argument_may_be_a_set_element() -> None:
    text = "def held(j) := carried[j]\nspec forall j in Objects: held(j)\nspec !carried[b1]"
    assert status(text, 0) == "unsat"


def test_a_definition_without_parameters_is_used_by_name() -> None:
    text = "def moving := m == Move\nspec moving & X moving & !X X moving"
    assert status(text, 2) == "sat"


def test_constants_are_folded_exactly() -> None:
    text = "const L = 1 / 3\nconst M2 = L * 3\nspec r == L & c == M2"
    (state,) = trace(text, 0)
    assert state["r"] == "1/3" and state["c"] == 1


# ---- traces in JSON ----
def test_a_real_that_is_not_a_finite_decimal_is_an_exact_fraction_string() -> None:
    assert trace("r == 1/3", 0)[0]["r"] == "1/3"


def test_a_real_that_is_a_finite_decimal_is_a_json_number() -> None:
    assert trace("r == 0.25", 0)[0]["r"] == 0.25
    assert trace("r == 0 - 7/4", 0)[0]["r"] == -1.75


def test_a_real_with_an_integer_value_is_a_json_number() -> None:
    value = trace("r == 6/3", 0)[0]["r"]
    assert value == 2 and not isinstance(value, str)


def test_indexed_variables_are_objects_keyed_by_index() -> None:
    state = trace("carried[b2] & !carried[b1] & at[b1] == 4 & at[b2] == 0 - 1", 0)[0]
    assert state["carried"] == {"b1": False, "b2": True}
    assert state["at"] == {"b1": 4, "b2": -1}


def test_enums_are_member_names_and_booleans_are_json_booleans() -> None:
    state = trace("m == Grab & l == Green & p & !q", 0)[0]
    assert (state["m"], state["l"], state["p"], state["q"]) == ("Grab", "Green", True, False)
    assert isinstance(state["c"], int) and not isinstance(state["c"], bool)


def test_the_trace_has_k_plus_1_states_of_every_declared_variable() -> None:
    states = trace("G(wnext(c) == c + 1) & c == 0", 4)
    assert [s["c"] for s in states] == [0, 1, 2, 3, 4]
    names = {"p", "q", "s", "c", "d", "r", "m", "n", "l", "carried", "at"}
    assert all(set(s) == names for s in states)


def test_a_bound_of_0_has_one_state() -> None:
    assert len(trace("p", 0)) == 1


def test_exact_rationals_survive_the_trace() -> None:
    outcome = solve(load_program(DECLS + "spec 3 * r == 1 & X(r == 2 * prev(r))"), 1)
    assert outcome.trace is not None
    assert outcome.states.values[("r", ())] == [Fraction(1, 3), Fraction(2, 3)]


def test_a_variable_with_two_indexes_is_a_nested_object() -> None:
    text = ("set Rows = {a1, a2}\nset Cols = {x1}\nvar v[Rows, Cols]: int\n"
            "spec v[a1, x1] == 1 & v[a2, x1] == 2")
    (state,) = trace(text, 0)
    assert state["v"] == {"a1": {"x1": 1}, "a2": {"x1": 2}}
