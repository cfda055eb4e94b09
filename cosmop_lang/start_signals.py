"""A Ctrl-C (or SIGTERM) while cosmopc is still starting ends it cleanly: `cosmopc: interrupted`,
exit 3, never a KeyboardInterrupt traceback.

This module imports nothing but the exit codes, so `cli.py` can install the handlers before it
imports anything slow (the CLI guard, typer, the commands); `cli_guard.guarded` takes over for
the command's body.
"""

from __future__ import annotations

import signal
import sys
import threading
from typing import Any

from . import exitcodes


def _interrupted_while_starting(signum: int, frame: Any) -> None:
    """Ctrl-C or SIGTERM before a command body runs (or after it): no solver yet, exit 3."""
    sys.stderr.write("cosmopc: interrupted\n")
    raise SystemExit(exitcodes.UNKNOWN)


def catch_start_up_signals() -> dict[int, Any]:
    """Make SIGINT/SIGTERM end cosmopc with `cosmopc: interrupted`, exit 3, instead of a
    KeyboardInterrupt traceback (or typer's silent 130); `guarded` takes over for the body.

    Only where the handlers are still Python's defaults and only in the main thread, so an
    application that imports this module keeps its own. Returns the handlers replaced.
    """
    if threading.current_thread() is not threading.main_thread():
        return {}
    defaults = {signal.SIGINT: signal.default_int_handler, signal.SIGTERM: signal.SIG_DFL}
    replaced = {}
    for sig, default in defaults.items():
        if signal.getsignal(sig) is default:
            replaced[sig] = signal.signal(sig, _interrupted_while_starting)
    return replaced
