"""The `cosmopc` console script: `cosmopc --help` and `cosmopc --version` answered before typer
loads, everything else handed to the typer CLI (`cli.main`).

Importing typer is most of a short command's start-up, and the top-level help is the same text
each time: the first `cosmopc --help` runs typer and keeps what it printed, in the cache folder,
under a key of everything the text depends on (this install of cosmop-lang and of typer, the
terminal's width, the environment variables typer and click read); a later run with the same
key prints the kept text. So the fast answer is always typer's own, byte for byte.
"""

from __future__ import annotations

import os
import sys

_HELP_FLAGS = (["--help"], ["-h"])
#: the environment variables that can change typer's help text (width, colour, rich)
_ENV_PREFIXES = ("COLUMNS", "LINES", "TERM", "NO_COLOR", "FORCE_COLOR", "CLICOLOR", "TYPER",
                 "_TYPER", "LANG", "LC_", "PYTHONIOENCODING", "COLORTERM", "JUPYTER", "GITHUB")


def main() -> None:
    """Console-script entry point (see the module docstring)."""
    argv = sys.argv[1:]
    if argv == ["--version"]:
        from . import __version__

        _write(f"cosmopc {__version__}\n")
        raise SystemExit(0)
    if argv in _HELP_FLAGS:
        key = _help_key(argv[0])
        text = _kept_help(key)
        if text is not None:
            _write(text)
            raise SystemExit(0)
        _run_and_keep_help(key)
        return
    from .cli import main as typer_main

    typer_main()


def _write(text: str) -> None:
    """Print to stdout as the commands do: a reader that went away ends the run quietly (exit
    0), a full disk or a closed stdout is `<stdout>: error: cannot write: ...`, exit 2."""
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    except BrokenPipeError:
        _silence_stdout()
        raise SystemExit(0) from None
    except (OSError, ValueError, AttributeError) as e:  # (no stdout at all: None)
        _silence_stdout()
        reason = getattr(e, "strerror", None) or "stdout is closed"
        sys.stderr.write(f"<stdout>: error: cannot write: {reason}\n")
        raise SystemExit(2) from None


def _silence_stdout() -> None:
    """Point stdout at /dev/null, so the flush at exit finds nothing to fail on."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
    except OSError:
        pass
    sys.stdout = open(os.devnull, "w", encoding="utf-8")  # noqa: SIM115 - for the exit


def _help_key(flag: str) -> str | None:
    """Everything the help text depends on, or None if that cannot be told cheaply."""
    from importlib.machinery import PathFinder

    from . import __version__

    parts = [flag, __version__, sys.version, sys.executable]
    here = os.path.dirname(os.path.abspath(__file__))
    spec = PathFinder.find_spec("typer")
    files = [os.path.join(here, name) for name in ("cli.py", "cli_options.py", "cli_entry.py")]
    if spec is None or not spec.origin:
        return None
    files.append(spec.origin)
    for path in files:
        try:
            st = os.stat(path)
        except OSError:
            return None
        parts.append(f"{path}:{st.st_size}:{st.st_mtime_ns}")
    try:
        parts.append(f"tty={os.isatty(sys.stdout.fileno())}")
        parts.append(f"size={tuple(os.get_terminal_size(sys.__stdout__.fileno()))}")  # type: ignore[union-attr]
    except (OSError, ValueError, AttributeError):
        parts.append("size=none")
    parts.extend(f"{k}={v}" for k, v in sorted(os.environ.items()) if k.startswith(_ENV_PREFIXES))
    return "\n".join(parts)


def _help_file(key: str) -> str | None:
    import zlib

    from .cache_dir import cache_dir

    folder = cache_dir()
    if folder is None:
        return None
    return os.path.join(folder, f"help-{zlib.crc32(key.encode()):08x}.txt")


def _kept_help(key: str | None) -> str | None:
    """The kept help text of `key`, if there is one."""
    if key is None:
        return None
    path = _help_file(key)
    if path is None:
        return None
    try:
        with open(path, encoding="utf-8") as f:
            stored = f.read()
    except (OSError, UnicodeDecodeError):
        return None
    head, sep, text = stored.partition("\0\n")
    return text if sep and head == key else None


class _Tee:
    """A text stream that writes through to `stream` and keeps a copy of what was written."""

    def __init__(self, stream: object) -> None:
        self._stream = stream
        self.kept: list[str] = []

    def write(self, text: str) -> int:
        written: int = self._stream.write(text)  # type: ignore[attr-defined]
        self.kept.append(text)  # (click probes with b"" first: the stream refuses it)
        return written

    def __getattr__(self, name: str) -> object:
        return getattr(self._stream, name)


def _run_and_keep_help(key: str | None) -> None:
    """Run typer's `--help` and keep its text for the next time (if it succeeded)."""
    from .cli import main as typer_main

    real = sys.stdout
    if real is None:  # no stdout at all
        _write("")
    tee = _Tee(real)
    sys.stdout = tee  # type: ignore[assignment]
    try:
        typer_main()
    except SystemExit as done:
        sys.stdout = real
        if done.code in (0, None) and key is not None:
            _keep(key, "".join(tee.kept))
        raise
    except OSError as e:  # (typer lets a failed write through: say it as the commands do)
        sys.stdout = real
        _silence_stdout()
        if isinstance(e, BrokenPipeError):
            raise SystemExit(0) from None
        sys.stderr.write(f"<stdout>: error: cannot write: {e.strerror or e}\n")
        raise SystemExit(2) from None
    finally:
        if sys.stdout is tee:
            sys.stdout = real


def _keep(key: str, text: str) -> None:
    from pathlib import Path

    from .errors import CosmopError
    from .safe_write import write_atomic

    path = _help_file(key)
    if path is None:
        return
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        write_atomic(Path(path), f"{key}\0\n{text}")
    except (OSError, CosmopError):
        pass  # no cache folder: the next run asks typer again
