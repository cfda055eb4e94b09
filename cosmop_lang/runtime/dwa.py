"""Go To: a Dynamic Window Approach (Fox, Burgard, Thrun 1997) that keeps passive safety.

Each cycle: the dynamic window is the set of (v, w) the robot can reach within one cycle from
its current speeds under its accelerations; a grid of arcs is sampled from it (plus the arc a
plain go-to-point law would pick); an arc is admissible only if its `arc_envelope` is below the
footprint's clearance to every static obstacle (V = 0) and every person (moving at up to V
towards the robot). When the window holds (0, 0), an inadmissible arc is slowed down along its
own direction until it is admissible (`slow_to_admissible`), so the robot can always creep away
from an obstacle it is close to. Admissible arcs are rolled out and scored by heading to the waypoint, progress,
clearance (of the exact footprint) and speed; the best is taken. With no admissible arc the
robot brakes at full deceleration. Near the waypoint the speed is capped so that the robot stops
on it; then it turns on the spot to the heading the next step needs, if any.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .geometry import squares_boundary_distance, squares_rects_distance
from .perception import Perception
from .robot import Command, RobotLimits, RobotState, brake_command, turn_window, wrap_angle
from .safety import admissible_arcs, slow_to_admissible


@dataclass(frozen=True)
class DWAConfig:
    """Sampling and scoring parameters of the DWA."""

    n_v: int = 7  #: linear speeds sampled from the window
    n_w: int = 11  #: turn rates sampled from the window
    horizon: float = 1.5  #: seconds each arc is rolled out for scoring
    n_pred: int = 4  #: points per rolled-out arc
    w_heading: float = 0.5
    w_progress: float = 1.0
    w_clearance: float = 0.3
    w_speed: float = 0.15
    w_leg: float = 0.3  #: cost of straying from the plan's straight leg ...
    leg_scale: float = 500.0  #: ... growing up to this distance from it, mm
    leg_lookahead: float = 600.0  #: the heading aims this far ahead along the leg, mm
    stuck_cycles: int = 30  #: this many cycles without headway (50 mm or 10 deg) is stuck ...
    recover_cycles: int = 20  #: ... and then this many are scored on the goal alone
    clearance_scale: float = 150.0  #: clearance c scores 1 - exp(-c / scale), mm
    approach_decel: float = 0.4  #: fraction of b used to plan the stop on the waypoint
    pos_tol: float = 5.0  #: the controller's own arrival tolerance, mm
    #: arcs that end closer than this to a static obstacle (or a person) lose, mm ...
    contact_margin: float = 15.0
    goal_zone: float = 50.0  #: ... unless they end this close to the waypoint, mm
    turn_clearance: float = 1.0  #: a turn on the spot must keep the corners this clear, mm
    heading_tol: float = math.radians(1.0)  #: its heading tolerance, rad
    #: the DWA reverses only towards a waypoint this close, or to get out of a local minimum
    #: (mm): farther off, backing towards it scores well at once and ends up hugging a wall,
    #: where turning on the spot first is the way
    reverse_range: float = 600.0
    #: no cycle may end closer than this to a static obstacle, unless it ends farther from
    #: them than the robot is now (mm): creeping on into contact (admissibility allows it, ever
    #: slower) leaves a robot that passive safety never lets move again
    stall_margin: float = 5.0


class GoToController:
    """Drive to `goal` (x, y), then turn to `heading` (radians) if one is given."""

    def __init__(
        self,
        goal: tuple[float, float],
        heading: float | None,
        limits: RobotLimits,
        half: float,
        rho: float,
        config: DWAConfig | None = None,
    ) -> None:
        self.goal, self.heading = goal, heading
        self.limits, self.half, self.rho = limits, half, rho
        self.cfg = config or DWAConfig()
        self.phase = "drive"
        self.arrived = False
        self.start: tuple[float, float] | None = None  # the leg starts where the robot is first
        self._anchor: tuple[float, float, float] | None = None  # where it last made headway
        self._still = 0  # cycles since then
        self._recover = 0  # cycles of recovery left

    def command(self, s: RobotState, per: Perception) -> Command:
        """The command for this cycle; `self.arrived` turns true once the robot is there."""
        if self.start is None:
            self.start = (s.x, s.y)
        dist = math.hypot(self.goal[0] - s.x, self.goal[1] - s.y)
        if self.phase == "drive" and dist <= self.cfg.pos_tol:
            self.phase = "turn"
        elif self.phase == "turn" and dist > 4 * self.cfg.pos_tol:
            self.phase = "drive"
        if self.phase == "turn":
            return self._turn(s, per)
        self._watch_headway(s)
        return self._drive(s, per, dist)

    def _watch_headway(self, s: RobotState) -> None:
        """A DWA can settle in a local minimum where standing still scores best: after
        `stuck_cycles` without headway, score `recover_cycles` cycles on the goal alone."""
        a = self._anchor
        if (
            a is None
            or math.hypot(s.x - a[0], s.y - a[1]) > 50.0
            or abs(wrap_angle(s.theta - a[2])) > math.radians(10.0)
        ):
            self._anchor, self._still = (s.x, s.y, s.theta), 0
            return
        self._still += 1
        if self._still >= self.cfg.stuck_cycles and self._recover == 0:
            self._recover = self.cfg.recover_cycles

    # -- final turn on the spot ---------------------------------------------------------------
    def _turn(self, s: RobotState, per: Perception) -> Command:
        lim = self.limits
        err = 0.0 if self.heading is None else wrap_angle(self.heading - s.theta)
        if abs(err) <= self.cfg.heading_tol:
            if s.stopped:
                self.arrived = True
            return brake_command(s, lim)
        err = self._turn_way(s, per, err)
        if err is None:  # the corners would hit something either way round: stay
            return brake_command(s, lim)
        w_want = math.copysign(
            min(lim.omega_max_rad, math.sqrt(lim.alpha_rad * abs(err)), 3.0 * abs(err)), err
        )
        v1 = brake_command(s, lim).v
        w_lo, w_hi = turn_window(s, self.limits)
        w1 = np.unique(
            np.append(np.linspace(w_lo, w_hi, self.cfg.n_w), np.clip(w_want, w_lo, w_hi))
        )
        v1s = np.full_like(w1, v1)
        d_static, d_moving = per.clearance(s.x, s.y, s.theta, self.half)
        if v1 == 0.0 and w_lo <= 0.0 <= w_hi:
            v1s, w1 = slow_to_admissible(
                s, per.V, d_static, d_moving, v1s, w1, self.limits, self.rho
            )
        ok = admissible_arcs(d_static, d_moving, per.V, s.v, s.omega, v1s, w1, lim, self.rho)
        ok &= w1 * err >= 0  # only ever the chosen way round (or not at all)
        if not ok.any():
            return brake_command(s, lim)
        cand = w1[ok]
        return Command(v1, float(cand[np.argmin(np.abs(cand - w_want))]))

    def _turn_way(self, s: RobotState, per: Perception, err: float) -> float | None:
        """The turn still to go, the short way round unless the corners would sweep into
        something on it and not on the long way; None when both ways are blocked."""
        for way in (err, err - math.copysign(2 * math.pi, err)):
            n = max(2, math.ceil(abs(way) / math.radians(5.0)))
            th = s.theta + way * np.linspace(0.0, 1.0, n + 1)[1:]
            xs, ys = np.full_like(th, s.x), np.full_like(th, s.y)
            clear = squares_boundary_distance(xs, ys, th, self.half, per.box)
            if len(per.rects):
                clear = np.minimum(
                    clear, squares_rects_distance(xs, ys, th, self.half, per.rects).min(axis=1)
                )
            if clear.min() > self.cfg.turn_clearance:
                return way
        return None

    # -- driving: the dynamic window -----------------------------------------------------------
    def _drive(self, s: RobotState, per: Perception, dist: float) -> Command:
        lim, cfg = self.limits, self.cfg
        v_cap = math.sqrt(2 * cfg.approach_decel * lim.brake * max(dist - cfg.pos_tol / 2, 0.0))
        reverse = dist <= cfg.reverse_range or self._recover > 0
        v_lo, v_hi = self._v_window(s, min(lim.v_max, v_cap), reverse)
        w_lo, w_hi = turn_window(s, self.limits)
        v_ideal, w_ideal = self._pose_control(s, dist, v_cap)
        vs = np.linspace(v_lo, v_hi, cfg.n_v)
        ws = np.linspace(w_lo, w_hi, cfg.n_w)
        extra_v = [x for x in (0.0, s.v) if v_lo <= x <= v_hi]
        extra_w = [x for x in (0.0, s.omega) if w_lo <= x <= w_hi]
        vs = np.unique(np.concatenate((vs, extra_v)))
        ws = np.unique(np.concatenate((ws, extra_w)))
        v1, w1 = (a.ravel() for a in np.meshgrid(vs, ws, indexing="ij"))
        v1 = np.append(v1, np.clip(v_ideal, v_lo, v_hi))
        w1 = np.append(w1, np.clip(w_ideal, w_lo, w_hi))
        d_static, d_moving = per.clearance(s.x, s.y, s.theta, self.half)
        if v_lo <= 0.0 <= v_hi and w_lo <= 0.0 <= w_hi:
            v1, w1 = slow_to_admissible(s, per.V, d_static, d_moving, v1, w1, lim, self.rho)
        ok = admissible_arcs(d_static, d_moving, per.V, s.v, s.omega, v1, w1, lim, self.rho)
        if ok.any():
            end_clear = self._cycle_end_clearance(s, per, v1[ok], w1[ok])
            ok[ok] = (end_clear >= cfg.stall_margin) | (end_clear >= d_static)
        if not ok.any():
            return brake_command(s, lim)
        v1, w1 = v1[ok], w1[ok]
        nearest = min(d_static, d_moving - standstill_margin(per.V, lim.cycle))
        score = self._score(s, per, dist, v1, w1, nearest)
        i = int(np.argmax(score))
        return Command(float(v1[i]), float(w1[i]))

    def _cycle_end_clearance(
        self, s: RobotState, per: Perception, v1: np.ndarray, w1: np.ndarray
    ) -> np.ndarray:
        """The footprint's clearance to static obstacles where each arc (v -> v1, w -> w1,
        ramped over one cycle: the mean speeds) leaves the robot at the end of this cycle."""
        eps = self.limits.cycle
        v, w = (s.v + v1) / 2, (s.omega + w1) / 2
        th = s.theta + w * eps
        straight = np.abs(w) < 1e-9
        r = np.where(straight, 0.0, v / np.where(straight, 1.0, w))
        xs = np.where(
            straight, s.x + v * eps * math.cos(s.theta), s.x + r * (np.sin(th) - math.sin(s.theta))
        )
        ys = np.where(
            straight, s.y + v * eps * math.sin(s.theta), s.y - r * (np.cos(th) - math.cos(s.theta))
        )
        clear = squares_boundary_distance(xs, ys, th, self.half, per.box)
        if len(per.rects):
            clear = np.minimum(
                clear, squares_rects_distance(xs, ys, th, self.half, per.rects).min(axis=1)
            )
        return clear

    def _v_window(self, s: RobotState, v_cap: float, reverse: bool = True) -> tuple[float, float]:
        """Reachable linear speeds; the sign of v does not flip within one cycle. Without
        `reverse`, no backwards speed is reached (a reversing robot slows down)."""
        lim = self.limits
        dv_up, dv_down = lim.accel * lim.cycle, lim.brake * lim.cycle
        if s.v > 0:
            lo, hi = max(0.0, s.v - dv_down), min(v_cap, s.v + dv_up)
        elif s.v < 0:
            lo, hi = max(-lim.v_back, s.v - dv_up), min(0.0, s.v + dv_down)
            if not reverse:
                lo = hi
        else:
            lo, hi = -min(lim.v_back, dv_up) if reverse else 0.0, min(v_cap, dv_up)
        return lo, max(lo, hi)

    def _pose_control(self, s: RobotState, dist: float, v_cap: float) -> tuple[float, float]:
        """A plain go-to-point law, added to the samples so the DWA can pick it exactly."""
        err = wrap_angle(math.atan2(self.goal[1] - s.y, self.goal[0] - s.x) - s.theta)
        w = float(np.clip(2.0 * err, -self.limits.omega_max_rad, self.limits.omega_max_rad))
        if abs(err) > 0.6:
            return 0.0, w
        return min(v_cap, self.limits.v_max, 1.5 * dist) * math.cos(err), w

    def _score(
        self,
        s: RobotState,
        per: Perception,
        dist: float,
        v1: np.ndarray,
        w1: np.ndarray,
        clear_now: float,
    ) -> np.ndarray:
        """Fox et al.'s objective: heading + progress + clearance + speed, on rolled-out arcs."""
        cfg, lim = self.cfg, self.limits
        # roll each arc out for the horizon, but no further than the waypoint: the robot stops
        # there, so what lies beyond it along the arc must not count against the arc
        reach = np.minimum(cfg.horizon, max(dist, 1.0) / np.maximum(np.abs(v1), 1e-6))
        tau = reach[:, None] * (np.arange(1, cfg.n_pred + 1) / cfg.n_pred)[None, :]
        th = s.theta + w1[:, None] * tau
        straight = np.abs(w1) < 1e-6
        w_safe = np.where(straight, 1.0, w1)[:, None]
        v = v1[:, None]
        c0, s0 = math.cos(s.theta), math.sin(s.theta)
        xs = s.x + np.where(straight[:, None], v * c0 * tau, v / w_safe * (np.sin(th) - s0))
        ys = s.y + np.where(straight[:, None], v * s0 * tau, -v / w_safe * (np.cos(th) - c0))
        gx, gy = self.goal
        d_goal = np.sqrt((gx - xs) ** 2 + (gy - ys) ** 2)
        # follow the plan's straight leg: head for a point on it ahead of the robot, keep near
        # it (its corridor is what the global layer checked against the static obstacles)
        (cx, cy), lateral = self._on_leg(s.x, s.y, xs[:, -1], ys[:, -1])
        bearing = np.arctan2(cy - ys[:, -1], cx - xs[:, -1])
        heading = 1.0 - np.abs(_wrap_arr(bearing - th[:, -1])) / math.pi
        progress = (dist - d_goal.min(axis=1)) / (lim.v_max * cfg.horizon)
        clear, away = self._static_clearance(per, xs, ys, th)
        if len(per.people):
            # near a person the robot must keep more than contact_margin: closer than V(2 eps)
            # it could not set off again until they move (see `arc_envelope`), so count the
            # people's clearance minus that
            people = (self._people_clearance(per, xs, ys, th, tau)
                      - standstill_margin(per.V, lim.cycle))
            clear, away = np.minimum(clear, people), np.minimum(away, people)
        near = min(1.0, dist / 300.0)  # at the waypoint itself, closeness is wanted
        w_clearance, w_leg = cfg.w_clearance, cfg.w_leg
        if self._recover > 0:  # stuck: the goal alone (admissibility still keeps it safe)
            self._recover -= 1
            w_clearance = w_leg = 0.0
            if self._recover == 0:
                self._anchor = None
        score = (
            cfg.w_heading * min(1.0, dist / 500.0) * heading
            + cfg.w_progress * progress
            + w_clearance * near * (1.0 - np.exp(-np.maximum(away, 0.0) / cfg.clearance_scale))
            + cfg.w_speed * v1 / lim.v_max
            - w_leg * np.minimum(lateral / cfg.leg_scale, 1.0)
        )
        # an arc that ends closer than contact_margin to something (and closer than the robot
        # is now: getting away is always fine) is a bad idea, unless it ends on the waypoint,
        # which the plan may have put right against an object (admissibility keeps it slow)
        ok = (clear > cfg.contact_margin) | (clear > clear_now) | (d_goal[:, -1] <= cfg.goal_zone)
        return np.where(ok, score, score - 10.0)

    def _on_leg(
        self, x: float, y: float, xs: np.ndarray, ys: np.ndarray
    ) -> tuple[tuple[float, float], np.ndarray]:
        """The point `leg_lookahead` ahead of (x, y)'s projection on the leg start -> goal, and
        the distances of the points (xs, ys) from the leg."""
        (sx, sy), (gx, gy) = self.start or (x, y), self.goal
        dx, dy = gx - sx, gy - sy
        length = math.hypot(dx, dy)
        if length < 1e-9:
            return (gx, gy), np.hypot(xs - gx, ys - gy)
        ux, uy = dx / length, dy / length
        along = min(length, max(0.0, (x - sx) * ux + (y - sy) * uy) + self.cfg.leg_lookahead)
        lateral = np.abs(-(xs - sx) * uy + (ys - sy) * ux)
        return (sx + along * ux, sy + along * uy), lateral

    def _static_clearance(
        self, per: Perception, xs: np.ndarray, ys: np.ndarray, th: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Exact footprint clearance to static obstacles where each rolled-out arc ends: to
        all of them, and to those not right at the waypoint (which the robot must approach)."""
        px, py, pt = xs[:, -1], ys[:, -1], th[:, -1]
        clear = squares_boundary_distance(px, py, pt, self.half, per.box)
        if not len(per.rects):
            return clear, clear
        d = squares_rects_distance(px, py, pt, self.half, per.rects)
        # what (nearly) touches the waypoint's footprint, axis-parallel there as the plan has it
        gx, gy = np.array([self.goal[0]]), np.array([self.goal[1]])
        at_goal = squares_rects_distance(gx, gy, np.zeros(1), self.half, per.rects)[0] < (
            self.cfg.contact_margin
        )
        away = np.minimum(clear, d[:, ~at_goal].min(axis=1)) if (~at_goal).any() else clear
        return np.minimum(clear, d.min(axis=1)), away

    def _people_clearance(
        self, per: Perception, xs: np.ndarray, ys: np.ndarray, th: np.ndarray, tau: np.ndarray
    ) -> np.ndarray:
        """Least footprint clearance to the people, who walk on at their current velocities."""
        px = per.people[:, 0] + per.velocities[:, 0] * tau[:, :, None]  # (N, H, P)
        py = per.people[:, 1] + per.velocities[:, 1] * tau[:, :, None]
        dx, dy = px - xs[:, :, None], py - ys[:, :, None]
        c, s = np.cos(th)[:, :, None], np.sin(th)[:, :, None]
        ax = np.maximum(np.abs(c * dx + s * dy) - self.half, 0.0)
        ay = np.maximum(np.abs(c * dy - s * dx) - self.half, 0.0)
        return (np.sqrt(ax * ax + ay * ay) - per.radii).min(axis=(1, 2))


def standstill_margin(V: float, cycle: float) -> float:
    """2 V eps: a robot stopped closer than this to a person could not set off again until
    they move (see `arc_envelope`), so the DWA counts people's clearance minus it."""
    return 2.0 * V * cycle


def _wrap_arr(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi
