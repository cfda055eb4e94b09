"""Passive safety (Mitsch et al., IJRR 2017): the robot is stopped, or it can still stop in time.

Three quantities, all distances in mm, compared with the distance from the robot's *footprint*
(the exact rotated square, not its centre) to an obstacle:

* `mitsch_margin`: the paper's controller condition for a point robot driving straight,
  v^2/2b + V v/b + (A/b + 1)(A/2 eps^2 + eps (v + V)): how far the robot and an obstacle
  moving at up to V can get towards each other if the robot accelerates for one more cycle
  and then brakes.
* `arc_envelope`: the same bound for one sampled DWA arc (v, w) -> (v1, w1), which also covers
  turning: a point of the footprint at distance <= rho from the centre moves at most
  |v| + rho |w|, so rotation adds rho times the angle turned. For v1 = v + A eps and no turning
  it equals `mitsch_margin`; every other arc of the dynamic window gives less.
* `stopping_envelope`: the invariant the monitor checks at every instant (the paper's phi_ps,
  with turning): v^2/2b + rho w^2/2 alpha + V max(v/b, w/alpha).
"""

from __future__ import annotations

import math

import numpy as np

from .robot import RobotLimits, RobotState


def braking_distance(v: float, brake: float) -> float:
    """How far the robot rolls from speed v while braking at `brake`: v^2 / 2b."""
    return v * v / (2.0 * brake)


def mitsch_margin(v: float, V: float, limits: RobotLimits) -> float:
    """v^2/2b + V v/b + (A/b + 1)(A/2 eps^2 + eps (v + V)) for a robot at speed v >= 0."""
    A, b, eps = limits.accel, limits.brake, limits.cycle
    return v * v / (2 * b) + V * v / b + (A / b + 1) * (A / 2 * eps * eps + eps * (v + V))


def stopping_envelope(
    v: np.ndarray | float,
    w: np.ndarray | float,
    V: float,
    limits: RobotLimits,
    rho: float,
) -> np.ndarray | float:
    """How close an obstacle may get before the robot, braking now, can no longer stop first."""
    b, al = limits.brake, limits.alpha_rad
    av, aw = np.abs(v), np.abs(w)
    return av * av / (2 * b) + rho * aw * aw / (2 * al) + V * np.maximum(av / b, aw / al)


def arc_envelope(
    v: float,
    w: float,
    v1: np.ndarray | float,
    w1: np.ndarray | float,
    V: float,
    limits: RobotLimits,
    rho: float,
) -> np.ndarray | float:
    """Footprint travel + obstacle travel if the robot ramps (v, w) -> (v1, w1) for one cycle
    and then brakes fully: the clearance an arc needs to be admissible."""
    eps, b, al = limits.cycle, limits.brake, limits.alpha_rad
    av1, aw1 = np.abs(v1), np.abs(w1)
    lin = eps * (abs(v) + av1) / 2 + av1 * av1 / (2 * b)
    ang = eps * (abs(w) + aw1) / 2 + aw1 * aw1 / (2 * al)
    return lin + rho * ang + V * (eps + np.maximum(av1 / b, aw1 / al))


def admissible_arcs(
    d_static: float,
    d_moving: float,
    V: float,
    v: float,
    w: float,
    v1: np.ndarray,
    w1: np.ndarray,
    limits: RobotLimits,
    rho: float,
) -> np.ndarray:
    """Which candidate arcs keep passive safety: against static obstacles (nearest at d_static,
    V = 0) and moving ones (nearest at d_moving, each moving at up to V)."""
    ok = arc_envelope(v, w, v1, w1, 0.0, limits, rho) < d_static
    if np.isfinite(d_moving):
        ok &= arc_envelope(v, w, v1, w1, V, limits, rho) < d_moving
    return ok


def slow_to_admissible(
    state: RobotState,
    V: float,
    d_static: float,
    d_moving: float,
    v1: np.ndarray,
    w1: np.ndarray,
    limits: RobotLimits,
    rho: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Each arc (v1, w1) scaled by the largest s in (0, 1] that makes it admissible.

    `arc_envelope` along s (v1, w1) is a + b s + c s^2 (the max in its V term is linear in s
    too), so s solves a quadratic. Scaled arcs stay reachable when the dynamic window is a box
    holding (0, 0). Arcs with no admissible scale (not even s -> 0) are returned unscaled.
    """
    v, w = state.v, state.omega
    scale = np.ones_like(v1)
    for d, speed in ((d_static, 0.0), (d_moving, V)):
        if not math.isfinite(d):
            continue
        a = arc_envelope(v, w, 0.0, 0.0, speed, limits, rho)
        e1 = arc_envelope(v, w, v1, w1, speed, limits, rho)
        e_half = arc_envelope(v, w, v1 / 2, w1 / 2, speed, limits, rho)
        c = 2 * (e1 - 2 * e_half + a)  # the quadratic through s = 0, 1/2, 1
        b = e1 - a - c
        room = 0.999 * d - a
        with np.errstate(divide="ignore", invalid="ignore"):
            root = np.where(
                c > 1e-12,
                (-b + np.sqrt(np.maximum(b * b + 4 * c * room, 0.0))) / (2 * c),
                np.where(b > 1e-12, room / b, 1.0),
            )
        usable = (room > 0) & (root > 0)
        scale = np.where(usable, np.minimum(scale, np.clip(root, 0.0, 1.0)), scale)
    v1, w1 = v1 * scale, w1 * scale
    # a footprint creeping slower than this is standing still: make it stand still (else it
    # would inch ever closer to an obstacle, down to float rounding)
    creep = np.abs(v1) + rho * np.abs(w1) < MIN_CREEP
    return np.where(creep, 0.0, v1), np.where(creep, 0.0, w1)


#: slowest footprint speed worth commanding, mm/s: slower only inches closer to an obstacle
#: down to float rounding (escaping from one grows the admissible speed geometrically)
MIN_CREEP = 1e-3


def footprint_radius(side: float) -> float:
    """Half the diagonal of the square footprint: the farthest a body point is from the centre."""
    return side * 2**0.5 / 2
