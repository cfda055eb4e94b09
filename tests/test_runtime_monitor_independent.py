"""The monitor is independent of the controllers: its own geometry and formulas agree with
theirs where both are right, and a deliberately broken controller is caught.

Also the contact accounting: a person walking into the stopped robot is a counted contact, not
a violation; and the world's clamp of commands to the robot's physical limits.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from cosmop_lang.runtime import safety
from cosmop_lang.runtime.api import run_plan
from cosmop_lang.runtime.demo import clean_up_scene, steps_from_actions
from cosmop_lang.runtime.geometry import (
    square_boundary_distance,
    square_discs_distance,
    square_rect_distance,
)
from cosmop_lang.runtime.monitor import Monitor, ijrr_admissible_margin, phi_ps_envelope
from cosmop_lang.runtime.monitor_geometry import (
    footprint_discs_distance,
    footprint_edge_distance,
    footprint_rects_distance,
)
from cosmop_lang.runtime.people import Crowd, PersonSpec
from cosmop_lang.runtime.robot import Command, RobotLimits, brake_command
from cosmop_lang.runtime.world import World

SCENE = clean_up_scene()
LIM = RobotLimits()
RHO = 200.0 * math.sqrt(2)
#: through d1 to b1 and back with it: doors, walls and an object within reach
ACTIONS = [
    ("GoTo", (-2000, -500, 0)),
    ("Push", "d1"),
    ("GoTo", (0, -500, 0)),
    ("GoTo", (1650, -1000, 0)),
    ("PickUp", "b1"),
]
STEPS = steps_from_actions(SCENE, ACTIONS)


def world_at(x: float, y: float, heading: float, people=()) -> World:
    return World(SCENE, LIM, list(people), np.random.Generator(np.random.PCG64(0)),
                 door_margin=200.0, pose=(x, y, heading), objects={})


def test_the_monitors_geometry_agrees_with_the_controllers():
    rng = np.random.Generator(np.random.PCG64(3))
    rects = rng.uniform(-1000, 1000, (40, 2))
    rects = np.column_stack((rects, rects + rng.uniform(0, 600, (40, 2))))
    rects[:5, 2] = rects[:5, 0]  # degenerate walls
    for _ in range(200):
        x, y = rng.uniform(-1200, 1200, 2)
        th = rng.uniform(-math.pi, math.pi)
        mine = footprint_rects_distance(x, y, th, 200.0, rects)
        theirs = np.array([square_rect_distance(x, y, th, 200.0, r) for r in rects])
        apart = theirs > 0
        np.testing.assert_allclose(mine[apart], theirs[apart], atol=1e-6)
        assert np.all(mine[~apart] <= 1e-9)
        discs = rng.uniform(-1500, 1500, (6, 2))
        radii = rng.uniform(100, 300, 6)
        np.testing.assert_allclose(
            footprint_discs_distance(x, y, th, 200.0, discs, radii),
            square_discs_distance(x, y, th, 200.0, discs, radii),
            atol=1e-6,
        )
        box = (-2500.0, -2500.0, 2500.0, 2500.0)
        assert footprint_edge_distance(x, y, th, 200.0, box) == pytest.approx(
            square_boundary_distance(x, y, th, 200.0, box), abs=1e-6
        )


def test_the_ijrr_form_equals_the_controllers_arc_envelope():
    rng = np.random.Generator(np.random.PCG64(4))
    for _ in range(500):
        v = rng.uniform(0, 800)
        v1 = float(np.clip(v + rng.uniform(-100, 50), 0, 800))
        w = rng.uniform(-1.5, 1.5)
        w1 = w + rng.uniform(-0.3, 0.3)
        w1 = 0.0 if w * w1 < 0 else w1
        V = rng.uniform(0, 1500)
        assert ijrr_admissible_margin(v, w, v1, w1, V, LIM, RHO) == pytest.approx(
            float(safety.arc_envelope(v, w, v1, w1, V, LIM, RHO)), rel=1e-9, abs=1e-9
        )
    # accelerating at A without turning: Mitsch's margin term for term
    for v in (0.0, 300.0, 750.0):
        assert ijrr_admissible_margin(v, 0, v + 50, 0, 900, LIM, RHO) == pytest.approx(
            safety.mitsch_margin(v, 900, LIM)
        )
    assert phi_ps_envelope(500.0, 0.0, np.array([0.0]), LIM, RHO)[0] == pytest.approx(125.0)


def _broken(drop: str):
    true = safety.arc_envelope

    def envelope(v, w, v1, w1, V, limits, rho):
        if drop == "V":
            return true(v, w, v1, w1, 0.0, limits, rho)
        # without the braking term v1^2/2b (and the turn's w1^2/2 alpha)
        eps = limits.cycle
        lin = eps * (abs(v) + np.abs(v1)) / 2
        ang = eps * (abs(w) + np.abs(w1)) / 2
        return lin + rho * ang + V * eps

    return envelope


def test_a_controller_that_ignores_v_is_caught(monkeypatch):
    person = PersonSpec("p", 0.0, -400.0, speed=900.0, behaviour="straight", heading=90.0)
    honest = run_plan(SCENE, STEPS, people=[person], seed=1, crowd="careless")
    assert honest.violations == []
    monkeypatch.setattr(safety, "arc_envelope", _broken("V"))
    result = run_plan(SCENE, STEPS, people=[person], seed=1, crowd="careless")
    kinds = {(v.kind, v.obstacle) for v in result.violations}
    assert ("unsafe-command", "p") in kinds
    assert result.robot_at_fault and not result.safe


def test_a_controller_without_the_braking_term_is_caught(monkeypatch):
    monkeypatch.setattr(safety, "arc_envelope", _broken("braking"))
    result = run_plan(SCENE, STEPS[:3])
    assert {v.kind for v in result.violations} >= {"unsafe-command", "envelope"}
    assert all(v.obstacle != "p" for v in result.violations)


def test_a_person_faster_than_the_v_the_robot_assumes_is_caught(monkeypatch):
    monkeypatch.setattr(Crowd, "max_speed", property(lambda self: 500.0))
    person = PersonSpec("fast", 1000.0, 1500.0, speed=800.0, behaviour="straight", heading=0.0)
    world, monitor = world_at(-1000.0, -1500.0, 0.0, [person]), Monitor(LIM, 400.0)
    for _ in range(5):
        world.step(brake_command(world.robot, LIM), 2, monitor.observe)
    (v,) = [v for v in monitor.violations if v.kind == "person-speed"]
    assert v.obstacle == "fast" and v.distance == pytest.approx(800.0) and v.envelope == 500.0


def test_a_person_walking_into_the_stopped_robot_is_a_counted_contact():
    person = PersonSpec("p", 1000.0, -1500.0, speed=800.0, behaviour="straight", heading=180.0)
    world, monitor = world_at(0.0, -1500.0, 0.0, [person]), Monitor(LIM, 400.0)
    for _ in range(20):
        world.step(brake_command(world.robot, LIM), 2, monitor.observe)
    assert monitor.violations == []
    (c,) = monitor.contacts
    assert c.person == "p" and c.depth < 0
    # at 800 mm/s it reaches the square (550 mm away) at 0.6875 s: the sub-step ending at 0.7;
    # careless, it walks right through the robot
    assert c.start == pytest.approx(0.7) and c.duration > 1.0 and c.end > c.start


def test_a_reactive_person_keeps_clear_of_the_stopped_robot():
    person = PersonSpec("p", 1000.0, -1500.0, speed=800.0, behaviour="social", heading=180.0)
    world, monitor = world_at(0.0, -1500.0, 0.0, [person]), Monitor(LIM, 400.0)
    world.crowd.social.goal[0] = (-1000.0, -1500.0)  # right through the robot
    for _ in range(100):
        world.step(brake_command(world.robot, LIM), 2, monitor.observe)
    assert monitor.contacts == [] and monitor.violations == []
    assert monitor.min_person_distance > 0


def test_the_world_clamps_commands_to_the_robots_limits_and_logs_it():
    world = world_at(-1000.0, -1500.0, 0.0)
    world.step(Command(800.0, math.radians(90.0)), 2)
    assert world.robot.v == pytest.approx(LIM.accel * LIM.cycle)
    assert math.degrees(world.robot.omega) == pytest.approx(LIM.alpha * LIM.cycle)
    (clamp,) = world.clamps
    assert clamp.limit == "accel, alpha" and clamp.asked == (800.0, pytest.approx(90.0))
    world.step(Command(50.0, math.radians(18.0)), 2)  # within the limits: no clamp
    assert len(world.clamps) == 1


def test_the_summary_and_counts_show_both_figures():
    person = PersonSpec("p", 1000.0, -400.0, speed=900.0, behaviour="straight", heading=180.0)
    result = run_plan(SCENE, STEPS[:1], people=[person], crowd="careless")
    counts = result.counts()
    assert set(counts) == {"completed", "violations", "robot_at_fault", "contacts",
                           "contact_time", "replans", "clamps", "sim_time", "min_distance_moving"}
    assert counts["robot_at_fault"] == len(result.robot_at_fault) == 0
    assert counts["contacts"] == len(result.contacts)
    summary = result.summary()
    assert "0 safety violations, 0 replans, " in summary and "; 0 at the robot's fault, " in summary
    n = len(result.contacts)
    assert f"{n} contact{'' if n == 1 else 's'} by people with the stopped robot" in summary
    assert json.loads(result.to_json())["counts"]["contacts"] == len(result.contacts)


def test_the_time_limit_follows_the_plans_nominal_duration():
    from cosmop_lang.runtime.api import MIN_TIME, TIME_FACTOR, nominal_duration

    # (-2000, 0) -> (-2000, -500): 500 mm at 800 mm/s, no turn; then the Push d1, 1000 mm
    assert nominal_duration(STEPS[:2], (-2000.0, 0.0, 0.0), LIM) == pytest.approx(1500 / 800)
    full = nominal_duration(STEPS, (-2000.0, 0.0, 0.0), LIM)
    assert TIME_FACTOR * full < MIN_TIME  # a short plan gets the floor
    result = run_plan(SCENE, STEPS, max_time=8.0)
    assert not result.completed and result.message == "out of time (8 s) in step 2 (Push)"
    assert result.sim_time == pytest.approx(8.0, abs=0.11)
