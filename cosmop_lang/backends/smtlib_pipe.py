"""The `smtlib:CMD` backend: any SMT-LIB2 solver binary driven over a pipe.

The session writes commands to the solver's stdin and reads its answers with `SexprReader` from a
reader thread, so a long `add` never deadlocks on a full pipe. `(error ...)` in the output is a
`BackendError` whatever the exit code. Timeouts are ours: at the deadline the process is killed
and the check answers unknown/timeout; the next call starts a new process and replays what was
sent so far. `close()` (and an interrupt, and garbage collection) always ends the process.
"""

from __future__ import annotations

import os
import queue
import re
import shlex
import shutil
import signal
import subprocess
import sysconfig
import threading
import time
import weakref
from collections import deque
from collections.abc import Sequence
from functools import cache
from typing import BinaryIO

from ..errors import BackendError, SolverCrash, UsageError
from .base import Backend, CheckResult, Session, Sort, Value
from .sexpr import SexprReader, parse, string_contents, to_value
from .smtlib_text import bare, declarations_text, quoted

#: symbols per `(get-value ...)` request, so one answer stays a few tens of kB
_VALUES_PER_REQUEST = 1000
_STATUSES = ("sat", "unsat", "unknown")
_IGNORED = ("success", "unsupported")
_VERSION_NUMBER = re.compile(r"\d+(?:\.\d+)+[^\s,;)]*")
#: longest a blocking read waits before looking at signals (a Ctrl-C) again, in seconds
_WAKE_UP = 0.2
_EXITED = "the solver exited"
_STOPPED_READING = "the solver stopped reading its input"


def signal_name(number: int) -> str:
    """`SIGSEGV` for 11, and so on."""
    try:
        return signal.Signals(number).name
    except ValueError:
        return f"signal {number}"


def find_program(program: str) -> str | None:
    """A program on PATH, or in this Python's scripts folder (where pip puts solver binaries)."""
    found = shutil.which(program)
    if found is None and os.sep not in program:
        found = shutil.which(program, path=sysconfig.get_path("scripts"))
    return found


@cache
def program_version(path: str) -> str | None:
    """The version number `PROGRAM --version` prints (else its first line); None if it is silent."""
    try:
        run = subprocess.run([path, "--version"], stdin=subprocess.DEVNULL, capture_output=True,
                             text=True, timeout=5, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    lines = (run.stdout or run.stderr).strip().splitlines()
    if not lines:
        return None
    number = _VERSION_NUMBER.search(lines[0])
    return number.group() if number else lines[0].strip()


class SmtLibBackend(Backend):
    """A solver binary spoken to in SMT-LIB2 over a pipe, e.g. `smtlib:z3 -in`."""

    def __init__(self, command: str, *, name: str | None = None, description: str = "") -> None:
        self.argv = shlex.split(command)
        if not self.argv:
            raise UsageError("smtlib: needs a command, e.g. 'smtlib:z3 -in'")
        self.name = name or f"smtlib:{command}"
        self.description = description or f"the binary `{command}` over an SMT-LIB2 pipe"

    def executable(self) -> str | None:
        return find_program(self.argv[0])

    def is_installed(self) -> bool:
        return self.executable() is not None

    def version(self) -> str | None:
        path = self.executable()
        return program_version(path) if path else None

    def open(self, logic: str) -> Session:
        if logic not in self.logics:
            raise UsageError(f"the {self.name} backend does not take logic {logic!r}")
        path = self.executable()
        if path is None:
            # the user named a program that is not there: a usage error (exit 2), not a bug
            raise UsageError(f"backend {self.name}: cannot find the program {self.argv[0]!r}",
                             hint="is it installed and on PATH? `cosmopc backends` lists the "
                                  "solvers that work here")
        return PipeSession([path, *self.argv[1:]], logic, self.name)


class PipeSession(Session):
    """One solver process; restarted (and fed the transcript again) after a timeout kill."""

    def __init__(self, argv: list[str], logic: str, name: str, *,
                 merge_stderr: bool = False) -> None:
        self._argv = argv
        self._name = name
        #: the solver's stderr joins its stdout in one ordered stream: what it writes about a
        #: check (its progress lines, which `_diagnostic` picks out) comes before the answer
        self._merge_stderr = merge_stderr
        self._preamble = (
            "(set-option :produce-models true)\n"
            "(set-option :produce-unsat-assumptions true)\n"
            f"(set-logic {logic})\n"
        )
        self._transcript: list[str] = []
        self._process: subprocess.Popen[bytes] | None = None
        self._lines: queue.Queue[str | None] = queue.Queue()
        self._errors: deque[str] = deque(maxlen=20)
        self._reader = SexprReader()
        self._finalizer: weakref.finalize | None = None
        self._last: str | None = None
        self._assumed: dict[str, str] = {}
        #: why the last check had no answer when its solver died on a signal
        self.crashed: str | None = None
        #: the thread writing the last long `add`, so the solver parses while we go on
        self._writer: threading.Thread | None = None
        self._write_failed = False

    # -- the process ---------------------------------------------------------------------

    def _ensure_started(self) -> subprocess.Popen[bytes]:
        if self._process is not None:
            return self._process
        try:
            stderr = subprocess.STDOUT if self._merge_stderr else subprocess.PIPE
            process = subprocess.Popen(self._argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                       stderr=stderr, bufsize=0)
        except OSError as exc:
            raise BackendError(f"{self._name}: cannot start {self._argv[0]}: {exc}") from exc
        self._process = process
        self._lines = queue.Queue()
        self._errors.clear()
        self._reader = SexprReader()
        self._finalizer = weakref.finalize(self, _kill, process)
        threading.Thread(target=_pump, args=(process.stdout, self._lines), daemon=True).start()
        if process.stderr is not None:
            threading.Thread(target=_drain, args=(process.stderr, self._errors),
                             daemon=True).start()
        self._write_async(self._preamble + "".join(self._transcript))
        return process

    def _kill(self) -> None:
        if self._finalizer is not None:
            self._finalizer()  # kills and reaps, once
        self._process = None
        self._finalizer = None
        writer, self._writer = self._writer, None
        if writer is not None:
            writer.join(1.0)  # the pipe is closed: the write ends at once
        self._write_failed = False

    def _write_async(self, text: str) -> None:
        """Write from a thread: the solver reads (and parses) while the caller computes."""
        self._join_writer()
        process = self._process
        assert process is not None and process.stdin is not None
        stdin = process.stdin

        def write() -> None:
            try:
                stdin.write(text.encode())
                stdin.flush()
            except (OSError, ValueError):
                self._write_failed = True

        self._writer = threading.Thread(target=write, daemon=True)
        self._writer.start()

    def _join_writer(self) -> None:
        writer = self._writer
        if writer is not None:
            while writer.is_alive():  # short waits, so that Ctrl-C is seen at once
                writer.join(_WAKE_UP)
            self._writer = None
        if self._write_failed:
            self._write_failed = False
            self._fail(_STOPPED_READING)

    def _write(self, text: str) -> None:
        self._join_writer()
        assert self._process is not None and self._process.stdin is not None
        try:
            self._process.stdin.write(text.encode())
            self._process.stdin.flush()
        except (BrokenPipeError, OSError):
            self._fail(_STOPPED_READING)
        except BaseException:
            self._kill()
            raise

    def _next(self, deadline: float | None) -> str:
        """The next expression the solver prints; TimeoutError at the deadline."""
        while True:
            expression = self._reader.pop()
            if expression is not None:
                return expression
            remaining = _WAKE_UP if deadline is None else deadline - time.monotonic()
            if remaining <= 0:
                raise TimeoutError
            try:  # short waits, so that Ctrl-C is seen at once even without a deadline
                line = self._lines.get(timeout=min(remaining, _WAKE_UP))
            except queue.Empty:
                continue
            if line is None:
                self._fail(_EXITED)
            if self._between_answers() and self._diagnostic(line):
                continue  # a line about the solver's work, between answers: not an answer
            self._reader.feed(line)

    def _between_answers(self) -> bool:
        """Whether no answer has begun in what the reader holds (only white space is left)."""
        held = self._reader.pending()
        return not held or held.isspace()  # (stops at the first character of an answer)

    def _diagnostic(self, line: str) -> bool:
        """Whether an output line that starts between answers is the solver's own report of
        its work rather than (part of) an answer; it may raise to end the check."""
        return False

    def _answer(self, deadline: float | None = None) -> str:
        """The next answer that is not `success`/`unsupported`; an `(error ...)` raises."""
        try:
            while True:
                expression = self._next(deadline)
                if expression in _IGNORED:
                    continue
                if expression.startswith("(") and expression[1:].lstrip().startswith("error"):
                    tree = parse(expression)
                    has_detail = isinstance(tree, list) and len(tree) > 1
                    detail = string_contents(tree[1]) if has_detail else expression
                    self._kill()
                    raise BackendError(f"{self._name} reported an error: {detail}")
                return expression
        except TimeoutError:
            raise
        except BackendError:
            raise
        except BaseException:
            self._kill()
            raise

    def _fail(self, what: str) -> None:
        process = self._process
        code = process.poll() if process is not None else None
        if process is not None and code is None and what in (_EXITED, _STOPPED_READING):
            try:  # its output has ended: it is exiting, give it a moment to say how
                code = process.wait(timeout=1.0)
            except subprocess.TimeoutExpired:
                pass
        pieces = (self._reader.pending().strip(), " ".join(self._errors).strip())
        said = " ".join(piece for piece in pieces if piece)
        self._kill()
        said = f": {said[:2000]}" if said else ""
        if code is not None and code < 0:
            raise SolverCrash(f"{self._name}: the solver died on {signal_name(-code)}{said}")
        detail = f" (exit code {code})" if code is not None else ""
        raise BackendError(f"{self._name}: {what}{detail}{said}")

    # -- the session ---------------------------------------------------------------------

    def add(self, declarations: Sequence[tuple[str, Sort]], commands: str) -> None:
        text = declarations_text(declarations) + commands
        if not text.endswith("\n"):
            text += "\n"
        self._transcript.append(text)
        self._last = None
        if self._process is None:
            self._ensure_started()  # start now: the solver reads this while we go on
        else:
            self._write_async(text)

    def check(self, assumptions: Sequence[str] = (), timeout: float | None = None) -> CheckResult:
        self._last = None
        self._assumed = {bare(a): a for a in assumptions}
        self.crashed = None
        try:
            self._ensure_started()
            if assumptions:
                self._write(f"(check-sat-assuming ({' '.join(map(quoted, assumptions))}))\n")
            else:
                self._write("(check-sat)\n")
            deadline = None if timeout is None else time.monotonic() + timeout
            answer = self._answer(deadline)
        except TimeoutError:
            self._kill()
            return CheckResult("unknown", "timeout")
        except SolverCrash as crash:
            # no answer, not a bug of ours: unknown, saying which solver died on what signal
            self.crashed = crash.message
            return CheckResult("unknown", crash.message)
        if answer not in _STATUSES:
            self._fail(f"expected sat, unsat or unknown, got {answer[:200]!r}")
        self._last = answer
        if answer != "unknown":
            return CheckResult(answer)  # type: ignore[arg-type]
        return CheckResult("unknown", self._reason_unknown())

    def _reason_unknown(self) -> str:
        self._write("(get-info :reason-unknown)\n")
        try:
            tree = parse(self._answer(time.monotonic() + 5))
        except (BackendError, TimeoutError):
            self._kill()
            return "incomplete"
        words = string_contents(tree[-1]) if isinstance(tree, list) and tree else str(tree)
        if "timeout" in words:
            return "timeout"
        return "incomplete" if words in ("", "unknown") else words

    def values(self, symbols: Sequence[tuple[str, Sort]]) -> dict[str, Value]:
        if self._last != "sat":
            raise BackendError("no model: the last check did not answer sat")
        out: dict[str, Value] = {}
        for first in range(0, len(symbols), _VALUES_PER_REQUEST):
            chunk = symbols[first : first + _VALUES_PER_REQUEST]
            self._write(f"(get-value ({' '.join(quoted(n) for n, _ in chunk)}))\n")
            tree = parse(self._answer())
            if not isinstance(tree, list) or len(tree) != len(chunk):
                self._fail(f"cannot read the answer to get-value: {str(tree)[:200]}")
            for (name, sort), pair in zip(chunk, tree):
                if not isinstance(pair, list) or len(pair) != 2:
                    self._fail(f"cannot read the value of {name}: {pair!r}")
                out[name] = to_value(pair[1], sort)
        return out

    def unsat_assumptions(self) -> list[str]:
        if self._last != "unsat":
            raise BackendError("no unsat assumptions: the last check did not answer unsat")
        if not self._assumed:
            return []
        self._write("(get-unsat-assumptions)\n")
        tree = parse(self._answer())
        if not isinstance(tree, list) or not all(isinstance(t, str) for t in tree):
            self._fail(f"cannot read the answer to get-unsat-assumptions: {tree!r}")
        return [self._assumed.get(bare(t), bare(t)) for t in tree]  # type: ignore[arg-type]

    def close(self) -> None:
        process = self._process
        if process is not None and process.poll() is None:
            try:
                assert process.stdin is not None
                process.stdin.write(b"(exit)\n")
                process.stdin.close()
                process.wait(timeout=0.5)
            except (OSError, subprocess.TimeoutExpired):
                pass
        self._kill()


def _pump(stream: BinaryIO, lines: queue.Queue[str | None]) -> None:
    """Reader thread: the solver's stdout, line by line, then None at end of file."""
    try:
        for raw in iter(stream.readline, b""):
            lines.put(raw.decode(errors="replace"))
    except (OSError, ValueError):
        pass
    finally:
        lines.put(None)
        stream.close()


def _drain(stream: BinaryIO, lines: deque[str]) -> None:
    """Reader thread: the last lines of the solver's stderr, for error messages."""
    try:
        for raw in iter(stream.readline, b""):
            lines.append(raw.decode(errors="replace").strip())
    except (OSError, ValueError):
        pass
    finally:
        stream.close()


def _kill(process: subprocess.Popen[bytes]) -> None:
    if process.poll() is None:
        process.kill()
    process.wait()
    try:
        if process.stdin is not None:
            process.stdin.close()
    except OSError:
        pass
