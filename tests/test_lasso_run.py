"""`cosmopc run` of a lasso plan: the prefix once, then the loop `--loops N` times (default
2), with the same monitor and replanning; complete after that."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import run_cli

from cosmop_lang.runtime.plan import unrolled_steps


def test_unrolled_steps_run_the_prefix_once_and_the_loop_n_times() -> None:
    steps = [{"step": i, "primitive": f"P{i}"} for i in range(1, 6)]  # K = 4, 5 steps
    out = unrolled_steps(steps, 2, 3)
    assert [s["primitive"] for s in out] == ["P1", "P2"] + ["P3", "P4", "P5"] * 3
    assert [s["step"] for s in out] == list(range(1, 12))
    assert unrolled_steps(steps, None, 3) == steps


def test_the_patrol_example_runs_its_loop_twice_and_completes(tmp_path: Path) -> None:
    assert run_cli("example", "patrol", "-o", tmp_path).exit_code == 0
    # (solved with the clearance `run` plans with, so that the run takes the file as it is)
    solved = json.loads(run_cli("solve", tmp_path / "task.cltl", "--plan-out",
                                tmp_path / "plan.json", "--const", "clearance=100",
                                "--format", "json").stdout)
    K, loop = solved["bound"], solved["loop"]
    result = run_cli("run", tmp_path / "task.cltl", "--scene", tmp_path / "scene.toml",
                     "--plan", tmp_path / "plan.json", "--const", "clearance=100",
                     "--format", "json")
    assert result.exit_code == 0, result.stdout + result.stderr
    data = json.loads(result.stdout)
    assert data["status"] == "completed"
    assert data["steps_total"] == data["steps_done"] == loop + 2 * (K + 1 - loop)
    prefix = f"steps 1..{loop} once, then " if loop else ""
    assert data["notes"][0] == f"a lasso: {prefix}the loop (steps {loop + 1}..{K + 1}) 2 times"


def test_a_replanned_lasso_runs_the_turns_of_the_loop_still_owed() -> None:
    from cosmop_lang.run import CompilerReplanner

    replanner = CompilerReplanner(None, None, {}, 9, None, None)  # type: ignore[arg-type]
    replanner.loops, replanner.lasso = 3, (1, 9)  # step 1, then steps 2..10 three times
    assert [replanner.turns_left(s) for s in (1, 2, 10, 11, 19, 20, 28)] == [3, 3, 3, 2, 2, 1, 1]
    replanner.lasso = None
    assert replanner.turns_left(5) == 3


def test_loops_must_be_positive(tmp_path: Path) -> None:
    assert run_cli("example", "patrol", "-o", tmp_path).exit_code == 0
    result = run_cli("run", tmp_path / "task.cltl", "--scene", tmp_path / "scene.toml",
                     "--loops", "0")
    assert result.exit_code == 2
    assert "--loops must be 1 or more, not 0" in result.stderr


def test_a_lasso_plan_whose_last_step_misses_the_loop_is_refused(tmp_path: Path) -> None:
    assert run_cli("example", "patrol", "-o", tmp_path).exit_code == 0
    run_cli("solve", tmp_path / "task.cltl", "--plan-out", tmp_path / "plan.json")
    document = json.loads((tmp_path / "plan.json").read_text())
    loop = document["loop"]
    document["loop"] = (loop + 1) % (document["bound"] + 1)  # another state than the one reached
    (tmp_path / "bad.json").write_text(json.dumps(document))
    result = run_cli("run", tmp_path / "task.cltl", "--scene", tmp_path / "scene.toml",
                     "--plan", tmp_path / "bad.json")
    assert result.exit_code == 2
    last = document["bound"] + 1
    assert f"step {last} (" in result.stderr and "the last step of a lasso ends at" in result.stderr
    assert f"not in state {document['loop']}'s pose" in result.stderr


@pytest.mark.slow
def test_patrol_among_people_replans_lassos_and_completes(tmp_path: Path) -> None:
    assert run_cli("example", "patrol", "-o", tmp_path).exit_code == 0
    result = run_cli("run", tmp_path / "task.cltl", "--scene", tmp_path / "scene.toml",
                     "--humans", "3", "--seed", "2", "--format", "json")
    data = json.loads(result.stdout)
    assert result.exit_code == 0 and data["status"] == "completed"
    assert data["replans"] > 0 and data["steps_done"] == data["steps_total"]
