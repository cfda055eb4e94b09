"""Replanning: a person parked on a waypoint blocks a step; the supervisor asks for new steps."""

from __future__ import annotations

import math

import pytest

from cosmop_lang.runtime import NoPlan
from cosmop_lang.runtime.api import retry_replanner, run_plan
from cosmop_lang.runtime.demo import clean_up_scene, steps_from_actions
from cosmop_lang.runtime.people import PersonSpec

SCENE = clean_up_scene()
#: through d1, via the waypoint W = (0, -500), to pick up b1
ACTIONS = [
    ("GoTo", (-2000, -500, 0)),
    ("Push", "d1"),
    ("GoTo", (0, -500, 0)),
    ("GoTo", (1650, -1000, 0)),
    ("PickUp", "b1"),
]
STEPS = steps_from_actions(SCENE, ACTIONS)


def parked_on_w(until: float = math.inf) -> PersonSpec:
    """Someone standing on W; when `until` comes, they walk off south at 500 mm/s."""
    return PersonSpec(
        "parker", 0.0, -500.0, speed=500.0, behaviour="parked", heading=270.0, park_until=until
    )


def detour_replanner(calls: list):
    """Steer around whoever blocks: a waypoint 1 m south of them, then the rest of the plan."""

    def replan(state, update):
        calls.append((state, update))
        blocker = update["blocking"][0]
        remaining = state["remaining"]
        detour = dict(remaining[0], pose=[blocker["x"], blocker["y"] - 1000.0, 0.0])
        return [detour] + remaining[1:]

    return replan


def test_a_parked_person_forces_a_replan_and_the_detour_completes():
    calls: list = []
    result = run_plan(SCENE, STEPS, people=[parked_on_w()], replan=detour_replanner(calls))
    assert result.completed, result.message
    assert result.violations == []
    assert len(result.replans) == 1
    rp = result.replans[0]
    assert rp.step == 3 and "parker stands on the waypoint" in rp.reason and rp.new_steps == 3
    assert rp.blocking[0]["name"] == "parker"
    assert (rp.blocking[0]["x"], rp.blocking[0]["y"]) == (0.0, -500.0)
    assert [s.status for s in result.steps] == ["done", "done", "blocked", "done", "done", "done"]
    # the replanner saw where the robot is and what it carries
    state, update = calls[0]
    assert (
        math.hypot(
            state["pose"][0] - result.steps[2].pose[0], state["pose"][1] - result.steps[2].pose[1]
        )
        < 1e-6
    )
    assert state["objects"]["b1"] == {"x": 1900.0, "y": -1000.0, "carried": False}
    assert update["failed_step"]["pose"] == [0.0, -500.0, 0.0]
    assert [s["primitive"] for s in state["remaining"]] == ["GoTo", "GoTo", "PickUp"]


def test_retrying_succeeds_once_the_person_walks_off():
    result = run_plan(SCENE, STEPS, people=[parked_on_w(until=25.0)], replan=retry_replanner)
    assert result.completed, result.message
    assert result.violations == []
    assert len(result.replans) >= 1
    assert all("stands on the waypoint" in r.reason for r in result.replans)
    w = next(s for s in result.steps if s.step == 3 and s.status == "done")
    assert w.end > 25.0 and w.error_mm <= 50.0


def test_without_a_replanner_the_run_stops_at_the_blocked_step():
    result = run_plan(SCENE, STEPS, people=[parked_on_w()])
    assert not result.completed
    assert result.steps_done == 2
    assert "step 3 (GoTo) blocked" in result.message
    assert result.violations == []


def test_a_replanner_that_gives_up_ends_the_run():
    result = run_plan(SCENE, STEPS, people=[parked_on_w()], replan=lambda s, u: None)
    assert not result.completed
    assert "found no plan" in result.message
    assert result.replans[0].new_steps is None


def test_replanned_steps_that_do_not_fit_are_refused():
    def bad(state, update):
        steps = [dict(s) for s in state["remaining"]]
        steps[-1] = dict(steps[-1], args=["b9"])
        return steps

    result = run_plan(SCENE, STEPS, people=[parked_on_w()], replan=bad)
    assert not result.completed
    assert "unknown object 'b9'" in result.replans[0].rejected
    assert "do not fit" in result.message


def test_replanning_stops_after_max_replans():
    result = run_plan(SCENE, STEPS, people=[parked_on_w()], replan=retry_replanner)
    assert not result.completed
    assert len(result.replans) == 10
    assert "no replans left" in result.message


def test_the_world_moves_on_during_a_fixed_planning_latency():
    calls: list = []
    walker = PersonSpec("walker", 1500.0, 1500.0, speed=600.0, behaviour="social")
    runs = [
        run_plan(SCENE, STEPS, people=[parked_on_w(), walker], replan=detour_replanner(calls),
                 plan_latency=2.0, max_time=900.0)
        for _ in range(2)
    ]
    assert runs[0].to_json() == runs[1].to_json()  # deterministic
    result = runs[0]
    assert result.completed, result.message
    rp = result.replans[0]
    after = next(s for s in result.steps if s.start >= rp.time)
    assert after.start == pytest.approx(rp.time + 2.0)
    # 20 cycles of the robot braking while the walker walks on
    waited = [c for c in result.log if rp.time - 1e-9 <= c.t < rp.time + 2.0 - 1e-9]
    assert len(waited) == 20 and all(c.braking for c in waited)
    assert waited[0].people[1] != waited[-1].people[1]


def test_a_replanner_saying_there_is_no_plan_ends_the_run_at_once():
    result = run_plan(SCENE, STEPS, people=[parked_on_w()],
                      replan=lambda s, u: NoPlan("no plan avoids the person at (0, -500)"))
    assert not result.completed and len(result.replans) == 1
    assert result.message.endswith("; no plan avoids the person at (0, -500)")
