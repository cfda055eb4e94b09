"""Running the tasks of a grid: in this process (`workers=0`), or on dask.distributed, a
`LocalCluster` (one single-threaded worker process per core) or an existing scheduler.

Plans are tasks too: each scene's plan is solved once, and the runs that execute it depend on
its future (Dask ships the plan to each worker once). Every finished task's record goes to
`sink` as it arrives, with `retried`: whether the scheduler had to run it again because a
worker died with it (the task's `suspicious` count on the scheduler). `stop` (set on Ctrl-C)
ends the loop at the next poll; what finished is kept.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from ..errors import CosmopError, UsageError
from . import tasks as T

#: how often the loop looks at `stop` while waiting for results (s)
POLL_S = 0.2
#: how long to wait for the first worker of an existing cluster (s)
WORKER_WAIT_S = 60.0


class ClusterError(CosmopError):
    """The cluster cannot be used: workers of another cosmop-lang version (exit 2)."""


class NoWorkers(CosmopError):
    """No worker joined the scheduler in time (exit 3)."""

    exit_code = 3


@dataclass(frozen=True)
class Job:
    """One task of the grid: `fn(params)` or, for a run, `fn(params, plan)` with the plan of
    `plan` (a key of the plans)."""

    params: T.RunParams | T.SolveParams
    plan: str | None = None

    @property
    def key(self) -> str:
        return self.params.key


@dataclass(frozen=True)
class PlanJob:
    case: T.SceneCase
    backend: str
    timeout: float | None


@dataclass
class Execution:
    """What happened: how many records came, whether `stop` cut it short, and where."""

    finished: int = 0
    interrupted: bool = False
    where: str = ""  #: "this process", "LocalCluster of N workers" or the scheduler address


Sink = Callable[[dict[str, Any]], None]


@cache
def build_id() -> str:
    """cosmop-lang's version and a digest of its Python sources: what workers must share with
    the client (a worker with other sources could give other answers for the same task)."""
    import cosmop_lang

    root = Path(cosmop_lang.__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return f"{cosmop_lang.__version__}+{h.hexdigest()[:12]}"


def execute(jobs: list[Job], plans: dict[str, PlanJob], sink: Sink, *, workers: int | None,
            scheduler: str | None, stop: threading.Event) -> Execution:
    """Run `jobs` (those of a run need `plans`) and give each record to `sink` as it comes."""
    if workers == 0 and scheduler is None:
        return _serial(jobs, plans, sink, stop)
    return _on_dask(jobs, plans, sink, workers=workers, scheduler=scheduler, stop=stop)


def _call(job: Job, plan: dict[str, Any] | None) -> dict[str, Any]:
    if isinstance(job.params, T.RunParams):
        assert plan is not None
        return T.run_task(job.params, plan)
    return T.solve_task(job.params)


def _serial(jobs: list[Job], plans: dict[str, PlanJob], sink: Sink,
            stop: threading.Event) -> Execution:
    done: dict[str, dict[str, Any]] = {}
    out = Execution(where="this process")
    for job in jobs:
        if stop.is_set():
            out.interrupted = True
            break
        plan = None
        if job.plan is not None:
            if job.plan not in done:
                p = plans[job.plan]
                done[job.plan] = T.solve_plan(p.case, p.backend, p.timeout)
            plan = done[job.plan]
        record = _call(job, plan)
        record["retried"] = False
        sink(record)
        out.finished += 1
    return out


def import_distributed() -> Any:
    """`distributed`, or a `UsageError` (exit 2) saying how to install it."""
    try:
        import distributed
    except ImportError:
        raise UsageError("running on a cluster needs dask.distributed, which is not installed",
                         hint='pip install "cosmop-lang[cluster]"  (or run serially with '
                              "--workers 0)") from None
    return distributed


def _on_dask(jobs: list[Job], plans: dict[str, PlanJob], sink: Sink, *, workers: int | None,
             scheduler: str | None, stop: threading.Event) -> Execution:
    distributed = import_distributed()
    with quiet_cluster_logs():
        return _on_dask_quietly(distributed, jobs, plans, sink, workers=workers,
                                scheduler=scheduler, stop=stop)


@contextlib.contextmanager
def quiet_cluster_logs() -> Iterator[None]:
    """Keep the cluster's own log records (tracebacks of connections closed under a Ctrl-C,
    of tasks cancelled on the way out) off the user's terminal for the campaign's duration:
    what goes wrong in a task comes back as its record's `error`, and a scheduler that cannot
    be reached is a usage error."""
    before = logging.root.manager.disable
    logging.disable(logging.CRITICAL)
    try:
        yield
    finally:
        logging.disable(before)


def _on_dask_quietly(distributed: Any, jobs: list[Job], plans: dict[str, PlanJob], sink: Sink, *,
                     workers: int | None, scheduler: str | None,
                     stop: threading.Event) -> Execution:
    cluster = None
    out = Execution()
    try:
        if scheduler is None:
            n = workers or os.cpu_count() or 1
            cluster = distributed.LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                silence_logs=logging.CRITICAL)
            out.where = f"a LocalCluster of {n} worker{'s' if n != 1 else ''}"
            client = distributed.Client(cluster)
            ignore_interrupts(client)
        else:
            try:
                client = distributed.Client(scheduler, timeout="10s")
            except (OSError, TimeoutError) as e:
                raise UsageError(f"cannot connect to the scheduler at {scheduler}: {e}") from None
            out.where = scheduler
        try:
            check_workers(client, scheduler)
            _drive(client, jobs, plans, sink, stop, out)
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()
    return out


def ignore_interrupts(client: Any) -> None:
    """Make the LocalCluster's worker processes ignore SIGINT: a Ctrl-C at the terminal
    reaches the whole process group, and the client, not each worker, stops the campaign
    (workers would die printing tracebacks). Workers the nanny restarts get it too."""
    from distributed.diagnostics.plugin import WorkerPlugin

    class IgnoreInterrupts(WorkerPlugin):  # local: cloudpickle ships it by value
        name = "cosmop-ignore-sigint"

        def setup(self, worker: Any) -> None:
            import signal
            import threading

            if threading.current_thread() is threading.main_thread():
                signal.signal(signal.SIGINT, signal.SIG_IGN)

    client.register_plugin(IgnoreInterrupts())


def check_workers(client: Any, scheduler: str | None) -> None:
    """Every worker runs the client's cosmop-lang (`build_id`), or a `ClusterError` (exit 2)."""
    if scheduler is not None:
        try:
            client.wait_for_workers(1, timeout=WORKER_WAIT_S)
        except TimeoutError:
            raise NoWorkers(f"no worker joined the scheduler at {scheduler} in "
                            f"{WORKER_WAIT_S:g} s") from None

    def worker_build_id() -> str:  # nested: cloudpickle ships it by value
        try:
            import importlib

            return str(importlib.import_module("cosmop_lang.campaign.execute").build_id())
        except Exception as e:  # noqa: BLE001 - reported to the client
            return f"missing ({type(e).__name__}: {e})"

    ours = build_id()
    theirs = client.run(worker_build_id)
    wrong = {w: v for w, v in theirs.items() if v != ours}
    if wrong:
        listed = "; ".join(f"{w} has {v}" for w, v in sorted(wrong.items()))
        raise ClusterError(f"workers run another cosmop-lang than this client ({ours}): {listed}",
                           hint="install the same cosmop-lang on every worker and restart them")


def _drive(client: Any, jobs: list[Job], plans: dict[str, PlanJob], sink: Sink,
           stop: threading.Event, out: Execution) -> None:
    from distributed import as_completed

    salt = uuid.uuid4().hex[:8]
    plan_futures = {}
    for name, p in plans.items():
        if any(j.plan == name for j in jobs):
            plan_futures[name] = client.submit(T.solve_plan, p.case, p.backend, p.timeout,
                                               key=f"plan-{salt}-{name}", pure=False)
    by_key: dict[str, Job] = {}
    futures = []
    for job in jobs:
        key = f"task-{salt}-{job.key}"
        by_key[key] = job
        if job.plan is not None:
            futures.append(client.submit(T.run_task, job.params, plan_futures[job.plan],
                                         key=key, pure=False))
        else:
            futures.append(client.submit(T.solve_task, job.params, key=key, pure=False))
    pending = set(futures)
    waiting = as_completed(futures)
    try:
        while pending:
            if stop.is_set():
                out.interrupted = True
                break
            batch = waiting.next_batch(block=False)
            if not batch:
                time.sleep(POLL_S)
                continue
            suspicious = _suspicious(client, [f.key for f in batch])
            for future in batch:
                pending.discard(future)
                job = by_key[future.key]
                if future.status == "finished":
                    record = future.result()
                else:
                    record = T.failure_record(job.params, future.exception())
                record["retried"] = suspicious.get(future.key, 0) > 0
                sink(record)
                out.finished += 1
                future.release()
    finally:
        if pending:
            client.cancel(list(pending) + list(plan_futures.values()))


def _suspicious(client: Any, keys: list[str]) -> dict[str, int]:
    """How many times each task was on a worker that died (the scheduler's count)."""

    def count(dask_scheduler: Any, keys: list[str]) -> dict[str, int]:  # nested: by value
        out = {}
        for k in keys:
            ts = dask_scheduler.tasks.get(k)
            out[k] = ts.suspicious if ts is not None else 0
        return out

    try:
        return client.run_on_scheduler(count, keys=keys)
    except Exception:  # noqa: BLE001 - an old scheduler: say "not retried" rather than fail
        return {}
