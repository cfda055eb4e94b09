"""Straight-line motion under passive safety: pushing a door, backing off from an object.

The controller follows the line start -> end (forwards, or backwards with `reverse`), steering
back onto it, and stops precisely at `end`. Each cycle it tries the desired arc, then slower
ones, and takes the fastest that is admissible (`admissible_arcs`); with none it brakes.
"""

from __future__ import annotations

import math

import numpy as np

from .perception import Perception
from .robot import Command, RobotLimits, RobotState, brake_command, turn_window, wrap_angle
from .safety import admissible_arcs, slow_to_admissible

#: speed fractions tried, fastest first, before braking
SPEED_SCALES = (1.0, 0.8, 0.6, 0.45, 0.3, 0.2, 0.12, 0.06, 0.03)
#: how far ahead on the line the steering aims, mm
LOOKAHEAD = 250.0


class LineController:
    """Drive along the straight line start -> end, facing along it (or away, with `reverse`)."""

    def __init__(
        self,
        start: tuple[float, float],
        end: tuple[float, float],
        limits: RobotLimits,
        half: float,
        rho: float,
        *,
        reverse: bool = False,
        pos_tol: float = 5.0,
    ) -> None:
        self.start, self.end = start, end
        self.limits, self.half, self.rho = limits, half, rho
        self.reverse = reverse
        self.pos_tol = pos_tol
        self.psi = math.atan2(end[1] - start[1], end[0] - start[0])  # direction of travel
        self.arrived = False

    def command(self, s: RobotState, per: Perception) -> Command:
        lim = self.limits
        ux, uy = math.cos(self.psi), math.sin(self.psi)
        rem = (self.end[0] - s.x) * ux + (self.end[1] - s.y) * uy
        if rem <= self.pos_tol:
            if s.stopped:
                self.arrived = True
            return brake_command(s, lim)
        lateral = -(s.x - self.start[0]) * uy + (s.y - self.start[1]) * ux
        track = self.psi - math.atan2(lateral, LOOKAHEAD)
        facing = track + math.pi if self.reverse else track
        err = wrap_angle(facing - s.theta)
        eps = lim.cycle
        top = lim.v_back if self.reverse else lim.v_max
        speed = min(top, math.sqrt(lim.brake * max(rem - self.pos_tol / 2, 0.0)))
        sign = -1.0 if self.reverse else 1.0
        cur = sign * s.v  # speed along the direction of travel
        if cur < 0:  # moving the wrong way: stop first (v never flips sign within a cycle)
            return brake_command(s, lim)
        lo = max(0.0, cur - lim.brake * eps)
        hi = max(lo, min(top, cur + lim.accel * eps))
        w_lo, w_hi = turn_window(s, lim)
        w_goal = float(np.clip(2.0 * err, w_lo, w_hi))
        v1 = sign * np.clip(np.array(SPEED_SCALES) * min(speed, hi), lo, hi)
        w1 = np.full_like(v1, w_goal)
        d_static, d_moving = per.clearance(s.x, s.y, s.theta, self.half)
        if lo == 0.0 and w_lo <= 0.0 <= w_hi:  # creep rather than freeze when close
            v1, w1 = slow_to_admissible(s, per.V, d_static, d_moving, v1, w1, lim, self.rho)
        ok = admissible_arcs(d_static, d_moving, per.V, s.v, s.omega, v1, w1, lim, self.rho)
        if not ok.any():
            return brake_command(s, lim)
        i = int(np.argmax(ok))
        return Command(float(v1[i]), float(w1[i]))
