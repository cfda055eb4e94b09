"""Shared test set-up: the package on sys.path, Hypothesis profiles, and CLI runners.

Profiles: `cosmop` (the default) is derandomized with no example database, so every run of the
property tests sees the same formulas; `fuzz` (HYPOTHESIS_PROFILE=fuzz) draws fresh ones. The
number of examples of each property is scaled by COSMOP_PROPERTY_SCALE (default 1).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:  # the checkout, also when the package is not installed
    sys.path.insert(0, str(ROOT))

_QUIET = [HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much]
settings.register_profile("cosmop", derandomize=True, database=None, deadline=None,
                          suppress_health_check=_QUIET, print_blob=True)
settings.register_profile("fuzz", derandomize=False, deadline=None,
                          suppress_health_check=_QUIET, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "cosmop"))

# A shell running the tests in the background (`cmd &` without job control) starts them with
# SIGINT ignored, and every child inherits that: Ctrl-C would reach neither the in-process
# interrupt tests nor the cosmopc processes the signal tests start. Python's own handler here
# makes each exec'd child start with the default again.
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
if signal.getsignal(signal.SIGTERM) == signal.SIG_IGN:
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


@dataclass
class CliResult:
    """What one `cosmopc` run gave: exit code, stdout and stderr."""

    exit_code: int
    stdout: str
    stderr: str


def run_cli(*args: str | Path) -> CliResult:
    """Run `cosmopc ARGS...` in-process (typer's CliRunner); the exit code is the real one."""
    from typer.testing import CliRunner

    from cosmop_lang.cli import app

    result = CliRunner().invoke(app, [str(a) for a in args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    return CliResult(result.exit_code, result.stdout, result.stderr)


def run_cosmopc(*args: str | Path, cwd: Path | None = None, timeout: float = 120,
                stdin: str | None = None) -> CliResult:
    """Run `python -m cosmop_lang.cli ARGS...` as a separate process (real stdio, real exit)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env.pop("COSMOP_DEBUG", None)
    run = subprocess.run([sys.executable, "-m", "cosmop_lang.cli", *map(str, args)],
                         check=False, capture_output=True, text=True, cwd=cwd, env=env, timeout=timeout,
                         input=stdin)
    return CliResult(run.returncode, run.stdout, run.stderr)


@pytest.fixture
def cli():
    """`cli(*args)` runs cosmopc in-process and returns a `CliResult`."""
    return run_cli


@pytest.fixture
def cosmopc():
    """`cosmopc(*args, cwd=...)` runs cosmopc as a subprocess and returns a `CliResult`."""
    return run_cosmopc


@pytest.fixture
def spec_file(tmp_path: Path):
    """`spec_file(text, name='spec.cltl')` writes a spec into a temporary folder: its path."""

    def write(text: str, name: str = "spec.cltl") -> Path:
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return path

    return write
