"""The `portfolio` and `portfolio:A,B,...` backends: several backends race in worker processes.

Each check starts one worker process per member (`python -m cosmop_lang.backends.portfolio`, in
its own session, so no `__main__` guard is needed in the caller) on everything added so far; the
first definite answer (sat/unsat) wins, its name is kept as `winner` (on the session and the
result) and every worker is killed with its whole process group, so solver binaries started by
`smtlib:` members go too. Workers are registered with `procs`, so Ctrl-C, SIGTERM and the exit
end them too, and a worker whose parent is gone ends itself. Sessions keep the text and re-solve
from scratch per check: incremental in behaviour, not in cost.
"""

from __future__ import annotations

import multiprocessing.connection
import os
import pickle
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .. import limits, procs
from ..errors import BackendError, CosmopError, UsageError
from .base import Backend, CheckResult, Session, Sort, Value
from .smtlib_text import bare

#: members of plain `portfolio`, those installed
DEFAULT_MEMBERS = ("z3", "cvc5", "yices")


class PortfolioBackend(Backend):
    deterministic = False

    def __init__(self, members: Sequence[str] | None = None) -> None:
        from .registry import get_backend

        self._explicit = members is not None
        names = list(members) if members is not None else list(DEFAULT_MEMBERS)
        if any(n == "portfolio" or n.startswith("portfolio:") for n in names):
            raise UsageError("a portfolio cannot contain another portfolio")
        if not names:
            raise UsageError("portfolio: needs at least one member, e.g. 'portfolio:z3,yices'")
        self.members = [get_backend(n) for n in names]  # unknown names fail here
        self.name = "portfolio" if members is None else "portfolio:" + ",".join(names)
        self.description = "first definite answer of " + ", ".join(names) + " run in parallel"
        self.logics = frozenset.intersection(*(m.logics for m in self.members))

    def running_members(self) -> list[Backend]:
        """The members a check starts: all of them if named, else the installed defaults."""
        if self._explicit:
            return self.members
        return [m for m in self.members if m.is_installed()]

    def is_installed(self) -> bool:
        if self._explicit:
            return all(m.is_installed() for m in self.members)
        return bool(self.running_members())

    def version(self) -> str | None:
        if not self.is_installed():
            return None
        return "; ".join(f"{m.name} {m.version()}" for m in self.running_members())

    def open(self, logic: str) -> Session:
        if logic not in self.logics:
            raise UsageError(f"the {self.name} backend does not take logic {logic!r}")
        members = [m.name for m in self.running_members()]
        if not members or not self.is_installed():
            missing = [m.name for m in self.members if not m.is_installed()]
            # the user named a solver that is not there: a usage error (exit 2)
            raise UsageError(f"backend {self.name}: not installed here: "
                             + (", ".join(missing) or "any member"),
                             hint="`cosmopc backends` lists the solvers that work here")
        return PortfolioSession(members, logic)


class PortfolioSession(Session):
    def __init__(self, members: list[str], logic: str) -> None:
        self._members = members
        self._logic = logic
        self._declarations: list[tuple[str, Sort]] = []
        self._commands: list[str] = []
        self._answer: dict[str, Any] | None = None
        #: the member whose answer the last check returned
        self.winner: str | None = None

    def add(self, declarations: Sequence[tuple[str, Sort]], commands: str) -> None:
        self._declarations += declarations
        self._commands.append(commands)
        self._answer = None

    def check(self, assumptions: Sequence[str] = (), timeout: float | None = None) -> CheckResult:
        self._answer, self.winner = None, None
        job = (self._logic, self._declarations, "".join(self._commands), list(assumptions), timeout)
        answer = race(self._members, job, timeout)
        self._answer = answer
        self.winner = answer.get("winner")
        return CheckResult(answer["status"], answer.get("reason", ""), winner=self.winner or "")

    def values(self, symbols: Sequence[tuple[str, Sort]]) -> dict[str, Value]:
        if self._answer is None or self._answer["status"] != "sat":
            raise BackendError("no model: the last check did not answer sat")
        known = {bare(n): v for n, v in self._answer["values"].items()}
        try:
            return {name: known[bare(name)] for name, _ in symbols}
        except KeyError as exc:
            raise BackendError(f"symbol {exc.args[0]!r} was never declared") from None

    def unsat_assumptions(self) -> list[str]:
        if self._answer is None or self._answer["status"] != "unsat":
            raise BackendError("no unsat assumptions: the last check did not answer unsat")
        return list(self._answer["core"])

    def close(self) -> None:
        self._answer = None


def race(members: list[str], job: tuple, timeout: float | None) -> dict[str, Any]:
    """Run `job` on every member in its own process; the first sat/unsat answer wins."""
    workers: dict[Any, tuple[str, subprocess.Popen[bytes], Any]] = {}
    outcomes: list[str] = []
    deadline = None if timeout is None else time.monotonic() + timeout + _START_UP
    run = limits.current()
    if run is not None and run.deadline is not None:  # the whole run's --timeout comes first
        deadline = run.deadline if deadline is None else min(deadline, run.deadline)
    try:
        for name in members:
            process, errors = _start_worker(name, job)
            workers[process.stdout] = (name, process, errors)
        pending = list(workers)
        while pending:
            remaining = None if deadline is None else max(0.0, deadline - time.monotonic())
            ready = multiprocessing.connection.wait(pending, timeout=remaining)
            if not ready:
                return {"status": "unknown", "reason": "timeout"}
            for stream in ready:
                pending.remove(stream)
                name, process, errors = workers[stream]
                answer = _read_answer(stream, process, errors)
                if answer["status"] in ("sat", "unsat"):
                    return {**answer, "winner": name}
                outcomes.append(f"{name}: {answer.get('reason') or answer['status']}")
        if all(": error " in o for o in outcomes):
            raise BackendError("every portfolio member failed: " + "; ".join(outcomes))
        reasons = {o.split(": ", 1)[1] for o in outcomes}
        reason = "timeout" if reasons == {"timeout"} else "; ".join(outcomes)
        return {"status": "unknown", "reason": reason}
    finally:
        for _, process, errors in workers.values():
            _kill_group(process)
            errors.close()


#: seconds a worker may take to start Python and import its solver, on top of the timeout
_START_UP = 2.0


def _start_worker(name: str, job: tuple) -> tuple[subprocess.Popen[bytes], Any]:
    """`python -m cosmop_lang.backends.portfolio NAME` in a new session, the job on its stdin."""
    package_root = str(Path(__file__).resolve().parents[2])
    environment = dict(os.environ)
    environment["PYTHONPATH"] = os.pathsep.join(
        p for p in (package_root, environment.get("PYTHONPATH", "")) if p
    )
    errors = tempfile.TemporaryFile()  # noqa: SIM115 - closed by race() with the worker
    try:
        process = subprocess.Popen(
            [sys.executable, "-m", "cosmop_lang.backends.portfolio", name],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=errors, env=environment,
            start_new_session=True,  # its own process group: killed with its solver children
        )
    except OSError as exc:
        errors.close()
        raise BackendError(f"portfolio: cannot start a worker for {name}: {exc}") from exc
    # its own session is out of reach of a terminal's Ctrl-C and of our exit: Ctrl-C, SIGTERM
    # and the exit kill it (and its solver children) through procs
    procs.register(process, group=True)
    assert process.stdin is not None
    try:
        process.stdin.write(pickle.dumps(job))
        process.stdin.close()
    except OSError:
        pass  # it died at once; its missing answer says so
    return process, errors


def _read_answer(stream: Any, process: subprocess.Popen[bytes], errors: Any) -> dict[str, Any]:
    data = stream.read()
    process.wait()
    try:
        answer = pickle.loads(data)
    except Exception:  # noqa: BLE001 - any unreadable answer means the worker died
        errors.seek(0)
        said = errors.read().decode(errors="replace").strip().splitlines()
        detail = said[-1] if said else f"exit code {process.returncode}"
        return {"status": "error", "reason": f"error: the worker died: {detail}"}
    return answer if isinstance(answer, dict) and "status" in answer else {
        "status": "error", "reason": f"error: the worker answered {answer!r}"}


def _kill_group(process: subprocess.Popen[bytes]) -> None:
    """Kill a worker and everything it started (it leads its own process group)."""
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    if process.poll() is None:
        process.kill()
    process.wait()
    procs.unregister(process)
    if process.stdout is not None:
        process.stdout.close()


def solve_job(name: str, job: tuple) -> dict[str, Any]:
    """What a worker does: solve `job` with backend `name`; errors become an answer too."""
    from .registry import get_backend

    logic, declarations, commands, assumptions, timeout = job
    try:
        with get_backend(name).open(logic) as session:
            session.add(declarations, commands)
            result = session.check(assumptions, timeout)
            answer: dict[str, Any] = {"status": result.status, "reason": result.reason}
            if result.status == "sat":
                answer["values"] = session.values(declarations)
            if result.status == "unsat":
                answer["core"] = session.unsat_assumptions() if assumptions else []
    except CosmopError as exc:
        answer = {"status": "error", "reason": f"error {type(exc).__name__}: {exc.message}"}
    except Exception as exc:  # noqa: BLE001 - a worker must always answer, whatever happened
        answer = {"status": "error", "reason": f"error {type(exc).__name__}: {exc}"}
    return answer


def _die_with_parent(member: str) -> None:
    """End this worker and its solver children once the process that started it is gone.

    The parent kills its workers itself; this covers a parent killed outright (SIGKILL, the
    OOM killer). A watcher thread kills the worker's process group, solver binaries included.
    A member that solves in this process (z3, cvc5, pysmt) has no children but may hold the
    interpreter for a whole check (cvc5), so there the kernel kills the worker instead (Linux
    `PR_SET_PDEATHSIG`; it would orphan a binary member's solver, which the watcher reaches).
    """
    from .registry import get_backend
    from .smtlib_pipe import SmtLibBackend

    parent = os.getppid()
    try:
        in_process = not isinstance(get_backend(member), SmtLibBackend)
    except CosmopError:
        in_process = False  # an unknown member: the job's own error says so
    if in_process:
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass  # not Linux: the watcher alone

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.2)
        os.killpg(0, signal.SIGKILL)

    threading.Thread(target=watch, name="cosmop-parent-watch", daemon=True).start()


def _worker_main() -> None:
    """Read a pickled job on stdin, write the pickled answer on stdout (and nothing else there)."""
    _die_with_parent(sys.argv[1])
    answer_stream = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # whatever a solver library prints goes to stderr, not into the answer
    job = pickle.loads(sys.stdin.buffer.read())
    answer_stream.write(pickle.dumps(solve_job(sys.argv[1], job)))
    answer_stream.close()


if __name__ == "__main__":
    _worker_main()
