"""The rooms generator (paper §VI): counts, geometry that the primitives can use, and files."""

from __future__ import annotations

import math
import re
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cosmop_lang.errors import SceneError
from cosmop_lang.resources import data_dir
from cosmop_lang.scene import rooms as rooms_module
from cosmop_lang.scene.load import RESERVED, dumps_scene, load_scene, scene_to_dict
from cosmop_lang.scene.model import Obstacle, Scene
from cosmop_lang.scene.rooms import (
    door_offset,
    rooms_comment,
    rooms_goal,
    rooms_grid,
    rooms_scene,
    write_rooms_example,
)

PAPER_CASES = [(9, s) for s in (4, 8, 16, 32, 64, 128, 256)] + [
    (r, 32) for r in (16, 25, 36, 49, 64, 81)
]


def clear_of(x: Fraction, y: Fraction, wall: Obstacle, margin: Fraction) -> bool:
    """The robot's square at (x, y) is left of, right of, below or above the wall (paper §IV-A)."""
    return (
        x <= wall.xmin - margin
        or x >= wall.xmax + margin
        or y <= wall.ymin - margin
        or y >= wall.ymax + margin
    )


def inside(scene: Scene, x: Fraction, y: Fraction) -> bool:
    w, half = scene.workspace, scene.workspace.l / 2 - scene.agent.l / 2
    return w.x - half <= x <= w.x + half and w.y - half <= y <= w.y + half


def separates(wall: Obstacle, a: tuple, b: tuple) -> bool:
    """The segment a-b crosses the wall."""
    if wall.xmin == wall.xmax:  # vertical
        sides = (a[0] - wall.xmin) * (b[0] - wall.xmin) < 0
        return sides and wall.ymin <= a[1] == b[1] <= wall.ymax
    sides = (a[1] - wall.ymin) * (b[1] - wall.ymin) < 0
    return sides and wall.xmin <= a[0] == b[0] <= wall.xmax


def numbers(scene: Scene) -> list[Fraction]:
    out = [scene.workspace.x, scene.workspace.y, scene.workspace.l, *scene.robot.at]
    for o in scene.obstacles:
        out += [*o.p1, *o.p2]
    for d in scene.doors:
        out += [*d.q1, *d.q2]
    return out


# --- the grid -------------------------------------------------------------------------------


@pytest.mark.parametrize(("rooms", "n"), [(1, 1), (4, 2), (9, 3), (81, 9)])
def test_rooms_must_be_a_square_number(rooms, n):
    assert rooms_grid(rooms) == n


@pytest.mark.parametrize("rooms", [0, -4, 2, 8, 10, 2.0, True, "9"])
def test_other_room_counts_are_refused(rooms):
    with pytest.raises(SceneError, match="the number of rooms must be"):
        rooms_grid(rooms)


@pytest.mark.parametrize("size", [0, -4, float("nan"), float("inf"), True, "4"])
def test_bad_sizes_are_refused(size):
    with pytest.raises(SceneError, match="the size must be"):
        rooms_scene(9, size)


@pytest.mark.parametrize(("rooms", "size"), PAPER_CASES)
def test_counts_of_walls_and_doors(rooms, size):
    n = math.isqrt(rooms)
    scene = rooms_scene(rooms, size)
    assert len(scene.obstacles) == 2 * (n - 1)
    assert len(scene.doors) == 2 * n * (n - 1)
    assert scene.objects == () and scene.moving == ()
    assert scene.agent.l == 400
    assert (scene.workspace.x, scene.workspace.y, scene.workspace.l) == (0, 0, size * 1000)


def test_one_room_has_no_walls_and_no_doors():
    scene = rooms_scene(1, 4)
    assert scene.obstacles == scene.doors == ()
    assert scene.robot.at == (0, 0, 0)
    assert rooms_goal(1, 4) == (-1000, 1000, -1000, 1000)


def test_the_9_room_4_m_scene_in_numbers():
    scene = rooms_scene(9, 4)
    assert [(o.name, o.p1, o.p2) for o in scene.obstacles] == [
        ("wall_v1", (-667, -2000), (-667, 2000)),
        ("wall_v2", (667, -2000), (667, 2000)),
        ("wall_h1", (-2000, -667), (2000, -667)),
        ("wall_h2", (-2000, 667), (2000, 667)),
    ]
    assert scene.robot.at == (-1334, -1334, 0)
    east, north = scene.doors[0], scene.doors[1]
    assert (east.name, east.q1, east.q2) == ("d_r0c0_r0c1", (-1000, -1334, 0), (-334, -1334, 180))
    assert (north.name, north.q1, north.q2) == (
        "d_r0c0_r1c0",
        (-1334, -1000, 90),
        (-1334, -334, 270),
    )
    assert rooms_goal(9, 4) == (1000, 1667, 1000, 1667)


def test_walls_run_the_full_length_of_the_workspace():
    scene = rooms_scene(25, 32)
    for wall in scene.obstacles:
        vertical = wall.xmin == wall.xmax
        assert vertical or wall.ymin == wall.ymax
        lo, hi = (wall.ymin, wall.ymax) if vertical else (wall.xmin, wall.xmax)
        assert (lo, hi) == (-16000, 16000)


def test_door_names_read_as_the_rooms_they_join():
    scene = rooms_scene(9, 8)
    pattern = re.compile(r"d_r(\d)c(\d)_r(\d)c(\d)")
    for d in scene.doors:
        r1, c1, r2, c2 = map(int, pattern.fullmatch(d.name).groups())
        assert (r2 - r1, c2 - c1) in ((0, 1), (1, 0))
    names = [x.name for x in (*scene.obstacles, *scene.doors)]
    assert len(set(names)) == len(names) and not set(names) & RESERVED


def test_door_offset_is_min_500_and_a_quarter_room_but_clears_the_robot():
    assert door_offset(Fraction(4000)) == 500
    assert door_offset(Fraction(4000, 3)) == 333
    assert door_offset(Fraction(600)) == 200  # 150 would put the robot over the wall


# --- geometry the primitives need -----------------------------------------------------------


def check_geometry(rooms: int, size: float) -> None:
    scene = rooms_scene(rooms, size)
    margin = scene.agent.l / 2
    assert all(v.denominator == 1 for v in numbers(scene))
    x, y, heading = scene.robot.at
    assert heading == 0 and inside(scene, x, y)
    assert all(clear_of(x, y, wall, margin) for wall in scene.obstacles)
    for d in scene.doors:
        for q in (d.q1, d.q2):
            assert inside(scene, q[0], q[1]), d
            assert all(clear_of(q[0], q[1], wall, margin) for wall in scene.obstacles), d
        crossed = [w for w in scene.obstacles if separates(w, d.q1, d.q2)]
        assert len(crossed) == 1, d
        wall = crossed[0]
        if wall.xmin == wall.xmax:
            assert d.q1[0] < wall.xmin < d.q2[0] and (d.q1[2], d.q2[2]) == (0, 180)
        else:
            assert d.q1[1] < wall.ymin < d.q2[1] and (d.q1[2], d.q2[2]) == (90, 270)


@pytest.mark.parametrize(("rooms", "size"), PAPER_CASES + [(9, 1.2), (4, 0.8), (1, 0.4)])
def test_doors_cross_one_wall_and_every_pose_is_clear(rooms, size):
    check_geometry(rooms, size)


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 9), extra_mm=st.integers(0, 40_000))
def test_any_size_that_fits_the_robot_gives_a_usable_scene(n, extra_mm):
    check_geometry(n * n, (400 * n + extra_mm) / 1000)


def test_the_robot_starts_in_the_bottom_left_room_and_the_goal_is_top_right():
    scene = rooms_scene(16, 32)  # rooms of 8000 mm
    assert scene.robot.at == (-12000, -12000, 0)
    assert rooms_goal(16, 32) == (10000, 14000, 10000, 14000)


@pytest.mark.parametrize(("rooms", "size"), PAPER_CASES)
def test_the_goal_is_the_centre_half_of_the_top_right_room(rooms, size):
    n, side = math.isqrt(rooms), Fraction(size * 1000)
    room_lo, room_hi = side / 2 - side / n, side / 2
    xmin, xmax, ymin, ymax = rooms_goal(rooms, size)
    assert (xmin, xmax) == (ymin, ymax)
    assert all(v.denominator == 1 for v in (xmin, xmax))
    assert room_lo < xmin < xmax < room_hi
    assert abs((xmax - xmin) - side / n / 2) <= 1
    assert abs((xmin + xmax) / 2 - (room_lo + room_hi) / 2) <= 1


def test_the_grid_is_symmetric_about_the_centre():
    scene = rooms_scene(9, 4)
    walls = {(o.p1, o.p2) for o in scene.obstacles}
    assert {((-a[0], -a[1]), (-b[0], -b[1]))[::-1] for a, b in walls} == walls


# --- too small ------------------------------------------------------------------------------


def test_rooms_narrower_than_the_robot_are_refused_with_a_way_out():
    with pytest.raises(SceneError) as info:
        rooms_scene(9, 1)
    assert info.value.message == (
        "rooms 333 mm wide (9 in a 1 m square) are narrower than the robot (400 mm)"
    )
    assert info.value.hint == "use at most 4 rooms at this size, or a square of at least 1.2 m"


def test_a_square_smaller_than_the_robot_is_refused():
    with pytest.raises(SceneError, match="narrower than the robot") as info:
        rooms_scene(1, 0.3)
    assert info.value.hint == "a square of at least 0.4 m"


# --- files ----------------------------------------------------------------------------------


def test_a_rooms_scene_survives_a_trip_through_toml(tmp_path):
    scene = rooms_scene(25, 32)
    (tmp_path / "scene.toml").write_text(dumps_scene(scene))
    assert scene_to_dict(load_scene(tmp_path / "scene.toml")) == scene_to_dict(scene)


def test_write_rooms_example_writes_the_scene_only_without_a_task_template(tmp_path):
    written = write_rooms_example(9, 4, tmp_path / "out")
    assert written == [tmp_path / "out" / "scene.toml"]
    assert scene_to_dict(load_scene(written[0])) == scene_to_dict(rooms_scene(9, 4))
    assert not (tmp_path / "out" / "task.cltl").exists()


def test_write_rooms_example_fills_the_task_template_when_set(tmp_path, monkeypatch):
    template = "// {rooms} rooms, {n} x {n}\nspec F (x >= {xmin} & x <= {xmax})\n"
    monkeypatch.setattr(rooms_module, "ROOMS_TASK_TEMPLATE", template)
    written = write_rooms_example(9, 4, tmp_path)
    assert [p.name for p in written] == ["scene.toml", "task.cltl"]
    assert (tmp_path / "task.cltl").read_text() == (
        "// 9 rooms, 3 x 3\nspec F (x >= 1000 & x <= 1667)\n"
    )


def test_the_shipped_rooms_example_is_the_generators_output():
    shipped = Path(data_dir("examples")) / "rooms" / "scene.toml"
    assert shipped.read_text() == dumps_scene(rooms_scene(9, 32), comment=rooms_comment(9, 32))
