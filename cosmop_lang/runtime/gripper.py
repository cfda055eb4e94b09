"""Pick Up and Leave: gripper events that change an object's state while the robot stands still.

The gripper works `grip_gap` mm in front of the robot's front face: it picks up an object whose
centre is there (the global layer's b.x - (b.l + a.l)/2 pose, less the gap that the preceding
Go To leaves so that the robot never has to touch the object), lifts it on board, where it
rides at the robot's centre inside the footprint, and sets it down there again on Leave (at
the plan's position for it, if that is within the gripper's reach of where it holds it).
"""

from __future__ import annotations

import math

from .geometry import rects_array, square_discs_distance, square_rects_distance
from .robot import angle_between
from .world import World


def grip_point(world: World, side: float) -> tuple[float, float]:
    """Where the centre of an object of this side is when the gripper holds it."""
    r = world.robot
    reach = world.half + world.limits.grip_gap + side / 2
    return r.x + reach * math.cos(r.theta), r.y + reach * math.sin(r.theta)


def pick_up(world: World, name: str, pos_tol: float, heading_tol: float) -> str | None:
    """Pick `name` up; None on success, else why not (the world is unchanged then)."""
    r = world.robot
    if any(o.carried for o in world.objects.values()):
        return "the robot already carries an object"
    heading = angle_between(math.degrees(r.theta), 0.0)
    if heading > heading_tol:
        return f"heading {heading:.1f} deg off 0"
    o = world.objects[name]
    gx, gy = grip_point(world, world.object_sides[name])
    off = math.hypot(o.x - gx, o.y - gy)
    if off > pos_tol:
        return f"{name} is {off:.0f} mm from the gripper"
    o.carried, o.x, o.y = True, r.x, r.y
    return None


def leave(
    world: World, name: str, planned: tuple[float, float] | None = None, reach: float = 0.0
) -> str | None:
    """Set `name` down in front of the robot; None on success, else why not (try again later
    if a person stands there).

    The gripper sets it down at `planned` (the plan's position for it) when that is within
    `reach` mm of where it holds it: the small offsets of the robot's stop would otherwise add
    up, and the plan packs objects and later poses against each other to the millimetre.
    """
    o = world.objects[name]
    if not o.carried:
        return f"the robot does not carry {name}"
    side = world.object_sides[name]
    x, y = grip_point(world, side)
    if planned is not None and math.hypot(planned[0] - x, planned[1] - y) <= reach:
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
