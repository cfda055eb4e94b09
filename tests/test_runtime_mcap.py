"""`--log run.mcap`: the run as MCAP with JSON schemas, read back with the mcap reader."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import run_cli
from mcap.reader import make_reader

from cosmop_lang.errors import UsageError
from cosmop_lang.runtime.api import run_plan
from cosmop_lang.runtime.demo import clean_up_plan, clean_up_scene
from cosmop_lang.runtime.logfile import write_log
from cosmop_lang.runtime.mcap_log import TOPICS

SCENE = clean_up_scene()
EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "cleanup"


def read(path: Path) -> dict[str, list[tuple[str, int, dict]]]:
    out: dict[str, list[tuple[str, int, dict]]] = {}
    with path.open("rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            json.loads(schema.data)  # a JSON schema
            out.setdefault(channel.topic, []).append(
                (schema.name, message.log_time, json.loads(message.data)))
    return out


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    result = run_plan(SCENE, clean_up_plan()[:4], humans=3, seed=2, crowd="careless")
    path = tmp_path_factory.mktemp("mcap") / "run.mcap"
    write_log(path, SCENE, result)
    return result, read(path)


def test_every_topic_is_there_with_its_schema(recorded):
    _result, topics = recorded
    assert set(topics) >= set(TOPICS) - {"/monitor/markers"}
    for topic, messages in topics.items():
        assert {name for name, _, _ in messages} == {TOPICS[topic]}


def test_pose_state_and_people_follow_the_log_cycle_by_cycle(recorded):
    result, topics = recorded
    assert len(topics["/robot/pose"]) == len(result.log)
    cycle = result.log[25]
    _, t, pose = topics["/robot/pose"][25]
    assert t == round(cycle.t * 1e9)
    assert pose["pose"]["position"]["x"] == pytest.approx(cycle.pose[0] / 1000)
    _, _, state = topics["/robot/state"][25]
    assert state["v"] == pytest.approx(cycle.v) and state["step"] == cycle.step
    assert len(state["footprint"]) == 4
    _, _, people = topics["/people/state"][25]
    assert [(p["x"], p["y"]) for p in people["people"]] == [pytest.approx(p) for p in cycle.people]
    assert len(topics["/people"][25][2]["entities"][0]["cylinders"]) == 3


def test_the_scene_plan_and_steps_are_markers_and_messages(recorded):
    _result, topics = recorded
    (scene,) = topics["/scene"]
    walls = scene[2]["entities"][0]["cubes"]
    assert len(walls) == len(SCENE.obstacles)
    (plan,) = topics["/plan"]
    assert [s["primitive"] for s in plan[2]["steps"]] == ["GoTo", "Push", "GoTo", "PickUp"]
    assert [m[2]["step"] for m in topics["/plan/step"]] == [1, 2, 3, 4]


def test_monitor_events_carry_contacts_and_clamps(recorded):
    result, topics = recorded
    events = [m[2] for m in topics.get("/monitor/events", [])]
    assert sum(e["event"] == "contact" for e in events) == len(result.contacts)
    assert sum(e["event"] == "clamp" for e in events) == len(result.clamps)
    assert sum(e["event"] == "violation" for e in events) == len(result.violations) == 0


def test_an_unknown_log_extension_is_a_usage_error_before_the_run(tmp_path):
    result = run_cli("run", EXAMPLE / "task.cltl", "--scene", EXAMPLE / "scene.toml",
                     "--log", tmp_path / "run.txt")
    assert result.exit_code == 2
    assert "cannot tell the log format" in result.stderr and ".mcap" in result.stderr
    assert not (tmp_path / "run.txt").exists()


def test_writing_is_atomic_a_failed_write_leaves_no_file(tmp_path, monkeypatch):
    from cosmop_lang.runtime import mcap_log

    def broken(*args):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(mcap_log, "write_mcap", broken)
    result = run_plan(SCENE, clean_up_plan()[:1])
    with pytest.raises(UsageError, match="No space left"):
        write_log(tmp_path / "run.mcap", SCENE, result)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("flag", "value", "words"), [
    ("--people", "polite", "--people must be one of reactive, careless, not 'polite'"),
    ("--max-time", "0", "--max-time must be a positive number of seconds, not 0"),
    ("--plan-latency", "-1", "--plan-latency must be >= 0 seconds, not -1"),
])
def test_bad_run_options_are_usage_errors_before_anything_is_solved(flag, value, words):
    result = run_cli("run", EXAMPLE / "task.cltl", "--scene", EXAMPLE / "scene.toml",
                     flag, value)
    assert result.exit_code == 2 and words in result.stderr
