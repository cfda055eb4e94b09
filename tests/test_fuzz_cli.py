"""A seeded sample of the fuzzer of every command (`benchmarks/fuzz_cli.py`) in the default run.

Eight inputs (seeds 8-15), one of each kind (valid specs, mutants, token soup and bytes,
mutated scenes, mutated plans, runs among people, language-server sessions, mutated campaign
and sweep configs), run by one batch child forked from the loaded fuzzer: none may print a
traceback, exit 4, break the exit-code table or the error-line form, leave a thread behind,
hang past its limit or take the language server down. The long run (10^5 inputs) and its figures are in
docs/testing.md.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

pytest.importorskip("matplotlib")
pytest.importorskip("pygls")


def test_a_seeded_sample_of_the_fuzzer_of_every_command(tmp_path: Path) -> None:
    figures_path = tmp_path / "figures.json"
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    env.pop("COSMOP_DEBUG", None)
    run = subprocess.run([sys.executable, "-m", "benchmarks.fuzz_cli", "--inputs", "8",
                          "--seed", "8", "--kind", "each", "--limit", "120", "--out",
                          str(figures_path), "--repro", str(tmp_path / "repro")], cwd=ROOT,
                         env=env, capture_output=True, text=True, timeout=600, check=False)
    figures = json.loads(figures_path.read_text())
    assert (figures["tracebacks"], figures["exit_4_internal"], figures["exit_4_certification"],
            figures["hangs"], figures["crashes"], figures["leftover_thread_inputs"],
            figures["other_problems"]) == (0, 0, 0, 0, 0, 0, {}), figures["failures"]
    assert run.returncode == 0, run.stderr
    assert figures["completed"] == 8
    assert figures["inputs_by_kind"] == {kind: 1 for kind in (
        "valid", "mutant", "soup", "scene", "plan", "run", "lsp", "campaign")}
    commands = set(figures["calls_by_command"])  # (seeds 8-15 draw a plot and a campaign)
    assert {"check", "compile", "solve", "plot", "run", "fmt", "lsp", "campaign",
            "verify"} <= commands, commands
    # the language server answered requests of the session (not only the formatting check)
    assert sum(figures["lsp_requests"].values()) > 2, figures["lsp_requests"]
    assert not (tmp_path / "repro").exists()


@pytest.mark.slow
def test_an_input_past_its_limit_is_a_hang_and_the_next_child_goes_on(tmp_path: Path) -> None:
    """The watchdog: every `run` input takes longer than 0.3 s, so each is killed with its
    child, counted as a hang under its own seed, saved as a reproducer, and a new child takes
    the next seed."""
    figures_path = tmp_path / "figures.json"
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    run = subprocess.run([sys.executable, "-m", "benchmarks.fuzz_cli", "--inputs", "2",
                          "--seed", "5", "--kind", "run", "--limit", "0.3", "--out",
                          str(figures_path), "--repro", str(tmp_path / "repro")], cwd=ROOT,
                         env=env, capture_output=True, text=True, timeout=600, check=False)
    figures = json.loads(figures_path.read_text())
    assert run.returncode == 1
    assert (figures["hangs"], figures["hang_seeds"], figures["children"]) == (2, [5, 6], 2)
    assert figures["calls"] == 0 and figures["inputs_by_kind"] == {"run": 2}
    saved = json.loads((tmp_path / "repro" / "seed-6" / "calls.json").read_text())
    assert saved["problems"] == ["hang: still running after 0.3 s"]
    assert saved["calls"][0]["command"] == "run"


def test_a_failing_input_is_saved_as_a_reproducer_with_its_calls(tmp_path: Path) -> None:
    """`save_reproducer` regenerates the input from its seed alone: the same files, and argv
    that point at them."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from fuzz_cli import save_reproducer

    context = {"plan": {"plan": [], "bound": 0}}  # (a spec input does not use the plan)
    where = save_reproducer(tmp_path, 3, context, ["exit 4 (internal): an example"], "valid")
    again = save_reproducer(tmp_path / "again", 3, context, ["x"], "valid")
    saved = json.loads((where / "calls.json").read_text())
    assert saved["seed"] == 3 and saved["kind"] == "valid"
    assert saved["problems"] == ["exit 4 (internal): an example"]
    assert saved["calls"][0]["argv"] == ["check", str(where / "input.cltl"), "--timeout", "10"]
    assert (where / "input.cltl").read_bytes() == (again / "input.cltl").read_bytes()
    assert saved["replay"] == "python -m benchmarks.fuzz_cli --replay 3 --kind valid"


def test_a_plan_step_whose_primitive_is_a_list_is_a_plan_error(tmp_path: Path) -> None:
    """Found by the long run (seed 1001555): `run --plan` with `"primitive": []` in a step was
    exit 4, `TypeError: unhashable type: 'list'`."""
    from conftest import run_cli

    cleanup = ROOT / "examples" / "cleanup"
    plan = tmp_path / "plan.json"
    solved = run_cli("solve", cleanup / "task.cltl", "--scene", cleanup / "scene.toml",
                     "--plan-out", plan)
    assert solved.exit_code == 0, solved.stderr
    document = json.loads(plan.read_text())
    document["plan"][1]["primitive"] = []
    plan.write_text(json.dumps(document))
    result = run_cli("run", cleanup / "task.cltl", "--scene", cleanup / "scene.toml", "--plan",
                     plan)
    assert result.exit_code == 2, result.stderr
    assert result.stderr.startswith(f"{plan}: error: step 2: field 'primitive': unknown "
                                    "primitive []")



@pytest.mark.parametrize(("text", "logic"), [
    ("var q: bool\nvar r: real\nbound 1\nspec abs(wnext(ite(q, 3, 1))) >= r >= -2.25\n",
     "QF_LIRA"),
    ("var q: bool\nbound 2\nspec G (ite(q, 3, 1) > 2)\n", "QF_LIA"),
    ("var q: bool\nbound 2\nspec G (ite(q, 0.5, 1) > 0.7)\n", "QF_LRA"),
])
def test_an_int_valued_term_without_int_variables_is_solved_by_yices(
        tmp_path: Path, text: str, logic: str) -> None:
    """Found by the long run (seed 147155): a spec with real (or no numeric) variables and an
    int-valued term such as `ite(q, 3, 1)` was declared QF_LRA (or QF_UF); yices-smt2 stopped at
    `undefined sort: Int` and solve was exit 4 ("the solver stopped reading its input")."""
    from conftest import run_cli

    from cosmop_lang.compiler import load_program
    from cosmop_lang.pipeline.encoding import logic_for

    assert logic_for(load_program(text)) == logic
    spec = tmp_path / "spec.cltl"
    spec.write_text(text)
    result = run_cli("solve", spec, "--backend", "yices")
    assert result.exit_code == 0, result.stderr
    assert result.stdout.startswith("sat within bound "), result.stdout
