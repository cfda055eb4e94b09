"""The rooms family of the paper's §VI benchmarks: an n x n grid of rooms joined by push doors.

The workspace is an L x L m square centred at (0, 0). Interior walls run the full length of
the workspace; every two adjacent rooms share one push door in the middle of their wall. The
robot starts in the centre of the bottom-left room; the goal is the centre of the top-right one.
All positions are whole millimetres.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction
from pathlib import Path

from ..errors import FileError, SceneError
from .load import dump_scene
from .model import Agent, Door, Obstacle, Robot, Scene, Workspace

#: The robot's side in every rooms scene (mm).
ROOMS_AGENT_L = 400

#: The largest distance (mm) of a door pose from its wall.
DOOR_OFFSET_MAX = 500

#: The task to write next to a generated scene as `task.cltl`: a `str.format` template over
#: the keys of `rooms_task_fields`. While it is `None`, `write_rooms_example` writes the scene
#: only; it is to be set once the task language is settled.
ROOMS_TASK_TEMPLATE: str | None = None


def rooms_grid(rooms: int) -> int:
    """The side n of a grid of `rooms` = n² rooms; anything else is a `SceneError`."""
    if isinstance(rooms, bool) or not isinstance(rooms, int) or rooms < 1:
        raise SceneError(
            f"the number of rooms must be a positive square (1, 4, 9, ...), not {rooms!r}"
        )
    n = math.isqrt(rooms)
    if n * n != rooms:
        raise SceneError(
            f"the number of rooms must be a square n * n, not {rooms}",
            hint=f"the nearest are {n * n} and {(n + 1) * (n + 1)}",
        )
    return n


def rooms_side_mm(size_m: float) -> int:
    """The workspace side in whole millimetres for a square of `size_m` metres."""
    if isinstance(size_m, bool) or not isinstance(size_m, (int, float, Fraction)):
        raise SceneError(f"the size must be a number of metres, not {size_m!r}")
    if isinstance(size_m, float) and not math.isfinite(size_m):
        raise SceneError(f"the size must be a finite number of metres, not {size_m!r}")
    exact = Fraction(str(size_m)) if isinstance(size_m, float) else Fraction(size_m)
    side = int(_round(exact * 1000))
    if side <= 0:
        raise SceneError(f"the size must be positive, not {size_m!r} m")
    return side


def rooms_scene(rooms: int, size_m: float) -> Scene:
    """The scene of `rooms` = n² rooms in a `size_m` x `size_m` m square (scene in mm).

    Walls are named `wall_v1`..(left to right) and `wall_h1`..(bottom to top); the door
    between rooms (r, c) and (r', c') (row 0 at the bottom, column 0 at the left) is
    `d_r{r}c{c}_r{r'}c{c'}`. Rooms narrower than the robot are a `SceneError`.
    """
    n = rooms_grid(rooms)
    side = rooms_side_mm(size_m)
    lines = _grid_lines(side, n)
    _check_rooms_fit(rooms, size_m, lines)
    half = Fraction(side, 2)
    lo, hi = Fraction(math.floor(-half)), Fraction(math.ceil(half))
    centres = [_round((a + b) / 2) for a, b in itertools.pairwise(lines)]
    offset = door_offset(Fraction(side, n))
    walls = [Obstacle(f"wall_v{i}", (lines[i], lo), (lines[i], hi)) for i in range(1, n)]
    walls += [Obstacle(f"wall_h{i}", (lo, lines[i]), (hi, lines[i])) for i in range(1, n)]
    doors: list[Door] = []
    for r in range(n):
        for c in range(n):
            if c + 1 < n:  # east door, in the vertical wall at lines[c + 1]
                x = lines[c + 1]
                q1 = (x - offset, centres[r], Fraction(0))
                q2 = (x + offset, centres[r], Fraction(180))
                doors.append(Door(f"d_r{r}c{c}_r{r}c{c + 1}", q1, q2))
            if r + 1 < n:  # north door, in the horizontal wall at lines[r + 1]
                y = lines[r + 1]
                q1 = (centres[c], y - offset, Fraction(90))
                q2 = (centres[c], y + offset, Fraction(270))
                doors.append(Door(f"d_r{r}c{c}_r{r + 1}c{c}", q1, q2))
    return Scene(
        workspace=Workspace(Fraction(0), Fraction(0), Fraction(side)),
        agent=Agent(Fraction(ROOMS_AGENT_L)),
        robot=Robot((centres[0], centres[0], Fraction(0))),
        obstacles=tuple(walls),
        doors=tuple(doors),
        name=f"rooms-{rooms}-{_metres(side)}m",
    )


def rooms_goal(rooms: int, size_m: float) -> tuple[Fraction, Fraction, Fraction, Fraction]:
    """(xmin, xmax, ymin, ymax): the centre square of the top-right room, of half its side."""
    n = rooms_grid(rooms)
    lines = _grid_lines(rooms_side_mm(size_m), n)
    a, b = lines[-2], lines[-1]
    centre, quarter = (a + b) / 2, (b - a) / 4
    lo, hi = _round(centre - quarter), _round(centre + quarter)
    return lo, hi, lo, hi


def door_offset(room_side: Fraction) -> Fraction:
    """How far (mm) a door's poses stand off its wall: min(500, side / 4), at least `a.l / 2`.

    Below 800 mm rooms, side / 4 would put the robot's square over the wall; it stands off by
    half its side instead, which still fits any room at least as wide as the robot.
    """
    wanted = min(Fraction(DOOR_OFFSET_MAX), _round(room_side / 4))
    return max(wanted, Fraction(math.ceil(Fraction(ROOMS_AGENT_L, 2))))


def rooms_task_fields(rooms: int, size_m: float) -> dict[str, object]:
    """The values `ROOMS_TASK_TEMPLATE` may use: rooms, n, size_m, side_mm, goal bounds."""
    xmin, xmax, ymin, ymax = rooms_goal(rooms, size_m)
    return {
        "rooms": rooms,
        "n": rooms_grid(rooms),
        "size_m": size_m,
        "side_mm": rooms_side_mm(size_m),
        "xmin": xmin,
        "xmax": xmax,
        "ymin": ymin,
        "ymax": ymax,
        "scene": "scene.toml",
    }


def rooms_comment(rooms: int, size_m: float) -> str:
    """The header of a generated rooms scene file: what it is and how to make it again."""
    n = rooms_grid(rooms)
    return (
        f"The rooms family of the CoSMoP paper (§VI): {rooms} rooms ({n} x {n}) in a "
        f"{size_m} x {size_m} m square, in mm.\n"
        f"Generated by cosmop_lang.scene.rooms.write_rooms_example({rooms}, {size_m}, ...): "
        "do not edit by hand.\n"
        "Start: the centre of the bottom-left room; goal: the centre of the top-right room."
    )


def write_rooms_example(rooms: int, size_m: float, out_dir: str | Path) -> list[Path]:
    """Write `scene.toml` (and `task.cltl`, once `ROOMS_TASK_TEMPLATE` is set) into `out_dir`.

    Returns the paths written.
    """
    scene = rooms_scene(rooms, size_m)
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise FileError(f"cannot create folder: {e.strerror or e}", path=str(out)) from None
    written = [out / "scene.toml"]
    dump_scene(scene, written[0], comment=rooms_comment(rooms, size_m))
    if ROOMS_TASK_TEMPLATE is not None:
        task = out / "task.cltl"
        text = ROOMS_TASK_TEMPLATE.format(**rooms_task_fields(rooms, size_m))
        from ..outputs import write_text_atomic

        write_text_atomic(task, text)
        written.append(task)
    return written


def _grid_lines(side: int, n: int) -> list[Fraction]:
    """The n + 1 x (= y) coordinates of the room borders: workspace edges, then whole-mm walls."""
    half = Fraction(side, 2)
    inner = [_round(-half + Fraction(i * side, n)) for i in range(1, n)]
    return [-half, *inner, half]


def _check_rooms_fit(rooms: int, size_m: float, lines: list[Fraction]) -> None:
    """Refuse rooms narrower than the robot: it could not stand in them, nor at their doors."""
    narrowest = min(b - a for a, b in itertools.pairwise(lines))
    if narrowest >= ROOMS_AGENT_L:
        return
    side, n = lines[-1] - lines[0], len(lines) - 1
    per_row = int(side // ROOMS_AGENT_L)
    least = f"a square of at least {n * ROOMS_AGENT_L / 1000:g} m"
    hint = f"use at most {per_row * per_row} rooms at this size, or {least}" if per_row else least
    raise SceneError(
        f"rooms {float(narrowest):g} mm wide ({rooms} in a {size_m} m square) are narrower "
        f"than the robot ({ROOMS_AGENT_L} mm)",
        hint=hint,
    )


def _round(value: Fraction) -> Fraction:
    """Round to whole mm, halves away from zero, so that the grid stays symmetric about (0, 0)."""
    magnitude = math.floor(abs(value) + Fraction(1, 2))
    return Fraction(magnitude if value >= 0 else -magnitude)


def _metres(side_mm: int) -> str:
    return f"{side_mm / 1000:g}"
