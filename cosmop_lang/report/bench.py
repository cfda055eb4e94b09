"""The paper's benchmark (CoSMoP §VI, Tables II-V) on the rooms generator: run, tabulate, plot.

Every row writes a rooms scene and task (`cosmop_lang.examples.write_rooms`) into a temporary
folder and runs, per backend and per run, the whole `cosmopc solve` process as a child:

    [sys.executable, "-m", "cosmop_lang.cli", "solve", task, "--scene", scene,
     "--backend", b, "--format", "json"]

Measured per run:

* `wall_s`: wall time of the child process, fork/exec and interpreter start-up included,
  from spawning it to reaping it (the plan and the JSON printed);
* `compile_s`, `solve_s`, `certify_s`: the child's own `"timings"` (its JSON); `parse_s` too
  if the CLI reports it (today `compile_s` starts after the spec and scene are loaded);
* `other_s`: `wall_s` minus those, i.e. start-up, imports, parsing, plan extraction, output;
* `cpu_s`: the child's user + system CPU time (same `rusage`), steadier than wall time on a
  loaded machine;
* `maxrss_mb`: the child's peak resident set size, from `os.wait4` on that child's pid (the
  kernel's per-child `rusage`, not a `RUSAGE_CHILDREN` delta), the child started from a small
  process so that the runner's own memory is not in it (see `run_child`).

Per row and backend: the median and the spread (min-max) of N runs, the paper's figure beside
them. With `auto`, also the minimal-K search (`--bound auto`) per distinct scene and backend.

Library entry point: `run_bench(tables, backends, runs, out_dir, quick=False, auto=False)`;
command-line style entry point (for `cosmopc bench` and `python -m benchmarks`): `bench_main`.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from ..errors import UsageError

# ---------------------------------------------------------------------------------------------
# The paper's tables (cosmop-paper.tex §VI). Times are the paper's "avg ± std" over 35 runs on
# an Intel i7 with 8 GB; the average is printed in ms, the std without a unit (kept as printed).
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Row:
    """One line of one of the paper's tables."""

    table: str  # "II", "III", "IV", "V"
    size_m: float  # side of the square environment, metres
    rooms: int  # n * n
    K: int  # the bound
    paper_ms: float | None  # the paper's average time, ms (None: a row past the paper's)
    paper_std: float | None  # the paper's std, as printed (no unit in the paper)

    @property
    def key(self) -> str:
        return f"{self.table}/{self.size_m:g}m/{self.rooms}r/K{self.K}"

    @property
    def n(self) -> int:
        return math.isqrt(self.rooms)


TABLE_TITLES: dict[str, str] = {
    "II": "Table II: increasing the environment size (9 rooms, K = 14)",
    "III": "Table III: increasing the number of rooms (32 m, K = 50)",
    "IV": "Table IV: increasing the bound K (32 m, 25 rooms)",
    "V": "Table V: increasing the problem complexity (32 m, n x n rooms, K = 6n - 4)",
}

#: What varies along each table (the x axis of its plot).
TABLE_VARIES: dict[str, str] = {"II": "size_m", "III": "rooms", "IV": "K", "V": "rooms"}

TABLES: dict[str, list[Row]] = {
    "II": [
        Row("II", 4, 9, 14, 30.2, 0.0067),
        Row("II", 8, 9, 14, 30.9, 0.0057),
        Row("II", 16, 9, 14, 30.2, 0.0088),
        Row("II", 32, 9, 14, 30.6, 0.019),
        Row("II", 64, 9, 14, 30.7, 0.0052),
        Row("II", 128, 9, 14, 30.1, 0.056),
        Row("II", 256, 9, 14, 30.0, 0.0047),
    ],
    "III": [
        Row("III", 32, 9, 50, 121.5, 0.020),
        Row("III", 32, 25, 50, 434.3, 0.13),
        Row("III", 32, 49, 50, 1007.0, 0.94),
        Row("III", 32, 81, 50, 3994.1, 12),
    ],
    "IV": [
        Row("IV", 32, 25, 26, 181.6, 3.0),
        Row("IV", 32, 25, 32, 284.9, 0.031),
        Row("IV", 32, 25, 38, 290.4, 0.027),
        Row("IV", 32, 25, 44, 344.4, 0.034),
        Row("IV", 32, 25, 50, 369.1, 0.032),
    ],
    "V": [
        Row("V", 32, 9, 14, 34.7, 0.0051),
        Row("V", 32, 16, 20, 69.3, 0.026),
        Row("V", 32, 25, 26, 298.2, 0.28),
        Row("V", 32, 36, 32, 461.6, 0.59),
        Row("V", 32, 49, 38, 856.2, 0.63),
        Row("V", 32, 64, 44, 1126.9, 0.26),
        Row("V", 32, 81, 50, 3909.3, 1.7),
        # past the paper: up to a 20 x 20 grid
        Row("V", 32, 121, 62, None, None),
        Row("V", 32, 169, 74, None, None),
        Row("V", 32, 225, 86, None, None),
        Row("V", 32, 289, 98, None, None),
        Row("V", 32, 400, 116, None, None),
    ],
}

ALL_TABLES = tuple(TABLES)
DEFAULT_BACKENDS = ("z3", "yices")

#: Seconds before a child `cosmopc solve` is killed and its run recorded as a timeout.
CHILD_TIMEOUT_S = 900.0

#: Seconds before a `--bound auto` child is killed (the search can be far slower than one K).
AUTO_TIMEOUT_S = 300.0

#: The timing keys a child's JSON may carry, in the order they are shown.
TIMING_KEYS = ("parse_s", "compile_s", "solve_s", "certify_s")


def rows_for(tables: Iterable[str], quick: bool = False, rooms: Iterable[int] | None = None,
             sizes: Iterable[float] | None = None) -> list[Row]:
    """The rows of `tables` (names as "II".."V", case-insensitive); `quick`: the first of each;
    `rooms`, `sizes`: only the rows with these numbers of rooms, environment sides (m)."""
    out: list[Row] = []
    room_set = None if rooms is None else {int(r) for r in rooms}
    size_set = None if sizes is None else {float(x) for x in sizes}
    for name in tables:
        key = name.strip().upper()
        if key not in TABLES:
            raise UsageError(f"unknown benchmark table {name!r}; the tables are "
                             + ", ".join(ALL_TABLES))
        rows = [r for r in TABLES[key] if (room_set is None or r.rooms in room_set)
                and (size_set is None or float(r.size_m) in size_set)]
        out.extend(rows[:1] if quick else rows)
    return out


# ---------------------------------------------------------------------------------------------
# Measuring one child process
# ---------------------------------------------------------------------------------------------


@dataclass
class ChildRun:
    argv: list[str]
    returncode: int
    wall_s: float
    maxrss_kb: int
    cpu_s: float  # user + system CPU time of the child (and the descendants it waited for)
    stdout: str
    stderr: str
    timed_out: bool = False


#: the small process every measured child is started from (see `run_child`): it starts the
#: child, kills it at the timeout, reaps it with `os.wait4` and writes what it measured as JSON
_SPAWNER = """\
import json, os, subprocess, sys, threading, time
argv, timeout, result = json.loads(sys.argv[1]), float(sys.argv[2]), sys.argv[3]
start = time.perf_counter()
try:
    child = subprocess.Popen(argv)
except OSError as e:
    sys.stderr.write(f"cannot start {argv[0]}: {e}\\n")
    sys.exit(127)
killed = threading.Event()
def kill():
    killed.set()
    child.kill()
timer = threading.Timer(min(timeout, 1e9), kill)
timer.daemon = True
timer.start()
_, status, usage = os.wait4(child.pid, 0)
wall = time.perf_counter() - start
timer.cancel()
with open(result, "w") as f:
    json.dump({"code": os.waitstatus_to_exitcode(status), "wall_s": wall,
               "maxrss": usage.ru_maxrss, "cpu_s": usage.ru_utime + usage.ru_stime,
               "timed_out": killed.is_set()}, f)
"""
#: how long past its timeout a child's spawner may take before it is killed too
_SPAWNER_GRACE_S = 30.0


def run_child(argv: list[str], cwd: Path, timeout: float = CHILD_TIMEOUT_S,
              env: dict[str, str] | None = None) -> ChildRun:
    """Run `argv`; wall time from spawn to reap, and the peak RSS of exactly this child.

    `os.wait4(pid)` returns the rusage of the one child it reaps (Linux: `ru_maxrss` in KiB,
    the largest of that child and the descendants it waited for), so nothing else run before
    or in parallel leaks into the figure. But Linux also counts in a child's peak the memory it
    had before its `exec`: that of the process it was forked from (with vfork, as Python's
    subprocess uses, that process's own peak). So the child is started by a small fresh Python
    process (`_SPAWNER`), not by this one, which may be large by now; the spawner measures it
    and writes the figures to a file. Output goes to temporary files, not pipes, so the child
    can never block on a full pipe while we wait.
    """
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err, \
            tempfile.TemporaryDirectory() as scratch:
        result = Path(scratch) / "child.json"
        spawner_argv = [sys.executable, "-c", _SPAWNER, json.dumps(argv), repr(timeout),
                        str(result)]
        start = time.perf_counter()
        # its own process group (the child shares it): a timeout, an interrupt or the end of
        # the run also takes down the solver processes the child started
        proc = subprocess.Popen(spawner_argv, cwd=cwd, stdout=out, stderr=err,
                                stdin=subprocess.DEVNULL, start_new_session=True, env=env)
        killed = threading.Event()
        reaped = threading.Lock()

        def kill() -> None:
            with reaped:
                if proc.returncode is None:
                    killed.set()
                    _kill_group(proc.pid)

        timer = threading.Timer(timeout + _SPAWNER_GRACE_S, kill)
        timer.daemon = True
        timer.start()
        try:
            _, status, usage = os.wait4(proc.pid, 0)
            wall = time.perf_counter() - start
        except BaseException:  # interrupted: leave nothing running behind
            timer.cancel()
            _kill_group(proc.pid)
            proc.wait()
            raise
        with reaped:
            timer.cancel()
            code = os.waitstatus_to_exitcode(status)
            proc.returncode = code  # reaped by wait4: tell Popen, so it never waits again
        _kill_group(proc.pid)  # any solver process the child left behind (none, normally)
        try:
            measured = json.loads(result.read_text(encoding="utf-8"))
        except (OSError, ValueError):  # the spawner did not get that far: its own figures
            measured = {"code": code, "wall_s": wall, "maxrss": usage.ru_maxrss,
                        "cpu_s": usage.ru_utime + usage.ru_stime, "timed_out": killed.is_set()}
        maxrss = int(measured["maxrss"])
        if sys.platform == "darwin":  # bytes there, KiB on Linux
            maxrss //= 1024
        out.seek(0)
        err.seek(0)
        return ChildRun(argv, int(measured["code"]), float(measured["wall_s"]), maxrss,
                        float(measured["cpu_s"]), out.read().decode("utf-8", "replace"),
                        err.read().decode("utf-8", "replace"),
                        bool(measured["timed_out"]) or killed.is_set())


def _kill_group(pid: int) -> None:
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def solve_argv(task: Path, scene: Path, backend: str, bound: str | None = None) -> list[str]:
    argv = [sys.executable, "-m", "cosmop_lang.cli", "solve", str(task), "--scene", str(scene),
            "--backend", backend, "--format", "json"]
    if bound is not None:
        argv += ["--bound", bound]
    return argv


def measure_solve(task: Path, scene: Path, backend: str, bound: str | None = None,
                  timeout: float = CHILD_TIMEOUT_S,
                  env: dict[str, str] | None = None) -> dict[str, Any]:
    """One `cosmopc solve` run: status, wall time, the child's timings, peak memory."""
    child = run_child(solve_argv(task, scene, backend, bound), task.parent, timeout, env)
    run: dict[str, Any] = {
        "returncode": child.returncode,
        "wall_s": child.wall_s,
        "cpu_s": child.cpu_s,
        "maxrss_mb": child.maxrss_kb / 1024.0,
    }
    if child.timed_out:
        run.update(status="timeout", error=f"killed after {timeout:g} s")
        return run
    try:
        data = json.loads(child.stdout)
    except ValueError:
        tail = (child.stderr.strip() or child.stdout.strip())[-500:]
        run.update(status="error", error=f"exit {child.returncode}, no JSON: {tail}")
        return run
    run["status"] = data.get("status", "error")
    run["bound"] = data.get("bound")
    if "winner" in data:
        run["winner"] = data["winner"]
    timings = data.get("timings") or {}
    for key in TIMING_KEYS:
        if key in timings:
            run[key] = float(timings[key])
    run["other_s"] = child.wall_s - sum(run.get(k, 0.0) for k in TIMING_KEYS)
    if "search" in data:
        run["search"] = [{"bound": r.get("bound"), "status": r.get("status")}
                         for r in data["search"]]
    return run


# ---------------------------------------------------------------------------------------------
# Statistics over N runs
# ---------------------------------------------------------------------------------------------

STAT_KEYS = ("wall_s", "cpu_s", "parse_s", "compile_s", "solve_s", "certify_s", "other_s", "maxrss_mb")


def summarize(runs: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """Median, min, max, and the quartiles of each measured quantity over the runs."""
    out: dict[str, dict[str, float]] = {}
    for key in STAT_KEYS:
        values = sorted(r[key] for r in runs if isinstance(r.get(key), (int, float)))
        if not values:
            continue
        if len(values) >= 2:
            q1, _, q3 = statistics.quantiles(values, n=4, method="inclusive")
        else:
            q1 = q3 = values[0]
        out[key] = {"median": statistics.median(values), "min": values[0], "max": values[-1],
                    "q1": q1, "q3": q3, "n": len(values)}
    return out


def overall_status(runs: list[dict[str, Any]]) -> str:
    statuses = {r.get("status", "error") for r in runs}
    return statuses.pop() if len(statuses) == 1 else "mixed:" + ",".join(sorted(statuses))


# ---------------------------------------------------------------------------------------------
# The runner
# ---------------------------------------------------------------------------------------------


def _git_describe(repo: Path) -> dict[str, Any]:
    """The checkout's commit and whether it has changes; None for an installed copy (whose
    folder may lie inside some other repository: that one's commit would be wrong)."""
    if not (repo / ".git").exists():
        return {"commit": None, "dirty": None}
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True, check=False,
                              text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=repo, capture_output=True, text=True, timeout=10, check=False).stdout
        return {"commit": head or None, "dirty": bool(dirty.strip())}
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}


def _machine() -> dict[str, Any]:
    info: dict[str, Any] = {
        "python": platform.python_version(),
        "platform": platform.platform(),
        "cpus": os.cpu_count(),
        "processor": platform.processor() or platform.machine(),
    }
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    info["processor"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        info["loadavg_start"] = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        pass
    return info


def _versions(backends: list[str]) -> dict[str, str]:
    """Solver versions as `cosmopc backends --format json` reports them (best effort)."""
    try:
        proc = subprocess.run([sys.executable, "-m", "cosmop_lang.cli", "backends", "--format",
                               "json"], capture_output=True, text=True, timeout=120, check=False)
        table = json.loads(proc.stdout)
    except (OSError, ValueError, subprocess.SubprocessError):
        return {}
    return {r["name"]: r.get("version") or "" for r in table if r.get("name") in backends}


def run_bench(tables: list[str], backends: list[str], runs: int, out_dir: Path,
              quick: bool = False, auto: bool = False, *, warmup: bool = True,
              plot: bool = True, timeout: float = CHILD_TIMEOUT_S,
              auto_timeout: float = AUTO_TIMEOUT_S, bytecode_cache: bool = True,
              command_line: str | None = None, rooms: Iterable[int] | None = None,
              sizes: Iterable[float] | None = None,
              progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Run the paper's Tables `tables` on `backends`, `runs` times each; write the results.

    Writes `out_dir/bench.json` (everything, every run), `out_dir/bench.md` (the tables) and,
    if matplotlib is installed and `plot`, `out_dir/bench.png` (time against rooms and K, log
    scale, the paper's series beside ours). `quick`: only the first (smallest) row of each
    table, one run; `rooms`, `sizes`: only the rows with these numbers of rooms / sides. `auto`: also the minimal-K search (`--bound auto`) once per distinct scene
    (environment size and rooms) and backend, `runs` times. `warmup`: one unmeasured solve per
    backend first, so that byte-code compilation and cold disk caches are not charged to the
    first row. A child still running after `timeout` s (`auto_timeout` for the search) is
    killed with its process group and recorded as "timeout". `bytecode_cache`: the children
    write and read byte-code in a private cache (PYTHONPYCACHEPREFIX in the temporary folder,
    PYTHONDONTWRITEBYTECODE cleared), so that, after the warm-up, start-up is that of an
    installed package with its .pyc files, even where the environment forbids writing them;
    without it the children run in this process's environment as it is. Returns the JSON
    document.
    """
    if not backends:
        raise UsageError("the benchmark needs at least one backend")
    if quick:
        runs = 1
    if runs < 1:
        raise UsageError(f"the number of runs must be at least 1, not {runs}")
    rows = rows_for(tables, quick, rooms, sizes)
    if not rows:
        raise UsageError("no benchmark row matches the tables, rooms and sizes asked for")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda _msg: None)
    from ..examples import write_rooms

    repo = Path(__file__).resolve().parents[2]
    doc: dict[str, Any] = {
        "date": _dt.datetime.now(_dt.UTC).astimezone().isoformat(timespec="seconds"),
        "command": {"tables": [t.upper() for t in tables], "backends": list(backends),
                    "runs": runs, "quick": quick, "auto": auto, "warmup": warmup,
                    "rooms": None if rooms is None else list(rooms),
                    "sizes": None if sizes is None else list(sizes),
                    "bytecode_cache": bytecode_cache,
                    "env_PYTHONDONTWRITEBYTECODE": os.environ.get("PYTHONDONTWRITEBYTECODE"),
                    "line": command_line},
        "machine": _machine(),
        "git": _git_describe(repo),
        "versions": _versions(list(backends)),
        "rows": [],
    }
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="cosmop-bench-") as tmp:
        tmp_path = Path(tmp)
        env: dict[str, str] | None = None
        if bytecode_cache:
            env = dict(os.environ)
            env.pop("PYTHONDONTWRITEBYTECODE", None)
            env["PYTHONPYCACHEPREFIX"] = str(tmp_path / "pycache")
        scenes: dict[tuple[int, float, int], tuple[Path, Path]] = {}

        def files(rooms: int, size_m: float, K: int) -> tuple[Path, Path]:
            key = (rooms, size_m, K)
            if key not in scenes:
                folder = tmp_path / f"r{rooms}-s{size_m:g}-K{K}"
                task, scene = write_rooms(rooms, size_m, folder, K)[:2]
                scenes[key] = (task, scene)
            return scenes[key]

        if warmup and rows:
            task, scene = files(rows[0].rooms, rows[0].size_m, rows[0].K)
            for b in backends:
                say(f"warm-up {b}")
                measure_solve(task, scene, b, timeout=timeout, env=env)

        auto_cache: dict[tuple[int, float, str], dict[str, Any]] = {}
        for row in rows:
            task, scene = files(row.rooms, row.size_m, row.K)
            per_backend: dict[str, list[dict[str, Any]]] = {b: [] for b in backends}
            for i in range(runs):
                for b in backends:  # interleaved, so drifting load hits every backend alike
                    r = measure_solve(task, scene, b, timeout=timeout, env=env)
                    per_backend[b].append(r)
                    say(f"{row.key} {b} run {i + 1}/{runs}: {r.get('status')} "
                        f"{r['wall_s'] * 1000:.0f} ms")
            for b in backends:
                entry: dict[str, Any] = {
                    **asdict(row), "backend": b,
                    "status": overall_status(per_backend[b]),
                    "stats": summarize(per_backend[b]),
                    "runs": per_backend[b],
                }
                med = entry["stats"].get("wall_s", {}).get("median")
                entry["speedup_vs_paper"] = (row.paper_ms / 1000.0 / med
                                             if med and row.paper_ms is not None else None)
                if auto:
                    akey = (row.rooms, row.size_m, b)
                    if akey not in auto_cache:
                        auto_cache[akey] = _run_auto(row, task, scene, b, runs, auto_timeout,
                                                   say, env)
                    entry["auto"] = auto_cache[akey]
                doc["rows"].append(entry)
    doc["total_s"] = time.perf_counter() - started
    try:
        doc["machine"]["loadavg_end"] = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        pass
    from ..outputs import write_text_atomic

    write_text_atomic(out_dir / "bench.json", json.dumps(doc, indent=1) + "\n")
    write_text_atomic(out_dir / "bench.md", markdown(doc))
    if plot:
        written = plot_bench(doc, out_dir / "bench.png")
        if written is not None:
            doc["plot"] = str(written)
    return doc


def _run_auto(row: Row, task: Path, scene: Path, backend: str, runs: int, timeout: float,
              say: Callable[[str], None], env: dict[str, str] | None) -> dict[str, Any]:
    """`--bound auto` on the row's scene: the smallest K, and that every K below it is unsat."""
    results = []
    for i in range(runs):
        r = measure_solve(task, scene, backend, bound="auto", timeout=timeout, env=env)
        results.append(r)
        say(f"auto {row.rooms}r/{row.size_m:g}m {backend} run {i + 1}/{runs}: "
            f"{r.get('status')} K={r.get('bound')} {r['wall_s'] * 1000:.0f} ms")
        if r.get("status") == "timeout":
            break  # the next runs would time out too
    first = results[0]
    search = first.get("search") or []
    found = first.get("bound") if first.get("status") == "sat" else None
    below = {s["bound"]: s.get("status") for s in search
             if isinstance(s.get("bound"), int) and found is not None and s["bound"] < found}
    # the search starts at K = 0: every K in 0..found-1 must have been tried and be unsat
    proved = found is not None and set(below) == set(range(found)) \
        and all(v == "unsat" for v in below.values())
    return {
        "status": overall_status(results),
        "bound": found,
        "expected_4n_3": 4 * row.n - 3,
        "tried": len(search),
        "below_all_unsat": proved,
        "stats": summarize(results),
        "runs": results,
    }


# ---------------------------------------------------------------------------------------------
# Markdown
# ---------------------------------------------------------------------------------------------


def _ms(stat: dict[str, float] | None, spread: bool = True) -> str:
    if not stat:
        return "-"
    med = _fmt_ms(stat["median"] * 1000)
    if not spread or stat.get("n", 1) < 2:
        return med
    return f"{med} ({_fmt_ms(stat['min'] * 1000)}–{_fmt_ms(stat['max'] * 1000)})"


def _fmt_ms(ms: float) -> str:
    if ms >= 100:
        return f"{ms:.0f}"
    if ms >= 10:
        return f"{ms:.1f}"
    return f"{ms:.2f}"


def _mb(stat: dict[str, float] | None) -> str:
    if not stat:
        return "-"
    if stat.get("n", 1) < 2:
        return f"{stat['median']:.0f}"
    return f"{stat['median']:.0f} (≤{stat['max']:.0f})"


def _merged_lines(doc: dict[str, Any]) -> list[str]:
    merged = doc.get("merged")
    if not merged:
        return []
    what = "; ".join(" ".join(str(x) for x in r) for r in merged.get("replaced", []))
    commit = merged.get("rerun_git", {}).get("commit") or "none: not a git checkout"
    line = (f"- merged: {merged.get('why', '')}; re-run on {merged.get('rerun_date')} with "
            f"`{merged.get('rerun_command')}` (commit {commit}): {what}")
    return [line]


def _cache_text(cmd: dict[str, Any]) -> str:
    if cmd.get("bytecode_cache"):
        return "private (PYTHONPYCACHEPREFIX), filled by the warm-up"
    if cmd.get("env_PYTHONDONTWRITEBYTECODE"):
        return "none written (PYTHONDONTWRITEBYTECODE set): modules without .pyc compile each run"
    return "the environment's"


def _commit_line(git: dict[str, Any], dirty: str) -> str:
    """`- commit: HASH`, or what there is instead (an installed copy has no git history)."""
    if not git.get("commit"):
        return "- commit: none (not a git checkout)"
    return f"- commit: {git['commit']}{dirty}"


def markdown(doc: dict[str, Any]) -> str:
    """The benchmark as Markdown: one table per paper table, one line per row and backend."""
    cmd = doc.get("command", {})
    mach = doc.get("machine", {})
    git = doc.get("git", {})
    versions = doc.get("versions", {})
    used = ", ".join(f"{b} ({versions.get(b, '?')})" for b in cmd.get("backends", []))
    quick = " (quick)" if cmd.get("quick") else ""
    dirty = " (with uncommitted changes)" if git.get("dirty") else ""
    legend = (
        "- times in ms: median (min–max) over the runs; end-to-end is the wall time of the "
        "whole `cosmopc solve` process; CPU its user + system time (median); memory is the "
        "child's peak RSS in MB, median (≤ max); "
        "paper: avg ± std as printed (35 runs, i7, 2016; the std has no unit in the paper); "
        "speed-up: the paper's time ÷ our end-to-end median (> 1: faster than the paper)"
    )
    lines = [
        "# CoSMoP benchmark (paper §VI, Tables II-V)",
        "",
        f"- date: {doc.get('date')}",
        *([f"- command: `{cmd['line']}`"] if cmd.get("line") else []),
        f"- runs per row: {cmd.get('runs')}{quick}; backends: {used}",
        f"- warm-up: {'yes' if cmd.get('warmup', True) else 'no'}; byte-code: {_cache_text(cmd)}",
        (f"- machine: {mach.get('processor')}, {mach.get('cpus')} CPUs, Python "
         f"{mach.get('python')}; load average at start {mach.get('loadavg_start')}, at end "
         f"{mach.get('loadavg_end')}"),
        _commit_line(git, dirty),
        *_merged_lines(doc),
        legend,
        "",
    ]
    has_parse = any("parse_s" in e.get("stats", {}) for e in doc.get("rows", []))
    has_auto = any("auto" in e for e in doc.get("rows", []))
    has_cpu = any("cpu_s" in e.get("stats", {}) for e in doc.get("rows", []))
    for table in ALL_TABLES:
        entries = [e for e in doc.get("rows", []) if e["table"] == table]
        if not entries:
            continue
        lines += [f"## {TABLE_TITLES[table]}", ""]
        head = ["env (m)", "rooms", "K", "paper (ms)", "backend", "status"]
        if has_parse:
            head.append("parse")
        head += ["compile", "solve", "certify", "other", "end-to-end"]
        if has_cpu:
            head.append("CPU")
        head += ["peak MB", "speed-up"]
        if has_auto:
            head += ["auto K", "auto end-to-end"]
        lines.append("| " + " | ".join(head) + " |")
        lines.append("|" + "|".join("---:" if h not in ("backend", "status") else "---"
                                    for h in head) + "|")
        for e in entries:
            s = e.get("stats", {})
            cells = [f"{e['size_m']:g}", str(e["rooms"]), str(e["K"]),
                     "—" if e["paper_ms"] is None else f"{e['paper_ms']:g} ± {e['paper_std']:g}",
                     e["backend"], e["status"]]
            if has_parse:
                cells.append(_ms(s.get("parse_s"), spread=False))
            cells += [_ms(s.get("compile_s"), spread=False), _ms(s.get("solve_s")),
                      _ms(s.get("certify_s"), spread=False), _ms(s.get("other_s"), spread=False),
                      _ms(s.get("wall_s"))]
            if has_cpu:
                cells.append(_ms(s.get("cpu_s"), spread=False))
            cells.append(_mb(s.get("maxrss_mb")))
            sp = e.get("speedup_vs_paper")
            cells.append(f"{sp:.2g}" if sp else "-")
            if has_auto:
                a = e.get("auto")
                if a and a.get("status") == "sat":
                    mark = "" if a.get("below_all_unsat") else " (!)"
                    cells += [f"{a.get('bound')}{mark}", _ms(a.get("stats", {}).get("wall_s"))]
                elif a and a.get("status") == "timeout":
                    limit = a.get("stats", {}).get("wall_s", {}).get("max", 0)
                    cells += ["timeout", f"> {limit:.0f} s"]
                elif a:
                    cells += [str(a.get("status")), "-"]
                else:
                    cells += ["-", "-"]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    if has_auto:
        note = ("auto K: the smallest bound `--bound auto` finds (every smaller K proved unsat "
                "on the way; `(!)` if not); auto end-to-end: the whole search process.")
        lines += [note, ""]
    lines.append(f"Total benchmark time: {doc.get('total_s', 0):.0f} s.")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------------
# Plot
# ---------------------------------------------------------------------------------------------


def plot_bench(doc: dict[str, Any], out_path: Path) -> Path | None:
    """Time against rooms (Tables III, V) and against K (Table IV), log scale; paper beside ours.

    Returns the path written, or None when matplotlib is not installed or nothing is plottable.
    """
    try:
        import matplotlib

        matplotlib.use("Agg", force=False)
        from matplotlib.figure import Figure
    except ImportError:
        return None
    rows = [e for e in doc.get("rows", []) if e.get("stats", {}).get("wall_s")]
    panels = [("rooms", ("III", "V"), "rooms (n × n)"), ("K", ("IV", "V"), "bound K"),
              ("size_m", ("II",), "environment side (m)")]
    panels = [p for p in panels if any(e["table"] in p[1] for e in rows)]
    if not panels:
        return None
    fig = Figure(figsize=(5.2 * len(panels), 5.6))
    backends = list(dict.fromkeys(e["backend"] for e in rows))
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    styles = {"II": "o", "III": "s", "IV": "^", "V": "D"}
    for i, (axis, tables, label) in enumerate(panels):
        ax = fig.add_subplot(1, len(panels), i + 1)
        for table in tables:
            ts = [e for e in rows if e["table"] == table]
            if not ts:
                continue
            paper = sorted({(e[axis], e["paper_ms"]) for e in ts if e["paper_ms"] is not None})
            ax.plot([p[0] for p in paper], [p[1] for p in paper], styles[table] + "--",
                    color="0.35", mfc="none", label=f"paper, Table {table}")
            for j, b in enumerate(backends):
                pts = sorted((e[axis], e["stats"]["wall_s"]) for e in ts if e["backend"] == b)
                if not pts:
                    continue
                xs = [p[0] for p in pts]
                med = [p[1]["median"] * 1000 for p in pts]
                lo = [m - p[1]["min"] * 1000 for m, p in zip(med, pts)]
                hi = [p[1]["max"] * 1000 - m for m, p in zip(med, pts)]
                ax.errorbar(xs, med, yerr=[lo, hi], fmt=styles[table] + "-",
                            color=colours[j % len(colours)], capsize=2,
                            label=f"{b} end-to-end, Table {table}")
                solve = [(e[axis], e["stats"]["solve_s"]["median"] * 1000) for e in ts
                         if e["backend"] == b and e["stats"].get("solve_s")]
                if solve:
                    solve.sort()
                    ax.plot([p[0] for p in solve], [p[1] for p in solve], styles[table] + ":",
                            color=colours[j % len(colours)], alpha=0.6, ms=3,
                            label=f"{b} solve only, Table {table}")
        ax.set_yscale("log")
        if axis == "size_m":
            ax.set_xscale("log", base=2)
        ax.set_xlabel(label)
        ax.set_ylabel("time (ms, log)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    fig.suptitle("CoSMoP rooms benchmark: ours (end-to-end median, min–max; solve only "
                 "dotted) vs the paper (dashed)", fontsize=10)
    fig.tight_layout()
    out_path = Path(out_path)
    import io

    from ..outputs import write_bytes_atomic

    picture = io.BytesIO()
    fig.savefig(picture, format="png", dpi=110)
    write_bytes_atomic(out_path, picture.getvalue())
    return out_path


# ---------------------------------------------------------------------------------------------
# Command-line style entry point
# ---------------------------------------------------------------------------------------------


def _split(value: str | Iterable[str] | None, default: Iterable[str]) -> list[str]:
    if value is None:
        return list(default)
    if isinstance(value, str):
        items = value.split(",")
    else:
        items = [part for v in value for part in str(v).split(",")]
    return [s.strip() for s in items if s.strip()]


def bench_main(tables: str | list[str] | None = None, backends: str | list[str] | None = None,
               runs: int = 3, out: str | Path = "bench-results", auto: bool = False,
               quick: bool = False, warmup: bool = True, plot: bool = True,
               quiet: bool = False, timeout: float = CHILD_TIMEOUT_S,
               auto_timeout: float = AUTO_TIMEOUT_S, bytecode_cache: bool = True,
               command_line: str | None = None, rooms: Iterable[int] | None = None,
               sizes: Iterable[float] | None = None) -> int:
    """`cosmopc bench` / `python -m benchmarks`: comma lists or lists for tables and backends.

    Prints progress to stderr and the Markdown to stdout; returns an exit code: 0 when every
    row (and search) is sat on every backend, 3 when some run timed out (and none failed
    otherwise), 4 when a run failed, was not sat, or the runs of a row disagreed.
    """
    from .. import exitcodes

    def say(msg: str) -> None:
        if not quiet:
            sys.stderr.write(msg + "\n")
            sys.stderr.flush()

    doc = run_bench(_split(tables, ALL_TABLES), _split(backends, DEFAULT_BACKENDS), runs,
                    Path(out), quick=quick, auto=auto, warmup=warmup, plot=plot, timeout=timeout,
                    auto_timeout=auto_timeout, bytecode_cache=bytecode_cache,
                    command_line=command_line, rooms=rooms, sizes=sizes, progress=say)
    sys.stdout.write(markdown(doc))
    out_dir = Path(out)
    say(f"wrote {out_dir / 'bench.md'}, {out_dir / 'bench.json'}"
        + (f", {doc['plot']}" if doc.get("plot") else ""))
    statuses = [e["status"] for e in doc["rows"]]
    statuses += [e["auto"]["status"] for e in doc["rows"] if e.get("auto")]
    if all(st == "sat" for st in statuses):
        return exitcodes.SUCCESS
    if all(st in ("sat", "timeout") for st in statuses):
        return exitcodes.UNKNOWN
    return exitcodes.INTERNAL


def render(json_path: Path, out_dir: Path | None = None, plot: bool = True) -> dict[str, Any]:
    """Re-write bench.md (and bench.png) from a bench.json, without running anything."""
    json_path = Path(json_path)
    doc = json.loads(json_path.read_text(encoding="utf-8"))
    out = Path(out_dir) if out_dir is not None else json_path.parent
    out.mkdir(parents=True, exist_ok=True)
    from ..outputs import write_text_atomic

    write_text_atomic(out / "bench.md", markdown(doc))
    if plot:
        written = plot_bench(doc, out / "bench.png")
        if written is not None:
            doc["plot"] = str(written)
    return doc
