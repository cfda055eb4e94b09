"""Standard output and error that fail the right way: full, closed, or read by `head`.

`standard_streams()` wraps a command: a write to stdout that fails (a full disk, a closed
descriptor, an I/O error) becomes an `OutputError` (`<stdout>: error: cannot write: REASON`,
exit 2) instead of an internal error; `BrokenPipeError` (the reader went away, `| head`) passes
through untouched for the CLI to stop quietly. A stdout closed before the start (`>&-`) fails
on the first write, so an answer is never lost with exit 0. A closed stderr (`2>&-`) becomes
/dev/null, so the exit code never depends on it, and a descriptor 0, 1 or 2 that is closed is
held on /dev/null so that no file the run opens can take its number.
"""

from __future__ import annotations

import contextlib
import errno
import os
import sys
from collections.abc import Iterator
from typing import Any, TextIO

from .errors import FileError


class OutputError(FileError):
    """Writing to stdout failed (not a closed pipe): `<stdout>: error: cannot write: ...`."""


def _output_error(err: OSError) -> OutputError:
    return OutputError(f"cannot write: {err.strerror or err}", path="<stdout>")


class _CheckedStream:
    """A text stream whose failed writes are `OutputError`s (BrokenPipeError excepted)."""

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream
        self.written = 0  #: characters written so far

    def write(self, text: str) -> int:
        self.written += len(text)
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            raise
        except OSError as e:
            raise _output_error(e) from None

    def flush(self) -> None:
        try:
            self._stream.flush()
        except BrokenPipeError:
            raise
        except OSError as e:
            raise _output_error(e) from None

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


class _ClosedStream:
    """Stands for a stdout that was closed before the start: every write fails."""

    encoding = "utf-8"
    errors = "strict"

    def write(self, text: str) -> int:
        if not text:
            return 0
        raise _output_error(OSError(errno.EBADF, "standard output is closed"))

    def flush(self) -> None:
        pass

    def isatty(self) -> bool:
        return False

    def writable(self) -> bool:
        return True


@contextlib.contextmanager
def standard_streams() -> Iterator[None]:
    """Guard stdout and stderr for the duration of a command (see the module docstring)."""
    _hold_closed_descriptors()
    stdout, stderr = sys.stdout, sys.stderr
    sys.stdout = _ClosedStream() if stdout is None else _CheckedStream(stdout)  # type: ignore[assignment]
    if stderr is None:
        sys.stderr = open(os.devnull, "w", encoding="utf-8")  # noqa: SIM115 - for the process
    try:
        yield
    finally:
        sys.stdout = stdout
        if stderr is not None:
            sys.stderr = stderr


def wrote_stdout() -> bool:
    """Whether the command in progress has written anything to stdout yet."""
    return isinstance(sys.stdout, _CheckedStream) and sys.stdout.written > 0


def flush_stdout() -> None:
    """Flush stdout now, so that a failure is reported while it still can be."""
    if sys.stdout is not None:
        sys.stdout.flush()


def silence_stdout() -> None:
    """After a failed write (or a closed pipe): send fd 1 to /dev/null, so that the flush at exit
    neither fails again nor prints `Exception ignored`."""
    _redirect_to_devnull(1)


def silence_stderr() -> None:
    _redirect_to_devnull(2)


def write_stderr(text: str) -> None:
    """Write a diagnostic; if stderr cannot take it (full, closed), give up quietly."""
    try:
        sys.stderr.write(text)
        sys.stderr.flush()
    except (OSError, ValueError, AttributeError):
        silence_stderr()


def _redirect_to_devnull(fd: int) -> None:
    stream = sys.stdout if fd == 1 else sys.stderr
    try:
        if stream is None or stream.fileno() != fd:
            return  # not the process's own stream (a test runner's): nothing to silence
    except (OSError, ValueError, AttributeError):
        return
    with contextlib.suppress(OSError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, fd)
        os.close(devnull)


def _hold_closed_descriptors() -> None:
    for fd in (0, 1, 2):
        try:
            os.fstat(fd)
        except OSError:
            with contextlib.suppress(OSError):
                devnull = os.open(os.devnull, os.O_RDWR)
                if devnull != fd:
                    os.dup2(devnull, fd)
                    os.close(devnull)
