"""What the controllers see each cycle: static rectangles, the workspace edge, people and V.

The simulation gives the controllers perfect perception (positions, not intentions): the
people's current velocities are there for the DWA's scoring only; safety assumes the worst case,
every person heading for the robot at V.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .geometry import (
    Rects,
    square_boundary_distance,
    square_discs_distance,
    square_rects_min_distance,
)


@dataclass(frozen=True)
class Perception:
    """A snapshot of the robot's surroundings at the start of a cycle."""

    rects: Rects  #: (M, 4) static rectangles: walls (doors closed unless pushed), loose objects
    box: tuple[float, float, float, float]  #: the workspace [xmin, ymin, xmax, ymax]
    people: np.ndarray  #: (P, 2) centres
    radii: np.ndarray  #: (P,)
    velocities: np.ndarray  #: (P, 2), mm/s
    V: float  #: top speed of any moving obstacle, mm/s

    def clearance(self, x: float, y: float, theta: float, half: float) -> tuple[float, float]:
        """Distances from the footprint at (x, y, theta) to the nearest static obstacle (the
        workspace edge included) and to the nearest person (inf when there is none)."""
        d_static = min(
            square_boundary_distance(x, y, theta, half, self.box),
            square_rects_min_distance(x, y, theta, half, self.rects),
        )
        d_moving = math.inf
        if len(self.people):
            d_moving = float(
                square_discs_distance(x, y, theta, half, self.people, self.radii).min()
            )
        return d_static, d_moving
