"""Running the pipeline on a thread with a large stack, so deeply nested input cannot overflow.

Parsing and the IR walkers are iterative, but a few passes (expansion of definitions and
quantifiers) recurse along the formula's depth; on a 512 MiB stack with a high recursion limit
formulas nested far beyond 100,000 levels are fine. Ctrl-C reaches the main thread, which
ends every solver subprocess (`procs.kill_all`) and stops the pipeline thread before it
re-raises; the waiting thread also enforces the run's limits (`limits.enforce`).
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Callable
from typing import Any, TypeVar

R = TypeVar("R")

_STACK_BYTES = 512 * 1024 * 1024
_RECURSION = 1_000_000


_LOCK = threading.Lock()
#: pipeline threads running now, and the recursion limit from before the first of them
_ACTIVE = 0
_OLD_LIMIT = 0


def run_deep(fn: Callable[..., R], *args: Any, **kwargs: Any) -> R:
    """Call fn(*args, **kwargs) on a big-stack thread; return its result or raise its error."""
    box: dict[str, Any] = {}
    done = threading.Event()

    def target() -> None:
        me = threading.current_thread()
        try:
            box["value"] = fn(*args, **kwargs)
        except BaseException as e:  # noqa: BLE001 - handed back to the caller's thread
            box.setdefault("error", e)
        while True:  # a stop raised again after fn ended lands here, and is dropped
            try:
                me.cosmop_finished = True  # type: ignore[attr-defined]
                done.set()
                return
            except BaseException:  # noqa: BLE001, S112
                continue

    _raise_limit()
    try:
        old_size = threading.stack_size()
        try:
            threading.stack_size(_STACK_BYTES)
            worker = threading.Thread(target=target, name="cosmop-pipeline", daemon=True)
            worker.start()
        finally:
            threading.stack_size(old_size)
        from . import limits

        try:
            # an Event, not `join()`: on Python 3.11 a KeyboardInterrupt that lands in `join()`
            # marks the running thread as stopped (the bpo-45274 handling), and `is_alive()`
            # must stay true for `limits.stop`
            while not done.wait(0.05) and worker.is_alive():
                limits.enforce(worker)  # the run's --timeout and --max-memory
            worker.join(1.0)
        except KeyboardInterrupt:
            # the pipeline stops too (its `finally` blocks remove temporary files), solvers first
            limits.stop(worker, KeyboardInterrupt)
            raise
    finally:
        # the limit is global: the caller's normal-sized stack must not run with it once no
        # pipeline runs (a stopped pipeline still unwinding meets the old limit and stops)
        _restore_limit()
    if "error" in box:
        raise box["error"]
    if "value" not in box:
        from .errors import InternalError

        raise InternalError("internal: the pipeline thread ended without an answer")
    return box["value"]


def _raise_limit() -> None:
    global _ACTIVE, _OLD_LIMIT
    with _LOCK:
        if _ACTIVE == 0:
            _OLD_LIMIT = sys.getrecursionlimit()
            sys.setrecursionlimit(max(_OLD_LIMIT, _RECURSION))
        _ACTIVE += 1


def _restore_limit() -> None:
    global _ACTIVE
    with _LOCK:
        _ACTIVE -= 1
        if _ACTIVE == 0:
            sys.setrecursionlimit(_OLD_LIMIT)


def deep(fn: Callable[..., R]) -> Callable[..., R]:
    """Decorate a public entry point so that it always runs on the big-stack thread."""
    import functools

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> R:
        if threading.current_thread().name == "cosmop-pipeline":
            return fn(*args, **kwargs)
        return run_deep(fn, *args, **kwargs)

    return wrapper
