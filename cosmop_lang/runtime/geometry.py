"""Distances between the robot's footprint (a rotated square) and the things it must not touch.

Rectangles are rows `[xmin, ymin, xmax, ymax]` of an (M, 4) array; a wall is a degenerate one.
Every function is exact (no sampling) and vectorized over the obstacles; a distance is 0 when
the shapes touch or overlap (discs report how deep they overlap as a negative number).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

#: an (M, 4) float array of rectangles [xmin, ymin, xmax, ymax]
Rects = np.ndarray


def rects_array(rows: list[tuple[float, float, float, float]]) -> Rects:
    """Rectangles as an (M, 4) array (M may be 0)."""
    return np.asarray(rows, dtype=float).reshape(-1, 4)


def square_corners(x: float, y: float, theta: float, half: float) -> np.ndarray:
    """The (4, 2) corners of the square of half-side `half` centred at (x, y), turned by theta."""
    c, s = math.cos(theta) * half, math.sin(theta) * half
    return np.array(
        [
            [x + c - s, y + s + c],
            [x - c - s, y - s + c],
            [x - c + s, y - s - c],
            [x + c + s, y + s - c],
        ]
    )


def points_rects_distance(points: np.ndarray, rects: Rects) -> np.ndarray:
    """(N, M) distances from N points (N, 2) to M rectangles (0 inside)."""
    px = points[:, 0:1]
    py = points[:, 1:2]
    dx = np.maximum(np.maximum(rects[:, 0] - px, px - rects[:, 2]), 0.0)
    dy = np.maximum(np.maximum(rects[:, 1] - py, py - rects[:, 3]), 0.0)
    return np.hypot(dx, dy)


def square_rect_distance(
    x: float, y: float, theta: float, half: float, rect: Sequence[float]
) -> float:
    """Exact distance from the rotated square to one rectangle, 0 if they overlap.

    Two disjoint convex polygons are closest at a vertex of one of them, so the distance is the
    smaller of (square corners -> rectangle) and (rectangle corners -> square); overlap is decided
    by the separating-axis test on the four edge directions. Plain floats: this runs for a few
    rectangles every sub-step, where numpy's per-call cost would dominate.
    """
    xmin, ymin, xmax, ymax = rect
    c, s = math.cos(theta), math.sin(theta)
    hc, hs = half * c, half * s
    reach = abs(hc) + abs(hs)  # the square's half extent along x and y
    separated = x + reach < xmin or x - reach > xmax or y + reach < ymin or y - reach > ymax
    best = math.inf
    for px, py in (
        (x + hc - hs, y + hs + hc),
        (x - hc - hs, y - hs + hc),
        (x - hc + hs, y - hs - hc),
        (x + hc + hs, y + hs - hc),
    ):
        dx = xmin - px if px < xmin else (px - xmax if px > xmax else 0.0)
        dy = ymin - py if py < ymin else (py - ymax if py > ymax else 0.0)
        best = min(best, math.hypot(dx, dy))
    lx_lo = ly_lo = math.inf
    lx_hi = ly_hi = -math.inf
    for qx, qy in ((xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax)):
        dx, dy = qx - x, qy - y
        lx, ly = c * dx + s * dy, c * dy - s * dx
        lx_lo, lx_hi = min(lx_lo, lx), max(lx_hi, lx)
        ly_lo, ly_hi = min(ly_lo, ly), max(ly_hi, ly)
        best = min(best, math.hypot(max(abs(lx) - half, 0.0), max(abs(ly) - half, 0.0)))
    separated = separated or lx_hi < -half or lx_lo > half or ly_hi < -half or ly_lo > half
    return best if separated else 0.0


def square_rects_bounds(x: float, y: float, theta: float, half: float, rects: Rects) -> np.ndarray:
    """(M,) lower bounds of `square_rect_distance`: from the square's bounding box."""
    reach = half * (abs(math.cos(theta)) + abs(math.sin(theta)))
    dx = np.maximum(np.maximum(rects[:, 0] - (x + reach), (x - reach) - rects[:, 2]), 0.0)
    dy = np.maximum(np.maximum(rects[:, 1] - (y + reach), (y - reach) - rects[:, 3]), 0.0)
    return np.hypot(dx, dy)


def square_rects_distance(
    x: float, y: float, theta: float, half: float, rects: Rects, *, upto: float = math.inf
) -> np.ndarray:
    """(M,) exact distances from the rotated square to each rectangle (0 if they overlap).

    With `upto`, distances known to exceed it (by the bounding-box bound) are left as that
    lower bound instead of being computed exactly: callers that only compare with `upto`, or
    take the minimum, lose nothing.
    """
    out = square_rects_bounds(x, y, theta, half, rects) if len(rects) else np.zeros(0)
    rows = rects.tolist()
    for i in np.nonzero(out <= upto)[0] if math.isfinite(upto) else range(len(rows)):
        out[i] = square_rect_distance(x, y, theta, half, rows[i])
    return out


def square_rects_min_distance(x: float, y: float, theta: float, half: float, rects: Rects) -> float:
    """The least exact distance from the rotated square to the rectangles (inf if none):
    branch and bound, nearest bounding-box distance first."""
    if not len(rects):
        return math.inf
    bounds = square_rects_bounds(x, y, theta, half, rects)
    rows = rects.tolist()
    best = math.inf
    for i in np.argsort(bounds, kind="stable"):
        if bounds[i] >= best:
            break
        best = min(best, square_rect_distance(x, y, theta, half, rows[i]))
    return best


def squares_rects_distance(
    xs: np.ndarray, ys: np.ndarray, ths: np.ndarray, half: float, rects: Rects
) -> np.ndarray:
    """(K, M) exact distances from K rotated squares (poses xs, ys, ths) to M rectangles:
    `square_rect_distance` vectorized over poses, for scoring many candidate arcs at once.
    (The four corners are unrolled: numpy reduces badly over a length-4 axis.)"""
    if not len(rects):
        return np.zeros((len(xs), 0))
    c, s = (np.cos(ths) * half)[:, None], (np.sin(ths) * half)[:, None]
    x, y = xs[:, None], ys[:, None]
    x0, y0, x1, y1 = rects[:, 0], rects[:, 1], rects[:, 2], rects[:, 3]
    best2 = None
    cx_lo = cx_hi = cy_lo = cy_hi = None
    for ux, uy in ((1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)):
        px = x + c * ux - s * uy  # (K, 1) one corner of every square
        py = y + s * ux + c * uy
        dx = np.maximum(np.maximum(x0 - px, px - x1), 0.0)
        dy = np.maximum(np.maximum(y0 - py, py - y1), 0.0)
        d2 = dx * dx + dy * dy
        best2 = d2 if best2 is None else np.minimum(best2, d2)
        cx_lo = px if cx_lo is None else np.minimum(cx_lo, px)
        cx_hi = px if cx_hi is None else np.maximum(cx_hi, px)
        cy_lo = py if cy_lo is None else np.minimum(cy_lo, py)
        cy_hi = py if cy_hi is None else np.maximum(cy_hi, py)
    separated = (cx_hi < x0) | (cx_lo > x1) | (cy_hi < y0) | (cy_lo > y1)
    cn, sn = c / half, s / half
    lx_lo = lx_hi = ly_lo = ly_hi = None
    for qx, qy in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)):
        dx, dy = qx - x, qy - y  # (K, M) one corner of every rectangle, from each centre
        lx = cn * dx + sn * dy
        ly = cn * dy - sn * dx
        ex = np.maximum(np.abs(lx) - half, 0.0)
        ey = np.maximum(np.abs(ly) - half, 0.0)
        best2 = np.minimum(best2, ex * ex + ey * ey)
        lx_lo = lx if lx_lo is None else np.minimum(lx_lo, lx)
        lx_hi = lx if lx_hi is None else np.maximum(lx_hi, lx)
        ly_lo = ly if ly_lo is None else np.minimum(ly_lo, ly)
        ly_hi = ly if ly_hi is None else np.maximum(ly_hi, ly)
    separated |= (lx_hi < -half) | (lx_lo > half) | (ly_hi < -half) | (ly_lo > half)
    return np.where(separated, np.sqrt(best2), 0.0)


def squares_boundary_distance(
    xs: np.ndarray,
    ys: np.ndarray,
    ths: np.ndarray,
    half: float,
    box: tuple[float, float, float, float],
) -> np.ndarray:
    """(K,) `square_boundary_distance` vectorized over poses."""
    reach = half * (np.abs(np.cos(ths)) + np.abs(np.sin(ths)))
    xmin, ymin, xmax, ymax = box
    return np.minimum(
        np.minimum(xs - reach - xmin, xmax - xs - reach),
        np.minimum(ys - reach - ymin, ymax - ys - reach),
    )


def square_discs_distance(
    x: float, y: float, theta: float, half: float, centres: np.ndarray, radii: np.ndarray
) -> np.ndarray:
    """(P,) distances from the rotated square to discs; negative when they overlap."""
    if len(centres) == 0:
        return np.zeros(0)
    c, s = math.cos(theta), math.sin(theta)
    dx = centres[:, 0] - x
    dy = centres[:, 1] - y
    ax = np.abs(c * dx + s * dy) - half
    ay = np.abs(c * dy - s * dx) - half
    outside = np.hypot(np.maximum(ax, 0.0), np.maximum(ay, 0.0))
    # a centre inside the square: minus its depth to the nearest edge
    inside = np.maximum(ax, ay)
    return np.where(inside > 0.0, outside, inside) - radii


def square_boundary_distance(
    x: float, y: float, theta: float, half: float, box: tuple[float, float, float, float]
) -> float:
    """Distance from the rotated square to the edge of the box it should lie in (negative: out)."""
    # the square's extent along x and y is the same: half (|cos| + |sin|)
    reach = half * (abs(math.cos(theta)) + abs(math.sin(theta)))
    xmin, ymin, xmax, ymax = box
    return min(x - reach - xmin, xmax - x - reach, y - reach - ymin, ymax - y - reach)


def points_boundary_distance(
    points: np.ndarray, box: tuple[float, float, float, float]
) -> np.ndarray:
    """(N,) distances from points to the edge of a box they lie in (negative: outside)."""
    xmin, ymin, xmax, ymax = box
    return np.minimum(
        np.minimum(points[:, 0] - xmin, xmax - points[:, 0]),
        np.minimum(points[:, 1] - ymin, ymax - points[:, 1]),
    )


def segment_rect_overlap(
    p: tuple[float, float], q: tuple[float, float], rect: tuple[float, float, float, float]
) -> tuple[float, float] | None:
    """The parameter interval [t0, t1] of segment p->q inside the closed rectangle, or None.

    Liang-Barsky clipping; a degenerate rectangle (a wall) works the same way.
    """
    t0, t1 = 0.0, 1.0
    d = (q[0] - p[0], q[1] - p[1])
    for axis, lo, hi in ((0, rect[0], rect[2]), (1, rect[1], rect[3])):
        if abs(d[axis]) < 1e-12:
            if p[axis] < lo or p[axis] > hi:
                return None
            continue
        a = (lo - p[axis]) / d[axis]
        b = (hi - p[axis]) / d[axis]
        if a > b:
            a, b = b, a
        t0, t1 = max(t0, a), min(t1, b)
        if t0 > t1:
            return None
    return (t0, t1)
