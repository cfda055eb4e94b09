"""`cosmopc campaign` and `cosmopc sweep`: config -> grid of tasks -> executor -> results file
-> summary; returns the exit code (see `summary.exit_code`).

The results file is appended to as tasks finish; `resume` skips the keys already in it. Ctrl-C
(or SIGTERM) reaches `_StopHandle` through `procs.kill_all`: the loop stops at its next poll,
the summary of what finished is written, and the cluster is closed.
"""

from __future__ import annotations

import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .config import (
    MAX_PEOPLE,
    CampaignConfig,
    SweepConfig,
    parse_int_list,
    read_campaign,
    read_sweep,
)
from .execute import Job, PlanJob, execute, import_distributed
from .results import ResultsWriter, check_out_path, read_results
from .summary import write_summary
from .tasks import RunParams, SolveParams


def campaign_jobs(config: CampaignConfig, backend: str) -> tuple[list[Job], dict[str, PlanJob]]:
    """Every run of the grid, in grid order, and the plan each scene's runs share."""
    plans = {case.name: PlanJob(case, backend, config.timeout) for case in config.scenes}
    jobs = []
    for case in config.scenes:
        for humans in config.humans:
            for behaviour in config.behaviours:
                for limits in config.limits:
                    for seed in config.seeds:
                        key = f"{case.name}/h{humans}/{behaviour}/{limits.name}/s{seed}"
                        jobs.append(Job(RunParams(key, case, humans, behaviour, limits.name,
                                                  limits.values, seed, config.max_time, backend,
                                                  config.timeout, config.replan), case.name))
    return jobs, plans


def sweep_jobs(config: SweepConfig) -> list[Job]:
    """Every solve of the grid, in grid order."""
    jobs = []
    for case in config.scenes:
        for bound in config.bounds:
            for backend in config.backends:
                for repeat in range(1, config.repeats + 1):
                    key = f"{case.name}/{bound}/{backend}/r{repeat}"
                    jobs.append(Job(SolveParams(key, case, bound, backend, repeat,
                                                config.timeout)))
    return jobs


@dataclass
class Progress:
    """Finished / failed / remaining and the rate, on stderr (one line redrawn on a terminal,
    a line every few seconds otherwise)."""

    total: int
    label: str
    finished: int = 0
    failed: int = 0
    start: float = field(default_factory=time.perf_counter)
    _shown: float = 0.0
    _shown_count: int = -1

    def update(self, record: dict[str, Any]) -> None:
        self.finished += 1
        if record.get("error") is not None or (record.get("kind") == "run" and not (
                record.get("completed") and record.get("safe", True))):
            self.failed += 1
        self.show()

    def show(self, final: bool = False) -> None:
        now = time.perf_counter()
        tty = sys.stderr.isatty()
        if self._shown_count == self.finished and not (final and tty):
            return
        if not (final or tty or now - self._shown >= 5.0 or self.finished == self.total):
            return
        self._shown, self._shown_count = now, self.finished
        elapsed = max(now - self.start, 1e-9)
        rate = 60.0 * self.finished / elapsed
        line = (f"{self.label}: {self.finished}/{self.total} finished, {self.failed} failed, "
                f"{self.total - self.finished} remaining, {rate:.1f} tasks/min")
        sys.stderr.write(("\r" + line + "\x1b[K") if tty else (line + "\n"))
        if tty and final:
            sys.stderr.write("\n")
        sys.stderr.flush()


class _StopHandle:
    """Looks like a process to `procs.kill_all` (Ctrl-C, SIGTERM, exit): `kill` asks the loop
    to stop, `join` waits until it has written the summary and closed the cluster."""

    pid = -1

    def __init__(self) -> None:
        self.stop = threading.Event()
        self.done = threading.Event()

    def is_alive(self) -> bool:
        return not self.done.is_set()

    def kill(self) -> None:
        self.stop.set()

    def join(self, timeout: float | None = None) -> None:
        self.done.wait(60.0)


def run_grid(kind: str, config_path: str, jobs: list[Job], plans: dict[str, PlanJob], *,
             out: Path, resume: bool, workers: int | None, scheduler: str | None) -> int:
    """Run the jobs not yet in `out`, append their records, summarise; the exit code."""
    from .. import procs

    check_out_path(out, resume)
    if workers != 0 or scheduler is not None:
        import_distributed()
    existing = read_results(out) if resume else None
    keys = {j.key for j in jobs}
    records: dict[str, dict[str, Any]] = {}
    if existing is not None:
        for number in existing.torn:
            _note(f"{out}:{number}: ignored a torn line (not a whole record): that task "
                  "runs again")
        records = {k: r for k, r in existing.records.items() if k in keys}
        if records:
            _note(f"{out}: {len(records)} of {len(jobs)} tasks already finished; "
                  f"running the other {len(jobs) - len(records)}")
    todo = [j for j in jobs if j.key not in records]
    progress = Progress(len(todo), kind)
    handle = _StopHandle()
    procs.register(handle)
    interrupted = False
    try:
        with ResultsWriter(out) as writer:
            def sink(record: dict[str, Any]) -> None:
                writer.append(record)
                records[record["key"]] = record
                progress.update(record)

            where = "this process" if workers == 0 and scheduler is None else \
                (scheduler or f"a LocalCluster of {workers or 'one worker per core'}")
            _note(f"{kind}: {len(todo)} tasks on {where}, results in {out}")
            if todo:
                execution = execute(todo, plans, sink, workers=workers, scheduler=scheduler,
                                    stop=handle.stop)
                interrupted = execution.interrupted
            progress.show(final=True)
        if interrupted:
            _note(f"{kind}: interrupted; {len(records)} finished tasks kept in {out} "
                  "(--resume continues)")
        ordered = [records[j.key] for j in jobs if j.key in records]
        doc = write_summary(kind, out, config_path, ordered, len(jobs), interrupted)
        print(doc["markdown"], end="")
        for f in doc["files"]:
            print(f)
        if "plot" in doc:
            _note(doc["plot"])
        for line in task_error_lines(config_path, ordered):
            _note(line)
        return int(doc["exit_code"])
    finally:
        handle.done.set()
        procs.unregister(handle)


def campaign_main(config: Path, *, seeds: str | None, humans: str | None, out: Path | None,
                  resume: bool, workers: int | None, scheduler: str | None) -> int:
    """`cosmopc campaign`."""
    from ..backends.registry import default_backend
    from ..errors import UsageError

    cfg = read_campaign(config)
    if seeds is not None:
        cfg.seeds = parse_int_list(seeds, "--seeds")
    if humans is not None:
        cfg.humans = parse_int_list(humans, "--humans")
        if max(cfg.humans) > MAX_PEOPLE:
            raise UsageError(f"--humans: at most {MAX_PEOPLE} people, not {max(cfg.humans)}")
    jobs, plans = campaign_jobs(cfg, cfg.backend or default_backend())
    return run_grid("campaign", str(config), jobs, plans, out=out or default_out(config),
                    resume=resume, workers=workers, scheduler=scheduler)


def sweep_main(config: Path, *, backends: str | None, out: Path | None, resume: bool,
               workers: int | None, scheduler: str | None) -> int:
    """`cosmopc sweep`."""
    from ..backends.registry import get_backend
    from ..errors import UsageError

    cfg = read_sweep(config)
    if backends is not None:
        cfg.backends = [b.strip() for b in backends.split(",") if b.strip()]
        if not cfg.backends:
            raise UsageError("--backends takes names separated by commas")
        for b in cfg.backends:
            get_backend(b)
    return run_grid("sweep", str(config), sweep_jobs(cfg), {}, out=out or default_out(config),
                    resume=resume, workers=workers, scheduler=scheduler)


def task_error_lines(config: str, records: list[dict[str, Any]], most: int = 5) -> list[str]:
    """The errors of failed tasks as `CONFIG: error: TASK: message` lines for stderr (the
    summary names the tasks only; an exit 2 must say what was wrong)."""
    failed = [r for r in records if r.get("error") is not None]
    lines = []
    for r in failed[:most]:
        message = str(r["error"].get("message", "")).splitlines()[0] if \
            r["error"].get("message") else r["error"].get("type", "error")
        lines.append(f"{config}: error: {r['key']}: {message.removeprefix('error: ')}")
    if len(failed) > most:
        lines.append(f"{config}: error: and {len(failed) - most} more failed tasks "
                     "(their errors are in the results file)")
    return lines


def default_out(config: Path) -> Path:
    """`<config stem>.results.jsonl` in the current folder."""
    return Path(f"{config.stem}.results.jsonl")


def _note(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()
