"""A solver session in a forked child process, so that Ctrl-C and SIGTERM end a check at once.

Why: cvc5's Python API (the `cvc5` backend, and `pysmt:cvc5` under pysmt) holds the GIL for the
whole of `checkSat`. No Python signal handler runs while it does, so a Ctrl-C or SIGTERM to
`cosmopc solve` was seen only when the check ended: minutes on a hard problem, unless
`--timeout` was given. Here the solver runs in a child process and the parent waits for its
answers with the GIL released, so the main thread's handlers run at once and the child is
simply killed.

How: `ForkedSession(factory)` builds the in-process session (`factory()`, in the parent, so that
every import and the allocation of the empty solver happen there) and forks. The child keeps
that session and serves the calls of the `Session` interface (`add`, `check`, `values`,
`unsat_assumptions`), sent as pickled frames over a pipe, in order; the parent forwards each
call and waits for its answer with `poll`, which lets signal handlers run (PEP 475: they run
before the call is retried). `add` does not wait for its answer: the child reads the commands
while the caller computes the next ones, and an error in them comes with the next answer. On
any exception while it waits (KeyboardInterrupt, SystemExit, an error) the parent kills and
reaps the child. The child is registered with `procs`, so `procs.kill_all` (Ctrl-C, SIGTERM,
exit) kills it from the main thread while the check waits on the pipeline thread. A child
that ends without answering is a `BackendError` naming its exit status or signal; a check it
could not answer because it was interrupted (SIGINT or SIGTERM to the process group, or
`procs.kill_all`) is `unknown (interrupted)`. A check with a time limit that has no answer
`GRACE` seconds past it is killed (`unknown (timeout)`), should the solver overrun its own
limit. One child holds the solver for the whole session, so the session stays incremental:
what the solver learned in one check serves the next (a child forked per check, from a
parent that keeps the state, made `--bound auto` 3 to 5 times slower). The parent keeps the
text of every `add`; the next call after its child is gone (killed at a time limit or on an
interrupt of the caller's own wait, died) starts a new one and adds it all again (the last
check's model and core went with the old child). After a child ended by an interrupt (SIGINT
or SIGTERM to it, `procs.kill_all`) the session refuses further calls: cosmopc is ending, and
a new child could outlive `procs.kill_all`.

Fork in a process with threads (the compiler runs on `cosmop_lang.deep`'s thread, and the main
thread waits for it): the child has only the thread that forked, and a lock another thread
held at the fork stays held in the child for ever. So the child takes no lock another thread
may hold: it calls the solver (every call into cvc5 is made under the GIL, which the forking
thread holds at the fork, so no other thread is inside it), unpickles and pickles plain values
(pickle, the solver and pysmt are imported before the fork; the child imports nothing), runs
the backend's own glue (cvc5's InputParser loop; for `pysmt:cvc5`, pysmt's parser and
converters, plain Python without locks) and reads and writes its pipes with
`os.read`/`os.write`. It never prints, logs or flushes Python's stdio; the garbage collector
is frozen first, so no finalizer of the parent's objects runs in it; every inherited file but
stdio and its two pipes is closed. glibc's `fork` resets its malloc locks in the child; Python
3.11 re-initialises the GIL, the import lock and `threading` after a fork and makes the forking
thread the child's main thread, which then puts SIGINT and SIGTERM back to their defaults (a
terminal's Ctrl-C reaches the whole process group and ends the child on the spot). Every fork
is made by one thread, `_Forker`'s, that lives as long as the process and has the big stack of
`deep`'s thread (the solver runs on it in the child). On Linux the child dies with that thread
(PR_SET_PDEATHSIG), so not even a SIGKILL of cosmopc leaves it running.

Where there is no `os.fork` (not POSIX), backends use their in-process session, as before.
"""
from __future__ import annotations

import gc
import os
import pickle
import queue
import select
import signal
import struct
import sys
import threading
import time
import warnings
import weakref
from collections.abc import Callable, Sequence
from typing import Any

from .. import procs
from ..deep import _STACK_BYTES
from ..errors import BackendError, CosmopError, SolverCrash
from .base import CheckResult, Session, Sort, Value

#: sessions run in a child process (tests may turn it off to compare with in-process ones)
ENABLED = hasattr(os, "fork")
#: seconds past a check's time limit after which the parent kills a child that has not answered
GRACE = 1.0
#: what a child exits with when it could not even report its own failure
_FAILED = 70
_HEADER = struct.Struct("!Q")  # the length of the pickled frame that follows
#: adds sent and not answered after which `add` waits (their answers fill the pipe back)
_MOST_PENDING = 100


class _Interrupted(Exception):
    """The child ended by an interrupt (`ForkedChild.interrupted`) before it answered."""


class _TimedOut(Exception):
    """A check had no answer within its time limit plus `GRACE`; the child was killed."""


class ForkedSession(Session):
    """A `Session` whose solver lives in a forked child process; see the module docstring.

    `add` does not wait: the child reads the commands while the caller goes on (computing the
    next ones), and an error in them is raised by the next call that waits for an answer.
    """

    def __init__(self, factory: Callable[[], Session], what: str) -> None:
        self._factory = factory
        self._what = what
        #: every `add` not refused, to give a new child the same state
        self._added: list[tuple[list[tuple[str, Sort]], str]] = []
        #: the worker that answered the last check (values and cores are asked of it only)
        self._checked: _Worker | None = None
        self._closed = False
        self._worker: _Worker | None = self._start()

    def add(self, declarations: Sequence[tuple[str, Sort]], commands: str) -> None:
        self._checked = None
        entry = (list(declarations), commands)
        worker = self._usable_worker()
        self._added.append(entry)
        self._send_add(worker, entry)

    def check(self, assumptions: Sequence[str] = (), timeout: float | None = None) -> CheckResult:
        self._checked = None
        try:
            status, reason = self._call("check", (list(assumptions), timeout), limit=timeout)
        except _TimedOut:
            return CheckResult("unknown", "timeout")
        except _Interrupted:
            return CheckResult("unknown", "interrupted")
        self._checked = self._worker
        return CheckResult(status, reason)

    def values(self, symbols: Sequence[tuple[str, Sort]]) -> dict[str, Value]:
        if self._checked is None or self._checked is not self._worker:
            raise BackendError("no model: the last check did not answer sat")
        return self._call("values", (list(symbols),))

    def unsat_assumptions(self) -> list[str]:
        if self._checked is None or self._checked is not self._worker:
            raise BackendError("no unsat assumptions: the last check did not answer unsat")
        return self._call("unsat_assumptions", ())

    def close(self) -> None:
        self._closed = True
        self._added.clear()
        self._checked = None
        if self._worker is not None:
            self._worker.stop()
            self._worker = None

    # ---- the child

    def _start(self) -> _Worker:
        return _Worker.fork(self._factory(), self._what)

    def _usable_worker(self) -> _Worker:
        if self._closed:
            raise BackendError(f"{self._what}: the session is closed")
        if self._worker is None or not self._worker.is_usable():
            if self._worker is not None and self._worker.child.interrupted:
                # cosmopc is ending: a new child could outlive procs.kill_all
                raise BackendError(f"{self._what}: the solver's process was ended by an "
                                   "interrupt")
            # gone since the last call (killed, timed out): a new one, given every add again
            if self._worker is not None:
                self._worker.stop()
                self._worker = None
            worker = self._start()
            self._worker = worker
            for entry in list(self._added):
                self._send_add(worker, entry)
        return self._worker

    def _send_add(self, worker: _Worker, entry: tuple[list[tuple[str, Sort]], str]) -> None:
        worker.send("add", entry, entry)
        if len(worker.pending) > _MOST_PENDING:  # the answers would fill their pipe
            self._answer(worker, "add", None)

    def _call(self, name: str, args: tuple, limit: float | None = None) -> Any:
        worker = self._usable_worker()
        worker.send(name, args)
        return self._answer(worker, name, limit)

    def _answer(self, worker: _Worker, name: str, limit: float | None) -> Any:
        """The answers of every add sent, then the answer of `name` (None if it was an add).

        The first error answered is raised once every answer asked for is read, so that the
        next answer read belongs to the next call."""
        try:
            failed: tuple | None = None
            while len(worker.pending) > (0 if name == "add" else 1):
                entry = worker.pending[0]
                answer = worker.receive(None)
                if answer[0] == "error":  # refused: not to be added again to a new child
                    failed = failed or answer
                    self._added = [e for e in self._added if e is not entry]
            answer = ("ok", None) if name == "add" else worker.receive(limit)
        except _Interrupted as exc:
            if name == "check":
                raise
            raise BackendError(f"{self._what}: the solver process was interrupted "
                               f"({exc})") from None
        for outcome in (failed, answer):
            if outcome is not None and outcome[0] == "error":
                _, kind, message = outcome
                if kind == "memory":
                    raise MemoryError(message)
                if kind == "backend":
                    raise BackendError(message)
                raise BackendError(f"{self._what} failed: {message}")
        return answer[1]


class _Worker:
    """One forked child serving a session, the two pipes to it, and the calls it has not
    answered yet."""

    def __init__(self, child: ForkedChild, requests: int, answers: int, what: str) -> None:
        self.child = child
        self.requests = requests
        self.answers = answers
        self.what = what
        self.broken = False
        #: what each call sent and not answered yet was about (the `add` entry, or None)
        self.pending: list[Any] = []
        #: what the child wrote that is not a whole answer yet
        self.buffer = bytearray()
        self._finalizer = weakref.finalize(self, _stop, child, requests, answers)

    @classmethod
    def fork(cls, local: Session, what: str) -> _Worker:
        prctl = _pdeathsig_setter()
        parent = os.getpid()
        request_read, request_write = os.pipe()  # not inherited by programs started later
        answer_read, answer_write = os.pipe()

        def in_child() -> None:  # pragma: no cover - coverage cannot follow os._exit
            os.close(request_write)
            os.close(answer_read)
            _serve(local, request_read, answer_write, parent, prctl)

        try:
            child = _FORKER.fork(in_child)
        except BaseException as exc:
            for fd in (request_read, request_write, answer_read, answer_write):
                os.close(fd)
            local.close()
            if isinstance(exc, OSError):
                raise BackendError(f"{what}: cannot start the solver's process: {exc}") from exc
            raise
        finally:
            del in_child  # the parent's copy of `local` goes now
        os.close(request_read)
        os.close(answer_write)
        return cls(child, request_write, answer_read, what)

    def is_usable(self) -> bool:
        return not self.broken and self.child.is_alive()

    def send(self, name: str, args: tuple, about: Any = None) -> None:
        """Send one call; its answer is for `receive`, after those of the calls before it."""
        self.pending.append(about)
        frame = pickle.dumps((name, args), protocol=pickle.HIGHEST_PROTOCOL)
        try:
            _write_all(self.requests, _HEADER.pack(len(frame)) + frame)
        except BrokenPipeError:
            pass  # it is gone: `receive` says how
        except BaseException:
            self.broken = True
            self.child.kill(ours=True)
            raise

    def receive(self, limit: float | None) -> tuple:
        """The answer of the oldest call not answered yet: `("ok", value)` or
        `("error", kind, message)`. When none comes the child is killed: `_TimedOut` past
        `limit` seconds (and `GRACE`), `_Interrupted`, or a `BackendError` saying how it died."""
        self.pending.pop(0)
        try:
            return self._receive(None if limit is None else limit + GRACE)
        except BaseException:
            self.broken = True
            self.child.kill(ours=True)
            raise

    def _receive(self, limit: float | None) -> tuple:
        """The next answer frame; `_TimedOut` when nothing of it came within `limit` s."""
        deadline = None if limit is None else time.monotonic() + limit
        poller = select.poll()
        poller.register(self.answers, select.POLLIN)
        data = self.buffer
        started = len(data)
        while True:
            frame = _frame(data)
            if frame is not None:
                return frame
            wait = 0.1
            if deadline is not None and not data:
                wait = max(0.0, min(wait, deadline - time.monotonic()))
            if poller.poll(int(wait * 1000)):
                chunk = os.read(self.answers, 1 << 20)
                if not chunk:
                    self._died()
                data += chunk
                continue
            if not self.child.is_alive():
                # ended, yet its pipe is still open: a process forked since holds the write
                # end. What it wrote is already there.
                while poller.poll(0):
                    chunk = os.read(self.answers, 1 << 20)
                    if not chunk:
                        break
                    data += chunk
                if _frame(data, peek=True) is None:
                    self._died()
                continue
            if deadline is not None and len(data) == started == 0 \
                    and time.monotonic() >= deadline:
                raise _TimedOut

    def _died(self) -> None:
        self.broken = True
        self.child.wait()
        if self.child.interrupted:
            raise _Interrupted(self.child.describe())
        if self.child.signal is not None and not self.child.killed:
            raise SolverCrash(f"{self.what}: the solver's process died without an answer "
                              f"({self.child.describe()})")
        raise BackendError(f"{self.what}: the solver's process ended without an answer "
                           f"({self.child.describe()})")

    def stop(self) -> None:
        self.broken = True
        self._finalizer()


def _stop(child: ForkedChild, requests: int, answers: int) -> None:
    """Kill and reap a worker's child and close its pipes (also when a session is dropped)."""
    child.kill(ours=True)
    for fd in (requests, answers):
        try:
            os.close(fd)
        except OSError:
            pass
    child.wait()
    procs.unregister(child)


class ForkedChild:
    """A forked child process as `procs.kill_all` handles a `multiprocessing.Process`.

    Reaping and killing share a lock, so a pid is never signalled once it has been reaped
    (when it could already belong to another process).
    """

    def __init__(self, pid: int) -> None:
        self.pid = pid
        #: the wait status once reaped (-1: reaped by someone else, status unknown)
        self.status: int | None = None
        #: killed before it ended by itself: by this module (`ours`), or by `procs.kill_all`
        self.killed = False
        self.killed_by_procs = False
        self._lock = threading.Lock()

    def poll(self) -> int | None:
        with self._lock:
            if self.status is None:
                try:
                    pid, status = os.waitpid(self.pid, os.WNOHANG)
                except ChildProcessError:  # SIGCHLD ignored: the kernel reaped it
                    pid, status = self.pid, -1
                if pid:
                    self.status = status
            return self.status

    def is_alive(self) -> bool:
        return self.poll() is None

    def kill(self, *, ours: bool = False) -> None:
        """SIGKILL, unless it is reaped already. `procs.kill_all` calls it without `ours`."""
        with self._lock:
            if self.status is None:
                self.killed = True
                self.killed_by_procs = self.killed_by_procs or not ours
                try:
                    os.kill(self.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass

    def wait(self) -> int:
        """Reap it, blocking: only for a child that is ending (killed, or its pipe closed)."""
        with self._lock:
            if self.status is None:
                try:
                    self.status = os.waitpid(self.pid, 0)[1]
                except ChildProcessError:
                    self.status = -1
            return self.status

    def join(self, timeout: float | None = None) -> None:
        deadline = None if timeout is None else time.monotonic() + timeout
        pause = 0.0002
        while self.poll() is None:
            if deadline is not None and time.monotonic() >= deadline:
                return
            time.sleep(pause)
            pause = min(2 * pause, 0.01)

    @property
    def interrupted(self) -> bool:
        """Ended by an interrupt: SIGINT or SIGTERM (a Ctrl-C to the process group), or
        `procs.kill_all` (Ctrl-C, SIGTERM or the exit of cosmopc)."""
        return self.killed_by_procs or self.signal in (signal.SIGINT, signal.SIGTERM)

    @property
    def signal(self) -> int | None:
        """The signal that ended it, if one did."""
        if self.status is None or self.status < 0 or not os.WIFSIGNALED(self.status):
            return None
        return os.WTERMSIG(self.status)

    def describe(self) -> str:
        if self.status is None:
            return "still running"
        if self.status < 0:
            return "exit status unknown"
        number = self.signal
        if number is None:
            return f"exit status {os.WEXITSTATUS(self.status)}"
        try:
            name = signal.Signals(number).name
        except ValueError:
            name = f"signal {number}"
        if self.killed_by_procs:
            return f"killed by {name} on an interrupt"
        if self.killed:
            return f"killed by {name}, on purpose"
        return f"killed by {name}" + (" (out of memory?)" if name == "SIGKILL" else "")


class _Forker:
    """The one thread that makes every fork of this process, and lives as long as it does.

    The child dies with the thread that forked it (PR_SET_PDEATHSIG is about a thread, not a
    process), and a session may outlive the thread that opened it. This thread also has the
    big stack of `cosmop_lang.deep`'s, which the solver in the child runs on: as deep a
    formula as the pipeline handles in-process.
    """

    def __init__(self) -> None:
        self._jobs: queue.SimpleQueue[tuple[Callable[[], None], dict[str, Any],
                                            threading.Event]] = queue.SimpleQueue()
        self._lock = threading.Lock()
        #: the process whose thread it is (a fork of this process has no such thread)
        self._owner = 0

    def fork(self, in_child: Callable[[], None]) -> ForkedChild:
        """Fork on this thread; the child runs `in_child` (never returning). The child comes
        back registered with `procs` (by this thread, where no signal handler interrupts)."""
        self._start()
        box: dict[str, Any] = {}
        done = threading.Event()
        self._jobs.put((in_child, box, done))
        try:
            while not done.wait(0.05):
                pass
        except BaseException:
            done.wait()  # a fork takes milliseconds: end the child made meanwhile
            if "child" in box:
                box["child"].kill(ours=True)
                box["child"].wait()
                procs.unregister(box["child"])
            raise
        if "error" in box:
            raise box["error"]
        return box["child"]

    def _start(self) -> None:
        with self._lock:
            if self._owner == os.getpid():
                return
            old_size = threading.stack_size()
            try:
                try:
                    threading.stack_size(_STACK_BYTES)
                except (ValueError, RuntimeError):
                    pass  # the platform's default stack
                thread = threading.Thread(target=self._loop, name="cosmop-forker", daemon=True)
                thread.start()
            finally:
                threading.stack_size(old_size)
            self._owner = os.getpid()

    def _loop(self) -> None:
        while True:
            in_child, box, done = self._jobs.get()
            try:
                with warnings.catch_warnings():
                    # Python 3.12+ warns about fork in a process with threads: see the docstring
                    warnings.simplefilter("ignore", DeprecationWarning)
                    pid = os.fork()
                if pid == 0:  # pragma: no cover - the child
                    try:
                        in_child()
                    finally:
                        os._exit(_FAILED)
                box["child"] = ForkedChild(pid)
                procs.register(box["child"])
            except BaseException as exc:  # noqa: BLE001 - handed to the caller
                box["error"] = exc
            done.set()
            del in_child, box, done  # the parent's copy of the session goes now


_FORKER = _Forker()


# ---- the child's side


def _serve(local: Session, requests: int, answers: int, parent: int,
           prctl: Callable[[int, int], Any] | None) -> None:  # pragma: no cover - in the child
    """The forked child: answer calls on `local` until the parent closes the pipe (or dies).
    Never returns."""
    code = 0
    try:
        gc.freeze()
        _close_other_files(requests, answers)
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        try:
            signal.set_wakeup_fd(-1)  # an event loop's, which the parent's signals write to
        except ValueError:
            pass
        if prctl is not None:
            prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        if os.getppid() != parent:  # the parent died before that took effect
            os._exit(_FAILED)
        while True:
            frame = _read_frame(requests)
            if frame is None:
                break
            name, args = pickle.loads(frame)
            try:
                answer: tuple = ("ok", _perform(local, name, args))
            except MemoryError:
                answer = ("error", "memory", "out of memory")
            except CosmopError as exc:
                answer = ("error", "backend", exc.message)
            except Exception as exc:  # noqa: BLE001 - every failure is an answer
                answer = ("error", "other", f"{type(exc).__name__}: {exc}")
            frame = pickle.dumps(answer, protocol=pickle.HIGHEST_PROTOCOL)
            _write_all(answers, _HEADER.pack(len(frame)) + frame)
    except BaseException:  # noqa: BLE001 - the parent reads a missing answer
        code = _FAILED
    finally:
        os._exit(code)


def _close_other_files(*keep: int) -> None:
    """Close every inherited file but stdio and `keep`: the pipes of other sessions' children,
    a portfolio worker's answer pipe, a solver's stdin must see their end when their owner
    closes them, not when this child ends."""
    start = 3
    for fd in sorted(keep):
        os.closerange(start, fd)
        start = fd + 1
    os.closerange(start, max(start, os.sysconf("SC_OPEN_MAX")))


def _perform(local: Session, name: str, args: tuple) -> Any:
    if name == "check":
        result = local.check(*args)
        return result.status, result.reason
    if name == "add":
        local.add(*args)
        return None
    if name == "values":
        return local.values(*args)
    if name == "unsat_assumptions":
        return local.unsat_assumptions()
    raise BackendError(f"unknown call {name!r}")


def _frame(data: bytearray, *, peek: bool = False) -> tuple | None:
    """The first whole frame of `data`, unpickled and taken out of it (left in if `peek`)."""
    if len(data) < _HEADER.size:
        return None
    size = _HEADER.size + _HEADER.unpack_from(data)[0]
    if len(data) < size:
        return None
    if peek:
        return ()
    frame = pickle.loads(bytes(data[_HEADER.size:size]))
    del data[:size]
    return frame


def _read_frame(fd: int) -> bytes | None:
    """One length-prefixed frame, or None at the end of the pipe."""
    header = _read_exactly(fd, _HEADER.size)
    if header is None:
        return None
    return _read_exactly(fd, _HEADER.unpack(header)[0])


def _read_exactly(fd: int, size: int) -> bytes | None:
    chunks = bytearray()
    while len(chunks) < size:
        chunk = os.read(fd, min(size - len(chunks), 1 << 20))
        if not chunk:
            return None
        chunks += chunk
    return bytes(chunks)


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


_prctl: list[Callable[[int, int], Any] | None] = []


def _pdeathsig_setter() -> Callable[[int, int], Any] | None:
    """libc's `prctl` on Linux, looked up before any fork (dlopen is not for a forked child)."""
    if not _prctl:
        function = None
        if sys.platform.startswith("linux"):
            try:
                import ctypes

                function = ctypes.CDLL(None, use_errno=True).prctl
            except (OSError, AttributeError):
                function = None
        _prctl.append(function)
    return _prctl[0]
