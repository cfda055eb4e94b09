"""Every solver subprocess cosmop-lang starts, so that none outlives an interrupt or a timeout.

Backends that start processes `register` them and `unregister` them when done; `kill_all`
ends whatever is still running (on Ctrl-C, SIGTERM and at exit). A process registered with
`group=True` leads its own process group (it was started in a new session), and the whole group
is killed: the portfolio's workers and the solver binaries they start.
"""

from __future__ import annotations

import atexit
import os
import signal
import subprocess
import threading
from typing import Any

_LOCK = threading.Lock()
#: tracked process -> kill its whole process group too
_LIVE: dict[Any, bool] = {}


def register(proc: Any, *, group: bool = False) -> None:
    """Track a `subprocess.Popen` or `multiprocessing.Process` (and its group if `group`), or an
    in-process solver with an `interrupt()` method (z3's sessions: a stop interrupts them)."""
    with _LOCK:
        _LIVE[proc] = group


def unregister(proc: Any) -> None:
    with _LOCK:
        _LIVE.pop(proc, None)


def kill_all() -> None:
    """Kill every tracked process that is still running (and the groups of group leaders)."""
    with _LOCK:
        live = list(_LIVE.items())
        _LIVE.clear()
    for proc, group in live:
        try:
            if group:
                # the group outlives its leader: kill it even if the leader has exited
                try:
                    os.killpg(proc.pid, signal.SIGKILL)
                except (ProcessLookupError, PermissionError):
                    pass
            if hasattr(proc, "interrupt"):  # an in-process solver: it answers `unknown` soon
                proc.interrupt()
            elif isinstance(proc, subprocess.Popen):
                if proc.poll() is None:
                    proc.kill()
                    proc.wait(timeout=5)
            else:  # multiprocessing.Process
                if proc.is_alive():
                    proc.kill()
                    proc.join(timeout=5)
        except Exception:  # noqa: BLE001, S110 - best effort on the way out
            pass


atexit.register(kill_all)
