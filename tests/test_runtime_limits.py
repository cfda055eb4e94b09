"""Robot limits: defaults, the scene's overrides, `--limit NAME=VALUE`, and bad values."""

from __future__ import annotations

import dataclasses
from fractions import Fraction

import pytest

from cosmop_lang.errors import InputError, UsageError
from cosmop_lang.runtime.api import run_plan
from cosmop_lang.runtime.demo import clean_up_plan, clean_up_scene
from cosmop_lang.runtime.robot import RobotLimits, parse_limit_args, resolve_limits


def test_defaults_are_the_briefs():
    lim = RobotLimits()
    assert (lim.v_max, lim.omega_max, lim.accel, lim.brake, lim.cycle) == (800, 90, 500, 1000, 0.1)


def test_scene_limits_then_command_line_override_in_that_order():
    lim = resolve_limits({"v_max": Fraction(600), "brake": 800}, parse_limit_args(["v_max=500"]))
    assert lim.v_max == 500.0 and lim.brake == 800.0 and lim.accel == 500.0


def test_the_papers_symbols_are_accepted():
    lim = resolve_limits(None, {"A": 300, "b": 600, "eps": 0.05})
    assert (lim.accel, lim.brake, lim.cycle) == (300.0, 600.0, 0.05)


@pytest.mark.parametrize(
    ("name", "value", "words"),
    [
        ("brake", "nan", "finite"),
        ("v_max", "inf", "finite"),
        ("accel", -5, "positive"),
        ("cycle", 0, "positive"),
        ("v_back", -1, "negative"),
        ("grip_gap", "far", "number"),
        ("omega_max", True, "number"),
    ],
)
def test_bad_values_name_the_limit(name, value, words):
    with pytest.raises(InputError) as e:
        resolve_limits(None, {name: value})
    assert name in e.value.message and words in e.value.message
    assert "--limit" in e.value.message


def test_bad_scene_limits_say_they_come_from_the_scene():
    with pytest.raises(InputError, match="scene"):
        resolve_limits({"brake": float("nan")}, None)


def test_unknown_limit_lists_the_known_ones():
    with pytest.raises(InputError) as e:
        resolve_limits(None, {"top_speed": 1})
    assert "top_speed" in e.value.message and "v_max" in (e.value.hint or "")


def test_zero_reverse_speed_is_allowed():
    assert resolve_limits(None, {"v_back": 0}).v_back == 0.0


@pytest.mark.parametrize("item", ["v_max", "=3", "v_max=", "v_max 3"])
def test_malformed_limit_arguments(item):
    with pytest.raises(UsageError, match="NAME=VALUE"):
        parse_limit_args([item])


def test_run_plan_refuses_bad_limits_before_running():
    with pytest.raises(InputError, match="brake"):
        run_plan(clean_up_scene(), clean_up_plan(), limits={"brake": "nan"})


def test_limits_in_the_scene_reach_the_run():
    scene = clean_up_scene()
    slow = dataclasses.replace(scene, robot=dataclasses.replace(scene.robot, limits={"v_max": 300}))
    fast = run_plan(scene, clean_up_plan()[:3])
    slowed = run_plan(slow, clean_up_plan()[:3])
    assert max(c.v for c in slowed.log) <= 300.0 + 1e-9 < max(c.v for c in fast.log)
