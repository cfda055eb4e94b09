"""A person parked on a waypoint forces a replan by the compiler, and the run still completes.

The Clean Up example is solved once; a scene file adds a `parked` person standing, for good, on
the spot where the plan first sets an object down in the temporary area. `cosmopc run` with that
plan and that scene: the step there is blocked, the real `CompilerReplanner` solves the task
again from the robot's state with the standing person as an obstacle, and the new plan puts
the object somewhere else and finishes the task.
"""

from __future__ import annotations

import dataclasses
import json
import math
from fractions import Fraction
from pathlib import Path

import pytest
from conftest import run_cli

from cosmop_lang.compiler import load_program, solve
from cosmop_lang.model.planfile import plan_document
from cosmop_lang.run import RUN_CONSTS, CompilerReplanner, goto_can_leave, person_obstacle
from cosmop_lang.runtime import NoPlan
from cosmop_lang.scene.load import dumps_scene, load_scene
from cosmop_lang.scene.model import MovingObstacle
from cosmop_lang.source import Source

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "cleanup"


@pytest.fixture(scope="module")
def parked_run(tmp_path_factory):
    """(plan steps, the parked person's spot, the run's log) for `cosmopc run` with a parked
    person on the first Leave's waypoint."""
    folder = tmp_path_factory.mktemp("parked")
    scene = load_scene(EXAMPLE / "scene.toml")
    program = load_program(EXAMPLE / "task.cltl", scene, dict(RUN_CONSTS))
    outcome = solve(program)
    assert outcome.status == "sat", outcome.reason
    plan = outcome.plan
    plan_path = folder / "plan.json"
    plan_path.write_text(json.dumps(plan_document(program, outcome.states, plan)), encoding="utf-8")
    leave = next(i for i, s in enumerate(plan) if s["primitive"] == "Leave")
    spot = tuple(float(Fraction(v)) for v in plan[leave - 1]["pose"][:2])  # the Go To there
    parker = MovingObstacle("parker", spot, speed=500.0, behaviour="parked", heading=270.0)
    scene_path = folder / "scene.toml"
    scene_path.write_text(dumps_scene(dataclasses.replace(scene, moving=(parker,))),
                          encoding="utf-8")
    log_path = folder / "run.json"
    result = run_cli("run", EXAMPLE / "task.cltl", "--scene", scene_path, "--plan", plan_path,
                     "--log", log_path)
    return plan, leave, spot, result, json.loads(log_path.read_text(encoding="utf-8"))


def test_the_parked_person_blocks_the_step_and_the_compiler_replans(parked_run):
    _plan, leave, _spot, result, log = parked_run
    assert result.exit_code == 0, (result.stdout, result.stderr)
    assert log["completed"] is True and log["violations"] == []
    first = log["replans"][0]
    assert first["step"] == leave  # the Go To before the Leave (steps count from 1)
    assert "parker stands on the waypoint" in first["reason"]
    assert [p["name"] for p in first["blocking"]] == ["parker"]
    assert first["new_steps"] and not first["rejected"]


def test_the_new_plan_sets_the_object_down_elsewhere(parked_run):
    plan, leave, spot, _result, log = parked_run
    name = plan[leave]["args"][0]
    blocked = [s for s in log["steps"] if s["status"] == "blocked"]
    assert [s["step"] for s in blocked] == [leave]
    # after the replan, the first Leave of that object is done from somewhere else
    later = [s for s in log["steps"] if s["start"] >= blocked[0]["end"]]
    put = next(s for s in later if s["primitive"] == "Leave" and s["args"] == [name])
    assert put["status"] == "done"
    assert math.hypot(put["pose"][0] - spot[0], put["pose"][1] - spot[1]) > 250.0
    assert log["steps"][-1]["status"] == "done"


def test_standing_people_are_obstacles_and_walkers_are_not():
    spec = Source.from_file(EXAMPLE / "task.cltl")
    scene = load_scene(EXAMPLE / "scene.toml")
    replanner = CompilerReplanner(spec, scene, dict(RUN_CONSTS), 24, None, None)
    state = {"pose": [-2000.0, 0.0, 0.0], "objects": {}, "step": 1}
    standing = {"name": "a", "x": 0.0, "y": -1500.0, "radius": 250.0, "speed": 0.0}
    walking = {"name": "b", "x": 1000.0, "y": -1500.0, "radius": 250.0, "speed": 600.0}
    on_robot = {"name": "c", "x": -1900.0, "y": 100.0, "radius": 250.0, "speed": 0.0}
    tiers = replanner.obstacle_tiers(state, {"blocking": [standing, walking, on_robot]},
                                     Fraction(40))
    assert tiers == [("standing people", [standing]), ("none", [])]
    assert replanner.obstacle_tiers(state, {"blocking": [walking]}, Fraction(40)) == [("none", [])]


def test_a_person_by_the_only_door_does_not_make_the_replan_unsat():
    """The bug of `cosmopc run ... --humans 6 --seed 2`: a person walking by d3's pose (the way
    out of the lower right room for both d1 and d3) was taken for a wall, and every bound was
    unsat. Walkers are no obstacles now; a standing one there makes the scene unsat, and the
    replanner falls back to the scene without people."""
    spec = Source.from_file(EXAMPLE / "task.cltl")
    scene = load_scene(EXAMPLE / "scene.toml")
    state = {"pose": [-1094.8, -1000.0, 68.4], "step": 10, "start_pose": [1710.0, -1000.0, 0.0],
             "objects": {"b1": {"x": -500.0, "y": -1290.0, "carried": False},
                         "b2": {"x": -1094.8, "y": -1000.0, "carried": True}},
             "remaining": [{}] * 15}
    # by (-1000, -500), the pose of both d1 and d3, and clear of the robot's own Go To box
    by_the_door = {"name": "person6", "x": -800.0, "y": -300.0, "radius": 250.0, "speed": 650.0,
                   "on_waypoint": False}
    # a bound of 14 keeps the unsat scan short (13..22); the task needs 15 steps from here
    replanner = CompilerReplanner(spec, scene, dict(RUN_CONSTS), 14, None, None)
    steps = replanner(state, {"reason": "timeout", "blocking": [by_the_door]})
    assert steps is not None and [s["step"] for s in steps] == list(range(10, 25))
    assert [(e["obstacles"], e["status"]) for e in replanner.log] == [("none", "sat")]
    standing = dict(by_the_door, speed=0.0)
    replanner = CompilerReplanner(spec, scene, dict(RUN_CONSTS), 14, None, None)
    assert replanner(state, {"reason": "timeout", "blocking": [standing]}) is not None
    assert [(e["obstacles"], e["status"]) for e in replanner.log] == [
        ("standing people", "unsat"), ("none", "sat")]


def test_a_start_next_to_a_wall_is_snapped_to_where_go_to_can_leave():
    scene = load_scene(EXAMPLE / "scene.toml")
    spec = Source.from_file(EXAMPLE / "task.cltl")
    replanner = CompilerReplanner(spec, scene, dict(RUN_CONSTS), 24, None, None)
    # 30 mm from the wall o1 (x = -1500), with a clearance of 40: Go To's margin is 200 + 40 mm
    state = {"pose": [-1270.0, -1000.0, 0.0], "objects": {
        "b1": {"x": 1900.0, "y": -1000.0, "carried": False},
        "b2": {"x": 2000.0, "y": -1000.0, "carried": False}}}
    now = replanner.scene_now(state, {})
    assert not goto_can_leave(now, -1270, -1000, Fraction(40))
    start = replanner.start_for(now, state, Fraction(40))
    assert start is not None and start.how == "snapped"
    assert start.pose[:2] == (Fraction(-1260), Fraction(-1000))


def test_a_person_becomes_the_square_around_their_disc():
    # rounded outwards, so that the square holds the whole disc
    o = person_obstacle("p", {"x": 100.4, "y": -50.0, "radius": 250.0})
    assert (o.p1, o.p2) == ((-150, -300), (351, 200))
    # grown by the distance the controller keeps from people (the supervisor reports it)
    o = person_obstacle("p", {"x": 100.4, "y": -50.0, "radius": 250.0, "keep": 115.0})
    assert (o.p1, o.p2) == ((-265, -415), (466, 315))


def test_a_person_standing_on_the_waypoint_by_the_only_door_means_no_plan():
    """Standing on the failed step's waypoint, where every plan has to go: the replanner says
    so at once instead of retrying (`NoPlan`, the run stops with the reason)."""
    spec = Source.from_file(EXAMPLE / "task.cltl")
    scene = load_scene(EXAMPLE / "scene.toml")
    state = {"pose": [-1094.8, -1000.0, 68.4], "step": 10, "start_pose": [1710.0, -1000.0, 0.0],
             "objects": {"b1": {"x": -500.0, "y": -1290.0, "carried": False},
                         "b2": {"x": -1094.8, "y": -1000.0, "carried": True}},
             "remaining": [{}] * 15}
    standing = {"name": "person6", "x": -800.0, "y": -300.0, "radius": 250.0, "speed": 0.0,
                "on_waypoint": True}
    replanner = CompilerReplanner(spec, scene, dict(RUN_CONSTS), 14, None, None)
    answer = replanner(state, {"reason": "blocked: person6 stands on the waypoint",
                               "failed_step": {"pose": [-1000.0, -500.0, 90.0]},
                               "blocking": [standing]})
    assert answer == NoPlan("no plan avoids the person at (-800, -300)")


def test_a_plan_already_tried_is_no_plan():
    spec = Source.from_file(EXAMPLE / "task.cltl")
    scene = load_scene(EXAMPLE / "scene.toml")
    state = {"pose": [-2000.0, 0.0, 0.0], "step": 1, "remaining": [{}] * 20,
             "objects": {"b1": {"x": 1900.0, "y": -1000.0, "carried": False},
                         "b2": {"x": 2000.0, "y": -1000.0, "carried": False}}}
    # standing far from every way the task takes: an obstacle, but not in the way
    bystander = {"name": "p", "x": 2000.0, "y": 2000.0, "radius": 250.0, "speed": 0.0}
    update = {"reason": "timeout: not there after 90 s", "blocking": [bystander],
              "failed_step": {"pose": [-1000.0, -500.0, 0.0]}}
    replanner = CompilerReplanner(spec, scene, dict(RUN_CONSTS), 24, None, None)
    steps = replanner(state, update)
    assert isinstance(steps, list) and steps
    # the same step failed again, the robot where it was: the solver's answer is the same
    again = replanner(state, update)
    assert again == NoPlan("no plan avoids the person at (2000, 2000)")
    assert replanner.log[-1]["status"] == "already tried"


def test_a_person_51_mm_from_the_footprint_is_not_on_the_robot():
    spec = Source.from_file(EXAMPLE / "task.cltl")
    scene = load_scene(EXAMPLE / "scene.toml")
    replanner = CompilerReplanner(spec, scene, dict(RUN_CONSTS), 24, None, None)
    state = {"pose": [-2000.0, 0.0, 0.0], "objects": {}, "step": 1}
    near = {"name": "n", "x": -2000.0 + 200 + 51 + 250, "y": 0.0, "radius": 250.0, "speed": 0.0}
    touching = dict(near, name="t", x=-2000.0 + 200 + 250)
    tiers = replanner.obstacle_tiers(state, {"blocking": [near, touching]}, Fraction(100))
    assert tiers == [("standing people", [near]), ("none", [])]
