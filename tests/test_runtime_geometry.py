"""Footprint distances and door openings."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmop_lang.runtime.demo import clean_up_scene
from cosmop_lang.runtime.geometry import (
    rects_array,
    segment_rect_overlap,
    square_boundary_distance,
    square_discs_distance,
    square_rect_distance,
    square_rects_distance,
    square_rects_min_distance,
    squares_boundary_distance,
    squares_rects_distance,
)
from cosmop_lang.runtime.push import cut_opening, push_end
from cosmop_lang.runtime.world import scene_walls

SQRT2 = math.sqrt(2)


def test_axis_aligned_square_to_rectangle():
    assert square_rect_distance(0, 0, 0, 200, (300, -50, 400, 50)) == pytest.approx(100)
    # diagonal gap between corners (200, 200) and (300, 300)
    assert square_rect_distance(0, 0, 0, 200, (300, 300, 400, 400)) == pytest.approx(100 * SQRT2)


def test_turned_square_reaches_with_its_corner():
    # at 45 degrees the corner sticks out to 200 * sqrt(2)
    d = square_rect_distance(0, 0, math.pi / 4, 200, (300, -50, 400, 50))
    assert d == pytest.approx(300 - 200 * SQRT2)


def test_rectangle_corner_against_a_turned_square_edge():
    # turned 45 deg the square's edge faces (1, 1) at 200 from the centre; the nearest point of
    # the rectangle [300, 400]^2 is its corner (300, 300), 600 / sqrt(2) from the centre line
    d = square_rect_distance(0, 0, math.pi / 4, 200, (300, 300, 400, 400))
    assert d == pytest.approx(600 / SQRT2 - 200)


def test_overlap_and_touching_are_zero():
    assert square_rect_distance(0, 0, 0.3, 200, (-10, -10, 10, 10)) == 0.0  # inside
    assert square_rect_distance(0, 0, 0, 200, (200, -50, 300, 50)) == 0.0  # touching
    # a degenerate wall through the square
    assert square_rect_distance(0, 0, 1.0, 200, (0, -1000, 0, 1000)) == 0.0


def test_walls_are_degenerate_rectangles():
    assert square_rect_distance(-2000, -500, 0, 200, (-1500, -2500, -1500, 2500)) == pytest.approx(
        300
    )


@settings(max_examples=100, deadline=None)
@given(
    x=st.floats(-1500, 1500),
    y=st.floats(-1500, 1500),
    th=st.floats(-7, 7),
)
def test_vectorized_distances_equal_the_scalar_ones(x, y, th):
    rects = rects_array(
        [
            (-1500, -2500, -1500, 2500),
            (-1500, 0, 2500, 0),
            (1850, -1050, 1950, -950),
            (-300, -100, 300, 100),
        ]
    )
    one = np.array([square_rect_distance(x, y, th, 200, r) for r in rects.tolist()])
    many = squares_rects_distance(np.array([x]), np.array([y]), np.array([th]), 200, rects)[0]
    assert np.allclose(one, many)
    assert np.allclose(one, square_rects_distance(x, y, th, 200, rects))
    assert square_rects_min_distance(x, y, th, 200, rects) == pytest.approx(one.min())
    # with `upto`, distances beyond it may be lower bounds, never more
    bounded = square_rects_distance(x, y, th, 200, rects, upto=300.0)
    assert np.all(bounded <= one + 1e-9)
    assert np.allclose(bounded[one <= 300.0], one[one <= 300.0])


@settings(max_examples=100, deadline=None)
@given(x=st.floats(-2000, 2000), y=st.floats(-2000, 2000), th=st.floats(-7, 7))
def test_distance_is_never_more_than_between_sample_points(x, y, th):
    """The exact distance is at most the distance between any two points of the shapes."""
    rect = (100.0, -300.0, 700.0, 50.0)
    d = square_rect_distance(x, y, th, 200, rect)
    u = np.linspace(-200, 200, 9)
    gx, gy = np.meshgrid(u, u)
    c, s = math.cos(th), math.sin(th)
    px, py = x + c * gx - s * gy, y + s * gx + c * gy
    dx = np.maximum(np.maximum(rect[0] - px, px - rect[2]), 0)
    dy = np.maximum(np.maximum(rect[1] - py, py - rect[3]), 0)
    assert d <= np.hypot(dx, dy).min() + 1e-9


def test_discs_report_overlap_as_negative():
    centres = np.array([[600.0, 0.0], [0.0, 0.0], [200.0 + 250.0, 0.0]])
    d = square_discs_distance(0, 0, 0, 200, centres, np.full(3, 250.0))
    assert d[0] == pytest.approx(150.0)
    assert d[1] == pytest.approx(-450.0)  # centre inside: depth 200 plus the radius
    assert d[2] == pytest.approx(0.0)


def test_workspace_edge():
    box = (-2500.0, -2500.0, 2500.0, 2500.0)
    assert square_boundary_distance(-2000, 0, 0, 200, box) == pytest.approx(300)
    assert square_boundary_distance(-2000, 0, math.pi / 4, 200, box) == pytest.approx(
        500 - 200 * SQRT2
    )
    assert squares_boundary_distance(
        np.array([-2000.0]), np.array([0.0]), np.array([0.0]), 200, box
    )[0] == pytest.approx(300)


def test_segment_clipping():
    assert segment_rect_overlap((-2000, -500), (-1000, -500), (-1500, -2500, -1500, 2500)) == (
        pytest.approx(0.5),
        pytest.approx(0.5),
    )
    assert segment_rect_overlap((0, 0), (100, 0), (200, -10, 300, 10)) is None


def test_door_paths_cut_openings_into_the_walls_they_cross():
    scene = clean_up_scene()
    doors = {d.name: d for d in scene.doors}
    walls = scene_walls(scene)
    width = 400 + 200
    cut = dict(cut_opening(walls, doors["d1"], width))
    assert cut == {
        "o1/1": (-1500, -2500, -1500, -800),
        "o1/2": (-1500, -200, -1500, 2500),
        "o2": (-1500, 0, 2500, 0),
    }
    cut3 = dict(cut_opening(walls, doors["d3"], width))
    assert cut3["o2/1"] == (-1500, 0, -1300, 0)
    assert cut3["o2/2"] == (-700, 0, 2500, 0)
    assert cut3["o1"] == (-1500, -2500, -1500, 2500)
    # d1 and d2 both cross o1: three pieces
    both = cut_opening(cut_opening(walls, doors["d1"], width), doors["d2"], width)
    assert sorted(n for n, _ in both) == ["o1/1", "o1/2/1", "o1/2/2", "o2"]


def test_push_goes_to_the_other_door_pose():
    d1 = clean_up_scene().doors[0]
    assert push_end(d1, (-2000, -500), 50) == (-1000, -500)
    assert push_end(d1, (-1010, -490), 50) == (-2000, -500)
    assert push_end(d1, (0, 0), 50) is None
