"""Limits for a whole run: a deadline (`--timeout`) and a memory ceiling (`--max-memory`).

`run_limits(timeout, max_memory_mb)` sets the limits of the run in progress. The deadline covers
everything from reading the input to the answer: the pipeline runs on its own thread
(`deep.run_deep`), and the thread that waits for it calls `enforce(worker)` every few tens of
milliseconds; past the deadline (plus `GRACE`, so that a solver's own timeout, capped by `cap`,
answers first) or past the memory ceiling, it stops the pipeline (an exception raised inside
it, and every solver process killed) and raises `LimitExceeded`, naming the stage the
pipeline was in (read from its stack: parsing, expansion, lowering, printing, solving, ...).
Code on other threads can call `checkpoint()` at safe points in long loops.

Memory is bounded twice: the resident size of the process is watched (the run stops when it
passes the ceiling), and `RLIMIT_DATA` (inherited by the solver processes) is set to the ceiling
plus the pipeline thread's stack reservation, so that an allocation beyond it fails at once with
`MemoryError` instead of the machine swapping. The default ceiling is `default_memory_mb()`:
half of the machine's physical memory.
"""

from __future__ import annotations

import contextlib
import ctypes  # (at import: loading libffi later may fail under the memory limit)
import os
import resource
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from types import FrameType, TracebackType
from typing import Any

from .errors import ResourceError

#: seconds past the deadline before the run is stopped from outside: a solver whose timeout
#: was capped to the deadline gets to answer `unknown (timeout)` itself first
GRACE = 0.25
#: seconds a stopped pipeline gets to unwind (its `finally` blocks remove temporary files)
UNWIND = 2.0
#: seconds the pipeline gets to end by itself once its solvers are killed
SETTLE = 0.2
#: what the pipeline thread reserves for its stack (`deep._STACK_BYTES`), outside the ceiling
STACK_RESERVE_MB = 512

#: stage names by module, tried from the innermost frame outwards; modules not listed (the
#: term builder, helpers) say nothing and the next frame out decides
_STAGES: tuple[tuple[str, str], ...] = (
    ("lark", "parsing"),
    ("cosmop_lang.syntax", "parsing"),
    ("cosmop_lang.scene", "reading the scene"),
    ("cosmop_lang.checks", "checking"),
    ("cosmop_lang.passes.load", "expansion"),
    ("cosmop_lang.passes", "expansion"),
    ("cosmop_lang.temporal", "lowering"),
    ("cosmop_lang.pipeline.encoding", "lowering"),
    ("cosmop_lang.pipeline.explain", "explaining"),
    ("cosmop_lang.backends", "solving"),
    ("cosmop_lang.certify", "certification"),
    ("cosmop_lang.model", "reading the model"),
    ("cosmop_lang.report.plot", "plotting"),
    ("cosmop_lang.runtime", "running the plan"),
    ("cosmop_lang.outputs", "writing the output"),
)
#: functions whose name tells the stage better than their module
_FUNCTIONS = {"from_file": "reading the input", "script": "printing", "compile_problem": "lowering", "load_modules": "parsing",
              "load_program": "expansion", "invariant_commands": "lowering",
              "certify": "certification", "save_plan": "writing the output",
              "write_plan": "writing the output"}


class LimitExceeded(ResourceError):
    """The run passed its deadline or its memory ceiling (exit 3); `stage` says where."""

    def __init__(self, message: str, stage: str) -> None:
        super().__init__(message)
        self.stage = stage


class _Stop(BaseException):
    """Raised inside the pipeline thread to stop it (a BaseException: no `except Exception`
    in the pipeline may swallow it)."""


@dataclass
class Limits:
    """The limits of one run: its deadline (monotonic clock) and memory ceiling."""

    timeout: float | None = None
    max_memory_mb: int | None = None
    started: float = 0.0

    @property
    def deadline(self) -> float | None:
        return None if self.timeout is None else self.started + self.timeout

    def remaining(self) -> float | None:
        end = self.deadline
        return None if end is None else end - time.monotonic()


_CURRENT: Limits | None = None


def current() -> Limits | None:
    """The limits of the run in progress, if any."""
    return _CURRENT


def default_memory_mb() -> int:
    """The default `--max-memory`: half of the machine's physical memory, in MB."""
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError):
        return 4096
    return max(256, total // 2 // 2**20)


@contextlib.contextmanager
def run_limits(timeout: float | None = None, max_memory_mb: int | None = None, *,
               explicit_memory: bool = True) -> Iterator[Limits]:
    """Set the run's limits (the clock starts now) for the duration of the block; RLIMIT_DATA
    is put back as it was afterwards."""
    global _CURRENT
    if timeout is not None and timeout == float("inf"):
        timeout = None
    if max_memory_mb is not None and not explicit_memory:
        # the default ceiling is what this run may add to what the process already holds
        max_memory_mb += resident_mb() or 0
    limits = Limits(timeout, max_memory_mb, time.monotonic())
    previous, _CURRENT = _CURRENT, limits
    # RLIMIT_DATA is set only when the limit was asked for: the default (half the machine) is
    # watched on the resident size alone. A process that runs many commands (the test suite, an
    # application of the library) keeps what earlier runs left allocated, and past the rlimit a
    # new pipeline thread cannot even start (it dies allocating, and Thread.start waits forever)
    old_rlimit = _set_data_limit(max_memory_mb) if explicit_memory else None
    try:
        yield limits
    finally:
        _CURRENT = previous
        if old_rlimit is not None:
            with contextlib.suppress(ValueError, OSError):
                resource.setrlimit(resource.RLIMIT_DATA, old_rlimit)


def cap(timeout: float | None) -> float | None:
    """A solver call's timeout, cut to what is left of the run's deadline (at least 1 ms)."""
    limits = _CURRENT
    left = None if limits is None else limits.remaining()
    if left is None:
        return timeout
    left = max(0.001, left)
    return left if timeout is None else min(timeout, left)


def checkpoint(stage: str | None = None) -> None:
    """Raise `LimitExceeded` if the run is past its deadline (for loops on other threads)."""
    limits = _CURRENT
    if limits is not None and limits.deadline is not None and time.monotonic() > limits.deadline:
        where = stage or stage_of(sys._getframe(1))
        raise LimitExceeded(_timeout_message(limits, where), where)


def enforce(worker: threading.Thread) -> None:
    """Called by the thread waiting for the pipeline: past a limit, stop `worker` and raise
    `LimitExceeded` naming the stage it was in."""
    limits = _CURRENT
    if limits is None or not worker.is_alive():
        return
    message = None
    end = limits.deadline
    if end is not None and time.monotonic() > end + GRACE:
        stage = _stage_of_thread(worker)
        message = _timeout_message(limits, stage)
    elif limits.max_memory_mb is not None:
        rss = resident_mb()
        if rss is not None and rss > limits.max_memory_mb:
            stage = _stage_of_thread(worker)
            message = (f"out of memory: the run grew past its memory limit of "
                       f"{limits.max_memory_mb} MB ({rss} MB) while {stage}")
    if message is None:
        return
    stop(worker)
    raise LimitExceeded(message, stage)


def stop(worker: threading.Thread, exc: type[BaseException] = _Stop) -> None:
    """Stop the pipeline thread: end every solver process, then (if it still runs after
    `SETTLE` seconds) raise `exc` inside it, and give it `UNWIND` seconds to unwind.

    The exception is raised again every `RETRY` seconds while the thread runs: one raised
    while the thread runs a finalizer (a solver context freed by the garbage collector) is
    swallowed there ("Exception ignored in __del__"), and one raised while the thread is in a
    solver's C library waits for it to come back. A thread that outlives `UNWIND` is left to a
    reaper, which keeps raising it until the thread ends."""
    from . import procs

    _quiet_stops()
    procs.kill_all()
    # a check waiting on a killed solver answers `unknown (interrupted)` and the pipeline may
    # end by itself; if it does not, the exception stops it
    end = time.monotonic() + SETTLE
    while _running(worker) and time.monotonic() < end:
        time.sleep(0.01)
    # the worker, and any pipeline thread it started in turn (a nested `run_deep`)
    pipeline = [t for t in threading.enumerate()
                if (t is worker or t.name == worker.name) and t is not threading.current_thread()]
    _raise_until_gone(pipeline, exc, time.monotonic() + UNWIND)
    left = [t for t in pipeline if _running(t)]
    if left:
        reaper = threading.Thread(target=_raise_until_gone, args=(left, exc, None),
                                  name="cosmop-reaper", daemon=True)
        reaper.start()


#: seconds between two raises of the stop exception in a thread that still runs
RETRY = 0.1


def _raise_until_gone(threads: list[threading.Thread], exc: type[BaseException],
                      end: float | None) -> None:
    """Raise `exc` in each of `threads` every `RETRY` seconds until they have all ended (or,
    with an `end`, until then)."""
    from . import procs

    while True:
        running = [t for t in threads if _running(t)]
        if not running or (end is not None and time.monotonic() >= end):
            return
        procs.kill_all()  # a solver the unwinding pipeline started meanwhile
        for thread in running:
            ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(thread.ident),
                                                       ctypes.py_object(exc))
        wake = time.monotonic() + RETRY
        while any(_running(t) for t in running) and time.monotonic() < wake:
            time.sleep(0.01)


def _running(worker: threading.Thread) -> bool:
    """Whether the thread still runs the pipeline: alive (the thread object's own state, so a
    thread that ended cannot be mistaken for a new one that got its ident), and its function
    not yet returned (`deep.run_deep` marks it `cosmop_finished`: an exception raised in it
    then would land in the threading module's own clean-up)."""
    return worker.is_alive() and not getattr(worker, "cosmop_finished", False)


def _quiet_stops() -> None:
    """Keep a stop that lands where Python cannot raise it off the user's terminal: in a
    finalizer or a gc callback (`sys.unraisablehook`: "Exception ignored in ...") or past the
    end of the pipeline's function (`threading.excepthook`). Other reports pass through."""
    if not getattr(threading.excepthook, "cosmop_quiet", False):
        thread_hook = threading.excepthook

        def quiet_thread(args: Any) -> None:
            if args.exc_type is not _Stop:
                thread_hook(args)

        quiet_thread.cosmop_quiet = True  # type: ignore[attr-defined]
        threading.excepthook = quiet_thread
    if not getattr(sys.unraisablehook, "cosmop_quiet", False):
        unraisable_hook = sys.unraisablehook

        def quiet_unraisable(unraisable: Any) -> None:
            if unraisable.exc_type is not _Stop:
                unraisable_hook(unraisable)

        quiet_unraisable.cosmop_quiet = True  # type: ignore[attr-defined]
        sys.unraisablehook = quiet_unraisable


def memory_error(err: MemoryError) -> LimitExceeded:
    """The exit-3 error of a `MemoryError`, naming the stage it came from."""
    stage = stage_of_traceback(err.__traceback__)
    limits = _CURRENT
    ceiling = (f" (its memory limit is {limits.max_memory_mb} MB)"
               if limits is not None and limits.max_memory_mb is not None else "")
    return LimitExceeded(f"out of memory while {stage}{ceiling}", stage)


def resident_mb() -> int | None:
    """This process's resident memory, in MB (None where /proc is missing)."""
    try:
        with open("/proc/self/statm", "rb") as f:
            pages = int(f.read().split()[1])
    except (OSError, ValueError, IndexError):
        return None
    return pages * os.sysconf("SC_PAGE_SIZE") // 2**20


# ---- stages ----------------------------------------------------------------------------------


def stage_of(frame: FrameType | None) -> str:
    """The stage a stack is in, from its innermost frame that tells one."""
    while frame is not None:
        stage = _frame_stage(frame)
        if stage is not None:
            return stage
        frame = frame.f_back
    return "starting"


def stage_of_traceback(tb: TracebackType | None) -> str:
    frames: list[FrameType] = []
    while tb is not None:
        frames.append(tb.tb_frame)
        tb = tb.tb_next
    for frame in reversed(frames):
        stage = _frame_stage(frame)
        if stage is not None:
            return stage
    return "starting"


def _frame_stage(frame: FrameType) -> str | None:
    name = frame.f_code.co_name
    if name in _FUNCTIONS and frame.f_globals.get("__name__", "").startswith("cosmop_lang"):
        return _FUNCTIONS[name]
    module = frame.f_globals.get("__name__", "")
    for prefix, stage in _STAGES:
        if module == prefix or module.startswith(prefix + "."):
            return stage
    return None


def _stage_of_thread(worker: threading.Thread) -> str:
    frame = sys._current_frames().get(worker.ident or -1)
    return stage_of(frame)


def _timeout_message(limits: Limits, stage: str) -> str:
    return (f"timeout: the run took longer than its time limit of {limits.timeout:g} s (stopped "
            f"while {stage})")


def _set_data_limit(max_memory_mb: int | None) -> tuple[int, int] | None:
    """Set RLIMIT_DATA to the ceiling plus the pipeline's stack; the old limits (None if
    unchanged)."""
    if max_memory_mb is None:
        return None
    try:
        old = resource.getrlimit(resource.RLIMIT_DATA)
    except (ValueError, OSError):
        return None
    want = (max_memory_mb + STACK_RESERVE_MB) * 2**20
    soft, hard = old
    if hard != resource.RLIM_INFINITY:
        want = min(want, hard)
    if soft != resource.RLIM_INFINITY and soft <= want:
        return None  # already as tight
    try:
        resource.setrlimit(resource.RLIMIT_DATA, (want, hard))
    except (ValueError, OSError):
        return None
    return old
