"""Limits for the whole run: `--timeout` from reading the input to the answer, `--max-memory`.

`solve` of `bound 100000` on a two-line spec used to run past 120 s (and 642 MB) under
`--timeout 10`; deeply nested input kept `check` busy with no limit at all. Now the run stops
at the deadline, exit 3, saying which stage it was in, and the pipeline thread is gone
afterwards (the in-process runs check that no `cosmop-pipeline` thread is left running).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from conftest import run_cli

from cosmop_lang import limits

ROOT = Path(__file__).resolve().parent.parent
HUGE_BOUND = "var p: bool\nbound 100000\nspec G F p & F G !p | X p\n"
STOPPED = re.compile(r"^error: timeout: the run took longer than --timeout ([\d.]+) s "
                     r"\(stopped while (?P<stage>[a-z ]+)\)$")


def cosmopc(*args: str | Path, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("COSMOP_DEBUG", None)
    return subprocess.run([sys.executable, "-m", "cosmop_lang.cli", *map(str, args)], env=env,
                          capture_output=True, text=True, timeout=timeout, check=False)


def without_trap_warnings(stderr: str) -> list[str]:
    """The lines of stderr without the finite-trace-trap warnings (`G F p`, `F G !p` in
    HUGE_BOUND), each a located line, the source line and its caret."""
    lines = stderr.strip().splitlines()
    out, i = [], 0
    while i < len(lines):
        if ": warning: `" in lines[i] and "under finite semantics" in lines[i]:
            i += 3
            continue
        out.append(lines[i])
        i += 1
    return out


def pipeline_threads() -> list[threading.Thread]:
    """The pipeline threads still running, after a second for those that are ending."""
    threads = [t for t in threading.enumerate() if t.name == "cosmop-pipeline"]
    for thread in threads:
        thread.join(timeout=1.0)
    return [t for t in threads if t.ident in sys._current_frames()]


@pytest.fixture(scope="module")
def huge_bound(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("limits") / "huge.cltl"
    path.write_text(HUGE_BOUND, encoding="utf-8")
    return path


def test_timeout_10_on_bound_100000_exits_3_in_about_12_s(huge_bound: Path) -> None:
    """In-process, so that the interpreter's start-up (seconds on a busy machine) is left out."""
    started = time.monotonic()
    result = run_cli("solve", huge_bound, "--timeout", "10")
    took = time.monotonic() - started
    assert result.exit_code == 3, (result.stdout, result.stderr)
    *notes, last = without_trap_warnings(result.stderr)
    # yices may crash on this problem: the rescue on z3 is said first, and interrupted in time
    assert all(n.startswith("note: yices: ") for n in notes), result.stderr
    match = STOPPED.match(last)
    assert match, result.stderr
    assert match["stage"] in ("lowering", "printing", "solving")
    assert took < 10 + 3, f"{took:.1f} s"
    assert pipeline_threads() == []


def test_compile_stops_at_its_timeout_naming_the_stage(huge_bound: Path) -> None:
    result = run_cli("compile", huge_bound, "--timeout", "1", "-o", os.devnull)
    assert result.exit_code == 3, result.stderr
    match = STOPPED.match("\n".join(without_trap_warnings(result.stderr)))
    assert match and match["stage"] in ("lowering", "printing"), result.stderr
    assert pipeline_threads() == []


def test_check_of_deeply_nested_input_stops_at_its_timeout(tmp_path: Path) -> None:
    spec = tmp_path / "nested.cltl"
    depth = 50_000
    spec.write_text("var c: int\nspec " + "abs(" * depth + "c" + ")" * depth + " > 0\n")
    result = run_cli("check", spec, "--timeout", "1")  # (a full compile of it takes ~70 s)
    assert result.exit_code == 3, result.stderr
    match = STOPPED.match(result.stderr.strip())
    assert match and match["stage"] in ("parsing", "checking", "expansion"), result.stderr
    assert pipeline_threads() == []


def test_an_easy_run_is_unaffected_by_its_limits(tmp_path: Path) -> None:
    spec = tmp_path / "easy.cltl"
    spec.write_text("var c: int\nbound 2\nspec F c == 3\n")
    result = run_cli("solve", spec, "--timeout", "60", "--max-memory", "100000")
    assert result.exit_code == 0, result.stderr
    assert result.stdout.startswith("sat within bound 2")


@pytest.mark.parametrize("value", ["0", "-3"])
def test_a_timeout_that_is_not_positive_is_a_usage_error(value: str, tmp_path: Path) -> None:
    spec = tmp_path / "easy.cltl"
    spec.write_text("var p: bool\nspec p\n")
    result = run_cli("check", spec, f"--timeout={value}")
    assert result.exit_code == 2
    assert result.stderr.startswith("error: --timeout must be a positive number of seconds")


def test_a_run_growing_past_max_memory_stops_with_exit_3(huge_bound: Path) -> None:
    run = cosmopc("compile", huge_bound, "--max-memory", "150", "-o", os.devnull)
    assert run.returncode == 3, run.stderr
    assert re.match(r"^error: out of memory: the run grew past --max-memory 150 MB \(\d+ MB\) "
                    r"while [a-z ]+$", "\n".join(without_trap_warnings(run.stderr))), run.stderr
    assert "Traceback" not in run.stderr


def test_the_memory_ceiling_is_an_os_limit_too_and_is_put_back() -> None:
    import resource

    before = resource.getrlimit(resource.RLIMIT_DATA)
    with limits.run_limits(max_memory_mb=64):
        soft, _ = resource.getrlimit(resource.RLIMIT_DATA)
        assert soft == (64 + limits.STACK_RESERVE_MB) * 2**20
        with pytest.raises(MemoryError) as info:
            bytearray(4 * 2**30)
        error = limits.memory_error(info.value)
        assert error.exit_code == 3
        assert str(error) == "error: out of memory while starting (its memory limit is 64 MB)"
    assert resource.getrlimit(resource.RLIMIT_DATA) == before


def test_solver_timeouts_are_cut_to_what_is_left_of_the_run() -> None:
    assert limits.cap(5.0) == 5.0  # no run in progress: unchanged
    with limits.run_limits(timeout=2.0):
        assert 1.5 < limits.cap(None) <= 2.0
        assert limits.cap(0.5) == 0.5
        assert 1.5 < limits.cap(100.0) <= 2.0


def test_the_stage_comes_from_the_stack() -> None:
    from cosmop_lang.temporal import lower

    frame = sys._getframe()
    assert limits.stage_of(frame) == "starting"
    namespace = {"__name__": lower.__name__, "sys": sys}
    exec("def here():\n    return sys._getframe()\n", namespace)  # noqa: S102 - a frame of that module
    assert limits.stage_of(namespace["here"]()) == "lowering"


def test_the_library_stops_a_solve_past_its_time_limit() -> None:
    import cosmop_lang as cl

    with pytest.raises(limits.LimitExceeded) as info, limits.run_limits(timeout=1):
        cl.solve(text=HUGE_BOUND)
    assert str(info.value).startswith("error: timeout: the run took longer than its time "
                                      "limit of 1 s (stopped while ")
    assert pipeline_threads() == []


def test_a_checkpoint_past_the_deadline_raises_limit_exceeded() -> None:
    with limits.run_limits(timeout=0.01):
        time.sleep(0.05)
        with pytest.raises(limits.LimitExceeded) as info:
            limits.checkpoint("expansion")
    assert info.value.stage == "expansion" and info.value.exit_code == 3
