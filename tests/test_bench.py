"""The benchmark runner (paper §VI): one real run of the smallest row, and its outputs.

Timing is never asserted here: it belongs in the benchmark itself (docs/benchmarks.md).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from cosmop_lang.errors import UsageError
from cosmop_lang.report import bench

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def smallest(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    """Table II's smallest row (9 rooms, 4 m, K = 14) on z3, one run, through the runner."""
    out = tmp_path_factory.mktemp("bench")
    doc = bench.run_bench(["II"], ["z3"], 1, out, quick=True, warmup=False,
                          bytecode_cache=False)
    return doc, out


def test_rows_are_the_papers_tables() -> None:
    assert [(r.size_m, r.rooms, r.K) for r in bench.TABLES["II"]] == [
        (s, 9, 14) for s in (4, 8, 16, 32, 64, 128, 256)]
    assert [(r.rooms, r.K) for r in bench.TABLES["III"]] == [(9, 50), (25, 50), (49, 50), (81, 50)]
    assert [(r.rooms, r.K) for r in bench.TABLES["IV"]] == [(25, k) for k in (26, 32, 38, 44, 50)]
    assert [(r.rooms, r.K) for r in bench.TABLES["V"]] == [
        (n * n, 6 * n - 4) for n in (*range(3, 10), 11, 13, 15, 17, 20)]
    # the paper's rows carry its figures; the rows past it (n > 9) none
    assert [r.paper_ms is None for r in bench.TABLES["V"]] == [False] * 7 + [True] * 5
    assert all(r.size_m == 32 for t in ("III", "IV", "V") for r in bench.TABLES[t])
    assert bench.TABLES["III"][-1].paper_ms == 3994.1
    assert bench.rows_for(["ii", "V"], quick=True) == [bench.TABLES["II"][0], bench.TABLES["V"][0]]
    with pytest.raises(UsageError):
        bench.rows_for(["VI"])


def test_json_has_the_row_sat_with_positive_numbers(smallest: tuple[dict, Path]) -> None:
    doc, out = smallest
    on_disk = json.loads((out / "bench.json").read_text(encoding="utf-8"))
    assert on_disk["rows"] == doc["rows"]
    assert on_disk["command"]["runs"] == 1 and on_disk["command"]["backends"] == ["z3"]
    [row] = on_disk["rows"]
    assert (row["table"], row["size_m"], row["rooms"], row["K"], row["backend"]) == (
        "II", 4, 9, 14, "z3")
    assert row["status"] == "sat"
    assert row["paper_ms"] == 30.2
    [run] = row["runs"]
    assert run["status"] == "sat" and run["bound"] == 14 and run["returncode"] == 0
    for key in ("wall_s", "cpu_s", "compile_s", "solve_s", "certify_s", "maxrss_mb"):
        assert run[key] > 0, key
        assert row["stats"][key]["median"] == run[key]
    # the parts are the child's own timings, inside the wall time of the whole process
    assert run["compile_s"] + run["solve_s"] + run["certify_s"] < run["wall_s"]
    # a Python interpreter with a solver loaded is megabytes, not bytes or terabytes
    assert 10 < run["maxrss_mb"] < 10_000


def test_markdown_has_the_row(smallest: tuple[dict, Path]) -> None:
    _, out = smallest
    text = (out / "bench.md").read_text(encoding="utf-8")
    assert "## Table II" in text and "## Table III" not in text
    header = next(line for line in text.splitlines() if line.startswith("| env (m)"))
    cols = [c.strip() for c in header.strip("|").split("|")]
    lines = [line for line in text.splitlines() if line.startswith("| 4 |")]
    assert len(lines) == 1
    cells = dict(zip(cols, (c.strip() for c in lines[0].strip("|").split("|"))))
    assert (cells["rooms"], cells["K"], cells["backend"], cells["status"]) == ("9", "14", "z3",
                                                                              "sat")
    assert cells["paper (ms)"] == "30.2 ± 0.0067"
    for col in ("compile", "solve", "end-to-end", "peak MB"):
        assert float(cells[col].split()[0]) > 0, col


def test_plot_written(smallest: tuple[dict, Path]) -> None:
    pytest.importorskip("matplotlib")
    _, out = smallest
    assert (out / "bench.png").read_bytes().startswith(b"\x89PNG\r\n\x1a\n")


def test_render_rewrites_from_json(smallest: tuple[dict, Path], tmp_path: Path) -> None:
    _, out = smallest
    bench.render(out / "bench.json", tmp_path, plot=False)
    assert (tmp_path / "bench.md").read_text(encoding="utf-8") == (
        out / "bench.md").read_text(encoding="utf-8")


def test_child_memory_is_the_childs_own(tmp_path: Path) -> None:
    """`os.wait4` reports the child that allocated, not the largest child seen so far.

    Measured from a fresh, small Python process, as the benchmark runner is one: a child forked
    from a large process (this pytest run, after many tests) starts with the parent's pages
    resident, which Linux counts in the child's peak."""
    probe = (
        "import sys, json; from pathlib import Path; from cosmop_lang.report import bench\n"
        "grab = [sys.executable, '-c', \"b = bytearray(200 * 1024 * 1024); "
        "b[::4096] = b'x' * len(b[::4096])\"]\n"
        "big = bench.run_child(grab, Path(sys.argv[1]))\n"
        "little = bench.run_child([sys.executable, '-c', 'pass'], Path(sys.argv[1]))\n"
        "print(json.dumps([big.returncode, big.maxrss_kb, little.returncode, little.maxrss_kb]))\n"
    )
    import json
    import subprocess

    out = subprocess.run([sys.executable, "-c", probe, str(tmp_path)], capture_output=True,
                         text=True, check=True, timeout=120)
    big_rc, big_kb, little_rc, little_kb = json.loads(out.stdout)
    assert big_rc == 0 and little_rc == 0
    assert big_kb > 200 * 1024
    assert little_kb < 100 * 1024


def test_a_childs_memory_does_not_count_its_runners(tmp_path: Path) -> None:
    """Linux counts the memory a process had before its exec in its peak; a child started from
    this (large) process directly would report at least this process's peak."""
    ballast = bytearray(300 * 1024 * 1024)
    ballast[::4096] = b"x" * len(ballast[::4096])
    little = bench.run_child([sys.executable, "-c", "pass"], tmp_path)
    del ballast
    assert little.returncode == 0
    assert little.maxrss_kb < 100 * 1024


def test_runner_help() -> None:
    proc = subprocess.run([sys.executable, "-m", "benchmarks", "--help"], cwd=ROOT,
                          capture_output=True, text=True, timeout=60, check=False)
    assert proc.returncode == 0
    for flag in ("--tables", "--backends", "--runs", "--out", "--auto", "--quick"):
        assert flag in proc.stdout


def test_report_outside_a_git_checkout_says_so(smallest: tuple[dict, Path],
                                               tmp_path: Path) -> None:
    doc, _ = smallest
    git = bench._git_describe(tmp_path)  # an installed copy: no .git beside it
    assert git == {"commit": None, "dirty": None}
    text = bench.markdown({**doc, "git": git})
    assert "- commit: none (not a git checkout)" in text.splitlines()
    assert "None" not in text
