"""The Clean Up example (paper Examples 1-2) end to end, checked by the independent replay checker.

`tests/replay.py` recomputes every primitive's conditions from the scene (§IV,
docs/primitives.md) without the compiler. First the checker itself on hand-made plans (valid
ones, the paper's printed plan, and plans broken on purpose: it must catch each), then the
solver's plans: K = 24 solves, its plan replays and meets the task's goals on the replayed states,
`--bound auto` finds 24 with every smaller K unsat, and the same with `--const clearance=50`.
"""

from __future__ import annotations

import copy
import json
from fractions import Fraction
from pathlib import Path

import pytest
from conftest import ROOT, run_cli
from replay import (
    check_plan,
    check_plan_document,
    initial_from_scene,
    load_plan_document,
    replay_states,
)

from cosmop_lang.scene.load import load_scene

CLEANUP = ROOT / "examples" / "cleanup"
TASK = CLEANUP / "task.cltl"
SCENE_FILE = CLEANUP / "scene.toml"
GOALS = {"b1": (1900, 1000), "b2": (2000, 1000)}


@pytest.fixture(scope="module")
def scene():
    return load_scene(SCENE_FILE)


# ---------------------------------------------------------------------------------------------
# helpers


def build(scene, actions, initial=None, grip_gap=0):
    """A plan from (primitive, args, pose) triples, objects following the intended effects.

    `pose` is the pose reached, for GoTo and Push; None for PickUp and Leave (the robot stays).
    Leave puts the object `grip_gap` further than the paper's l^j. The result is what the
    checker reads; it does not check anything itself.
    """
    initial = initial or initial_from_scene(scene)
    reach = {b.name: (b.l + scene.agent.l) / 2 + grip_gap for b in scene.objects}
    pose = list(initial["pose"])
    objects = copy.deepcopy(initial["objects"])
    plan = []
    for k, (prim, args, to) in enumerate(actions, 1):
        if to is not None:
            pose = list(to)
        if prim == "PickUp":
            objects[args[0]]["carried"] = True
        if prim == "Leave":
            objects[args[0]].update(x=pose[0] + reach[args[0]], y=pose[1], carried=False)
        plan.append({"step": k, "primitive": prim, "args": list(args), "pose": list(pose),
                     "objects": copy.deepcopy(objects)})
    return plan


def in_q_temp(o) -> bool:
    return -1500 <= o.x <= -500 and -2500 <= o.y <= -1000 and not o.carried


def goals_hold(states) -> list[str]:
    """What of the Clean Up task fails on states 0..K (empty: both goals hold)."""
    wrong = []
    for name, goal in GOALS.items():
        if not any(in_q_temp(s.objects[name]) for s in states):
            wrong.append(f"{name} never in Q_temp, not carried")
        last = states[-1].objects[name]
        if (last.x, last.y, last.carried) != (*goal, False):
            wrong.append(f"{name} ends at ({last.x}, {last.y}) carried={last.carried}")
    return wrong


def rules(violations) -> set[tuple[int, str]]:
    return {(v.step, v.rule) for v in violations}


# The paper's printed plan (Example 2), with the doors and objects it must mean. Π1 GoTo,
# Π2 Push, Π3 PickUp, Π4 Leave.
PAPER = [
    ("GoTo", [], (-2000, -500, 0)), ("Push", ["d1"], (-1000, -500, 0)),
    ("GoTo", [], (1650, -1000, 0)), ("PickUp", ["b1"], None),
    ("GoTo", [], (-998, -1251, 0)), ("Leave", ["b1"], None),
    ("GoTo", [], (-999, -999, 0)), ("GoTo", [], (1750, -1000, 0)),
    ("PickUp", ["b2"], None), ("GoTo", [], (-751, -1001, 0)),
    ("Leave", ["b2"], None), ("PickUp", ["b2"], None),
    ("GoTo", [], (-1000, -500, 90)), ("Push", ["d3"], (-1000, 500, 90)),
    ("GoTo", [], (1750, 1000, 0)), ("Leave", ["b2"], None),
    ("GoTo", [], (-1000, 500, 270)), ("Push", ["d3"], (-1000, 500, 270)),
    ("GoTo", [], (-998, -1251, 0)), ("PickUp", ["b1"], None),
    ("GoTo", [], (-1000, -500, 90)), ("Push", ["d3"], (-1000, 500, 90)),
    ("GoTo", [], (1650, 1000, 0)), ("Leave", ["b1"], None),
]

# A short valid plan: through d1, fetch b1 and put it down in Q_temp, step back.
SHORT = [
    ("GoTo", [], (-2000, -500, 0)), ("Push", ["d1"], (-1000, -500, 0)),
    ("GoTo", [], (1650, -1000, 0)), ("PickUp", ["b1"], None),
    ("GoTo", [], (-999, -1250, 0)), ("Leave", ["b1"], None),
    ("GoTo", [], (-1001, -1000, 0)),
]


# ---------------------------------------------------------------------------------------------
# the checker on hand-made plans


def test_the_checker_is_independent_of_the_compiler():
    """replay.py imports nothing of cosmop_lang but the scene model (no compiler, lowering,
    evaluator, plan extraction)."""
    import ast

    tree = ast.parse((Path(__file__).parent / "replay.py").read_text(encoding="utf-8"))
    modules = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    modules |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    ours = {m for m in modules if m.split(".")[0] == "cosmop_lang"}
    assert ours == {"cosmop_lang.scene.model"}, ours


def test_the_checker_accepts_a_short_valid_plan(scene):
    plan = build(scene, SHORT)
    assert check_plan(scene, None, plan) == []
    # with a 50 mm clearance the same plan comes too close to b1 and grips it without the gap
    strict = {v.rule for v in check_plan(scene, initial_from_scene(scene), plan, clearance=50)}
    assert {"GoTo.object", "PickUp.pose"} <= strict
    assert replay_states(initial_from_scene(scene), plan)[-1].objects["b1"].x == -749


# SHORT with a 50 mm gap at PickUp and Leave (and 50 mm from b1 after the Leave).
SHORT_GAP_50 = SHORT[:2] + [("GoTo", [], (1600, -1000, 0)), ("PickUp", ["b1"], None),
                            ("GoTo", [], (-999, -1250, 0)), ("Leave", ["b1"], None),
                            ("GoTo", [], (-1001, -1000, 0))]


def test_the_checker_follows_clearance_and_grip_gap(scene, tmp_path):
    """grip_gap follows clearance unless given (docs/primitives.md); the compiler agrees."""
    plan = build(scene, SHORT_GAP_50, grip_gap=50)
    assert plan[5]["objects"]["b1"]["x"] == -699
    assert check_plan(scene, None, plan, clearance=50) == []
    assert check_plan(scene, None, plan, clearance=0, grip_gap=50) == []
    assert rules(check_plan(scene, None, plan)) == {(4, "PickUp.pose"), (6, "Leave.place")}
    assert (4, "PickUp.pose") in rules(check_plan(scene, None, plan, clearance=50, grip_gap=0))
    assert compiler_accepts(scene, initial_from_scene(scene), plan, tmp_path, clearance=50)
    assert not compiler_accepts(scene, initial_from_scene(scene), plan, tmp_path)


def test_an_object_the_scene_starts_carrying(scene):
    """A replanning scene may start with an object carried (`objects[].carried`)."""
    import dataclasses

    held = dataclasses.replace(scene, objects=tuple(
        dataclasses.replace(b, carried=True) if b.name == "b1" else b for b in scene.objects))
    start = initial_from_scene(held)
    assert start["objects"]["b1"]["carried"] is True
    plan = build(held, [("GoTo", [], (-2000, -500, 0)), ("Leave", ["b1"], None)], start)
    assert check_plan(held, None, plan) == []
    assert rules(check_plan(scene, start, plan)) == {(0, "initial.objects")}


def test_the_papers_printed_plan_fails_only_at_its_18th_entry(scene):
    """As the issue says: entry 18 (action 17) is a Push that ends where it started; the GoTo
    after it then starts on the wrong side of wall o2. Corrected, the plan meets the task."""
    plan = build(scene, PAPER)
    found = check_plan(scene, None, plan)
    assert rules(found) == {(18, "Push.poses"), (19, "GoTo.obstacle")}, found
    fixed = copy.deepcopy(PAPER)
    fixed[17] = ("Push", ["d3"], (-1000, -500, 270))
    plan = build(scene, fixed)
    assert check_plan(scene, None, plan) == []
    assert goals_hold(replay_states(initial_from_scene(scene), plan)) == []


def _edit(plan, k, **fields):
    """Change step k's pose coordinates (x, y, heading) or an object's fields (b1_x=...)."""
    step = plan[k - 1]
    for key, value in fields.items():
        if key in ("x", "y", "heading"):
            step["pose"][["x", "y", "heading"].index(key)] = value
        else:
            name, field = key.split("_")
            step["objects"][name][field] = value


def _broken(scene, case):
    """(plan, initial, expected (step, rule), clearance) for one hand-broken plan."""
    init = initial_from_scene(scene)
    if case == "goto through the walls":
        actions = [("GoTo", [], (1650, -1000, 0))] + SHORT[3:]
        return build(scene, actions), init, (1, "GoTo.obstacle"), 0
    if case == "goto onto an object":
        plan = build(scene, SHORT[:2] + [("GoTo", [], (1800, -1000, 0))])
        return plan, init, (3, "GoTo.object"), 0
    if case == "goto out of the workspace":
        return build(scene, [("GoTo", [], (-2301, 0, 0))]), init, (1, "GoTo.workspace"), 0
    if case == "goto touching a wall, with clearance":
        return build(scene, [("GoTo", [], (-1700, -500, 0))]), init, (1, "GoTo.obstacle"), 50
    if case == "goto drops the object":
        plan = build(scene, SHORT)
        _edit(plan, 5, b1_carried=False)
        return plan, init, (5, "GoTo.carry_static"), 0
    if case == "object teleports":
        plan = build(scene, SHORT)
        _edit(plan, 3, b2_x=1999)
        return plan, init, (3, "carry.frame"), 0
    if case == "push from the wrong heading":
        plan = build(scene, [("GoTo", [], (-2000, -500, 90)), ("Push", ["d1"], (-1000, -500, 0))])
        return plan, init, (2, "Push.poses"), 0
    if case == "push to the wrong end":
        plan = build(scene, [("GoTo", [], (-2000, -500, 0)), ("Push", ["d1"], (-1000, -499, 0))])
        return plan, init, (2, "Push.poses"), 0
    if case == "push of an unknown door":
        plan = build(scene, [("GoTo", [], (-2000, -500, 0)), ("Push", ["d9"], (-1000, -500, 0))])
        return plan, init, (2, "primitive.unknown"), 0
    if case == "pickup one mm off":
        plan = build(scene, SHORT[:2] + [("GoTo", [], (1649, -1000, 0)), ("PickUp", ["b1"], None)])
        return plan, init, (4, "PickUp.pose"), 0
    if case == "pickup at heading 90":
        plan = build(scene, SHORT[:2] + [("GoTo", [], (1650, -1000, 90)), ("PickUp", ["b1"], None)])
        return plan, init, (4, "PickUp.heading"), 0
    if case == "pickup while moving":
        plan = build(scene, SHORT[:4])
        _edit(plan, 4, x=1600)
        return plan, init, (4, "PickUp.robot_static"), 0
    if case == "pickup of two objects":
        plan = build(scene, SHORT[:4] + [("GoTo", [], (1750, -1000, 0)), ("PickUp", ["b2"], None)])
        return plan, init, (6, "PickUp.free"), 0
    if case == "leave in the wrong place":
        plan = build(scene, SHORT)
        _edit(plan, 6, b1_x=-748)
        _edit(plan, 7, b1_x=-748)
        return plan, init, (6, "Leave.place"), 0
    if case == "leave onto the other object":
        actions = SHORT[:4] + [("GoTo", [], (1710, -1000, 0)), ("Leave", ["b1"], None)]
        return build(scene, actions), init, (6, "Leave.object"), 0
    if case == "leave at heading 180":
        actions = SHORT[:4] + [("GoTo", [], (-999, -1250, 180)), ("Leave", ["b1"], None)]
        return build(scene, actions), init, (6, "Leave.heading"), 0
    if case == "leave without carrying":
        actions = SHORT[:3] + [("Leave", ["b1"], None)]
        return build(scene, actions), init, (4, "Leave.carried"), 0
    if case == "leave onto a wall":
        # Start (check_initial=False) carrying b1 right of wall o1 at x = -1500: b1 lands on it.
        start = copy.deepcopy(init)
        start["pose"] = [-1750, -1250, 0]
        start["objects"]["b1"]["carried"] = True
        return build(scene, [("Leave", ["b1"], None)], start), start, (1, "Leave.obstacle"), 0
    if case == "fractional position":
        plan = build(scene, [("GoTo", [], (-2000, "-1001/2", 0))])
        return plan, init, (1, "integer"), 0
    if case == "wrong initial pose":
        start = copy.deepcopy(init)
        start["pose"] = [-2000, 0, 90]
        return build(scene, SHORT, start), start, (0, "initial.pose"), 0
    if case == "an object missing":
        plan = build(scene, SHORT)
        del plan[2]["objects"]["b2"]
        return plan, init, (3, "objects.names"), 0
    raise AssertionError(case)


BROKEN = [
    "goto through the walls", "goto onto an object", "goto out of the workspace",
    "goto touching a wall, with clearance", "goto drops the object", "object teleports",
    "push from the wrong heading", "push to the wrong end", "push of an unknown door",
    "pickup one mm off", "pickup at heading 90", "pickup while moving", "pickup of two objects",
    "leave in the wrong place", "leave onto the other object", "leave at heading 180",
    "leave without carrying", "leave onto a wall", "fractional position", "wrong initial pose",
    "an object missing",
]


@pytest.mark.parametrize("case", BROKEN)
def test_the_checker_catches_a_hand_broken_plan(scene, case):
    plan, initial, expected, clearance = _broken(scene, case)
    found = check_plan(scene, initial, plan, clearance=clearance,
                       check_initial=case != "leave onto a wall")
    assert expected in rules(found), [str(v) for v in found]
    if case == "goto touching a wall, with clearance":  # touching is fine without clearance
        assert check_plan(scene, initial, plan) == []


def test_the_checker_reads_exact_numbers(scene):
    """Reals come as ints, exact floats, decimal text or "p/q" strings; all compare exactly."""
    plan = build(scene, [("GoTo", [], (-2000, -500, "1/3")), ("GoTo", [], (-2000, -501, 0.5))])
    assert check_plan(scene, None, plan) == []
    states = replay_states(initial_from_scene(scene), plan)
    assert states[1].heading == Fraction(1, 3) and states[2].heading == Fraction(1, 2)


def pinned_spec(initial, plan) -> str:
    """A Clean Up spec whose only traces are `plan`: each instant's state and action fixed."""
    def state(k, st):
        pose, objs = st["pose"], st["objects"]
        parts = [f"x == {pose[0]}", f"y == {pose[1]}", f"heading == {pose[2]}"]
        for name, o in objs.items():
            parts += [f"bx[{name}] == {o['x']}", f"by[{name}] == {o['y']}",
                      ("" if o["carried"] else "!") + f"carried[{name}]"]
        return "X " * k + "(" + " & ".join(parts) + ")"

    lines = ["import cosmop", "scene world", f"spec {state(0, initial)}"]
    for k, step in enumerate(plan, 1):
        label = step["primitive"] + (f"[{', '.join(step['args'])}]" if step["args"] else "")
        lines.append(f"spec {'X ' * (k - 1)}(action == {label})")
        lines.append(f"spec {state(k, step)}")
    return "\n".join(lines) + "\n"


def compiler_accepts(scene, initial, plan, tmp_path, clearance=0) -> bool:
    """Whether the compiler (Python API) finds the pinned plan a trace of the library."""
    from cosmop_lang.compiler import load_program, solve

    path = tmp_path / "pinned.cltl"
    path.write_text(pinned_spec(initial, plan), encoding="utf-8")
    program = load_program(path, scene, {"clearance": clearance} if clearance else None)
    outcome = solve(program, len(plan), "yices")
    assert outcome.status in ("sat", "unsat"), outcome
    return outcome.status == "sat"


# Hand-broken plans the compiler can be asked about (not: one starting from a state that is not
# the scene's, one naming a door the scene lacks, which the compiler refuses before solving, and
# one leaving an object out of a state, which a pinned spec cannot say).
PINNABLE = [c for c in BROKEN if c not in ("leave onto a wall", "push of an unknown door",
                                          "an object missing")]


@pytest.mark.parametrize("case", PINNABLE)
def test_the_compiler_agrees_with_the_checker_on_a_broken_plan(scene, case, tmp_path):
    """Differential: pinned to a plan the checker rejects, the library is unsat."""
    plan, initial, _, clearance = _broken(scene, case)
    assert check_plan(scene, initial, plan, clearance=clearance) != []
    assert not compiler_accepts(scene, initial, plan, tmp_path, clearance)
    if clearance:  # and accepts it where the checker does, without clearance
        assert check_plan(scene, initial, plan) == []
        assert compiler_accepts(scene, initial, plan, tmp_path)


@pytest.mark.parametrize("which", ["short", "paper", "paper corrected"])
def test_the_compiler_agrees_with_the_checker_on_hand_plans(scene, which, tmp_path):
    actions = {"short": SHORT, "paper": PAPER,
               "paper corrected": PAPER[:17] + [("Push", ["d3"], (-1000, -500, 270))] + PAPER[18:]}
    plan = build(scene, actions[which])
    valid = check_plan(scene, None, plan) == []
    assert valid == (which != "paper")
    assert compiler_accepts(scene, initial_from_scene(scene), plan, tmp_path) == valid


# ---------------------------------------------------------------------------------------------
# the solver's plans


def solve_json(tmp: Path, *args: str) -> tuple[dict, dict]:
    """`cosmopc solve` on Clean Up with JSON output and --plan-out: (stdout JSON, plan file)."""
    plan_out = tmp / "plan.json"
    r = run_cli("solve", TASK, "--scene", SCENE_FILE, "--format", "json",
                "--plan-out", plan_out, *args)
    assert r.exit_code == 0, (r.stdout, r.stderr)
    out = json.loads(r.stdout)
    assert json.loads(plan_out.read_text(encoding="utf-8"))["plan"] == out["plan"]
    return out, load_plan_document(plan_out)


@pytest.fixture(scope="module", params=["z3", "yices"])
def at_24(request, tmp_path_factory):
    """K = 24 (the task's own bound) with each of two backends."""
    out, doc = solve_json(tmp_path_factory.mktemp("k24"), "--backend", request.param)
    assert out["backend"] == request.param
    return out, doc


@pytest.fixture(scope="module")
def auto_from_22(tmp_path_factory):
    return solve_json(tmp_path_factory.mktemp("auto"), "--bound", "auto", "--min-bound", "22")


@pytest.fixture(scope="module")
def clearance_50(tmp_path_factory):
    return solve_json(tmp_path_factory.mktemp("c50"), "--const", "clearance=50")


def assert_valid_cleanup_plan(scene, out, doc, clearance=0):
    assert out["status"] == "sat" and out["bound"] == 24 and doc["bound"] == 24
    assert len(out["plan"]) == 24
    assert doc["initial"]["pose"] == [-2000, 0, 0]
    violations = check_plan_document(scene, doc, clearance=clearance)
    assert violations == [], "\n".join(map(str, violations))
    states = replay_states(doc["initial"], doc["plan"])
    assert goals_hold(states) == []


def test_cleanup_solves_at_24_and_the_plan_replays(scene, at_24):
    out, doc = at_24
    assert_valid_cleanup_plan(scene, out, doc)
    # its plan is one the paper could print: every primitive kind used, both doors d1 and d3
    kinds = {(s["primitive"], tuple(s["args"])) for s in doc["plan"]}
    assert {("PickUp", ("b1",)), ("PickUp", ("b2",)), ("Leave", ("b1",)), ("Leave", ("b2",))} <= kinds


def test_the_checker_catches_a_solver_plan_nudged_by_one_mm(scene, at_24):
    """A GoTo ending 1 mm off the exact pose the next PickUp, Leave or Push needs is caught."""
    _, doc = at_24
    caught = 0
    for i in range(1, len(doc["plan"])):
        step, before = doc["plan"][i], doc["plan"][i - 1]
        if step["primitive"] == "GoTo" or before["primitive"] != "GoTo":
            continue
        broken = copy.deepcopy(doc)
        broken["plan"][i - 1]["pose"][0] += 1
        found = check_plan_document(scene, broken)
        assert any(v.step == i + 1 for v in found), (i + 1, step, [str(v) for v in found])
        caught += 1
    assert caught >= 8


def test_bound_auto_from_22_finds_24_with_22_and_23_unsat(scene, auto_from_22):
    out, doc = auto_from_22
    assert [(s["bound"], s["status"]) for s in out["search"]] == [
        (22, "unsat"), (23, "unsat"), (24, "sat")]
    assert_valid_cleanup_plan(scene, out, doc)


@pytest.mark.slow
def test_bound_auto_from_0_finds_24_with_every_smaller_k_unsat(scene, tmp_path):
    out, doc = solve_json(tmp_path, "--bound", "auto")
    assert [(s["bound"], s["status"]) for s in out["search"]] == [
        (k, "unsat") for k in range(24)] + [(24, "sat")]
    assert_valid_cleanup_plan(scene, out, doc)


def test_clearance_50_solves_at_24_and_the_plan_keeps_50_mm(scene, clearance_50):
    out, doc = clearance_50
    assert_valid_cleanup_plan(scene, out, doc, clearance=50)


def test_clearance_50_bound_auto_from_22_finds_24(scene, tmp_path):
    out, doc = solve_json(tmp_path, "--const", "clearance=50", "--bound", "auto",
                          "--min-bound", "22")
    assert [(s["bound"], s["status"]) for s in out["search"]] == [
        (22, "unsat"), (23, "unsat"), (24, "sat")]
    assert_valid_cleanup_plan(scene, out, doc, clearance=50)


@pytest.mark.slow
def test_clearance_50_bound_auto_from_0_finds_24(scene, tmp_path):
    out, doc = solve_json(tmp_path, "--const", "clearance=50", "--bound", "auto")
    assert [(s["bound"], s["status"]) for s in out["search"]] == [
        (k, "unsat") for k in range(24)] + [(24, "sat")]
    assert_valid_cleanup_plan(scene, out, doc, clearance=50)
