"""Push the door: cut the door's opening out of the wall that the door's straight path crosses.

The planner's walls have no openings; a door is just the pair of robot poses on either side.
At run time the straight path between the two poses crosses a wall; that wall is split into two
pieces around the crossing, leaving an opening of the robot's side plus a margin. The push
itself is a `LineController` run (see `line.py`): straight, under the same passive-safety check
as the DWA, so the robot waits in front of a person in the doorway instead of hitting them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from ..scene.model import Door
from .geometry import segment_rect_overlap

#: a rectangle with a name: (name, (xmin, ymin, xmax, ymax))
NamedRect = tuple[str, tuple[float, float, float, float]]


def door_path(door: Door) -> tuple[tuple[float, float], tuple[float, float]]:
    """The straight path of a door: from q1's position to q2's."""
    return (float(door.q1[0]), float(door.q1[1])), (float(door.q2[0]), float(door.q2[1]))


def cut_opening(walls: Sequence[NamedRect], door: Door, width: float) -> list[NamedRect]:
    """The walls with an opening of `width` cut where the door's straight path crosses them.

    A crossed wall is split across its long axis into the (non-empty) pieces either side of
    the opening, named `wall/1` and `wall/2`; walls the path misses are kept unchanged.
    """
    p, q = door_path(door)
    out: list[NamedRect] = []
    for name, rect in walls:
        span = segment_rect_overlap(p, q, rect)
        if span is None:
            out.append((name, rect))
            continue
        tm = (span[0] + span[1]) / 2
        cx, cy = p[0] + tm * (q[0] - p[0]), p[1] + tm * (q[1] - p[1])
        xmin, ymin, xmax, ymax = rect
        h = width / 2
        if ymax - ymin >= xmax - xmin:  # a wall running along y: open it in y
            pieces = [(xmin, ymin, xmax, min(ymax, cy - h)), (xmin, max(ymin, cy + h), xmax, ymax)]
            pieces = [r for r in pieces if r[3] > r[1]]
        else:
            pieces = [(xmin, ymin, min(xmax, cx - h), ymax), (max(xmin, cx + h), ymin, xmax, ymax)]
            pieces = [r for r in pieces if r[2] > r[0]]
        out.extend((f"{name}/{i + 1}", r) for i, r in enumerate(pieces))
    return out


def push_end(door: Door, start: tuple[float, float], tol: float) -> tuple[float, float] | None:
    """The other door pose's position if `start` is within `tol` of one of the door's poses."""
    p, q = door_path(door)
    if math.hypot(start[0] - p[0], start[1] - p[1]) <= tol:
        return q
    if math.hypot(start[0] - q[0], start[1] - q[1]) <= tol:
        return p
    return None
