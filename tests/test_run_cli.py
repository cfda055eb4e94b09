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


def test_bound_auto_searches_the_range_it_is_given_before_anything_runs() -> None:
    """`run` takes the shared solve options: `--bound auto` with `--min-bound`/`--max-bound`
    (the Clean Up task needs 24 steps, so 3..5 has no plan)."""
    result = run_cli("run", EXAMPLE / "task.cltl", "--scene", EXAMPLE / "scene.toml",
                     "--bound", "auto", "--min-bound", "3", "--max-bound", "5")
    assert result.exit_code == 1, result.output
    assert result.output.strip() == "unsat: no plan within any bound in 3..5; nothing to run"


def test_bound_auto_runs_the_plan_of_the_smallest_bound() -> None:
    result = run_cli("run", EXAMPLE / "task.cltl", "--scene", EXAMPLE / "scene.toml",
                     "--bound", "auto", "--min-bound", "20", "--max-bound", "30",
                     "--format", "json")
    assert result.exit_code == 0, result.output
    document = json.loads(result.output)
    assert document["status"] == "completed" and document["steps_total"] == 24


def test_the_bound_range_applies_to_bound_auto_only() -> None:
    result = run_cli("run", EXAMPLE / "task.cltl", "--scene", EXAMPLE / "scene.toml",
                     "--bound", "10", "--min-bound", "3")
    assert result.exit_code == 1
    assert "warning: --min-bound and --max-bound apply to --bound auto only: ignored" in result.output
