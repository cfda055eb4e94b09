"""Scene files express everything `cosmopc run` can: every robot limit, every behaviour of a
moving obstacle (parked included); bad runtime values are `FILE: error: ...` with exit 2."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import pytest
from conftest import run_cli

from cosmop_lang.errors import SceneError
from cosmop_lang.runtime import people as runtime_people
from cosmop_lang.runtime import robot as runtime_robot
from cosmop_lang.runtime.api import run_plan
from cosmop_lang.runtime.robot import RobotLimits, resolve_limits
from cosmop_lang.scene import load as scene_load
from cosmop_lang.scene.load import dumps_scene, load_scene, scene_from_dict

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "cleanup"
BASE = {"workspace": {"x": 0, "y": 0, "l": 5000}, "agent": {"l": 400},
        "robot": {"at": [-2000, 0, 0]}}


def scene_with(robot_limits=None, moving=None):
    data = json.loads(json.dumps(BASE))
    if robot_limits is not None:
        data["robot"]["limits"] = robot_limits
    if moving is not None:
        data["moving"] = moving
    return data


def test_the_loader_knows_every_limit_and_behaviour_of_the_runtime():
    assert set(scene_load.LIMITS) == set(RobotLimits.names())
    assert scene_load.LIMIT_ALIASES == runtime_robot.LIMIT_ALIASES
    assert set(scene_load.BEHAVIOURS) == set(runtime_people.BEHAVIOURS)
    non_negative = {n for n in RobotLimits.names() if n not in runtime_robot._POSITIVE}
    assert scene_load.LIMITS_NON_NEGATIVE == non_negative


def test_every_limit_given_in_the_scene_reaches_the_runtime():
    values = {"v_max": 700, "v_back": 0, "omega_max": 60, "accel": 400, "brake": 900,
              "alpha": 120, "cycle": 0.05, "grip_gap": 30, "grip_reach": 150}
    scene = scene_from_dict(scene_with(values))
    assert resolve_limits(scene.robot.limits, None) == RobotLimits(**values)


def test_the_papers_symbols_are_accepted_in_a_scene_too():
    scene = scene_from_dict(scene_with({"A": 300, "b": 600, "eps": 0.05, "omega": 45}))
    assert scene.robot.limits == {"accel": 300.0, "brake": 600.0, "cycle": 0.05,
                                  "omega_max": 45.0}


def test_a_limit_given_under_two_names_is_an_error():
    with pytest.raises(SceneError, match=r"robot\.limits\.A: 'A' is another name of 'accel'"):
        scene_from_dict(scene_with({"accel": 300, "A": 300}))


@pytest.mark.parametrize(
    ("limits", "message"),
    [
        ({"v_back": -1}, r"robot\.limits\.v_back: must be at least 0, got -1"),
        ({"grip_gap": -0.5}, r"robot\.limits\.grip_gap: must be at least 0"),
        ({"alpha": 0}, r"robot\.limits\.alpha: must be positive, got 0"),
        ({"grip_reach": "far"}, r"robot\.limits\.grip_reach: expected a number"),
        ({"v_max": 10**400},
         r"robot\.limits\.v_max: number out of range \(beyond 1e100\), got a 401-digit integer"),
    ],
)
def test_bad_limits_name_the_field(limits, message):
    with pytest.raises(SceneError, match=message):
        scene_from_dict(scene_with(limits))


def test_a_parked_person_in_a_scene_becomes_a_parked_person_of_the_runtime():
    scene = scene_from_dict(scene_with(moving=[
        {"name": "p", "at": [0, -500], "behaviour": "parked", "park_until": 25, "heading": 270},
        {"name": "q", "at": [0, 1500], "behaviour": "parked"},
    ]))
    p, q = (runtime_people.PersonSpec.from_moving(m) for m in scene.moving)
    assert (p.behaviour, p.park_until, p.heading) == ("parked", 25.0, 270.0)
    assert q.park_until == math.inf


def test_park_until_belongs_to_parked_people_only():
    with pytest.raises(SceneError, match=r"moving\[0\]\.park_until: only a parked"):
        scene_from_dict(scene_with(moving=[{"at": [0, 0], "park_until": 5}]))


@pytest.mark.parametrize("fmt", ["toml", "json"])
def test_runtime_fields_round_trip_through_a_file(tmp_path, fmt):
    scene = scene_from_dict(scene_with(
        {"v_back": 0, "alpha": 90, "grip_reach": 150.5},
        [{"name": "p", "at": [0, -500], "behaviour": "parked", "park_until": 12.5},
         {"name": "q", "at": [0, 1500], "behaviour": "parked"}]))
    path = tmp_path / f"scene.{fmt}"
    path.write_text(dumps_scene(scene, fmt), encoding="utf-8")
    again = load_scene(path)
    assert dataclasses.replace(again, name=scene.name) == scene


def test_a_person_parked_in_the_scene_file_stands_still_in_a_run():
    scene = scene_from_dict(scene_with(moving=[
        {"name": "p", "at": [1500, 1500], "behaviour": "parked", "park_until": 2}]))
    step = {"step": 1, "primitive": "GoTo", "args": [], "pose": [-1800, 0, 0], "objects": {}}
    result = run_plan(scene, [step])
    assert result.completed and result.violations == []
    start = result.log[0].people[0]
    at_1s = next(c for c in result.log if c.t >= 1.0).people[0]
    at_end = result.log[-1].people[0]
    assert start == at_1s == (1500.0, 1500.0)
    assert at_end != start or result.sim_time < 2.0


def _write_scene(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "scene.toml"
    base = (EXAMPLE / "scene.toml").read_text(encoding="utf-8")
    path.write_text(base.replace("at = [-2000, 0, 0]\n", "at = [-2000, 0, 0]\n" + text, 1),
                    encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("limits = { brake = nan }\n", "robot.limits.brake: expected a finite number"),
        ("limits = { accel = -500 }\n", "robot.limits.accel: must be positive"),
        ("limits = { v_back = -1 }\n", "robot.limits.v_back: must be at least 0"),
        ("limits = { cycle = inf }\n", "robot.limits.cycle: expected a finite number"),
        ("limits = { grip_gap = \"20\" }\n", "robot.limits.grip_gap: expected a number"),
        ("limits = { alpha = true }\n", "robot.limits.alpha: expected a number"),
        (f"limits = {{ v_max = 1{'0' * 400} }}\n", "robot.limits.v_max: number out of range"),
        ("limits = { vmax = 800 }\n", "robot.limits: unknown field 'vmax'"),
        ("\n[[moving]]\nat = [0, nan]\n", "moving[0].at[1] (y): expected a finite number"),
        (f"\n[[moving]]\nat = [1{'0' * 400}, 0]\n", "moving[0].at[0] (x): number out of range"),
        ("\n[[moving]]\nat = [0, 0]\nspeed = -1\n", "moving[0].speed: must be at least 0"),
        ("\n[[moving]]\nat = [0, 0]\nbehaviour = \"parked\"\npark_until = -1\n",
         "moving[0].park_until: must be at least 0"),
        ("\n[[moving]]\nat = [0, 0]\nradius = inf\n", "moving[0].radius: expected a finite number"),
    ],
)
def test_bad_runtime_values_in_a_scene_file_exit_2_with_the_file_named(tmp_path, text, field):
    scene = _write_scene(tmp_path, text)
    result = run_cli("run", EXAMPLE / "task.cltl", "--scene", scene)
    assert result.exit_code == 2, (result.stdout, result.stderr)
    assert result.stderr.startswith(f"{scene}: error: {field}"), result.stderr
    assert "Traceback" not in result.stderr + result.stdout
