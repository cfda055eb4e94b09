"""Plan files: loading, and every way a plan can be malformed or not fit the scene."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cosmop_lang.errors import FileError, PlanError
from cosmop_lang.runtime.api import load_plan, run_plan
from cosmop_lang.runtime.demo import clean_up_plan, clean_up_scene

SCENE = clean_up_scene()


def plan_document() -> dict:
    return {
        "format": "cosmop-plan/1",
        "spec": "clean-up.cltl",
        "scene": "clean-up.toml",
        "bound": 24,
        "initial": {
            "pose": [-2000, 0, 0],
            "objects": {
                "b1": {"x": 1900, "y": -1000, "carried": False},
                "b2": {"x": 2000, "y": -1000, "carried": False},
            },
        },
        "plan": [s.to_dict() for s in clean_up_plan()],
    }


def write(tmp_path, doc, name="plan.json") -> str:
    p = tmp_path / name
    p.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return str(p)


def error_for(tmp_path, doc) -> PlanError:
    with pytest.raises(PlanError) as e:
        load_plan(write(tmp_path, doc), SCENE)
    return e.value


def test_a_good_plan_loads_and_runs(tmp_path):
    plan = load_plan(write(tmp_path, plan_document()), SCENE)
    assert [s.primitive for s in plan.steps][:4] == ["GoTo", "Push", "GoTo", "PickUp"]
    assert plan.steps == tuple(clean_up_plan())
    assert plan.bound == 24 and plan.initial_pose == (-2000.0, 0.0, 0.0)
    result = run_plan(SCENE, plan.steps[:2], initial=plan)
    assert result.completed


def test_malformed_json(tmp_path):
    err = error_for(tmp_path, '{"format": "cosmop-plan/1", "plan": [')
    assert "not valid JSON" in err.message and "line 1" in err.message
    assert err.path.endswith("plan.json")


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(FileError, match="no such file"):
        load_plan(tmp_path / "nope.json", SCENE)
    with pytest.raises(FileError, match="directory"):
        load_plan(tmp_path, SCENE)


def test_the_top_level_must_be_a_cosmop_plan(tmp_path):
    assert "JSON object" in error_for(tmp_path, "[1, 2]").message
    doc = plan_document()
    doc["format"] = "cosmop-plan/9"
    assert "format" in error_for(tmp_path, doc).message
    for key in ("format", "bound", "initial", "plan"):
        doc = plan_document()
        del doc[key]
        assert f"missing key {key!r}" in error_for(tmp_path, doc).message


def test_more_steps_than_the_bound(tmp_path):
    doc = plan_document()
    doc["bound"] = 3
    assert "bound 3" in error_for(tmp_path, doc).message


def edited(path: str, value) -> dict:
    """The plan document with the field at `path` (e.g. 'plan.2.pose') set to `value`, or
    deleted when value is DELETE."""
    doc = plan_document()
    *parents, last = path.split(".")
    node = doc
    for p in parents:
        node = node[int(p)] if isinstance(node, list) else node[p]
    key = int(last) if isinstance(node, list) else last
    if value is DELETE:
        del node[key]
    else:
        node[key] = value
    return doc


DELETE = object()


@pytest.mark.parametrize(
    ("path", "value", "words"),
    [
        ("plan.2.pose", DELETE, ["step 3", "missing field 'pose'"]),
        ("plan.2.pose", [1650, -1000], ["step 3 (GoTo)", "'pose'", "[x, y, heading]"]),
        ("plan.2.pose.0", "east", ["step 3 (GoTo)", "'pose'[0]", "number"]),
        ("plan.2.pose.1", float("nan"), ["step 3 (GoTo)", "'pose'[1]", "finite"]),
        ("plan.0.primitive", "Fly", ["step 1", "unknown primitive 'Fly'"]),
        ("plan.1.args", [], ["step 2 (Push)", "takes 1 argument"]),
        ("plan.1.args", ["d9"], ["step 2 (Push)", "unknown door 'd9'"]),
        ("plan.3.args", ["b7"], ["step 4 (PickUp)", "unknown object 'b7'"]),
        ("plan.3.step", 9, ["step 4", "expected 4"]),
        ("plan.3.step", True, ["step 4", "integer"]),
        ("plan.0.objects.b1.carried", "no", ["step 1", "'carried'", "true or false"]),
        ("plan.0.objects.b1", DELETE, ["step 1", "missing object 'b1'"]),
        (
            "plan.0.objects.b9",
            {"x": 0, "y": 0, "carried": False},
            ["step 1", "unknown object 'b9'"],
        ),
        ("initial.pose.2", float("inf"), ["initial", "'pose'[2]", "finite"]),
        ("bound", -1, ["'bound'", "non-negative integer"]),
    ],
)
def test_each_bad_field_is_named(tmp_path, path, value, words):
    message = error_for(tmp_path, edited(path, value)).message
    for w in words:
        assert w in message, message


def test_nan_written_as_json_nan_is_refused(tmp_path):
    text = json.dumps(plan_document()).replace(
        '"pose": [-2000.0, -500.0, 0.0]', '"pose": [NaN, -500.0, 0.0]', 1
    )
    assert "NaN" in text
    message = error_for(tmp_path, text).message
    assert "step 1 (GoTo)" in message and "finite" in message


def test_a_push_must_start_on_one_of_its_door_poses(tmp_path):
    doc = plan_document()
    doc["plan"][0]["pose"] = [-2000, -400, 0]  # 100 mm off d1.q1
    message = error_for(tmp_path, doc).message
    assert "step 2 (Push)" in message and "not one of its door poses" in message
    assert "(-2000, -500, 0)" in message


def test_a_push_must_end_on_the_other_door_pose(tmp_path):
    doc = plan_document()
    doc["plan"][1]["pose"] = [-1000, -300, 0]
    message = error_for(tmp_path, doc).message
    assert "step 2 (Push)" in message and "ends at (-1000, -500)" in message


def test_a_push_with_the_wrong_heading_is_not_at_the_door_pose(tmp_path):
    doc = plan_document()
    doc["plan"][0]["pose"] = [-2000, -500, 90]
    assert "not one of its door poses" in error_for(tmp_path, doc).message


def test_pick_up_needs_the_robot_in_front_of_the_object(tmp_path):
    for pose in ([1700, -1000, 0], [1650, -900, 0]):  # too close (inside it), beside it
        doc = plan_document()
        doc["plan"][2]["pose"] = pose
        doc["plan"][3]["pose"] = pose
        message = error_for(tmp_path, doc).message
        assert "step 4 (PickUp)" in message and "(1650, -1000, 0) or farther back" in message


def test_a_plan_may_leave_a_grip_gap(tmp_path):
    """The library's grip_gap constant: PickUp stands farther back, Leave puts farther ahead."""
    doc = plan_document()
    for k in (2, 3):
        doc["plan"][k]["pose"] = [1610, -1000, 0]
    doc["plan"][5]["objects"]["b1"]["x"] = -610  # the robot at x = -900 puts it 40 mm farther
    for later in doc["plan"][6:]:
        later["objects"]["b1"]["x"] = -610
    doc["plan"][6]["pose"] = [-1040, -1200, 0]  # and the next leg keeps clear of it
    plan = load_plan(write(tmp_path, doc), SCENE)
    assert plan.steps[3].pose == (1610.0, -1000.0, 0.0)


def test_pick_up_and_leave_keep_the_robot_still(tmp_path):
    doc = plan_document()
    doc["plan"][3]["pose"] = [1700, -1000, 0]
    assert "does not move" in error_for(tmp_path, doc).message


def test_leave_needs_the_object_carried(tmp_path):
    doc = plan_document()
    doc["plan"][5]["args"] = ["b2"]  # step 6 leaves b1, which it carries; b2 it does not
    message = error_for(tmp_path, doc).message
    assert "step 6 (Leave)" in message and "does not carry b2" in message


def test_object_states_must_follow_from_the_primitives(tmp_path):
    doc = plan_document()
    del doc["plan"][3]  # drop PickUp b1: b1 turns up carried after a GoTo
    for k, s in enumerate(doc["plan"], start=1):
        s["step"] = k
    message = error_for(tmp_path, doc).message
    assert "step 4 (GoTo)" in message and "b1" in message and "carried" in message


def test_leave_puts_the_object_in_front_of_the_robot(tmp_path):
    doc = plan_document()
    doc["plan"][5]["objects"]["b1"]["x"] = -700  # the robot at x = -900 reaches -650 at least
    message = error_for(tmp_path, doc).message
    assert "step 6 (Leave)" in message and "(-650, -1750) or farther ahead" in message


def test_poses_must_fit_the_workspace(tmp_path):
    doc = plan_document()
    doc["plan"][0]["pose"] = [-2400, -500, 0]
    assert "inside the workspace" in error_for(tmp_path, doc).message


def test_run_plan_checks_steps_too():
    steps = [s.to_dict() for s in clean_up_plan()]
    steps[1]["args"] = ["d7"]
    with pytest.raises(PlanError, match="unknown door 'd7'"):
        run_plan(SCENE, steps)


def test_exact_fractions_as_the_solver_writes_them_are_numbers(tmp_path):
    doc = plan_document()
    doc["plan"][2]["pose"] = ["3300/2", -1000, "0/1"]
    plan = load_plan(write(tmp_path, doc), SCENE)
    assert plan.steps[2].pose == (1650.0, -1000.0, 0.0)
    doc["plan"][2]["pose"] = ["3300/0", -1000, 0]
    assert "'pose'[0] must be a number" in error_for(tmp_path, doc).message


@pytest.mark.parametrize("digits", [401, 5000])
def test_a_whole_number_past_float_range_is_a_plan_error(tmp_path, digits):
    # 401 digits: float() overflows; 5000: past Python's digit limit for reading an int
    doc = plan_document()
    doc["plan"][0]["pose"][0] = "@@"
    text = json.dumps(doc).replace('"@@"', "9" * digits)
    path = tmp_path / "plan.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(PlanError) as e:
        load_plan(path, SCENE)
    assert "too large" in e.value.message or "too long" in e.value.message


def one_goto(x: float, y: float) -> dict:
    doc = plan_document()
    doc["plan"] = [dict(doc["plan"][0], pose=[x, y, 0])]
    return doc


def test_a_waypoint_inside_a_wall_is_a_plan_error_naming_the_step_and_the_wall(tmp_path):
    e = error_for(tmp_path, one_goto(-1550, -1000))
    assert e.message == (
        "step 1 (GoTo): field 'pose': the robot at (-1550, -1000) overlaps the obstacle o1"
    )
    assert e.path.endswith("plan.json")


def test_a_leg_through_a_wall_is_a_plan_error(tmp_path):
    # from the start (-2000, 0) to the lower right room: both ends clear, the leg through o1
    e = error_for(tmp_path, one_goto(-1000, -1000))
    assert e.message == (
        "step 1 (GoTo): the straight leg from (-2000, 0) to (-1000, -1000) passes through the "
        "obstacle o1"
    )


def test_touching_a_wall_is_allowed(tmp_path):
    # the square's side on o1 (x = -1500) and on o2 (y = 0): a plan made with clearance 0
    plan = load_plan(write(tmp_path, one_goto(-1700, -200)), SCENE)
    assert plan.steps[0].pose[:2] == (-1700.0, -200.0)


def test_a_malformed_plan_through_a_wall_exits_2(tmp_path):
    from conftest import run_cli

    path = write(tmp_path, one_goto(-1550, -1000))
    ex = Path(__file__).resolve().parent.parent / "examples" / "cleanup"
    result = run_cli("run", ex / "task.cltl", "--scene", ex / "scene.toml",
                     "--plan", path)
    assert result.exit_code == 2, result.stderr
    assert "overlaps the obstacle o1" in result.stderr
