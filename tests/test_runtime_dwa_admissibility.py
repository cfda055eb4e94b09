"""The controllers' admissibility check against hand-computed braking distances.

tests/test_runtime_safety.py checks the formulas; here the Go To DWA and the straight-line
(Push) controller are given a wall or a person at a hand-computed distance and must pick an
arc whose clearance need fits, or brake. Default limits: A = 500 mm/s², b = 1000 mm/s²,
ε = 0.1 s, α = 180°/s = π rad/s²; a 400 mm robot (ρ = 200√2 mm) at the origin, heading 0,
so its front face is at x = 200.

The clearance an arc from (v, ω) to (v₁, ω₁) needs (docs/runtime.md, "Per arc"):

    E = ε(|v| + |v₁|)/2 + v₁²/2b + ρ[ε(|ω| + |ω₁|)/2 + ω₁²/2α] + V(ε + max(|v₁|/b, |ω₁|/α))
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosmop_lang.runtime.dwa import GoToController
from cosmop_lang.runtime.line import LineController
from cosmop_lang.runtime.perception import Perception
from cosmop_lang.runtime.robot import RobotLimits, RobotState

LIM = RobotLimits()
HALF = 200.0
RHO = HALF * math.sqrt(2)
BOX = (-10_000.0, -10_000.0, 10_000.0, 10_000.0)
NOBODY = np.zeros((0, 2))


def need(v: float, w: float, v1: float, w1: float, V: float = 0.0) -> float:
    """E, written out by hand (not through cosmop_lang.runtime.safety)."""
    eps, b, alpha = 0.1, 1000.0, math.pi
    robot = eps * (abs(v) + abs(v1)) / 2 + v1**2 / (2 * b)
    corners = RHO * (eps * (abs(w) + abs(w1)) / 2 + w1**2 / (2 * alpha))
    person = V * (eps + max(abs(v1) / b, abs(w1) / alpha)) if V else 0.0
    return robot + corners + person


def wall_ahead(gap: float) -> Perception:
    """A wall across the robot's way, `gap` mm in front of its front face."""
    x = HALF + gap
    rects = np.array([[x, -2000.0, x + 10.0, 2000.0]])
    return Perception(rects, BOX, NOBODY, np.zeros(0), NOBODY, 0.0)


def person_ahead(gap: float, V: float) -> Perception:
    """A person (radius 250) standing `gap` mm in front of the robot; V is their speed bound."""
    people = np.array([[HALF + gap + 250.0, 0.0]])
    return Perception(np.zeros((0, 4)), BOX, people, np.array([250.0]), np.zeros((1, 2)), V)


def goto(goal=(5000.0, 0.0)) -> GoToController:
    return GoToController(goal, None, LIM, HALF, RHO)


def test_the_hand_computed_needs():
    # at 800 mm/s, slowing to 700 mm/s (the window's slowest) and going straight:
    # 0.1 * 750 + 700^2 / 2000 = 75 + 245
    assert need(800, 0, 700, 0) == pytest.approx(320.0)
    # the next turn rate in the DWA's window (11 samples of +-alpha*eps): 0.0628 rad/s more
    assert need(800, 0, 700, math.pi / 50) == pytest.approx(321.07, abs=0.01)
    # from rest, full acceleration: Mitsch's constant term (A/b + 1) A/2 eps^2 = 3.75
    assert need(0, 0, 50, 0) == pytest.approx(3.75)
    # from rest, next to a person at V = 1 m/s: V eps = 100 mm before anything moves
    assert need(0, 0, 0.0, 0.0, V=1000.0) == pytest.approx(100.0)


@pytest.mark.parametrize("gap", [330.0, 320.5])
def test_at_speed_the_dwa_keeps_going_while_some_arc_fits(gap):
    cmd = goto().command(RobotState(0.0, 0.0, 0.0, v=800.0), wall_ahead(gap))
    assert not cmd.braking
    assert need(800, 0, cmd.v, cmd.omega) < gap
    assert 700.0 <= cmd.v <= 850.0


def test_just_inside_320_mm_only_the_straight_slowest_arc_fits():
    cmd = goto().command(RobotState(0.0, 0.0, 0.0, v=800.0), wall_ahead(321.0))
    assert (cmd.v, cmd.omega, cmd.braking) == (pytest.approx(700.0), 0.0, False)


@pytest.mark.parametrize("gap", [319.9, 250.0, 100.0])
def test_below_320_mm_no_arc_fits_and_the_dwa_brakes(gap):
    cmd = goto().command(RobotState(0.0, 0.0, 0.0, v=800.0), wall_ahead(gap))
    assert cmd.braking
    assert cmd.v == pytest.approx(700.0) and cmd.omega == 0.0  # full deceleration b


@pytest.mark.parametrize("gap", [3.0, 10.0, 50.0])
def test_from_rest_the_dwa_creeps_only_as_fast_as_the_gap_allows(gap):
    cmd = goto().command(RobotState(0.0, 0.0, 0.0), wall_ahead(gap))
    assert need(0, 0, cmd.v, cmd.omega) < gap
    # straight on, E = 0.05 v1 + v1^2 / 2000 < gap: v1 < 1000 (sqrt(0.0025 + 0.002 gap) - 0.05)
    assert abs(cmd.v) < 1000 * (math.sqrt(0.0025 + 0.002 * gap) - 0.05) + 1e-9


def test_a_stopped_robot_does_not_start_within_v_eps_of_a_person():
    cmd = goto().command(RobotState(0.0, 0.0, 0.0), person_ahead(99.0, 1000.0))
    assert (cmd.v, cmd.omega) == (0.0, 0.0)


def test_with_room_for_the_persons_approach_the_robot_may_start():
    # straight, E = 100 + 1.05 |v1| + v1^2 / 2000 < 150: |v1| < 46.6 mm/s (the DWA backs away:
    # ending within 2 V eps of a person, it could not set off again)
    cmd = goto().command(RobotState(0.0, 0.0, 0.0), person_ahead(150.0, 1000.0))
    assert cmd.v != 0.0 and not cmd.braking
    assert need(0, 0, cmd.v, cmd.omega, V=1000.0) < 150.0
    assert abs(cmd.v) < 46.6


def test_a_person_at_speed_is_given_their_share():
    # 800 -> 700 mm/s towards a person who may come at 1 m/s: 320 + 1000 (0.1 + 0.7) = 1120
    assert need(800, 0, 700, 0, V=1000.0) == pytest.approx(1120.0)
    assert not goto().command(RobotState(0.0, 0.0, 0.0, v=800.0),
                              person_ahead(1125.0, 1000.0)).braking
    assert goto().command(RobotState(0.0, 0.0, 0.0, v=800.0),
                          person_ahead(1115.0, 1000.0)).braking


@pytest.mark.parametrize(("gap", "brakes"), [(321.0, False), (319.0, True)])
def test_the_push_controller_has_the_same_threshold(gap, brakes):
    line = LineController((0.0, 0.0), (5000.0, 0.0), LIM, HALF, RHO)
    cmd = line.command(RobotState(0.0, 0.0, 0.0, v=800.0), wall_ahead(gap))
    assert cmd.braking is brakes
    if not brakes:
        assert need(800, 0, cmd.v, cmd.omega) < gap
