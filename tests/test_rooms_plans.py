"""The rooms benchmark (paper §VI) end to end, checked by the independent replay checker.

`cosmopc example rooms --rooms N --size 32` writes an n x n grid of rooms (n² = N) and the task
"be in the centre square of the top-right room at the last instant" with the paper's bound
K = 6n - 4. Here: the checker accepts a hand-made plan of 4n - 3 steps (east along the bottom
row, north up the right column, a final GoTo) and catches broken ones; the solver's plans at
K = 6n - 4 (9 and 25 rooms; 49 behind `slow`) replay and end in the goal; `--bound auto` finds
4n - 3 with every smaller K unsat (9 rooms; 25 behind `slow`).
"""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import pytest
from conftest import run_cli
from replay import check_plan, check_plan_document, load_plan_document, replay_states

from cosmop_lang.scene.load import load_scene

SIZE_M = "32"
_GOAL = re.compile(
    r"spec last\((-?\d+) <= x <= (-?\d+) & (-?\d+) <= y <= (-?\d+)\)")


def write_rooms(rooms: int, out: Path, size_m: str = SIZE_M) -> tuple[Path, Path]:
    r = run_cli("example", "rooms", "--rooms", str(rooms), "--size", size_m, "-o", out)
    assert r.exit_code == 0, (r.stdout, r.stderr)
    return out / "task.cltl", out / "scene.toml"


def grid_side(rooms: int) -> int:
    n = round(rooms ** 0.5)
    assert n * n == rooms
    return n


def walls(scene):
    """x of the vertical walls and y of the horizontal ones, each sorted."""
    xs = sorted(o.p1[0] for o in scene.obstacles if o.p1[0] == o.p2[0])
    ys = sorted(o.p1[1] for o in scene.obstacles if o.p1[1] == o.p2[1])
    return xs, ys


def goal_of(task: Path) -> tuple[int, int, int, int]:
    """(xmin, xmax, ymin, ymax) of the task's goal region, read off its `spec last(...)`."""
    found = _GOAL.search(task.read_text(encoding="utf-8"))
    assert found, task.read_text(encoding="utf-8")
    return tuple(int(v) for v in found.groups())


def check_goal_region(scene, goal) -> None:
    """The goal is the centre square of the top-right room, of half its side (to 1 mm)."""
    xs, ys = walls(scene)
    w = scene.workspace
    right, top = w.x + w.l / 2, w.y + w.l / 2
    for (lo, hi), (a, b) in (((goal[0], goal[1]), (xs[-1], right)),
                             ((goal[2], goal[3]), (ys[-1], top))):
        centre, quarter = (a + b) / 2, (b - a) / 4
        assert abs(lo - (centre - quarter)) <= 1 and abs(hi - (centre + quarter)) <= 1


def in_goal(state, goal) -> bool:
    return goal[0] <= state.x <= goal[1] and goal[2] <= state.y <= goal[3]


def hand_plan(scene, n: int, goal) -> list[dict]:
    """4n - 3 steps: east through the doors of row 0, north through those of column n - 1, then
    a GoTo to the goal's centre. Poses come from the scene's doors (by their names)."""
    doors = {d.name: d for d in scene.doors}
    route = [doors[f"d_r0c{c}_r0c{c + 1}"] for c in range(n - 1)]
    route += [doors[f"d_r{r}c{n - 1}_r{r + 1}c{n - 1}"] for r in range(n - 1)]
    plan: list[dict] = []

    def add(prim, args, pose):
        plan.append({"step": len(plan) + 1, "primitive": prim, "args": args,
                     "pose": list(pose), "objects": {}})

    for d in route:
        add("GoTo", [], d.q1)
        add("Push", [d.name], (d.q2[0], d.q2[1], 0))
    add("GoTo", [], ((goal[0] + goal[1]) // 2, (goal[2] + goal[3]) // 2, 0))
    return plan


def solve_json(task: Path, scene_file: Path, tmp: Path, *args: str) -> tuple[dict, dict]:
    plan_out = tmp / "plan.json"
    r = run_cli("solve", task, "--scene", scene_file, "--format", "json",
                "--plan-out", plan_out, *args)
    assert r.exit_code == 0, (r.stdout, r.stderr)
    out = json.loads(r.stdout)
    assert json.loads(plan_out.read_text(encoding="utf-8"))["plan"] == out["plan"]
    return out, load_plan_document(plan_out)


def assert_valid_rooms_plan(scene, goal, out, doc, bound: int) -> None:
    assert out["status"] == "sat" and out["bound"] == bound and doc["bound"] == bound
    violations = check_plan_document(scene, doc)
    assert violations == [], "\n".join(map(str, violations))
    states = replay_states(doc["initial"], doc["plan"])
    assert in_goal(states[-1], goal), states[-1]
    # 2(n - 1) walls lie between start and goal: at least that many Pushes
    n = len(walls(scene)[0]) + 1
    assert sum(s["primitive"] == "Push" for s in doc["plan"]) >= 2 * (n - 1)


@pytest.fixture(scope="module")
def rooms9(tmp_path_factory):
    task, scene_file = write_rooms(9, tmp_path_factory.mktemp("rooms9"))
    return task, scene_file, load_scene(scene_file), goal_of(task)


# ---------------------------------------------------------------------------------------------
# the checker on hand-made rooms plans


@pytest.mark.parametrize("rooms", [9, 25, 81])
def test_a_hand_made_plan_of_4n_minus_3_steps_replays(tmp_path, rooms):
    task, scene_file = write_rooms(rooms, tmp_path)
    scene, goal, n = load_scene(scene_file), goal_of(task), grid_side(rooms)
    check_goal_region(scene, goal)
    assert f"bound {6 * n - 4}\n" in task.read_text(encoding="utf-8")
    plan = hand_plan(scene, n, goal)
    assert len(plan) == 4 * n - 3
    assert check_plan(scene, None, plan) == []
    assert in_goal(replay_states({"pose": list(scene.robot.at), "objects": {}}, plan)[-1], goal)


def _rules(found):
    return {(v.step, v.rule) for v in found}


def test_the_checker_catches_broken_rooms_plans(rooms9):
    _, _, scene, goal = rooms9
    plan = hand_plan(scene, 3, goal)
    # straight to the goal, through two walls
    direct = [dict(plan[-1], step=1)]
    assert _rules(check_plan(scene, None, direct)) == {(1, "GoTo.obstacle")}
    # the first GoTo skipped: the Push does not start at the door's pose
    skipped = [dict(s, step=i) for i, s in enumerate(plan[1:], 1)]
    assert (1, "Push.poses") in _rules(check_plan(scene, None, skipped))
    # arriving at the door facing the wrong way
    wrong = copy.deepcopy(plan)
    wrong[0]["pose"][2] = 90
    assert _rules(check_plan(scene, None, wrong)) == {(2, "Push.poses")}
    # a Push that stops half way, in the wall
    half = copy.deepcopy(plan)
    d = next(d for d in scene.doors if d.name == plan[1]["args"][0])
    half[1]["pose"][0] = (d.q1[0] + d.q2[0]) / 2
    found = _rules(check_plan(scene, None, half))
    assert (2, "Push.poses") in found and (3, "GoTo.obstacle") in found
    # the last GoTo 1 mm beyond the workspace border (and across the goal room's walls)
    out = copy.deepcopy(plan)
    out[-1]["pose"][:2] = [scene.workspace.l / 2 - 199, scene.workspace.l / 2 - 200]
    assert (len(plan), "GoTo.workspace") in _rules(check_plan(scene, None, out))
    # the door of another pair of rooms
    other = copy.deepcopy(plan)
    other[1]["args"] = ["d_r1c1_r1c2"]
    assert (2, "Push.poses") in _rules(check_plan(scene, None, other))


# ---------------------------------------------------------------------------------------------
# the solver's plans


def test_9_rooms_solve_at_6n_minus_4_and_the_plan_replays(rooms9, tmp_path):
    task, scene_file, scene, goal = rooms9
    out, doc = solve_json(task, scene_file, tmp_path)
    assert_valid_rooms_plan(scene, goal, out, doc, 14)


def test_9_rooms_bound_auto_finds_4n_minus_3_with_every_smaller_k_unsat(rooms9, tmp_path):
    task, scene_file, scene, goal = rooms9
    out, doc = solve_json(task, scene_file, tmp_path, "--bound", "auto")
    assert [(s["bound"], s["status"]) for s in out["search"]] == [
        (k, "unsat") for k in range(9)] + [(9, "sat")]
    assert_valid_rooms_plan(scene, goal, out, doc, 9)


def test_25_rooms_solve_at_6n_minus_4_and_the_plan_replays(tmp_path):
    task, scene_file = write_rooms(25, tmp_path)
    scene, goal = load_scene(scene_file), goal_of(task)
    out, doc = solve_json(task, scene_file, tmp_path)
    assert_valid_rooms_plan(scene, goal, out, doc, 26)


@pytest.mark.slow
def test_25_rooms_bound_auto_finds_4n_minus_3_with_every_smaller_k_unsat(tmp_path):
    task, scene_file = write_rooms(25, tmp_path)
    scene, goal = load_scene(scene_file), goal_of(task)
    out, doc = solve_json(task, scene_file, tmp_path, "--bound", "auto")
    assert [(s["bound"], s["status"]) for s in out["search"]] == [
        (k, "unsat") for k in range(17)] + [(17, "sat")]
    assert_valid_rooms_plan(scene, goal, out, doc, 17)


@pytest.mark.slow
def test_49_rooms_solve_at_6n_minus_4_and_the_plan_replays(tmp_path):
    task, scene_file = write_rooms(49, tmp_path)
    scene, goal = load_scene(scene_file), goal_of(task)
    out, doc = solve_json(task, scene_file, tmp_path)
    assert_valid_rooms_plan(scene, goal, out, doc, 38)


@pytest.mark.xfail(strict=True, reason=(
    "rooms generator: with rooms at most 2 m wide the door offset is side/4 (or side/2), so the "
    "last door's far pose lies on the edge of the goal square (or on the next door's pose) and "
    "no final GoTo is needed: the smallest K is below the 4n - 3 the generated task promises"))
def test_small_rooms_keep_the_promised_smallest_bound_4n_minus_3(tmp_path):
    """`cosmopc example rooms --rooms 9 --size 3.3`: task.cltl says the smallest K is 4n - 3 = 9;
    --bound auto finds 8, with a plan the checker accepts (GoTo, Push four times, no final
    GoTo: the last Push ends at x = 825, the goal's xmin)."""
    task, scene_file = write_rooms(9, tmp_path, size_m="3.3")
    scene, goal = load_scene(scene_file), goal_of(task)
    assert "the smallest is 4n - 3" in task.read_text(encoding="utf-8")
    out, doc = solve_json(task, scene_file, tmp_path, "--bound", "auto")
    assert check_plan_document(scene, doc) == []
    assert in_goal(replay_states(doc["initial"], doc["plan"])[-1], goal)
    assert out["bound"] == 4 * 3 - 3
