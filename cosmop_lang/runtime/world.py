"""The simulated world: the robot, the objects, the people, the walls and which door is open.

`World.step` advances one control cycle in sub-steps: the robot's speeds ramp to the command
(or fall at full deceleration when it brakes), the people walk, carried objects ride along, and
after every sub-step an observer (the monitor) is called with the world's true state.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..scene.model import Scene
from .geometry import Rects, rects_array
from .log import Clamp
from .people import Crowd, PersonSpec
from .perception import Perception
from .push import NamedRect, cut_opening
from .robot import Command, RobotLimits, RobotState, advance_pose


@dataclass
class ObjectState:
    """An object's centre (mm) and whether the robot carries it."""

    x: float
    y: float
    carried: bool = False


def scene_walls(scene: Scene) -> list[NamedRect]:
    """The scene's obstacles as named rectangles (float)."""
    return [
        (o.name, (float(o.xmin), float(o.ymin), float(o.xmax), float(o.ymax)))
        for o in scene.obstacles
    ]


class World:
    """Everything the simulation moves, and the static maps derived from the scene."""

    def __init__(
        self,
        scene: Scene,
        limits: RobotLimits,
        people: Sequence[PersonSpec],
        rng: np.random.Generator,
        *,
        door_margin: float,
        pose: tuple[float, float, float],
        objects: Mapping[str, ObjectState],
    ) -> None:
        self.scene, self.limits = scene, limits
        self.side = float(scene.agent.l)
        self.half = self.side / 2
        ws = scene.workspace
        h = float(ws.l) / 2
        self.box = (float(ws.x) - h, float(ws.y) - h, float(ws.x) + h, float(ws.y) + h)
        self.object_sides = {b.name: float(b.l) for b in scene.objects}
        walls = scene_walls(scene)
        width = self.side + door_margin
        self.walls: dict[str | None, list[NamedRect]] = {None: walls}
        for door in scene.doors:
            self.walls[door.name] = cut_opening(walls, door, width)
        open_walls = walls
        for door in scene.doors:
            open_walls = cut_opening(open_walls, door, width)
        self._people_walls = rects_array([r for _, r in open_walls])
        self.open_door: str | None = None
        self.robot = RobotState(pose[0], pose[1], math.radians(pose[2]))
        self.objects = {k: ObjectState(v.x, v.y, v.carried) for k, v in objects.items()}
        door_poses = [((float(d.q1[0]), float(d.q1[1])), (float(d.q2[0]), float(d.q2[1])))
                      for d in scene.doors]
        self.crowd = Crowd(people, self.box, rng, door_poses)
        self.t = 0.0
        self.clamps: list[Clamp] = []  #: every command cut to the robot's physical limits
        self._map_key: object = None
        self._map: tuple[list[NamedRect], Rects, Rects] = ([], rects_array([]), rects_array([]))

    # -- static maps ----------------------------------------------------------------------------
    def robot_obstacles(self) -> list[NamedRect]:
        """What the robot must not touch: walls (only the pushed door open) and loose objects."""
        return list(self._robot_map()[0])

    def robot_rects(self) -> Rects:
        """`robot_obstacles` as an (M, 4) array, in the same order."""
        return self._robot_map()[1]

    def people_rects(self) -> Rects:
        """What people bounce off: the walls with every door open, and loose objects."""
        return self._robot_map()[2]

    def _robot_map(self) -> tuple[list[NamedRect], Rects, Rects]:
        """The robot's and the people's static maps, rebuilt only when a door or object changes."""
        # carried objects ride along and are no obstacle: only loose ones are part of the key
        key = (
            self.open_door,
            tuple(None if o.carried else (o.x, o.y) for o in self.objects.values()),
        )
        if key != self._map_key:
            named = list(self.walls[self.open_door])
            loose = []
            for name, o in self.objects.items():
                if not o.carried:
                    h = self.object_sides[name] / 2
                    loose.append((name, (o.x - h, o.y - h, o.x + h, o.y + h)))
            named += loose
            people = np.vstack((self._people_walls, rects_array([r for _, r in loose])))
            self._map = (named, rects_array([r for _, r in named]), people)
            self._map_key = key
        return self._map

    def perceive(self) -> Perception:
        """The controllers' view at the start of a cycle."""
        return Perception(
            rects=self.robot_rects(),
            box=self.box,
            people=self.crowd.pos.copy(),
            radii=self.crowd.radius,
            velocities=self.crowd.velocities(),
            V=self.crowd.max_speed,
        )

    # -- dynamics -------------------------------------------------------------------------------
    def clamp(self, cmd: Command) -> Command:
        """`cmd` cut to what the robot can do in one cycle: speeds within v_max, v_back and
        omega_max; the speed change within A eps (faster) or b eps (slower), the turn rate's
        within alpha eps; no change of direction within a cycle. A cut is logged in `clamps`."""
        lim, r = self.limits, self.robot
        eps = lim.cycle
        v, w, cut = cmd.v, cmd.omega, []
        if v > lim.v_max or v < -lim.v_back:
            v, cut = min(max(v, -lim.v_back), lim.v_max), cut + ["v_max" if v > 0 else "v_back"]
        top = lim.omega_max_rad
        if abs(w) > top:
            w, cut = math.copysign(top, w), cut + ["omega_max"]
        if r.v * v < 0:
            v, cut = 0.0, cut + ["direction"]
        faster = abs(v) > abs(r.v)
        dv = (lim.accel if faster else lim.brake) * eps
        if abs(v - r.v) > dv * (1 + 1e-9):
            v, cut = r.v + math.copysign(dv, v - r.v), cut + ["accel" if faster else "brake"]
        dw = lim.alpha_rad * eps
        if abs(w - r.omega) > dw * (1 + 1e-9):
            w, cut = r.omega + math.copysign(dw, w - r.omega), cut + ["alpha"]
        if not cut:
            return cmd
        self.clamps.append(
            Clamp(
                self.t,
                (cmd.v, math.degrees(cmd.omega)),
                (v, math.degrees(w)),
                ", ".join(cut),
            )
        )
        return Command(v, w, cmd.braking)

    def step(
        self, cmd: Command, substeps: int, observe: Callable[[World], None] | None = None
    ) -> None:
        """One control cycle towards `cmd` (clamped first), in `substeps` exact arcs, observing
        after each."""
        cmd = self.clamp(cmd)
        lim = self.limits
        eps = lim.cycle
        dt = eps / substeps
        r = self.robot
        v0, w0 = r.v, r.omega
        if cmd.braking:
            rate_v, rate_w = lim.brake, lim.alpha_rad
        else:
            rate_v, rate_w = abs(cmd.v - v0) / eps, abs(cmd.omega - w0) / eps
        people_static = self.people_rects()
        for k in range(substeps):
            ta, tb = k * dt, (k + 1) * dt
            va, dist = _ramp(v0, cmd.v, rate_v, ta, tb)
            wa, turn = _ramp(w0, cmd.omega, rate_w, ta, tb)
            r.x, r.y, r.theta = advance_pose(r.x, r.y, r.theta, dist / dt, turn / dt, dt)
            if k == substeps - 1:  # end exactly on the commanded (or braked-to) speeds
                va, wa = cmd.v, cmd.omega
            r.v, r.omega = va, wa
            self.crowd.step(dt, self.t, (r.x, r.y), r.theta, people_static, self.half)
            self.t += dt
            for o in self.objects.values():
                if o.carried:
                    o.x, o.y = r.x, r.y
            if observe is not None:
                observe(self)
        self.t = round(self.t, 9)


def _ramp(x0: float, x1: float, rate: float, ta: float, tb: float) -> tuple[float, float]:
    """A value moving from x0 towards x1 at `rate`, then holding x1: (value at tb, integral
    over [ta, tb])."""

    def at(t: float) -> float:
        step = rate * t
        return x1 if abs(x1 - x0) <= step else x0 + math.copysign(step, x1 - x0)

    xa, xb = at(ta), at(tb)
    reach = abs(x1 - x0) / rate if rate > 0 else math.inf
    if ta < reach < tb:  # the ramp reaches x1 inside [ta, tb]
        return xb, (xa + x1) / 2 * (reach - ta) + x1 * (tb - reach)
    return xb, (xa + xb) / 2 * (tb - ta)
