"""Exit codes that tell the truth whatever the environment: crashed solvers, full or closed
standard streams.

A solver process that dies on a signal is an unknown answer (exit 3) naming the solver and the
signal; the default `yices` backend reruns the check on z3 and says so. Writing the answer to a
full disk (`> /dev/full`) or a closed stdout (`>&-`) exits 2 with a one-line message; a closed
stderr (`2>&-`) changes no exit code; a reader that goes away (`| head`) ends the run quietly.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import run_cli

ROOT = Path(__file__).resolve().parent.parent
#: a "solver" that reads a little of its input and then dies on SIGSEGV
CRASHING_SOLVER = "#!/bin/sh\nhead -c 10 > /dev/null\nkill -SEGV $$\n"


@pytest.fixture
def crashing_solver(tmp_path: Path) -> Path:
    path = tmp_path / "crashing-solver"
    path.write_text(CRASHING_SOLVER)
    path.chmod(0o755)
    return path


@pytest.fixture
def easy_spec(tmp_path: Path) -> Path:
    path = tmp_path / "ok.cltl"
    path.write_text("var c: int\nbound 2\nspec F c == 3\n")
    return path


def shell(command: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """Run a shell line in which `cosmopc` is this checkout's CLI."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("COSMOP_DEBUG", None)
    cosmopc = f"{sys.executable} -m cosmop_lang.cli"
    return subprocess.run(["sh", "-c", command.replace("cosmopc", cosmopc)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120, check=False)


# ---------------------------------------------------------------------------------------------
# solver crashes


def test_a_solver_dying_on_a_signal_is_unknown_naming_it(crashing_solver: Path,
                                                         easy_spec: Path) -> None:
    backend = f"smtlib:{crashing_solver}"
    result = run_cli("solve", easy_spec, "--backend", backend)
    assert result.exit_code == 3, result.stderr
    assert result.stdout.splitlines()[0] == (f"unknown ({backend}: the solver died on SIGSEGV): "
                                             "the solver gave no answer within bound 2")
    answer = json.loads(run_cli("solve", easy_spec, "--backend", backend, "-f", "json").stdout)
    assert answer["status"] == "unknown"
    assert answer["reason"] == f"{backend}: the solver died on SIGSEGV"


def test_a_solver_dying_during_a_bound_search_is_unknown(crashing_solver: Path,
                                                         easy_spec: Path) -> None:
    result = run_cli("solve", easy_spec, "--backend", f"smtlib:{crashing_solver}", "--bound",
                     "auto")
    assert result.exit_code == 3
    assert "the solver died on SIGSEGV" in result.stdout


@pytest.mark.parametrize("spec", ["var c: int\nbound 2\nspec F c == 3\n",
                                  "var p: bool\nbound 2\nspec F p & G(p -> X !p)\n"],
                         ids=["integers", "booleans"])
def test_a_crashing_yices_is_rescued_by_z3_and_says_so(spec: str, crashing_solver: Path,
                                                       tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    from cosmop_lang.backends import yices_binary

    monkeypatch.setattr(yices_binary, "yices_smt2_path", lambda: str(crashing_solver))
    path = tmp_path / "spec.cltl"
    path.write_text(spec)
    result = run_cli("solve", path, "--backend", "yices")
    assert result.exit_code == 0, (result.stdout, result.stderr)
    assert result.stdout.startswith("sat within bound 2 (yices, answered by z3)")
    assert result.stderr.splitlines()[0] == ("note: yices: the solver died on SIGSEGV; the check "
                                             "is rerun on z3")


# ---------------------------------------------------------------------------------------------
# standard streams


def test_an_answer_to_a_full_disk_exits_2(easy_spec: Path) -> None:
    run = shell(f"cosmopc solve {easy_spec} > /dev/full", easy_spec.parent)
    assert run.returncode == 2
    assert run.stderr == "<stdout>: error: cannot write: No space left on device\n"


def test_an_answer_to_a_closed_stdout_exits_2(easy_spec: Path) -> None:
    run = shell(f"cosmopc solve {easy_spec} >&-", easy_spec.parent)
    assert run.returncode == 2
    assert run.stderr == "<stdout>: error: cannot write: standard output is closed\n"


def test_a_json_error_to_a_closed_stdout_keeps_its_exit_code(easy_spec: Path) -> None:
    run = shell("cosmopc solve missing.cltl -f json >&-", easy_spec.parent)
    assert (run.returncode, run.stderr) == (2, "missing.cltl: error: no such file\n")


@pytest.mark.parametrize("redirect", ["2>&-", "2>/dev/full"])
def test_the_exit_code_does_not_depend_on_stderr(redirect: str, easy_spec: Path) -> None:
    folder = easy_spec.parent
    assert shell(f"cosmopc check missing.cltl {redirect}", folder).returncode == 2
    assert shell(f"cosmopc check {easy_spec.name} {redirect}", folder).returncode == 0
    assert shell(f"cosmopc solve {easy_spec.name} {redirect}", folder).returncode == 0


def test_a_reader_that_goes_away_ends_the_run_quietly(tmp_path: Path) -> None:
    spec = tmp_path / "long.cltl"
    spec.write_text("var c: int\nvar p: bool\nbound 3000\nspec G(p -> F c > 2)\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    process = subprocess.Popen([sys.executable, "-m", "cosmop_lang.cli", "compile", str(spec)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    assert process.stdout is not None
    assert process.stdout.read(100)
    process.stdout.close()
    _, err = process.communicate(timeout=120)
    assert (process.returncode, err) == (0, b"")


def test_a_write_to_a_folder_uses_the_file_error_form(easy_spec: Path) -> None:
    result = run_cli("compile", easy_spec, "-o", easy_spec.parent)
    assert (result.exit_code, result.stderr) == (
        2, f"{easy_spec.parent}: error: cannot write: Is a directory\n")
