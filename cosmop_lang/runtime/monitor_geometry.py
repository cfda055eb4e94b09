"""Signed distances for the safety monitor, written apart from the controllers' `geometry`.

The monitor must not share code with what it checks, so the footprint's distances are derived
here a second way: the square's corners and edges explicitly, point-to-segment distances for
shapes that are apart (two disjoint convex polygons are closest at a vertex of one of them), and
the separating-axis test's largest separation, negative, as the depth of an overlap. Rectangles
are (M, 4) rows [xmin, ymin, xmax, ymax]; a distance is negative when shapes overlap.
"""

from __future__ import annotations

import math

import numpy as np


def footprint_corners(x: float, y: float, theta: float, half: float) -> np.ndarray:
    """The square's (4, 2) corners, counter-clockwise from front-left in its own frame."""
    u = np.array([math.cos(theta), math.sin(theta)])  # forward
    n = np.array([-u[1], u[0]])  # left
    c = np.array([x, y])
    return np.array([c + half * (u + n), c + half * (-u + n), c + half * (-u - n), c + half * (u - n)])


def _point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances from points p (..., 2) to segments a -> b (..., 2), broadcast."""
    ab = b - a
    L2 = np.sum(ab * ab, axis=-1)
    t = np.where(L2 > 0, np.sum((p - a) * ab, axis=-1) / np.where(L2 > 0, L2, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    q = a + t[..., None] * ab
    return np.hypot(*np.moveaxis(p - q, -1, 0))


def footprint_rects_distance(
    x: float, y: float, theta: float, half: float, rects: np.ndarray
) -> np.ndarray:
    """(M,) signed distances from the footprint to each rectangle."""
    if not len(rects):
        return np.zeros(0)
    sq = footprint_corners(x, y, theta, half)  # (4, 2)
    rc = np.stack(
        [
            rects[:, [0, 1]],
            rects[:, [2, 1]],
            rects[:, [2, 3]],
            rects[:, [0, 3]],
        ],
        axis=1,
    )  # (M, 4, 2)
    sq_a, sq_b = sq, np.roll(sq, -1, axis=0)
    rc_a, rc_b = rc, np.roll(rc, -1, axis=1)
    # square corners -> rectangle edges: (M, 4 corners, 4 edges)
    d1 = _point_segment(sq[None, :, None, :], rc_a[:, None, :, :], rc_b[:, None, :, :])
    # rectangle corners -> square edges
    d2 = _point_segment(rc[:, :, None, :], sq_a[None, None, :, :], sq_b[None, None, :, :])
    apart = np.minimum(d1.reshape(len(rects), -1).min(axis=1), d2.reshape(len(rects), -1).min(axis=1))
    # separating axes: x, y and the square's two edge directions
    axes = np.array([[1.0, 0.0], [0.0, 1.0], [math.cos(theta), math.sin(theta)],
                     [-math.sin(theta), math.cos(theta)]])
    sq_proj = sq @ axes.T  # (4, 4 axes)
    rc_proj = rc @ axes.T  # (M, 4, 4 axes)
    gap = np.maximum(
        rc_proj.min(axis=1) - sq_proj.max(axis=0), sq_proj.min(axis=0) - rc_proj.max(axis=1)
    ).max(axis=1)  # (M,)
    return np.where(gap < 0, gap, apart)


def footprint_discs_distance(
    x: float, y: float, theta: float, half: float, centres: np.ndarray, radii: np.ndarray
) -> np.ndarray:
    """(P,) signed distances from the footprint to discs: the centre's signed distance to the
    square (negative inside), minus the radius."""
    if not len(centres):
        return np.zeros(0)
    c, s = math.cos(theta), math.sin(theta)
    rel = centres - np.array([x, y])
    fwd = np.abs(rel[:, 0] * c + rel[:, 1] * s) - half
    side = np.abs(-rel[:, 0] * s + rel[:, 1] * c) - half
    outside = np.hypot(np.maximum(fwd, 0.0), np.maximum(side, 0.0))
    inside = np.minimum(np.maximum(fwd, side), 0.0)
    return outside + inside - radii


def footprint_edge_distance(
    x: float, y: float, theta: float, half: float, box: tuple[float, float, float, float]
) -> float:
    """Signed distance from the footprint to the workspace's edge (negative: a corner is out)."""
    sq = footprint_corners(x, y, theta, half)
    xmin, ymin, xmax, ymax = box
    return float(
        np.min([sq[:, 0] - xmin, xmax - sq[:, 0], sq[:, 1] - ymin, ymax - sq[:, 1]])
    )
