"""The safety monitor: checks passive safety on the world's true state, apart from the controllers.

After every physics sub-step (several per control cycle) it measures the footprint's distance
to every wall piece, loose object, the workspace edge and every person, and records a violation
when the robot moves (v != 0 or w != 0) while an obstacle is within its `stopping_envelope`
(`envelope`) or touching it (`contact`). At every cycle start it also re-checks the command the
controller chose: an arc that is not full braking must have its `arc_envelope` of clearance
(`unsafe-command`). Consecutive failing checks of one obstacle merge into one episode.
"""

from __future__ import annotations

import math

import numpy as np

from .geometry import (
    square_boundary_distance,
    square_discs_distance,
    square_rects_distance,
)
from .log import Violation
from .robot import Command, RobotLimits
from .safety import arc_envelope, footprint_radius, stopping_envelope
from .world import World


class Monitor:
    """Watches a `World`; collects `violations` and the least distances seen."""

    def __init__(self, limits: RobotLimits, side: float) -> None:
        self.limits = limits
        self.half = side / 2
        self.rho = footprint_radius(side)
        self.violations: list[Violation] = []
        self.min_distance = math.inf
        self.min_person_distance = math.inf
        self.min_moving_distance = math.inf  #: least distance to anything while moving
        self.checks = 0
        self._open: dict[tuple[str, str], int] = {}  # (kind, obstacle) -> index of its episode

    def _distances(self, world: World, upto: float) -> tuple[list[str], np.ndarray, np.ndarray]:
        """Names, footprint distances and speed bounds of everything the robot must avoid.
        Static distances beyond `upto` may be lower bounds (see `square_rects_distance`)."""
        r = world.robot
        named = world.robot_obstacles()
        names = [n for n, _ in named] + ["workspace edge"] + list(world.crowd.names)
        d_rects = square_rects_distance(
            r.x,
            r.y,
            r.theta,
            self.half,
            world.robot_rects(),
            # beyond this only lower bounds, which are above both running minima: exact enough
            upto=max(upto, self.min_distance, self.min_moving_distance),
        )
        d_edge = square_boundary_distance(r.x, r.y, r.theta, self.half, world.box)
        d_people = square_discs_distance(
            r.x, r.y, r.theta, self.half, world.crowd.pos, world.crowd.radius
        )
        d = np.concatenate((d_rects, [d_edge], d_people))
        V = np.concatenate(
            (np.zeros(len(named) + 1), np.full(len(d_people), world.crowd.max_speed))
        )
        return names, d, V

    def observe(self, world: World) -> None:
        """Check the invariant on the current true state (call after every sub-step)."""
        self.checks += 1
        r = world.robot
        names, d, V = self._distances(
            world, stopping_envelope(r.v, r.omega, 0.0, self.limits, self.rho)
        )
        n_static = len(d) - len(world.crowd.names)
        if len(d):
            self.min_distance = min(self.min_distance, float(d.min()))
        if n_static < len(d):
            self.min_person_distance = min(self.min_person_distance, float(d[n_static:].min()))
        flagged: set[tuple[str, str]] = set()
        if not r.stopped:
            if len(d):
                self.min_moving_distance = min(self.min_moving_distance, float(d.min()))
            env = stopping_envelope(r.v, r.omega, V, self.limits, self.rho)
            for i in np.nonzero(d <= env)[0]:
                kind = "contact" if d[i] <= 0 else "envelope"
                flagged.add(self._record(kind, names[i], world.t, d[i], env[i], r.v, r.omega))
        self._close(flagged, {"contact", "envelope"})

    def check_command(self, world: World, cmd: Command) -> None:
        """Check the controller's choice at the start of a cycle (full braking is always allowed)."""
        flagged: set[tuple[str, str]] = set()
        if not cmd.braking:
            r = world.robot
            names, d, V = self._distances(
                world, arc_envelope(r.v, r.omega, cmd.v, cmd.omega, 0.0, self.limits, self.rho)
            )
            need = arc_envelope(r.v, r.omega, cmd.v, cmd.omega, V, self.limits, self.rho)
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
