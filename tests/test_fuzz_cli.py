"""A seeded sample of the fork-per-input fuzzer (`benchmarks/fuzz_cli.py`) in the default run.

Six inputs, one of each kind (valid specs, mutants, token soup and bytes, mutated scenes,
mutated plans, runs among people), through check, compile, solve, plot and run: none may print a
traceback, exit 4, break the exit-code table or the error-line form, or hang past its limit.
The long run (10^5 inputs) and its figures are in docs/testing.md.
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


def test_a_seeded_sample_of_the_fork_per_input_fuzzer(tmp_path: Path) -> None:
    figures_path = tmp_path / "figures.json"
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    env.pop("COSMOP_DEBUG", None)
    run = subprocess.run([sys.executable, "-m", "benchmarks.fuzz_cli", "--inputs", "6",
                          "--seed", "0", "--every-kind", "--limit", "120", "--out",
                          str(figures_path)], cwd=ROOT, env=env, capture_output=True, text=True,
                         timeout=600, check=False)
    figures = json.loads(figures_path.read_text())
    assert (figures["tracebacks"], figures["exit_4"], figures["hangs"],
            figures["other_problems"]) == (0, 0, 0, {}), figures["failures"]
    assert run.returncode == 0, run.stderr
    assert figures["completed"] == 6
    assert set(figures["inputs_by_kind"]) == {"valid", "mutant", "soup", "scene", "plan", "run"}
    assert set(figures["calls_by_command"]) == {"check", "compile", "solve", "plot", "run"}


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

