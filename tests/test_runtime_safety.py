"""Passive safety: the formulas against hand-computed braking distances, and admissibility."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmop_lang.runtime.robot import RobotLimits
from cosmop_lang.runtime.safety import (
    admissible_arcs,
    arc_envelope,
    braking_distance,
    footprint_radius,
    mitsch_margin,
    stopping_envelope,
)

LIM = RobotLimits()  # A = 500 mm/s^2, b = 1000 mm/s^2, eps = 0.1 s, alpha = 180 deg/s^2
RHO = footprint_radius(400.0)


def test_braking_distance_is_v_squared_over_2b():
    assert braking_distance(800.0, 1000.0) == pytest.approx(320.0)
    assert braking_distance(0.0, 1000.0) == 0.0


@pytest.mark.parametrize(
    ("v", "V", "expected"),
    [
        # (A/b + 1)(A/2 eps^2) = 1.5 * 2.5: the least clearance to start moving from rest
        (0.0, 0.0, 3.75),
        # 800^2/2000 + 1.5 * (2.5 + 80)
        (800.0, 0.0, 443.75),
        # + V v / b = 800, and eps V = 100 more inside the bracket
        (800.0, 1000.0, 320.0 + 800.0 + 1.5 * (2.5 + 180.0)),
        # 80 + 200 + 1.5 * (2.5 + 90)
        (400.0, 500.0, 418.75),
        # a stopped robot next to a person at 1 m/s: 1.5 * (2.5 + 100)
        (0.0, 1000.0, 153.75),
    ],
)
def test_mitsch_margin_matches_hand_computation(v, V, expected):
    assert mitsch_margin(v, V, LIM) == pytest.approx(expected)


def test_mitsch_margin_uses_the_given_limits():
    lim = RobotLimits(accel=1000.0, brake=500.0, cycle=0.2)
    # 100^2/1000 + 0 + (2 + 1)(500 * 0.04 + 0.2 * 100) = 10 + 3 * 40
    assert mitsch_margin(100.0, 0.0, lim) == pytest.approx(130.0)


@settings(max_examples=200, deadline=None)
@given(v=st.floats(0.0, 800.0), V=st.floats(0.0, 1000.0))
def test_arc_envelope_of_full_acceleration_straight_is_mitsch(v, V):
    v1 = v + LIM.accel * LIM.cycle
    assert arc_envelope(v, 0.0, v1, 0.0, V, LIM, RHO) == pytest.approx(mitsch_margin(v, V, LIM))


@settings(max_examples=200, deadline=None)
@given(v=st.floats(100.0, 800.0), V=st.floats(0.0, 1000.0), frac=st.floats(0.0, 1.0))
def test_no_straight_arc_of_the_window_needs_more_than_mitsch(v, V, frac):
    lo, hi = v - LIM.brake * LIM.cycle, v + LIM.accel * LIM.cycle
    v1 = lo + frac * (hi - lo)
    assert arc_envelope(v, 0.0, v1, 0.0, V, LIM, RHO) <= mitsch_margin(v, V, LIM) + 1e-9


def test_stopping_envelope_is_braking_distance_plus_obstacle_travel():
    assert stopping_envelope(600.0, 0.0, 0.0, LIM, RHO) == pytest.approx(180.0)
    # the person covers V * v / b = 600 mm while the robot brakes
    assert stopping_envelope(600.0, 0.0, 1000.0, LIM, RHO) == pytest.approx(780.0)
    # reversing is symmetric
    assert stopping_envelope(-600.0, 0.0, 0.0, LIM, RHO) == pytest.approx(180.0)


def test_turning_on_the_spot_sweeps_the_corners():
    w = math.pi / 2  # 90 deg/s, braking at alpha = pi rad/s^2: turns pi/8 rad before it stops
    assert stopping_envelope(0.0, w, 0.0, LIM, RHO) == pytest.approx(RHO * math.pi / 8)


def test_arc_needs_its_travel_over_the_cycle_and_the_stop():
    # 800 -> 850 mm/s: 0.1 * 825 = 82.5 mm in the cycle, then 850^2 / 2000 = 361.25 mm braking
    need = arc_envelope(800.0, 0.0, 850.0, 0.0, 0.0, LIM, RHO)
    assert need == pytest.approx(443.75)
    v1, w1 = np.array([850.0]), np.array([0.0])
    assert not admissible_arcs(443.7, math.inf, 0.0, 800.0, 0.0, v1, w1, LIM, RHO)[0]
    assert admissible_arcs(443.8, math.inf, 0.0, 800.0, 0.0, v1, w1, LIM, RHO)[0]


def test_braking_is_admissible_where_speeding_up_is_not():
    v1 = np.array([900.0, 800.0, 700.0])
    w1 = np.zeros(3)
    # 0.1 * 750 + 700^2 / 2000 = 320 mm for braking to 700 mm/s
    ok = admissible_arcs(330.0, math.inf, 0.0, 800.0, 0.0, v1, w1, LIM, RHO)
    assert ok.tolist() == [False, False, True]


def test_a_person_needs_room_for_its_own_approach():
    v1, w1 = np.array([200.0]), np.array([0.0])
    # robot 0 -> 200: 10 + 20 mm; the person closes V (eps + v1/b) = 1000 * 0.3 = 300 mm
    need = arc_envelope(0.0, 0.0, 200.0, 0.0, 1000.0, LIM, RHO)
    assert need == pytest.approx(330.0)
    assert not admissible_arcs(1000.0, 329.0, 1000.0, 0.0, 0.0, v1, w1, LIM, RHO)[0]
    assert admissible_arcs(1000.0, 331.0, 1000.0, 0.0, 0.0, v1, w1, LIM, RHO)[0]
    # the same person is no reason to stop for a static-only check
    assert admissible_arcs(1000.0, math.inf, 1000.0, 0.0, 0.0, v1, w1, LIM, RHO)[0]


def test_footprint_radius_is_half_the_diagonal():
    assert footprint_radius(400.0) == pytest.approx(200.0 * math.sqrt(2))
