"""Infinite semantics: lassos at bound K, by brute force over every lasso with K+1 states.

A lasso is states 0..K and a loop index l; the word is s0..sK (sl..sK)^ω. For random
propositional specs (every temporal operator, term shifts, the past across the loop) the
solver's answer at K must be "sat" exactly when some lasso with K+1 states satisfies the spec
by the reference semantics (tests/lasso_reference.py, written with quantifiers over the
infinite word), a sat lasso must satisfy it, and both certifiers (core evaluator, source
interpreter) must judge every lasso as the reference does.
"""

from __future__ import annotations

import random
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmop_lang.certify.evaluate import Evaluator
from cosmop_lang.certify.lasso import past_turns, unroll
from cosmop_lang.certify.source_eval import first_violation, trace_values
from cosmop_lang.certify.source_program import read_program
from cosmop_lang.compiler import load_program, solve

sys.path.insert(0, str(Path(__file__).parent))
from lasso_reference import (
    ATOMS,
    BINARY,
    UNARY,
    holds,
    lassos,
    random_formula,
    random_past_recurrence,
    text,
)

HEAD = "var p: bool\nvar c: int\nsemantics infinite\nspec G(c >= 0 & c <= 1)\n"


def program(f: tuple):
    return load_program(HEAD + "spec " + text(f))


def agrees(f: tuple, K: int, backend: str) -> bool:
    """The solver's answer at K is the brute force's, and a sat lasso satisfies f."""
    expected = any(holds(f, s, loop) for s, loop in lassos(K))
    result = solve(program(f), K, backend=backend)  # (a sat answer comes back certified)
    if (result.status == "sat") != expected:
        return False
    if result.status == "sat":
        states = tuple((row["p"], row["c"]) for row in result.trace)
        return len(states) == K + 1 and 0 <= result.loop <= K and holds(f, states, result.loop)
    return result.loop is None


def formulas(seed: int, count: int, depth: int = 3) -> list[tuple]:
    rng = random.Random(seed)
    return [random_formula(rng, depth) for _ in range(count)]


@pytest.mark.parametrize("K", [0, 1, 2])
def test_z3_agrees_with_the_brute_force_over_every_lasso(K: int) -> None:
    wrong = [text(f) for f in formulas(13, 14) if not agrees(f, K, "z3")]
    assert wrong == []


def test_the_past_under_recurrence_agrees_with_the_brute_force() -> None:
    rng = random.Random(5)
    cases = [random_past_recurrence(rng, 2) for _ in range(12)]
    wrong = [(text(f), K) for f in cases for K in range(3) if not agrees(f, K, "z3")]
    assert wrong == []


@pytest.mark.parametrize("backend", ["cvc5", "yices"])
def test_cvc5_and_yices_agree_with_the_brute_force(backend: str) -> None:
    wrong = [(text(f), K) for f in formulas(29, 6) for K in range(3)
             if not agrees(f, K, backend)]
    assert wrong == []


def judged(prog, source, states: tuple, loop: int) -> tuple[bool, bool]:
    """How the core evaluator and the source interpreter judge a program on a lasso."""
    K = len(states) - 1
    values = {("p", ()): [s[0] for s in states], ("c", ()): [s[1] for s in states]}
    turns = past_turns([c.formula for c in prog.constraints])
    long_values, last, after = unroll(values, K, loop, turns)
    evaluator = Evaluator(long_values, last, {}, loop=after)
    core = all(evaluator.truth(c.formula)[0] for c in prog.constraints)
    numeric = trace_values(source, values, K)
    return core, first_violation(source, numeric, K, loop, turns) is None


def test_both_certifiers_judge_every_lasso_as_the_reference_does() -> None:
    wrong = []
    for f in formulas(41, 8):
        prog = program(f)
        source = read_program(prog.modules, None, None)
        for K in range(3):
            for states, loop in lassos(K):
                want = holds(f, states, loop)
                if judged(prog, source, states, loop) != (want, want):
                    wrong.append((text(f), states, loop))
    assert wrong == []


def formula_strategy(depth: int = 3) -> st.SearchStrategy[tuple]:
    atoms = st.sampled_from(ATOMS).map(lambda a: (a,))
    return st.recursive(
        atoms,
        lambda sub: st.one_of(st.tuples(st.sampled_from(UNARY), sub),
                              st.tuples(st.sampled_from(BINARY), sub, sub)),
        max_leaves=5)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(formula_strategy(), st.integers(0, 2))
def test_property_every_answer_is_the_brute_force_answer(f: tuple, K: int) -> None:
    assert agrees(f, K, "z3")


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["z3", "cvc5", "yices"])
def test_many_formulas_agree_on_every_backend(backend: str) -> None:
    wrong = [(text(f), K) for f in formulas(7, 200, 4) for K in range(3)
             if not agrees(f, K, backend)]
    assert wrong == []


# ---- hand-checked cases ----
def answer(spec: str, K: int) -> tuple[str, int | None]:
    r = solve(load_program("var p: bool\nvar q: bool\nvar c: int\nsemantics infinite\n" + spec),
              K)
    return r.status, r.loop


def test_recurrence_needs_a_loop_of_both_values() -> None:
    assert answer("spec G F p & G F !p", 0)[0] == "unsat"
    assert answer("spec G F p & G F !p", 1)[0] == "sat"


def test_an_unbounded_counter_has_no_lasso() -> None:
    assert answer("spec c == 0 & G(next(c) == c + 1)", 6)[0] == "unsat"


def test_a_counter_that_wraps_has_one() -> None:
    status, loop = answer("spec c == 0 & G(next(c) == ite(c == 2, 0, c + 1))", 2)
    assert (status, loop) == ("sat", 0)


def test_next_at_K_reads_the_loop_state() -> None:
    # p only at 0; the loop must go back to a state without p, so not to 0
    status, loop = answer("spec p & X G !p", 2)
    assert status == "sat" and loop != 0


def test_x_and_wx_coincide() -> None:
    assert answer("spec G(wX false)", 2)[0] == "unsat"


def test_prev_at_0_follows_the_shift_rule() -> None:
    assert answer("spec prev(c) == prev(c)", 1)[0] == "unsat"
    assert answer("spec wprev(c) != wprev(c)", 1)[0] == "sat"


def test_the_past_across_the_loop_is_periodic_only_after_unrolling() -> None:
    # K = 1: p alternates on the loop 0 -> 1 -> 0; "p and two instants ago p" holds at
    # every even position >= 2 only
    assert answer("spec p & G(p <-> X !p) & G F (p & Y Y p)", 1)[0] == "sat"
    assert answer("spec G(p <-> X !p) & F G (Y p | p)", 1)[0] == "sat"
    assert answer("spec G(p <-> X !p) & F G (Y p)", 1)[0] == "unsat"


def test_the_plain_encoding_of_each_loop_index_agrees_with_the_brute_force() -> None:
    """The unsat check's own encoding (certify.source_smt), one problem per loop index."""
    from cosmop_lang.certify.source_smt import encode_program
    from cosmop_lang.certify.unsat_check import plain_answer

    wrong = []
    for f in formulas(53, 8):
        prog = program(f)
        source = read_program(prog.modules, None, None)
        turns = past_turns([c.formula for c in prog.constraints])
        for K in range(3):
            for loop in range(K + 1):
                want = any(holds(f, s, l) for s, l in lassos(K) if l == loop)
                status, _ = plain_answer(source, encode_program(source, K, loop, turns), K,
                                         "z3", None)
                if (status == "sat") != want:
                    wrong.append((text(f), K, loop))
    assert wrong == []


def test_an_unsat_lasso_answer_is_checked_on_the_plain_encoding() -> None:
    import cosmop_lang as cl

    r = cl.solve(text=HEAD + "spec G(p <-> X !p) & F G (Y p)", bound=3, verify="all")
    assert r.status == "unsat" and r.verified["unsat"].startswith("checked:")


def pinned(states: tuple) -> str:
    """A spec line that pins the trace to `states` (the loop index stays free)."""
    parts = []
    for k, (p, c) in enumerate(states):
        parts.append("X " * k + f"({'' if p else '!'}p & c == {c})")
    return "spec " + " & ".join(parts)


def test_pinned_words_agree_with_the_brute_force() -> None:
    """With the states fixed, sat means "some loop index makes f hold on these states": the
    evaluation of f on particular lassos, f and !f both, where a free trace would hide it."""
    rng = random.Random(17)
    wrong = []
    for f in formulas(19, 10):
        for K in range(3):
            for _ in range(2):
                states = tuple((rng.random() < 0.5, rng.randrange(2)) for _ in range(K + 1))
                for g in (f, ("!", f)):
                    want = any(holds(g, states, loop) for loop in range(K + 1))
                    r = solve(load_program(HEAD + "spec " + text(g) + "\n" + pinned(states)), K)
                    if (r.status == "sat") != want:
                        wrong.append((text(g), states))
    assert wrong == []


# ---- windows on a lasso ----
def test_a_past_window_longer_than_the_loop_needs_its_unrolling() -> None:
    # K = 0: the word is s0 s0 s0 ...; O[3,3] p holds from position 3 on exactly when p does
    assert answer("spec F G (O[3,3] p)", 0) == ("sat", 0)
    assert answer("spec F G (O[3,3] p) & !p", 0)[0] == "unsat"


def test_a_past_window_is_yy_and_clipped_at_0() -> None:
    for K in range(3):
        assert answer("spec F !(O[2,2] p <-> Y Y p)", K)[0] == "unsat"
        assert answer("spec F !(H[1,2] p <-> (Z p & Z Z p))", K)[0] == "unsat"


def test_a_future_window_reads_past_k_in_the_loop() -> None:
    assert answer("spec p & G(p <-> X !p) & G(F[2,2] p <-> p)", 1)[0] == "sat"
    assert answer("spec p & G(p <-> X !p) & F(F[1,1] p <-> p)", 1)[0] == "unsat"
    # q within 1..3 positions, p until then: p always, q at least every third position
    assert answer("spec G(p U[1,3] q) & G F !q", 2)[0] == "sat"
    assert answer("spec G(p U[1,3] q) & F !p", 2)[0] == "unsat"
