"""The CLI over the one solve path: --version, `-` for stdin, JSON errors, checks before any
solve, warnings for options that do nothing, the explanation in JSON."""

from __future__ import annotations

import json
from pathlib import Path

from conftest import run_cli, run_cosmopc

COUNTER = "var p: bool\nvar c: int\nbound 5\nspec c == 0 & G(wnext(c) == c + 1 | wnext(c) == c) & F(c >= 3 & p)\n"


def spec(tmp_path: Path, text: str = COUNTER) -> Path:
    path = tmp_path / "counter.cltl"
    path.write_text(text, encoding="utf-8")
    return path


def test_version() -> None:
    from cosmop_lang import __version__

    result = run_cosmopc("--version")
    assert (result.exit_code, result.stdout) == (0, f"cosmopc {__version__}\n")


def test_a_dash_reads_the_spec_from_stdin(tmp_path: Path) -> None:
    from_file = run_cosmopc("solve", spec(tmp_path))
    from_stdin = run_cosmopc("solve", "-", stdin=COUNTER)
    assert from_stdin.exit_code == 0
    assert from_stdin.stdout == from_file.stdout
    bad = run_cosmopc("check", "-", stdin="var p: bool\nspec p &&& q\n")
    assert bad.exit_code == 2
    assert bad.stderr.startswith("<stdin>:2:8: error:")


def test_with_format_json_an_error_is_also_a_json_document(tmp_path: Path) -> None:
    result = run_cosmopc("solve", spec(tmp_path, "var p: bool\nbound 1\nspec p &&& q\n"),
                         "--format", "json")
    assert result.exit_code == 2
    where, message = result.stderr.splitlines()[0].split(": error: ")
    doc = json.loads(result.stdout)
    assert doc["status"] == "error" and doc["exit_code"] == 2
    (error,) = doc["errors"]
    assert where == f"{error['file']}:{error['line']}:{error['column']}"
    assert error["file"].endswith("counter.cltl") and error["line"] == 3
    assert error["message"] == message
    missing = run_cosmopc("solve", tmp_path / "missing.cltl", "--format", "json")
    assert missing.exit_code == 2
    assert json.loads(missing.stdout)["errors"][0]["message"] == "no such file"


def test_explain_with_json_puts_the_core_in_the_document(tmp_path: Path) -> None:
    result = run_cli("solve", spec(tmp_path), "--bound", "2", "--explain", "--format", "json")
    assert result.exit_code == 1
    doc = json.loads(result.stdout)
    assert doc["status"] == "unsat"
    core = doc["explanation"]["core"]
    assert [(p["line"], p["column"], p["label"]) for p in core] == [
        (4, 6, "spec 1"), (4, 15, "spec 1"), (4, 54, "spec 1")]
    assert all(p["file"].endswith("counter.cltl") for p in core)
    assert doc["explanation"]["sat_at"] == 3


def test_explain_text_says_when_the_bound_is_the_cause(tmp_path: Path) -> None:
    result = run_cli("solve", spec(tmp_path), "--bound", "2", "--explain")
    assert result.exit_code == 1
    lines = result.stderr.splitlines()
    assert lines[0] == "explain: these 3 pieces cannot hold together within bound 2:"
    assert lines[1].endswith("counter.cltl:4:6: note: spec 1")
    assert "explain: these pieces hold together within bound 3: the bound 2 is too short" in lines
    assert lines[-1] == "  hint: --bound 3, or --bound auto"


def test_plan_options_are_refused_before_solving_a_spec_without_primitives(tmp_path: Path) -> None:
    for flag, value in (("--plan-out", "plan.json"), ("--plan-plot", "x.png"), ("--plot", "x.png")):
        result = run_cli("solve", spec(tmp_path), flag, tmp_path / value)
        assert result.exit_code == 2
        assert result.stdout == ""  # nothing was solved
        assert "has no primitives" in result.stderr
        assert not (tmp_path / value).exists()


def test_min_bound_without_auto_and_a_useless_scene_are_warned_about(tmp_path: Path) -> None:
    result = run_cli("solve", spec(tmp_path), "--min-bound", "3")
    assert result.exit_code == 0
    assert "warning: --min-bound and --max-bound apply to --bound auto only" in result.stderr
    scene = Path(__file__).resolve().parent.parent / "examples" / "cleanup" / "scene.toml"
    result = run_cli("solve", spec(tmp_path), "--scene", scene)
    assert result.exit_code == 0
    assert "is ignored" in result.stderr and "declares no scene" in result.stderr


def test_plot_takes_the_solve_options(tmp_path: Path) -> None:
    result = run_cli("plot", "--help")
    for flag in ("--const", "--timeout", "--min-bound", "--max-bound", "--max-terms", "--backend"):
        assert flag in result.stdout
    result = run_cli("run", "--help")
    assert "--backend" in result.stdout and "default: yices" in result.stdout


def test_compile_help_offers_no_bound_auto() -> None:
    result = run_cli("compile", "--help")
    assert "auto" not in result.stdout


def test_the_readme_flow_solve_plan_out_then_run_plan_completes(tmp_path: Path) -> None:
    """A plan `solve` writes with the library's defaults (clearance 0, the paper's) is solved
    again by `run` with the clearance the runtime needs, and `run` says so."""
    from cosmop_lang.examples import write_cleanup

    write_cleanup(tmp_path / "cleanup")
    task, scene = tmp_path / "cleanup" / "task.cltl", tmp_path / "cleanup" / "scene.toml"
    plan = tmp_path / "plan.json"
    solved = run_cli("solve", task, "--scene", scene, "--plan-out", plan)
    assert solved.exit_code == 0
    assert json.loads(plan.read_text())["consts"] == {}
    ran = run_cli("run", task, "--scene", scene, "--plan", plan)
    assert ran.exit_code == 0, ran.stdout + ran.stderr
    assert ran.stdout.startswith(f"note: {plan} was solved with clearance 0 mm")
    assert "--const clearance=100" in ran.stdout
    assert "completed: 24/24 steps" in ran.stdout
    # a plan solved with the run's clearance is run as it is
    again = run_cli("solve", task, "--scene", scene, "--plan-out", plan, "--const", "clearance=100")
    assert again.exit_code == 0
    assert json.loads(plan.read_text())["consts"] == {"clearance": 100}
    ran = run_cli("run", task, "--scene", scene, "--plan", plan)
    assert ran.exit_code == 0 and "note:" not in ran.stdout


def test_run_with_format_json_prints_its_summary_as_a_document(tmp_path: Path) -> None:
    from cosmop_lang.examples import write_cleanup

    write_cleanup(tmp_path / "cleanup")
    task, scene = tmp_path / "cleanup" / "task.cltl", tmp_path / "cleanup" / "scene.toml"
    result = run_cli("run", task, "--scene", scene, "--format", "json")
    assert result.exit_code == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["status"] == "completed" and doc["exit_code"] == 0
    assert doc["steps_done"] == doc["steps_total"] == 24
    assert doc["robot_at_fault"] == 0 and doc["violations"] == 0
    bad = run_cli("run", tmp_path / "nope.cltl", "--scene", scene, "--format", "json")
    assert bad.exit_code == 2 and json.loads(bad.stdout)["status"] == "error"
