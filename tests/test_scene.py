"""Scene files: the schema in TOML and JSON, exact numbers, and every validation message."""

from __future__ import annotations

import copy
import json
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest

from cosmop_lang.errors import FileError, SceneError
from cosmop_lang.scene.cleanup import cleanup_scene, cleanup_scene_path
from cosmop_lang.scene.load import (
    RESERVED,
    dump_scene,
    dumps_scene,
    load_scene,
    scene_from_dict,
    scene_to_dict,
)
from cosmop_lang.scene.model import Door, MovingObstacle, Object, Obstacle, Scene

F = Fraction

BASE: dict[str, Any] = {
    "workspace": {"x": 0, "y": 0, "l": 5000},
    "agent": {"l": 400},
    "robot": {"at": [-2000, 0, 0]},
    "obstacles": [{"p1": [-1500, -2500], "p2": [-1500, 2500]}],
    "doors": [
        {"q1": [-2000, -500, 0], "q2": [-1000, -500, 180]},
        {"q1": [-2000, 1000, 0], "q2": [-1000, 1000, 180]},
        {"q1": [-1000, 500, 270], "q2": [-1000, -500, 90]},
    ],
    "objects": [{"l": 100, "at": [1900, -1000]}],
}


def base() -> dict[str, Any]:
    return copy.deepcopy(BASE)


def error_of(data: Any, name: str = "scene.toml") -> SceneError:
    with pytest.raises(SceneError) as info:
        scene_from_dict(data, name)
    return info.value


def write(path: Path, text: str | bytes) -> Path:
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


# --- the Clean Up scene ---------------------------------------------------------------------


def test_cleanup_scene_holds_the_papers_example_1():
    s = cleanup_scene()
    assert (s.workspace.x, s.workspace.y, s.workspace.l) == (0, 0, 5000)
    assert s.agent.l == 400
    assert s.robot.at == (-2000, 0, 0)
    assert s.obstacles == (
        Obstacle("o1", (F(-1500), F(-2500)), (F(-1500), F(2500))),
        Obstacle("o2", (F(-1500), F(0)), (F(2500), F(0))),
    )
    assert s.doors == (
        Door("d1", (F(-2000), F(-500), F(0)), (F(-1000), F(-500), F(180))),
        Door("d2", (F(-2000), F(1000), F(0)), (F(-1000), F(1000), F(180))),
        Door("d3", (F(-1000), F(500), F(270)), (F(-1000), F(-500), F(90))),
    )
    assert s.objects == (
        Object("b1", F(100), (F(1900), F(-1000))),
        Object("b2", F(100), (F(2000), F(-1000))),
    )
    assert s.moving == ()
    assert s.name == str(cleanup_scene_path())


def test_every_number_is_a_fraction():
    s = cleanup_scene()
    numbers = [s.workspace.x, s.workspace.l, s.agent.l, *s.robot.at, *s.obstacles[0].p1]
    numbers += [*s.doors[2].q1, s.objects[0].l, *s.objects[0].at]
    assert all(type(v) is Fraction for v in numbers)


# --- formats --------------------------------------------------------------------------------


def test_toml_and_json_files_of_one_scene_load_equal(tmp_path):
    toml = load_scene(cleanup_scene_path())
    (tmp_path / "scene.json").write_text(dumps_scene(toml, "json"))
    loaded = load_scene(tmp_path / "scene.json")
    assert loaded == Scene(**{**toml.__dict__, "name": str(tmp_path / "scene.json")})


def test_a_hand_written_json_file_loads(tmp_path):
    path = write(tmp_path / "s.json", json.dumps(BASE))
    scene = load_scene(path)
    assert [d.name for d in scene.doors] == ["d1", "d2", "d3"]
    assert scene.objects[0].at == (1900, -1000)


@pytest.mark.parametrize("suffix", [".toml", ".json", ".TOML"])
def test_dump_then_load_gives_the_same_scene(tmp_path, suffix):
    scene = cleanup_scene()
    path = tmp_path / f"copy{suffix}"
    dump_scene(scene, path)
    assert scene_to_dict(load_scene(path)) == scene_to_dict(scene)


def test_round_trip_keeps_moving_obstacles_and_limits(tmp_path):
    data = base()
    data["robot"]["limits"] = {"v_max": 800, "omega_max": 1.5, "accel": 400, "brake": 600}
    data["moving"] = [{"at": [0, 0]}, {"name": "walker", "at": [1, 2.5], "behaviour": "random"}]
    scene = scene_from_dict(data, "x.toml")
    for name in ("a.toml", "a.json"):
        dump_scene(scene, tmp_path / name)
        again = load_scene(tmp_path / name)
        assert again.moving == scene.moving and again.robot.limits == scene.robot.limits


def test_decimals_stay_exact_in_toml_json_and_python(tmp_path):
    toml = write(
        tmp_path / "a.toml",
        "[workspace]\nx = 0.1\ny = 1e-3\nl = 2_500.5\n"
        "[agent]\nl = 400\n[robot]\nat = [0.3, 0, 0]\n",
    )
    s = load_scene(toml)
    assert (s.workspace.x, s.workspace.y, s.workspace.l) == (F(1, 10), F(1, 1000), F(5001, 2))
    assert s.robot.at[0] == F(3, 10)
    data = {
        "workspace": {"x": 0.1, "y": 0, "l": 1},
        "agent": {"l": 0.4},
        "robot": {"at": [0, 0, 0]},
    }
    assert load_scene(write(tmp_path / "a.json", json.dumps(data))).workspace.x == F(1, 10)
    assert scene_from_dict(data).agent.l == F(2, 5)


def test_default_names_number_entries_from_one_per_kind():
    data = base()
    data["moving"] = [{"at": [0, 0]}, {"at": [1, 1]}]
    s = scene_from_dict(data)
    assert [o.name for o in s.obstacles] == ["o1"]
    assert [d.name for d in s.doors] == ["d1", "d2", "d3"]
    assert [b.name for b in s.objects] == ["b1"]
    assert [h.name for h in s.moving] == ["h1", "h2"]


def test_moving_obstacles_take_defaults_and_floats():
    data = base()
    data["moving"] = [
        {
            "name": "alice",
            "at": [100, 200],
            "speed": 0,
            "heading": 90,
            "behaviour": "crossing",
            "radius": 300,
        }
    ]
    (h,) = scene_from_dict(data).moving
    assert h == MovingObstacle("alice", (100.0, 200.0), 0.0, 300.0, "crossing", 90.0)
    data["moving"] = [{"at": [0, 0]}]
    assert scene_from_dict(data).moving[0] == MovingObstacle("h1", (0.0, 0.0))


def test_sections_with_no_entries_may_be_left_out():
    s = scene_from_dict({k: BASE[k] for k in ("workspace", "agent", "robot")})
    assert s.obstacles == s.doors == s.objects == s.moving == ()


def test_a_number_with_no_exact_decimal_cannot_be_written():
    s = scene_from_dict({**base(), "agent": {"l": F(1, 3)}}, "x.toml")
    with pytest.raises(SceneError, match=r"agent.l: 1/3 has no exact decimal form"):
        dumps_scene(s)


def test_reserved_words_are_the_language_keywords():
    assert {"G", "F", "X", "wX", "forall", "scene", "primitive", "true", "last"} <= RESERVED
    assert "o1" not in RESERVED and "d1" not in RESERVED


# --- validation messages --------------------------------------------------------------------


def mutate(path: str, value: Any) -> dict[str, Any]:
    """BASE with the field at `path` (dots and [i]) set to `value` (or removed for DELETE)."""
    data = base()
    *parents, last = path.replace("[", ".").replace("]", "").split(".")
    node: Any = data
    for key in parents:
        node = node[int(key)] if key.isdigit() else node[key]
    key: Any = int(last) if last.isdigit() else last
    if value is DELETE:
        del node[key]
    else:
        node[key] = value
    return data


DELETE = object()

MESSAGES = [
    ("doors[2].q1", [-1000, 500], "doors[2].q1: expected 3 numbers [x, y, heading], got 2"),
    ("doors[0].q2", "x", 'doors[0].q2: expected 3 numbers [x, y, heading], got "x" (a string)'),
    ("obstacles[0].p1", [1, 2, 3], "obstacles[0].p1: expected 2 numbers [x, y], got 3"),
    ("objects[0].at", {"x": 1}, "objects[0].at: expected 2 numbers [x, y], got a table"),
    ("robot.at", [0, 0], "robot.at: expected 3 numbers [x, y, heading], got 2"),
    ("workspace.l", "5000", 'workspace.l: expected a number, got "5000" (a string)'),
    ("workspace.x", True, "workspace.x: expected a number, got true (a boolean)"),
    ("doors[1].q1", [0, False, 0], "doors[1].q1[1] (y): expected a number, got false (a boolean)"),
    ("workspace.y", float("nan"), "workspace.y: expected a finite number, got nan"),
    ("objects[0].at", [float("inf"), 0], "objects[0].at[0] (x): expected a finite number, got inf"),
    ("workspace.l", 0, "workspace.l: must be positive, got 0"),
    ("agent.l", -400, "agent.l: must be positive, got -400"),
    ("objects[0].l", 0.0, "objects[0].l: must be positive, got 0.0"),
    ("agent.l", None, "agent.l: expected a number, got null"),
    ("workspace", [1], "workspace: expected a table (the workspace), got a list of 1"),
    ("doors", {"q1": 1}, "doors: expected a list of tables, got a table"),
    ("doors[1]", [1, 2], "doors[1]: expected a table (a door), got a list of 2"),
    ("agent", DELETE, "missing section 'agent' (a scene needs workspace, agent, robot)"),
    ("doors[2].q2", DELETE, "doors[2]: missing field 'q2' (a door needs q1, q2)"),
    ("workspace.l", DELETE, "workspace: missing field 'l' (the workspace needs x, y, l)"),
    ("doors[0].q3", [0, 0, 0], "doors[0]: unknown field 'q3'"),
    ("obstacles[0].colour", "red", "obstacles[0]: unknown field 'colour'"),
    ("doors[1].name", "G", "doors[1].name: 'G' is a reserved word of the language"),
    ("objects[0].name", "forall", "objects[0].name: 'forall' is a reserved word of the language"),
    ("objects[0].name", "my box", "objects[0].name: 'my box' is not a valid name"),
    ("objects[0].name", "1st", "objects[0].name: '1st' is not a valid name"),
    ("objects[0].name", "caf\u00e9", "objects[0].name: 'caf\u00e9' is not a valid name"),
    ("objects[0].name", 7, "objects[0].name: expected a name (a string), got 7"),
    ("doors[1].name", "d1", "doors[1].name: duplicate name 'd1' (already used by doors[0])"),
    ("objects[0].name", "o1", "objects[0].name: duplicate name 'o1' (already used by obstacles[0])"),
    ("doors[0].name", "d2", "doors[1]: duplicate name 'd2' (already used by doors[0].name)"),
    ("robot.limits", {"v_max": 0}, "robot.limits.v_max: must be positive, got 0"),
    ("robot.limits", {"vmax": 1}, "robot.limits: unknown field 'vmax'"),
    ("moving", [{"at": [0, 0], "behaviour": "zigzag"}],
     'moving[0].behaviour: expected one of \'straight\', \'random\', \'crossing\', \'parked\', \'social\', got "zigzag"'),
    ("moving", [{"at": [0, 0], "speed": -1}], "moving[0].speed: must be at least 0, got -1"),
    ("moving", [{"at": [0, 0], "radius": 0}], "moving[0].radius: must be positive, got 0"),
    ("moving", [{"speed": 1}], "moving[0]: missing field 'at'"),
]  # fmt: skip


@pytest.mark.parametrize(("path", "value", "message"), MESSAGES, ids=[m[2] for m in MESSAGES])
def test_validation_errors_name_the_file_entry_and_field(path, value, message):
    err = error_of(mutate(path, value))
    assert str(err).splitlines()[0].startswith(f"scene.toml: error: {message}")
    assert err.path == "scene.toml" and not err.spans


def test_an_unknown_field_suggests_the_nearest_name():
    err = error_of(mutate("doors[0].nmae", "d0"))
    assert err.hint == "did you mean 'name'? the fields of a door are: q1, q2, name"
    err = error_of({**base(), "obstacle": []})
    assert err.message == "unknown section 'obstacle'"
    assert err.hint is not None and err.hint.startswith("did you mean 'obstacles'?")


def test_a_reserved_name_gets_a_suggested_alternative():
    assert error_of(mutate("doors[1].name", "G")).hint == "choose another name, e.g. 'G_1'"


def test_a_default_name_clash_says_to_name_the_entry():
    err = error_of(mutate("doors[0].name", "d2"))
    assert err.hint == "'d2' is this entry's default name; give it a name"


def test_the_top_level_must_be_a_table():
    assert (
        str(error_of([1, 2]))
        == "scene.toml: error: expected a table at the top level, got a list of 2"
    )


# --- files ----------------------------------------------------------------------------------


def test_toml_syntax_errors_are_located(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write(tmp_path / "scene.toml", "[workspace]\nx = 0\ny = = 1\n")
    with pytest.raises(SceneError) as info:
        load_scene("scene.toml")
    text = str(info.value)
    assert text.startswith("scene.toml:3:5: error: invalid TOML: Invalid value")
    assert text.splitlines()[1:] == ["  y = = 1", "      ^"]


def test_toml_errors_at_the_end_point_past_the_last_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write(tmp_path / "scene.toml", "[workspace]\nx = [1,")
    with pytest.raises(SceneError, match=r"^scene.toml:2:8: error: invalid TOML"):
        load_scene("scene.toml")


def test_json_syntax_errors_are_located(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write(tmp_path / "scene.json", '{"workspace": {"x": 0,\n  "y": }}')
    with pytest.raises(SceneError) as info:
        load_scene("scene.json")
    assert str(info.value).startswith("scene.json:2:8: error: invalid JSON: Expecting value")


def test_json_duplicate_keys_are_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write(tmp_path / "scene.json", '{"agent": {"l": 1, "l": 2}}')
    with pytest.raises(SceneError, match=r"^scene.json: error: duplicate key 'l' in a JSON"):
        load_scene("scene.json")


def test_json_top_level_must_be_an_object(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write(tmp_path / "scene.json", "[1, 2]")
    with pytest.raises(SceneError, match=r"^scene.json: error: expected an object at the top"):
        load_scene("scene.json")


def test_nan_in_a_toml_file_is_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write(
        tmp_path / "scene.toml",
        "[workspace]\nx = nan\ny = 0\nl = 1\n[agent]\nl = 1\n[robot]\nat = [0, 0, 0]\n",
    )
    with pytest.raises(SceneError, match=r"^scene.toml: error: workspace.x: expected a finite"):
        load_scene("scene.toml")


def test_nan_and_infinity_in_a_json_file_are_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    data = json.dumps(BASE).replace('"l": 5000', '"l": Infinity')
    write(tmp_path / "scene.json", data)
    with pytest.raises(SceneError, match=r"workspace.l: expected a finite number, got inf"):
        load_scene("scene.json")


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda d: d / "missing.toml", "no such file"),
        (lambda d: d, "is a directory, not a file"),
        (lambda d: write(d / "bad.toml", b"x = '\xff'\n"), "not valid UTF-8"),
        (lambda d: write(d / "bin.toml", b"\x00\x01binary"), "binary file"),
    ],
    ids=["missing", "directory", "not-utf8", "binary"],
)
def test_unreadable_files_are_file_errors(tmp_path, make, message):
    with pytest.raises(FileError, match=message):
        load_scene(make(tmp_path))


def test_an_unknown_extension_is_refused(tmp_path):
    path = write(tmp_path / "scene.yaml", "workspace: {}\n")
    with pytest.raises(SceneError, match=r"unknown scene format '.yaml'") as info:
        load_scene(path)
    assert info.value.hint == "scene files end in .toml or .json"


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        ("deep.json", "[" * 100_000 + "]" * 100_000, "invalid JSON: nested too deeply"),
        ("deep.toml", "x = " + "[" * 100_000 + "]" * 100_000, "invalid TOML: nested too deeply"),
        ("long.json", '{"a": ' + "1" * 5000 + "}", "invalid JSON: Exceeds the limit"),
        ("long.toml", "a = " + "1" * 5000, "invalid TOML: Exceeds the limit"),
    ],
)
def test_pathological_files_are_scene_errors(tmp_path, monkeypatch, name, text, message):
    monkeypatch.chdir(tmp_path)
    write(tmp_path / name, text)
    with pytest.raises(SceneError, match=f"^{name}: error: {message}"):
        load_scene(name)


def test_numbers_with_huge_exponents_are_refused_quickly(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write(tmp_path / "scene.json", json.dumps(BASE).replace('"x": 0', '"x": 1e999999999'))
    with pytest.raises(SceneError, match=r"workspace.x: number out of range \(beyond 1e100\)"):
        load_scene("scene.json")
