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


def run_deep(fn: Callable[..., R], *args: Any, **kwargs: Any) -> R:
    """Call fn(*args, **kwargs) on a big-stack thread; return its result or raise its error."""
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["value"] = fn(*args, **kwargs)
        except BaseException as e:  # noqa: BLE001 - handed back to the caller's thread
            box["error"] = e

    old_limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old_limit, _RECURSION))
    old_size = threading.stack_size()
    try:
        threading.stack_size(_STACK_BYTES)
        worker = threading.Thread(target=target, name="cosmop-pipeline", daemon=True)
        worker.start()
    finally:
        threading.stack_size(old_size)
    from . import limits

    try:
        while worker.is_alive():
            worker.join(0.05)
            limits.enforce(worker)  # the run's --timeout and --max-memory
    except KeyboardInterrupt:
        # the pipeline stops too (its `finally` blocks remove temporary files), solvers first
        limits.stop(worker, KeyboardInterrupt)
        raise
    finally:
        # the limit is global: the main thread's normal-sized stack must not run with it
        if not worker.is_alive():
            sys.setrecursionlimit(old_limit)
    if "error" in box:
        raise box["error"]
    return box["value"]


def deep(fn: Callable[..., R]) -> Callable[..., R]:
    """Decorate a public entry point so that it always runs on the big-stack thread."""
    import functools

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> R:
        if threading.current_thread().name == "cosmop-pipeline":
            return fn(*args, **kwargs)
        return run_deep(fn, *args, **kwargs)

    return wrapper
