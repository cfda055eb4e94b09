"""Writing a run's log to a file: the format follows the extension, and writes are atomic.

`.json` is the runtime's own log (`RunResult.to_json`); `.mcap` is an MCAP file with JSON
schemas for Foxglove (`mcap_log`, needs the `[log]` extra). The file appears complete or not at
all: it is written to a temporary file in the same folder, flushed to disk, then renamed.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO

from ..errors import UsageError
from ..scene.model import Scene
from .log import RunResult

#: extension -> what it is
LOG_FORMATS = {".json": "the runtime's JSON log", ".mcap": "MCAP (Foxglove, JSON schemas)"}


def check_log_path(path: Path) -> None:
    """A `UsageError` now, before the run, for an extension no writer knows or a missing
    library (the run may take minutes)."""
    suffix = path.suffix.lower()
    if suffix not in LOG_FORMATS:
        known = ", ".join(f"{k} ({v})" for k, v in LOG_FORMATS.items())
        raise UsageError(f"cannot tell the log format of {path}: known extensions are {known}")
    if suffix == ".mcap":
        try:
            import mcap  # noqa: F401
        except ImportError:
            raise UsageError(
                "writing .mcap logs needs the mcap package: pip install 'cosmop-lang[log]'"
            ) from None


def write_log(path: Path, scene: Scene, result: RunResult) -> None:
    """Write `result` to `path` in the format of its extension, atomically."""
    check_log_path(path)
    if path.suffix.lower() == ".mcap":
        from .mcap_log import write_mcap

        _atomic(path, lambda f: write_mcap(f, scene, result))
    else:
        text = (result.to_json(indent=1) + "\n").encode("utf-8")
        _atomic(path, lambda f: f.write(text))


def _atomic(path: Path, fill: Callable[[IO[bytes]], object]) -> None:
    folder = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    except OSError as e:
        raise UsageError(f"cannot write {path}: {e.strerror or e}") from None
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # as a plain open() would make it, not mkstemp's 0600
        with os.fdopen(fd, "wb") as f:
            fill(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as e:
        raise UsageError(f"cannot write {path}: {e.strerror or e}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
