"""The run animation: a GIF with one frame per `stride` cycles."""

from __future__ import annotations

import pytest

from cosmop_lang.runtime.animate import animate_run
from cosmop_lang.runtime.api import run_plan
from cosmop_lang.runtime.demo import clean_up_plan, clean_up_scene

PIL = pytest.importorskip("PIL.Image")


def test_animate_run_writes_a_gif(tmp_path):
    scene = clean_up_scene()
    result = run_plan(scene, clean_up_plan()[:1], humans=2, seed=1)
    out = animate_run(scene, result, tmp_path / "run.gif", stride=10, dpi=40)
    assert out.exists()
    with PIL.open(out) as im:
        assert im.format == "GIF"
        assert im.n_frames == len(result.log[::10])
