"""`cosmopc run`: solve, execute with the runtime, report; exit codes 0, 2 and 5."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from cosmop_lang.cli import app

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "cleanup"


def run_cli(*args: object):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_the_clean_up_plan_runs_to_completion_without_a_violation(tmp_path: Path) -> None:
    log = tmp_path / "run.json"
    result = run_cli("run", EXAMPLE / "task.cltl", "--scene", EXAMPLE / "scene.toml",
                     "--log", log)
    assert result.exit_code == 0, result.output
    assert result.output.startswith("completed: 24/24 steps")
    assert "0 safety violations" in result.output
    data = json.loads(log.read_text(encoding="utf-8"))
    assert data["completed"] is True and data["violations"] == []
    assert len(data["log"]) > 100  # every control cycle is logged


def test_a_malformed_plan_file_is_an_input_error(tmp_path: Path) -> None:
    bad = tmp_path / "plan.json"
    bad.write_text("{not json", encoding="utf-8")
    result = run_cli("run", EXAMPLE / "task.cltl", "--scene", EXAMPLE / "scene.toml",
                     "--plan", bad)
    assert result.exit_code == 2
    assert "Traceback" not in result.output


def test_an_unsatisfiable_bound_exits_1_before_anything_runs() -> None:
    result = run_cli("run", EXAMPLE / "task.cltl", "--scene", EXAMPLE / "scene.toml",
                     "--bound", "10")
    assert result.exit_code == 1
    assert "nothing to run" in result.output
