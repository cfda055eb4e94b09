"""How a Go To step is driven: the DWA, with a square approach for the gripper and a back-off.

A unicycle with a square footprint cannot always turn on the spot: its corners sweep
`rho - half` (83 mm for a 400 mm robot) beyond its sides. Two situations need care:

* the goal is tight (no room to turn there: a grip pose right in front of an object, a pose
  the plan puts against a wall): the robot drives (DWA) to a stage point up to
  `STAGE_DISTANCE` straight behind it along an axis (heading 0 for the gripper), turns to that
  heading there, then drives straight in, its square parallel to the plan's corridors;
* the robot stands where it cannot turn (just after gripping, the object is right ahead) and
  the goal is not straight ahead: it first backs off `BACKOFF` mm in a straight line.

Each only when it is needed and its own pose has room to turn; otherwise plain DWA.
"""

from __future__ import annotations

import math
from typing import Protocol

from .dwa import DWAConfig, GoToController
from .geometry import square_boundary_distance, square_rects_min_distance
from .line import LineController
from .perception import Perception
from .robot import Command, RobotState, angle_between, wrap_angle
from .world import World

#: a gripper approach starts this far short of the grip pose, straight behind it (mm) ...
STAGE_DISTANCE = 300.0
#: ... or, where there is no room to turn there, the first of these that has it
STAGE_DISTANCES = (STAGE_DISTANCE, 220.0, 160.0, 120.0)
#: how far the robot backs off when it can neither turn nor drive on (mm)
BACKOFF = 150.0
#: room to spare when deciding whether the robot can turn on the spot somewhere (mm)
TURN_SPARE = 5.0


class Controller(Protocol):
    """What the supervisor drives: a command per cycle until `arrived`."""

    arrived: bool

    def command(self, s: RobotState, per: Perception) -> Command: ...


class ChainedController:
    """Controllers run one after the other; arrived when the last one is."""

    def __init__(self, parts: list[Controller]) -> None:
        self.parts = parts
        self.arrived = False

    def command(self, s: RobotState, per: Perception) -> Command:
        while self.parts[0].arrived and len(self.parts) > 1:
            self.parts.pop(0)
        cmd = self.parts[0].command(s, per)
        if len(self.parts) > 1 and self.parts[0].arrived:
            self.parts.pop(0)
        self.arrived = len(self.parts) == 1 and self.parts[0].arrived
        return cmd


def goto_controller(
    world: World,
    goal: tuple[float, float],
    heading: float | None,
    rho: float,
    dwa: DWAConfig,
) -> Controller:
    """The controller (chain) that takes the robot from where it is to `goal`, then `heading`
    (degrees, or None for any)."""
    lim, half = world.limits, world.half
    staged = stage_point(world, goal, heading, rho)
    parts: list[Controller] = []
    backoff = backoff_line(world, staged[0] if staged else goal, rho)
    if backoff is not None:
        parts.append(backoff)
    if staged is None:
        rad = None if heading is None else math.radians(heading)
        parts.append(GoToController(goal, rad, lim, half, rho, dwa))
    else:  # to the stage point, turn there, then straight in (backwards when staged ahead)
        stage, axis, reverse = staged
        parts.append(GoToController(stage, math.radians(axis), lim, half, rho, dwa))
        parts.append(LineController(stage, goal, lim, half, rho, reverse=reverse))
    return parts[0] if len(parts) == 1 else ChainedController(parts)


def stage_point(
    world: World, goal: tuple[float, float], heading: float | None, rho: float
) -> tuple[tuple[float, float], float, bool] | None:
    """Where a straight, axis-parallel approach to a tight `goal` starts, its heading, and
    whether it is driven backwards.

    Tight: the robot could not turn on the spot at the goal. The approach runs along `heading`
    if one is required, else along whichever of 0, 90, 180, 270 degrees is closest to the
    robot's bearing to the goal and has a stage point with room to turn (the longest of
    `STAGE_DISTANCES`) and a clear straight way in. Where a required heading leaves no such
    stage point behind the goal (the goal faces away from a wall), the stage point is ahead of
    it and the robot reverses in, facing `heading` (if it may reverse: `v_back` > 0). None when
    the goal is not tight, when the robot already is on the approach, or when no stage point
    has room.
    """
    r = world.robot
    room = rho - world.half + TURN_SPARE
    gx, gy = goal
    if static_clearance(world, gx, gy) > room:
        return None
    if heading is not None:
        axes = [heading]
    else:
        bearing = math.degrees(math.atan2(gy - r.y, gx - r.x))
        axes = sorted((0.0, 90.0, 180.0, 270.0), key=lambda a: angle_between(a, bearing))
    sides = (1.0, -1.0) if heading is not None and world.limits.v_back > 0 else (1.0,)
    for side in sides:  # 1: stage behind the goal, drive in forwards; -1: ahead, reverse in
        for axis in axes:
            ux, uy = side * math.cos(math.radians(axis)), side * math.sin(math.radians(axis))
            behind = (gx - r.x) * ux + (gy - r.y) * uy
            aside = -(gx - r.x) * uy + (gy - r.y) * ux
            on_line = 0 <= behind <= STAGE_DISTANCE + 10 and abs(aside) <= 10
            if on_line and angle_between(math.degrees(r.theta), axis) <= 2:
                return None
            for back in STAGE_DISTANCES:  # the longest approach there is room for
                stage = (gx - back * ux, gy - back * uy)
                if static_clearance(world, *stage) > room and _straight_way_clear(
                    world, stage, goal, math.radians(axis)
                ):
                    return stage, axis, side < 0
    return None


def _straight_way_clear(
    world: World, start: tuple[float, float], end: tuple[float, float], theta: float
) -> bool:
    """Whether the footprint, turned by `theta`, clears every static obstacle along the
    straight line start -> end, up to the last 20 mm (a stage point beyond a wall is no way in;
    the goal itself may be flush against something, as plans with no clearance put it)."""
    n = max(2, math.ceil(math.hypot(end[0] - start[0], end[1] - start[1]) / 20.0))
    return all(
        static_clearance(
            world,
            start[0] + (end[0] - start[0]) * k / n,
            start[1] + (end[1] - start[1]) * k / n,
            theta,
        )
        > 0.0
        for k in range(n)
    )


def backoff_line(world: World, goal: tuple[float, float], rho: float) -> LineController | None:
    """A straight reverse of `BACKOFF` mm when the robot can neither turn on the spot nor
    drive straight at `goal`, and the pose behind it has room to turn; else None."""
    r = world.robot
    room = rho - world.half + TURN_SPARE
    if static_clearance(world, r.x, r.y, r.theta) > room:
        return None
    bearing = math.atan2(goal[1] - r.y, goal[0] - r.x)
    if abs(wrap_angle(bearing - r.theta)) < math.radians(20):
        return None
    back = (r.x - BACKOFF * math.cos(r.theta), r.y - BACKOFF * math.sin(r.theta))
    if static_clearance(world, back[0], back[1], r.theta) <= room:
        return None
    return LineController((r.x, r.y), back, world.limits, world.half, rho, reverse=True)


def static_clearance(world: World, x: float, y: float, theta: float = 0.0) -> float:
    """Footprint clearance at (x, y, theta) to walls, loose objects and the workspace edge."""
    return min(
        square_boundary_distance(x, y, theta, world.half, world.box),
        square_rects_min_distance(x, y, theta, world.half, world.robot_rects()),
    )
