"""Pick Up and Leave: gripper events that change an object's state while the robot stands still.

The gripper reaches an object straight ahead whose near side is between 0 and `grip_reach` mm
from the robot's front face (laterally within the tolerance). It lifts it on board, where it
rides at the robot's centre inside the footprint, and on Leave sets it down ahead again: at the
plan's spot for it when the gripper reaches that, else `grip_gap` ahead. The robot itself keeps
`grip_gap` (at least) from an object it grips, so it never has to touch one: the plan's poses
may already leave that gap (the library's `grip_gap` constant); where they do not, the Go To
before stops short by the difference (`approach_offset`).
"""

from __future__ import annotations

import math

from .geometry import rects_array, square_discs_distance, square_rects_distance
from .robot import angle_between
from .world import World


def ahead_of(world: World, x: float, y: float, side: float) -> tuple[float, float]:
    """(gap from the robot's front face to the near side, lateral offset) of an object of this
    side centred at (x, y), in the robot's frame."""
    r = world.robot
    c, s = math.cos(r.theta), math.sin(r.theta)
    dx, dy = x - r.x, y - r.y
    return c * dx + s * dy - world.half - side / 2, -s * dx + c * dy


def approach_offset(plan_gap: float, grip_gap: float) -> float:
    """How much shorter than the plan's pose the robot stops before gripping: the plan leaves
    `plan_gap` between the robot and the object, the robot wants `grip_gap` at least."""
    return max(0.0, grip_gap - plan_gap)


def pick_up(world: World, name: str, pos_tol: float, heading_tol: float) -> str | None:
    """Pick `name` up; None on success, else why not (the world is unchanged then)."""
    r = world.robot
    if any(o.carried for o in world.objects.values()):
        return "the robot already carries an object"
    heading = angle_between(math.degrees(r.theta), 0.0)
    if heading > heading_tol:
        return f"heading {heading:.1f} deg off 0"
    o = world.objects[name]
    gap, lateral = ahead_of(world, o.x, o.y, world.object_sides[name])
    if not (-pos_tol <= gap <= world.limits.grip_reach + pos_tol) or abs(lateral) > pos_tol:
        return f"{name} is out of the gripper's reach ({gap:.0f} mm ahead, {lateral:.0f} mm aside)"
    o.carried, o.x, o.y = True, r.x, r.y
    return None


def leave(
    world: World, name: str, planned: tuple[float, float] | None = None, pos_tol: float = 0.0
) -> str | None:
    """Set `name` down ahead; None on success, else why not (try again later if a person
    stands there)."""
    o = world.objects[name]
    if not o.carried:
        return f"the robot does not carry {name}"
    side = world.object_sides[name]
    r = world.robot
    reach = world.half + world.limits.grip_gap + side / 2
    x, y = r.x + reach * math.cos(r.theta), r.y + reach * math.sin(r.theta)
    if planned is not None:
        gap, lateral = ahead_of(world, planned[0], planned[1], side)
        if 0.0 <= gap <= world.limits.grip_reach and abs(lateral) <= pos_tol:
            x, y = planned
    h = side / 2
    others = [rect for n, rect in world.robot_obstacles() if n != name]
    # touching a wall or another object is fine (the planner allows it), overlapping is not
    inner = h - 0.5
    if others and square_rects_distance(x, y, 0.0, inner, rects_array(others)).min() <= 0:
        return f"no room to set {name} down at ({x:.0f}, {y:.0f})"
    crowd = world.crowd
    if len(crowd.names) and square_discs_distance(x, y, 0.0, h, crowd.pos, crowd.radius).min() <= 0:
        return f"a person stands where {name} goes"
    o.carried, o.x, o.y = False, x, y
    return None
