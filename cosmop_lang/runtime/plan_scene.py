"""Plans against the scene's walls: no waypoint inside a wall, no Go To leg through one.

The global layer keeps the robot's square axis-parallel, and its constraints are `<=`: a plan
made with clearance 0 may put the square right against a wall. So a conflict is the *open*
square (at a waypoint), or the open region it sweeps along a straight Go To leg (the hexagon
hull of the square at both ends), meeting a wall's closed rectangle by more than `TOUCH` mm;
touching is allowed. A wall of zero thickness counts too (it has no interior, but crossing it
is no less wrong). Push legs cross their door's wall by design and are not checked here.
"""

from __future__ import annotations

import math

import numpy as np

from ..scene.model import Scene

#: overlaps up to this depth are touching (float rounding of the solver's exact poses), mm
TOUCH = 1e-3


def footprint_conflict(
    x: float, y: float, half: float, scene: Scene
) -> str | None:
    """The name of a wall the open square at (x, y) overlaps, else None."""
    return leg_conflict((x, y), (x, y), half, scene)


def leg_conflict(
    p: tuple[float, float], q: tuple[float, float], half: float, scene: Scene
) -> str | None:
    """The name of the first wall the open square swept from p to q overlaps, else None."""
    h = half
    corners = np.array([[dx, dy] for dx in (-h, h) for dy in (-h, h)], dtype=float)
    hull = np.vstack((corners + p, corners + q))  # its convex hull is the swept region
    axes = [np.array([1.0, 0.0]), np.array([0.0, 1.0])]
    dx, dy = q[0] - p[0], q[1] - p[1]
    length = math.hypot(dx, dy)
    if length > 0:
        axes.append(np.array([-dy, dx]) / length)  # the leg's normal
    for o in scene.obstacles:
        rect = np.array(
            [[float(o.xmin), float(o.ymin)], [float(o.xmax), float(o.ymin)],
             [float(o.xmax), float(o.ymax)], [float(o.xmin), float(o.ymax)]]
        )
        overlaps = True
        for axis in axes:
            a, b = hull @ axis, rect @ axis
            if max(b.min() - a.max(), a.min() - b.max()) >= -TOUCH:
                overlaps = False
                break
        if overlaps:
            return o.name
    return None
