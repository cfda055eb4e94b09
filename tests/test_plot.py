"""Plots of scenes, plans and runs: one SVG element per wall, door and step; PNGs are PNGs."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections import Counter
from pathlib import Path

import pytest

from cosmop_lang.errors import PlanError, UsageError
from cosmop_lang.report.plot import plot_plan, plot_run, plot_scene
from cosmop_lang.scene.cleanup import cleanup_scene
from cosmop_lang.scene.rooms import rooms_scene

pytest.importorskip("matplotlib")

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

#: The plan of the paper's Example 2 (K = 24): primitive and pose after each step.
PAPER_PLAN = [
    ("GoTo", (-2000, -500, 0)), ("Push", (-1000, -500, 0)), ("GoTo", (1650, -1000, 0)),
    ("PickUp", (1650, -1000, 0)), ("GoTo", (-998, -1251, 0)), ("Leave", (-998, -1251, 0)),
    ("GoTo", (-999, -999, 0)), ("GoTo", (1750, -1000, 0)), ("PickUp", (1750, -1000, 0)),
    ("GoTo", (-751, -1001, 0)), ("Leave", (-751, -1001, 0)), ("PickUp", (-751, -1001, 0)),
    ("GoTo", (-1000, -500, 90)), ("Push", (-1000, 500, 90)), ("GoTo", (1750, 1000, 0)),
    ("Leave", (1750, 1000, 0)), ("GoTo", (-1000, 500, 270)), ("Push", (-1000, 500, 270)),
    ("GoTo", (-998, -1251, 0)), ("PickUp", (-998, -1251, 0)), ("GoTo", (-1000, -500, 90)),
    ("Push", (-1000, 500, 90)), ("GoTo", (1650, 1000, 0)), ("Leave", (1650, 1000, 0)),
]  # fmt: skip


def paper_plan() -> list[dict]:
    final = {"b1": {"x": 1900, "y": 1000, "carried": False},
             "b2": {"x": 2000, "y": 1000, "carried": False}}  # fmt: skip
    plan = []
    for k, (primitive, pose) in enumerate(PAPER_PLAN, start=1):
        args = ["d1"] if primitive == "Push" else []
        objects = final if k == len(PAPER_PLAN) else {}
        plan.append({"step": k, "primitive": primitive, "args": args, "pose": list(pose),
                     "objects": objects})  # fmt: skip
    return plan


def svg_ids(path: Path) -> Counter[str]:
    """Every element id in an SVG file (parsed as XML, so it must be well formed)."""
    root = ET.parse(path).getroot()
    return Counter(e.get("id") for e in root.iter() if e.get("id"))


def matching(ids: Counter[str], pattern: str) -> Counter[str]:
    return Counter({k: v for k, v in ids.items() if re.fullmatch(pattern, k)})


def test_a_plan_svg_holds_one_element_per_wall_door_and_step(tmp_path):
    scene = cleanup_scene()
    out = plot_plan(scene, paper_plan(), tmp_path / "plan.svg")
    ids = svg_ids(out)
    assert matching(ids, r"wall-.*") == Counter({"wall-o1": 1, "wall-o2": 1})
    assert matching(ids, r"door-.*") == Counter({"door-d1": 1, "door-d2": 1, "door-d3": 1})
    assert matching(ids, r"step-\d+") == Counter({f"step-{k}": 1 for k in range(1, 25)})


def test_a_plan_svg_marks_each_primitive_objects_and_path(tmp_path):
    ids = svg_ids(plot_plan(cleanup_scene(), paper_plan(), tmp_path / "plan.svg"))
    assert set(matching(ids, r"primitive-.*")) == {
        "primitive-GoTo", "primitive-Push", "primitive-PickUp", "primitive-Leave",
    }  # fmt: skip
    assert {"object-b1-start", "object-b2-start", "object-b1-goal", "object-b2-goal"} <= set(ids)
    assert {"workspace", "path", "robot-start"} <= set(ids)


def test_a_plan_png_is_a_png(tmp_path):
    out = plot_plan(cleanup_scene(), paper_plan(), tmp_path / "plan.png")
    assert out.read_bytes()[:8] == PNG_MAGIC


def test_an_empty_plan_draws_the_scene(tmp_path):
    ids = svg_ids(plot_plan(cleanup_scene(), [], tmp_path / "plan.svg"))
    assert not matching(ids, r"step-\d+") and "wall-o1" in ids


def test_a_carried_object_is_drawn_on_the_robot(tmp_path):
    plan = [{"step": 1, "primitive": "PickUp", "pose": [1650, -1000, 0],
             "objects": {"b1": {"x": 1900, "y": -1000, "carried": True}}}]  # fmt: skip
    ids = svg_ids(plot_plan(cleanup_scene(), plan, tmp_path / "plan.svg"))
    assert "object-b1-goal" in ids


def test_svg_output_is_reproducible(tmp_path):
    a = plot_plan(cleanup_scene(), paper_plan(), tmp_path / "a.svg").read_text()
    b = plot_plan(cleanup_scene(), paper_plan(), tmp_path / "b.svg").read_text()
    assert a == b


def test_a_scene_plot_of_the_rooms_family_holds_every_wall_and_door(tmp_path):
    scene = rooms_scene(16, 32)
    ids = svg_ids(plot_scene(scene, tmp_path / "rooms.svg"))
    assert len(matching(ids, r"wall-.*")) == len(scene.obstacles) == 6
    assert len(matching(ids, r"door-.*")) == len(scene.doors) == 24
    assert plot_scene(scene, tmp_path / "rooms.png").read_bytes()[:8] == PNG_MAGIC


def test_a_run_plot_draws_the_trajectory_and_each_track(tmp_path):
    poses = [(-2000, 0, 0), (-1990, -100, 270), (-2000, -500, 0)]
    tracks = {"h1": [(0, 0), (100, 50), (200, 100)], "h2": [(500, -500), (500, -300)]}
    ids = svg_ids(plot_run(cleanup_scene(), poses, tracks, tmp_path / "run.svg"))
    assert {"run-path", "track-h1", "track-h2"} <= set(ids)
    assert (
        plot_run(cleanup_scene(), poses, tracks, tmp_path / "run.png").read_bytes()[:8] == PNG_MAGIC
    )


@pytest.mark.parametrize(
    ("step", "message"),
    [
        ({"primitive": "GoTo", "pose": [0, 0]}, r"plan\[0\]\.pose: expected 3 numbers"),
        ({"primitive": "GoTo", "pose": [0, True, 0]}, r"plan\[0\]\.pose\[1\]: expected a number"),
        ({"pose": [0, 0, 0]}, r"plan\[0\]\.primitive: expected a primitive's name"),
        ({"primitive": "GoTo", "pose": [0, 0, 0], "step": "1"}, r"plan\[0\]\.step"),
        ("GoTo", r"plan\[0\]: expected a table"),
    ],
)
def test_malformed_plans_are_plan_errors(tmp_path, step, message):
    with pytest.raises(PlanError, match=message):
        plot_plan(cleanup_scene(), [step], tmp_path / "plan.svg")


def test_only_png_and_svg_are_written(tmp_path):
    with pytest.raises(UsageError, match="picture format"):
        plot_scene(cleanup_scene(), tmp_path / "scene.pdf")


def test_a_run_plot_marks_events_and_fades_tracks(tmp_path):
    poses = [(-2000, 0, 0), (-1990, -100, 270), (-2000, -500, 0)]
    tracks = {"h1": [(0, 0), (100, 50), (200, 100), (300, 100)]}
    marks = {"contact": [(-1990, -100)], "violation": [], "replan": [(-2000, -500), (0, 0)]}
    svg = plot_run(cleanup_scene(), poses, tracks, tmp_path / "run.svg", marks)
    ids = svg_ids(svg)
    assert {"mark-contact", "mark-replan", "track-h1"} <= set(ids)
    assert "mark-violation" not in ids  # nothing to mark
    text = svg.read_text()
    # the track's three segments go from faint to solid (opacity 1 is left out of the SVG)
    track = text[text.index('id="track-h1"'):text.index('id="track-h1-end"')]
    opacities = [float(x) for x in re.findall(r"stroke-opacity: ([0-9.]+)", track)]
    assert opacities == [pytest.approx(0.08 + 0.92 / 3, abs=1e-5),
                         pytest.approx(0.08 + 0.92 * 2 / 3, abs=1e-5)]


def test_a_long_track_fades_without_an_opacity_above_one(tmp_path):
    # 0.08 + 0.92 * n / n rounds to 1.0000000000000002 for some n: matplotlib refuses that
    track = [(100.0 * i, 0.0) for i in range(6)]  # 5 segments: n = 5 is such an n
    out = plot_run(cleanup_scene(), [(-2000, 0, 0)], {"h1": track}, tmp_path / "run.png")
    assert out.read_bytes()[:8] == PNG_MAGIC
