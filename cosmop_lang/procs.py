"""Every solver subprocess cosmop-lang starts, so that none outlives an interrupt or a timeout.

Backends that start processes `register` them and `unregister` them when done; `kill_all`
ends whatever is still running (on Ctrl-C, SIGTERM and at exit).
"""

from __future__ import annotations

import atexit
import subprocess
import threading
from typing import Any

_LOCK = threading.Lock()
_LIVE: set[Any] = set()


def register(proc: Any) -> None:
    """Track a `subprocess.Popen` or `multiprocessing.Process`."""
    with _LOCK:
        _LIVE.add(proc)


def unregister(proc: Any) -> None:
    with _LOCK:
        _LIVE.discard(proc)


def kill_all() -> None:
    """Kill every tracked process that is still running."""
    with _LOCK:
        live = list(_LIVE)
        _LIVE.clear()
    for proc in live:
        try:
            if isinstance(proc, subprocess.Popen):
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
