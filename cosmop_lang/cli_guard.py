"""Running a `cosmopc` command body: the signals, the limits, errors rendered, exit codes.

`run_guarded` is the one place where a `CosmopError` is rendered (in the CLI's words: the flags
named, `cli_words`) and turned into an exit code, and where anything unexpected becomes
"internal error" (exit 4) without a traceback (set COSMOP_DEBUG=1 to see one). `Outcome` holds
the exit-code policy. `catch_start_up_signals` makes a Ctrl-C before a body runs exit 3 too.
"""

from __future__ import annotations

import json
import os
import signal
import sys
from collections.abc import Callable
from typing import Any

from . import exitcodes
from .errors import CosmopError
from .start_signals import catch_start_up_signals  # noqa: F401 - part of the guard


class Outcome:
    """The exit-code policy of every command (the table in `cosmop_lang.exitcodes`):

    0 sat / success; 1 unsat (no trace or plan within the bound); 2 usage or input error;
    3 unknown, timeout or resource limit; 4 internal error or certification failure;
    5 `run` did not complete or recorded a safety violation.
    """

    @staticmethod
    def for_error(err: BaseException) -> int:
        if isinstance(err, CosmopError):
            return err.exit_code
        if isinstance(err, (KeyboardInterrupt, MemoryError)):
            return exitcodes.UNKNOWN
        return exitcodes.INTERNAL


def err(text: str) -> None:
    from .streams import write_stderr

    write_stderr(text.rstrip("\n") + "\n")


def run_guarded(fn: Callable[[], int], json_errors: bool = False, *,
                timeout: float | None = None, max_memory: int | None = None) -> int:
    """Run a command body within the run's limits (`--timeout` from reading the input to the
    answer, `--max-memory`); render errors (with `json_errors`, also as a JSON document on
    stdout); return the policy's exit code."""
    from . import limits
    from .streams import standard_streams
    from .syntax.numbers import long_int_text

    if timeout is not None and not timeout > 0:
        err(f"error: --timeout must be a positive number of seconds, not {timeout}")
        return exitcodes.INPUT_ERROR
    memory = limits.default_memory_mb() if max_memory is None else max_memory
    with standard_streams(), long_int_text(), \
            limits.run_limits(timeout, memory, explicit_memory=max_memory is not None):
        return _run_and_render(fn, json_errors)


def _run_and_render(fn: Callable[[], int], json_errors: bool = False) -> int:
    """The body's exit code, or that of what it raised, rendered on stderr."""
    from .deep import run_deep
    from .streams import OutputError, flush_stdout, silence_stdout, wrote_stdout

    def on_term(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    # during the body, both signals are a KeyboardInterrupt, handled below; before and after
    # it (and while an error is shown) the handlers of `main` are in force
    previous = signal.signal(signal.SIGTERM, on_term)
    previous_int = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        try:
            code = run_deep(fn)
            flush_stdout()  # a full disk or a closed stdout is reported while it can be
            return code
        finally:
            signal.signal(signal.SIGTERM, previous)
            signal.signal(signal.SIGINT, previous_int)
    except OutputError as e:  # stdout is full or closed: exit 2, and the exit flush is quiet
        silence_stdout()
        err(str(e))
        return e.exit_code
    except CosmopError as e:
        err(cli_words(str(e)))
        if json_errors and not wrote_stdout():  # (one document: not after the answer)
            _print_json_error(e)
        return Outcome.for_error(e)
    except BrokenPipeError:
        # the reader of stdout went away (`| head`): stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return exitcodes.SUCCESS
    except KeyboardInterrupt:
        from . import procs

        procs.kill_all()
        err("cosmopc: interrupted")
        return exitcodes.UNKNOWN
    except MemoryError as e:
        from .limits import memory_error

        err(cli_words(str(memory_error(e))))
        return exitcodes.UNKNOWN
    except RecursionError:
        err("internal error: recursion too deep; please report this input")
        return exitcodes.INTERNAL
    except Exception as e:
        if os.environ.get("COSMOP_DEBUG"):
            raise
        if isinstance(e, ValueError) and "integer string conversion" in str(e):
            # the encoding multiplies the spec's numbers: one past what Python converts
            err(f"error: a number in the encoding has more than "
                 f"{sys.get_int_max_str_digits()} digits (resource limit)")
            return exitcodes.UNKNOWN
        err(f"internal error: {type(e).__name__}: {e}\n(this is a bug in cosmop-lang; "
             "set COSMOP_DEBUG=1 for a traceback and report it)")
        return exitcodes.INTERNAL


#: library words for the caller's settings -> the flags that set them (the CLI's own words)
_FLAG_WORDS = (
    (r"\(`bound=K`\)", "with --bound K"),
    (r"`max_terms=N`", "--max-terms N"),
    (r"`scene=FILE`", "--scene FILE"),
    (r"cannot override the constant `([^`]*)`: ", r"--const \1: "),
    (r"min_bound and max_bound apply to bound='auto' only",
     "--min-bound and --max-bound apply to --bound auto only"),
    (r"the search's first bound (\d+) is above its last (\d+)",
     r"--min-bound \1 is above --max-bound \2"),
    (r"^error: the timeout must be", "error: --timeout must be"),
    (r"its time limit of (\S+) s", r"--timeout \1 s"),
    (r"its memory limit of (\d+) MB", r"--max-memory \1 MB"),
    (r"\(its memory limit is (\d+) MB\)", r"(--max-memory \1 MB)"),
)


def cli_words(text: str) -> str:
    """A library message as the CLI says it: the flags named instead of the API's settings."""
    import re

    for pattern, flag in _FLAG_WORDS:
        text = re.sub(pattern, flag, text, flags=re.MULTILINE)
    return text


def _print_json_error(e: CosmopError) -> None:
    """The error as the JSON document of a command run with `--format json`, on stdout."""
    from .streams import OutputError, silence_stdout

    data = {"status": "error", "exit_code": e.exit_code, "errors": [e.to_json()]}
    try:
        print(json.dumps(data, indent=1))
        sys.stdout.flush()
    except (BrokenPipeError, OutputError):  # (the error is on stderr already)
        silence_stdout()
