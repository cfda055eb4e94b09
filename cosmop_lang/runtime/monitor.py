"""The safety monitor: checks passive safety on the world's true state, independently.

It shares no code with the controllers (`dwa.py`, `line.py`, `safety.py`, `geometry.py`): the
distances come from `monitor_geometry`, and the conditions are written out below from the
paper, in their own form. What it checks, and the violation kind each failure is recorded as:

* every command the robot executes (`check_command`, once per cycle, after the world's clamp):
  unless it is full braking, the IJRR admissibility condition (Mitsch et al. 2017, the
  controller's guard, with the command's own acceleration a in place of A) plus the turning
  extension must hold for every obstacle (`unsafe-command`);
* after every physics sub-step (`observe`): the invariant phi_ps with turning, "stopped, or
  every obstacle outside the stopping envelope" (`envelope`; `contact` when touching), each
  person's speed against the V the robot assumes (`person-speed`), the robot's speeds against
  its limits (`speed-limit`) and its speed changes against A, b and alpha (`acceleration`).

A person touching the robot while it stands still is no violation (passive safety: the robot
was stopped): it is a `Contact`, counted apart. Consecutive failing checks of one obstacle merge
into one episode.
"""

from __future__ import annotations

import math

import numpy as np

from .log import ROBOT_FAULT_KINDS, Contact, Violation
from .monitor_geometry import (
    footprint_discs_distance,
    footprint_edge_distance,
    footprint_rects_distance,
)
from .robot import Command, RobotLimits
from .world import World

#: slack on the kinematic checks (relative): float rounding of the ramps
KINEMATIC_SLACK = 1e-6
#: walls and objects nearer than this (mm) get their exact distance every check (farther ones a
#: lower bound, unless a check needs more): `min_distance_moving` is exact below it
EXACT_WITHIN = 1000.0
#: slack on the people's speed check, mm/s
SPEED_SLACK = 1e-6

__all__ = ["ROBOT_FAULT_KINDS", "Monitor", "ijrr_admissible_margin", "phi_ps_envelope"]


def ijrr_admissible_margin(
    v: float, w: float, v1: float, w1: float, V: float, limits: RobotLimits, rho: float
) -> float:
    """The clearance a command (v, w) -> (v1, w1) needs to be admissible.

    Translation, the IJRR guard with the command's acceleration a = (|v1| - |v|)/eps:
        v^2/2b + V v/b + (a/b + 1)(a eps^2/2 + eps (v + V))
    (the robot's travel in the cycle and while braking after it, and a person's at V for as long).
    Turning: the footprint's corners at rho from the centre sweep rho times the angle turned in
    the cycle (gamma = (|w1| - |w|)/eps) and while braking at alpha:
        rho (|w| eps + gamma eps^2/2 + w1^2/2 alpha)
    and if the turn takes longer to stop than the translation, the person walks on that long:
        V max(0, |w1|/alpha - |v1|/b).
    """
    b, eps, al = limits.brake, limits.cycle, math.radians(limits.alpha)
    sv, sv1, sw, sw1 = abs(v), abs(v1), abs(w), abs(w1)
    a = (sv1 - sv) / eps
    translation = sv * sv / (2 * b) + V * sv / b + (a / b + 1) * (
        a * eps * eps / 2 + eps * (sv + V)
    )
    gamma = (sw1 - sw) / eps
    turning = rho * (sw * eps + gamma * eps * eps / 2 + sw1 * sw1 / (2 * al))
    longer_turn = V * max(0.0, sw1 / al - sv1 / b)
    return translation + turning + longer_turn


def phi_ps_envelope(v: float, w: float, V: np.ndarray, limits: RobotLimits, rho: float) -> np.ndarray:
    """phi_ps with turning: how near an obstacle moving at V may be while the robot moves at
    (v, w): braking distance v^2/2b, the corners' sweep while the turn stops rho w^2/2 alpha,
    and what the obstacle walks until both have stopped, V max(|v|/b, |w|/alpha)."""
    b, al = limits.brake, math.radians(limits.alpha)
    stop_time = max(abs(v) / b, abs(w) / al)
    return v * v / (2 * b) + rho * w * w / (2 * al) + V * stop_time


class Monitor:
    """Watches a `World`; collects `violations`, people's `contacts` and the least distances."""

    def __init__(self, limits: RobotLimits, side: float) -> None:
        self.limits = limits
        self.half = side / 2
        self.rho = math.hypot(self.half, self.half)
        self.violations: list[Violation] = []
        self.contacts: list[Contact] = []
        self.min_distance = math.inf
        self.min_person_distance = math.inf
        self.min_moving_distance = math.inf  #: least distance to anything while moving
        self.checks = 0
        self._open: dict[tuple[str, str], int] = {}  # (kind, obstacle) -> index of its episode
        self._open_contacts: dict[str, int] = {}
        self._last: tuple[float, float, float, np.ndarray] | None = None  # t, v, w, people
        self._cache: tuple[object, float, tuple[list[str], np.ndarray, np.ndarray]] | None = None

    def _distances(
        self, world: World, upto: float = 0.0
    ) -> tuple[list[str], np.ndarray, np.ndarray]:
        """Names, signed footprint distances and speed bounds of everything to avoid. Walls and
        objects farther than max(`upto`, `EXACT_WITHIN`) get a lower bound (the centre's
        distance to them minus rho) instead of the exact distance: both are above anything the
        checks compare them with."""
        r = world.robot
        rects = world.robot_rects()
        # the check of a command sees the state the last sub-step's check saw: measure once
        key = (world.t, r.x, r.y, r.theta, id(rects), world.crowd.pos.tobytes())
        if self._cache is not None and self._cache[0] == key and self._cache[1] >= upto:
            return self._cache[2]
        named = world.robot_obstacles()
        names = [n for n, _ in named] + ["workspace edge"] + list(world.crowd.names)
        dx = np.maximum(np.maximum(rects[:, 0] - r.x, r.x - rects[:, 2]), 0.0)
        dy = np.maximum(np.maximum(rects[:, 1] - r.y, r.y - rects[:, 3]), 0.0)
        d_rects = np.hypot(dx, dy) - self.rho
        near = d_rects <= max(upto, EXACT_WITHIN)
        d_rects[near] = footprint_rects_distance(r.x, r.y, r.theta, self.half, rects[near])
        d = np.concatenate(
            (
                d_rects,
                [footprint_edge_distance(r.x, r.y, r.theta, self.half, world.box)],
                footprint_discs_distance(
                    r.x, r.y, r.theta, self.half, world.crowd.pos, world.crowd.radius
                ),
            )
        )
        V = np.concatenate(
            (np.zeros(len(named) + 1), np.full(len(world.crowd.names), world.crowd.max_speed))
        )
        self._cache = (key, max(upto, EXACT_WITHIN), (names, d, V))
        return names, d, V

    def observe(self, world: World) -> None:
        """Check the invariant and the kinematics on the current true state (every sub-step)."""
        self.checks += 1
        r = world.robot
        names, d, V = self._distances(world, phi_ps_envelope(r.v, r.omega, np.zeros(1),
                                                             self.limits, self.rho)[0])
        n_static = len(d) - len(world.crowd.names)
        self.min_distance = min(self.min_distance, float(d.min()))
        flagged: set[tuple[str, str]] = set()
        dt = 0.0 if self._last is None else world.t - self._last[0]
        if n_static < len(d):
            self.min_person_distance = min(self.min_person_distance, float(d[n_static:].min()))
        if r.v != 0.0 or r.omega != 0.0:
            self.min_moving_distance = min(self.min_moving_distance, float(d.min()))
            env = phi_ps_envelope(r.v, r.omega, V, self.limits, self.rho)
            for i in np.nonzero(d <= env)[0]:
                kind = "contact" if d[i] <= 0 else "envelope"
                flagged.add(self._record(kind, names[i], world.t, d[i], env[i], r.v, r.omega))
            self._close_contacts(set())
        else:
            touching = {names[i] for i in range(n_static, len(d)) if d[i] <= 0}
            for name in touching:
                self._contact(name, world.t, dt, float(d[names.index(name)]))
            self._close_contacts(touching)
        flagged |= self._kinematics(world, dt)
        self._close(flagged, {"contact", "envelope", "person-speed", "speed-limit", "acceleration"})
        self._last = (world.t, r.v, r.omega, world.crowd.pos.copy())

    def _kinematics(self, world: World, dt: float) -> set[tuple[str, str]]:
        """People's speeds against V; the robot's speeds and speed changes against its limits."""
        lim, r, flagged = self.limits, world.robot, set()
        slack = 1 + KINEMATIC_SLACK
        w_max = math.radians(lim.omega_max) * slack
        if r.v > lim.v_max * slack or -r.v > lim.v_back * slack or abs(r.omega) > w_max:
            flagged.add(self._record("speed-limit", "robot", world.t, 0.0, 0.0, r.v, r.omega))
        if self._last is None or dt <= 0:
            return flagged
        _, v0, w0, people0 = self._last
        up = abs(r.v) > abs(v0) and r.v * v0 >= 0
        dv_max = (lim.accel if up else lim.brake) * dt * slack + 1e-9
        dw_max = math.radians(lim.alpha) * dt * slack + 1e-9
        if abs(r.v - v0) > dv_max or abs(r.omega - w0) > dw_max:
            flagged.add(self._record("acceleration", "robot", world.t, 0.0, 0.0, r.v, r.omega))
        if len(people0) == len(world.crowd.pos) and len(people0):
            speeds = np.hypot(*(world.crowd.pos - people0).T) / dt
            for j in np.nonzero(speeds > world.crowd.max_speed + SPEED_SLACK)[0]:
                name = world.crowd.names[j]
                flagged.add(self._record("person-speed", name, world.t, float(speeds[j]),
                                         world.crowd.max_speed, r.v, r.omega))
        return flagged

    def check_command(self, world: World, cmd: Command) -> None:
        """Check the command about to be executed (full braking is always allowed)."""
        flagged: set[tuple[str, str]] = set()
        if not cmd.braking:
            r = world.robot
            static_need = ijrr_admissible_margin(
                r.v, r.omega, cmd.v, cmd.omega, 0.0, self.limits, self.rho
            )
            names, d, V = self._distances(world, static_need)
            need_for = {
                speed: ijrr_admissible_margin(
                    r.v, r.omega, cmd.v, cmd.omega, speed, self.limits, self.rho
                )
                for speed in set(V.tolist())
            }
            need = np.array([need_for[speed] for speed in V.tolist()])
            for i in np.nonzero(d <= need)[0]:
                flagged.add(
                    self._record(
                        "unsafe-command", names[i], world.t, d[i], need[i], cmd.v, cmd.omega
                    )
                )
        self._close(flagged, {"unsafe-command"})

    def _record(
        self, kind: str, obstacle: str, t: float, d: float, env: float, v: float, w: float
    ) -> tuple[str, str]:
        key = (kind, obstacle)
        new = Violation(kind, obstacle, t, t, float(d), float(env), float(v), math.degrees(w))
        i = self._open.get(key)
        if i is None:
            self._open[key] = len(self.violations)
            self.violations.append(new)
        else:
            old = self.violations[i]
            worst = new if new.distance - new.envelope < old.distance - old.envelope else old
            self.violations[i] = Violation(
                kind, obstacle, old.time, t, worst.distance, worst.envelope, worst.v, worst.omega
            )
        return key

    def _close(self, flagged: set[tuple[str, str]], kinds: set[str]) -> None:
        """End the episodes of these kinds that were not flagged this time."""
        for key in [k for k in self._open if k[0] in kinds and k not in flagged]:
            del self._open[key]

    def _contact(self, person: str, t: float, dt: float, d: float) -> None:
        i = self._open_contacts.get(person)
        if i is None:
            self._open_contacts[person] = len(self.contacts)
            self.contacts.append(Contact(person, t, t, dt, d))
        else:
            old = self.contacts[i]
            self.contacts[i] = Contact(person, old.start, t, old.duration + dt, min(old.depth, d))

    def _close_contacts(self, touching: set[str]) -> None:
        for name in [n for n in self._open_contacts if n not in touching]:
            del self._open_contacts[name]
