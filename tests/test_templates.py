"""Per-step templates (temporal/templates.py) agree with the plain lowering.

A step-local formula asserted as `frame φ` is lowered once into a macro applied at every step;
the same formula as `spec G(last | φ)` goes through the ordinary per-instant lowering. Both must
have the same status for every bound, and every sat model is certified by the evaluator.
"""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmop_lang.compiler import compile_problem, load_program, solve
from cosmop_lang.temporal.templates import is_step_local

#: seconds per solve, a safety net: every one of these answers in milliseconds, so running into
#: the limit (an unknown answer) is a failure, not a hang of the suite
SOLVE_TIMEOUT = 20.0

DECLS = """var p: bool
var q: bool
var c: int
var d: int
var r: real
enum Mode { Idle, Move, Grab }
var m: Mode
set Objs = {s1, s2}
var f[Objs]: bool
var v[Objs]: int
"""


def _term(rng: random.Random, depth: int, shifted: bool) -> str:
    leaves = ["c", "d", "r", str(rng.randint(-3, 3)), "v[s1]", "v[s2]"]
    if not shifted:
        leaves += ["next(c)", "wnext(d)", "next(r)", "wnext(v[s2])"]
    if depth <= 0 or rng.random() < 0.3:
        return rng.choice(leaves)
    a = _term(rng, depth - 1, shifted)
    b = _term(rng, depth - 1, shifted)
    return rng.choice([
        f"({a} + {b})", f"({a} - {b})", f"{rng.randint(-2, 2)} * {a}", f"({a} / 2)",
        f"min({a}, {b})", f"max({a}, {b})", f"abs({a})",
        f"ite({_formula(rng, 0, True, 0)}, {a}, {b})",
        f"next({a})" if not shifted and "next" not in a else a,
    ])


def _formula(rng: random.Random, depth: int, shifted: bool = False, tdepth: int = 2) -> str:
    atoms = ["p", "q", "f[s1]", "true", "false", "m == Move", "m != Idle"]
    if not shifted:
        atoms += ["X p", "wX q", "X f[s2]", "next(m) == m", "next(m) == Grab"]
    if depth <= 0 or rng.random() < 0.25:
        if rng.random() < 0.5:
            rel = rng.choice(["<", "<=", "==", "!=", ">", ">="])
            return f"{_term(rng, tdepth, shifted)} {rel} {_term(rng, tdepth, shifted)}"
        return rng.choice(atoms)
    a = _formula(rng, depth - 1, shifted)
    b = _formula(rng, depth - 1, shifted)
    return rng.choice([
        f"!({a})", f"({a} & {b})", f"({a} | {b})", f"({a} -> {b})", f"({a} <-> {b})",
        f"(forall j in Objs: f[j] | {a})", f"(exists j in Objs: v[j] > c & {b})",
        f"X({_formula(rng, depth - 1, True)})" if not shifted else a,
    ])


@settings(max_examples=120, deadline=None, derandomize=True)
@given(seed=st.integers(0, 10**9), bound=st.integers(0, 3))
def test_a_step_formula_as_frame_agrees_with_the_plain_lowering(seed: int, bound: int) -> None:
    rng = random.Random(seed)
    phi = _formula(rng, 3)
    framed = load_program(DECLS + f"frame {phi}\nspec F p\n")
    assert is_step_local(framed.constraints[-1].formula), phi
    plain = load_program(DECLS + f"spec G(last | ({phi}))\nspec F p\n")
    for backend in ("z3", "yices"):
        # some tiny mixed int/real frames send yices-smt2's branch and bound round for ever
        # (docs/quirks/yices-lira-hang.cltl): the yices backend hands such a check to z3
        a = solve(framed, bound, backend, timeout=SOLVE_TIMEOUT)  # sat models are certified
        b = solve(plain, bound, backend, timeout=SOLVE_TIMEOUT)
        assert "unknown" not in (a.status, b.status), (phi, bound, backend, a.reason, b.reason)
        assert a.status == b.status, (phi, bound, backend)


def test_the_clean_up_encoding_applies_one_transition_template_per_step() -> None:
    from pathlib import Path

    from cosmop_lang.scene.load import load_scene

    root = Path(__file__).resolve().parent.parent / "examples" / "cleanup"
    program = load_program(root / "task.cltl", load_scene(root / "scene.toml"))
    text = compile_problem(program, 24).problem.body
    # GoTo, Push x3, PickUp x2, Leave x2 and the frame in one template, applied at steps 0..23
    assert text.count("(define-fun _step") == 1
    assert text.count("(_step0 ") == 24
    # named (for --explain): one template per primitive instance, so a core can name each
    named = compile_problem(program, 24, named=True).problem.body
    assert named.count("(define-fun _step") == 9


@pytest.mark.parametrize("formula, local", [
    ("next(c) > c", True), ("X p & p", True), ("wX(q) | next(m) == m", True),
    ("prev(c) > c", False), ("X X p", False), ("F p", False), ("next(next(c)) > 0", False),
    ("last", False), ("Y p", False),
])
def test_which_formulas_are_step_local(formula: str, local: bool) -> None:
    program = load_program(DECLS + f"frame {formula}\n")
    assert is_step_local(program.constraints[-1].formula) is local
