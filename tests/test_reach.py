"""Step invariants (temporal/reach.py): every reachable state lies in one of its instant's boxes.

The boxes are computed by interval propagation; these tests check them against the solver, not
against that propagation. For random programs (an init, primitives and a frame over bool, int,
real, enum and indexed variables), at each bound K the problem "init, the steps 0..K-1, and
state K outside every box of instant K" must be unsat. Adding the invariants must change no
answer, and the rooms benchmark's shortest bound must be unsat by the boxes alone.
"""

from __future__ import annotations

import random

import pytest
import z3
from hypothesis import given, settings
from hypothesis import strategies as st
from test_templates import DECLS, _formula

from cosmop_lang.compiler import compile_problem, load_program, solve
from cosmop_lang.temporal.reach import invariant_preamble, invariant_texts, reachable


def _state_formula(rng: random.Random) -> str:
    return _formula(rng, 2, shifted=True)


def _random_program(seed: int) -> str:
    rng = random.Random(seed)
    lines = [DECLS]
    # an init that often pins numbers down, so the boxes are not all unbounded
    pins = [f"d >= {rng.randint(-2, 2)}", "!p",
            f"v[s1] == {rng.randint(0, 2)}", "m == Idle", f"r <= {rng.randint(0, 3)}"]
    lines.append(f"init c == {rng.randint(-2, 2)} & "
                 + " & ".join(rng.sample(pins, rng.randint(1, len(pins)))))
    if rng.random() < 0.5:
        lines.append(f"init {_state_formula(rng)}")
    moves = [f"next(c) == c + {rng.randint(-1, 2)}", f"next(d) <= d - {rng.randint(0, 1)}",
             f"next(c) >= c & next(c) <= c + {rng.randint(0, 3)}", "(X p <-> !p)",
             "next(v[s1]) == v[s1] + c", "next(m) == Move", f"next(r) == r / 2 + {rng.randint(0, 2)}"]
    names = ("A", "B", "C")[: rng.randint(1, 3)]
    for name, step in zip(names, rng.sample(range(-2, 3), len(names))):
        # every primitive moves c its own way, so the instants have several boxes
        body = " & ".join([f"next(c) == c + {step}"]
                          + rng.sample(moves, rng.randint(0, 3)))
        if rng.random() < 0.25:
            body = f"({body}) | ({_formula(rng, 2)})"
        lines.append(f"primitive {name} := {body}")
    if rng.random() < 0.5:
        lines.append(f"frame {_formula(rng, 2)}")
    lines.append("spec true")
    return "\n".join(lines) + "\n"


def _escapes(program, K: int) -> bool:
    """Whether some state at instant K satisfying init and steps 0..K-1 lies outside the boxes."""
    compiled = compile_problem(program, K, invariants=False)
    reach = reachable(program.constraints, compiled.lowering, K)
    if reach is None:
        return False
    if reach.at(K) is None:
        return False  # not computed: no claim about instant K
    texts = invariant_texts(reach, K)
    # the invariant of instant K only (the earlier instants are checked at smaller K); when an
    # earlier instant has no box, no state reaches K at all
    inside = texts[K] if len(texts) > K else "false"
    script = (compiled.problem.declarations_text() + compiled.problem.body
              + invariant_preamble(reach, K) + f"(assert (not {inside}))\n")
    s = z3.Solver()
    s.set("timeout", 20_000)
    s.from_string(script)
    return s.check() == z3.sat


@settings(max_examples=60, deadline=None, derandomize=True)
@given(seed=st.integers(0, 10**9), bound=st.integers(0, 4))
def test_no_reachable_state_lies_outside_the_boxes(seed: int, bound: int) -> None:
    text = _random_program(seed)
    program = load_program(text)
    assert not _escapes(program, bound), text


@settings(max_examples=40, deadline=None, derandomize=True)
@given(seed=st.integers(0, 10**9), bound=st.integers(0, 4))
def test_the_invariants_change_no_answer(seed: int, bound: int) -> None:
    rng = random.Random(seed)
    text = _random_program(seed).replace("spec true", f"spec {_formula(rng, 2)}\nspec F(p | c > 2)")
    program = load_program(text)
    with_inv = compile_problem(program, bound).problem.script(get_model=False)
    without = compile_problem(program, bound, invariants=False).problem.script(get_model=False)
    statuses = []
    for script in (with_inv, without):
        s = z3.Solver()
        s.set("timeout", 20_000)
        s.from_string(script)
        statuses.append(str(s.check()))
    if "unknown" not in statuses:
        assert statuses[0] == statuses[1], text
    solve(program, bound, "yices", timeout=20.0)  # a sat model is certified inside solve


def _counter(up: str, K: int):
    """(program, compiled, boxes) of a counter c from 0 whose primitives are Up := `up` and
    Stay := next(c) == c, at bound K."""
    program = load_program("var c: int\ninit c == 0\n"
                           f"primitive Up := {up}\n"
                           "primitive Stay := next(c) == c\nspec true\n")
    compiled = compile_problem(program, K, invariants=False)
    reach = reachable(program.constraints, compiled.lowering, K)
    assert reach is not None
    return program, compiled, reach


def test_the_boxes_are_tight_on_a_counter() -> None:
    _, _, reach = _counter("next(c) == c + 1", 3)
    c = reach.names.index("c")
    assert [sorted(box[c] for box in reach.at(k)) for k in range(4)] == [
        [(0, 0)], [(0, 0), (1, 1)], [(0, 0), (1, 1), (2, 2)], [(0, 0), (1, 1), (2, 2), (3, 3)]]


def test_a_bound_too_short_for_the_rooms_goal_is_unsat_by_the_boxes(tmp_path) -> None:
    from cosmop_lang.examples import write_rooms
    from cosmop_lang.scene.load import load_scene

    task, scene = write_rooms(9, 32.0, tmp_path)[:2]
    program = load_program(task, load_scene(scene))
    # the smallest K is 4n - 3 = 9 for 3 x 3 rooms; at K = 8 no box of instant 8 meets the goal
    # room, so the problem is unsat with the goal and the boxes alone
    compiled = compile_problem(program, 8)
    reach = reachable(program.constraints, compiled.lowering, 8)
    assert reach is not None
    x, y = reach.names.index("x"), reach.names.index("y")
    goal = (8000, 13333)  # the goal region of the task, in x and in y
    assert not any(box[x][0] <= goal[1] and box[x][1] >= goal[0] and box[y][0] <= goal[1]
                   and box[y][1] >= goal[0] for box in reach.at(8))
    assert solve(program, 8).status == "unsat"
    assert solve(program, 9).status == "sat"


@pytest.mark.parametrize("bound", [0, 1, 5])
def test_a_program_without_steps_has_no_boxes(bound: int) -> None:
    program = load_program("var c: int\ninit c == 0\nspec F c > 2\n")
    compiled = compile_problem(program, bound, invariants=False)
    assert reachable(program.constraints, compiled.lowering, bound) is None


def test_instants_from_the_fixpoint_on_share_one_macro() -> None:
    # c counts up to 2 or stays: from instant 2 on the states are {0, 1, 2} at every instant
    program, compiled, reach = _counter("c < 2 & next(c) == c + 1", 6)
    assert reach.complete
    texts = invariant_texts(reach, 6)
    fixed = [k for k, t in enumerate(texts) if t.startswith("(_invfix ")]
    assert fixed == [2, 3, 4, 5, 6]
    assert texts[6] == "(_invfix " + " ".join(f"{n}@6" for n in reach.names) + ")"
    preamble = invariant_preamble(reach, 6)
    assert preamble.startswith("(define-fun _invfix ((p0 Int)")
    assert invariant_preamble(reach, 2) == ""  # the fixpoint at one instant only: inline
    # the macro holds exactly the reachable values: c = 3 at instant 6 is outside it, 2 inside
    for value, status in ((3, z3.unsat), (2, z3.sat)):
        s = z3.Solver()
        s.from_string(compiled.problem.declarations_text() + compiled.problem.body + preamble
                      + f"(assert {texts[6]})\n(assert (= c@6 {value}))\n")
        assert s.check() == status
    assert solve(program, 6).status == "sat"
