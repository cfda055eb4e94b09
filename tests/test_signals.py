"""SIGINT and SIGTERM end a running `cosmopc solve` cleanly, on every kind of backend.

`cosmopc solve` runs as a real subprocess, in its own session, on a pigeonhole problem in
integers (11 pigeons, 10 holes: no backend answers it within minutes). Once it is solving, it
gets SIGINT or SIGTERM, sent to the process (`kill -INT PID`) or to its whole process group (a
terminal's Ctrl-C). It must exit 3 (the table's "unknown": `cosmopc: interrupted`, or z3's own
`unknown (interrupted)`), print no traceback, and leave no process behind: every descendant seen
while it ran (tracked from /proc, or psutil when installed, through new sessions too: portfolio
workers start their own; the forked child that holds a cvc5 session) must be gone a second
after it exits. Whatever a test finds still running, it kills by pid afterwards.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

#: holes; pigeons = HOLES + 1
HOLES = 10
#: seconds a signalled cosmopc may take to exit, and then its children to be gone
GRACE = 10.0
LINGER = 1.0
#: longest wait for a run to reach its solver
START_LIMIT = 60.0


def pigeonhole(holes: int) -> str:
    pigeons = ", ".join(f"p{i}" for i in range(holes + 1))
    return (f"// {holes + 1} pigeons, {holes} holes: unsat, and hard for every backend\n"
            f"set P = {{{pigeons}}}\nvar h[P]: int\nbound 0\n"
            f"spec forall i in P: 1 <= h[i] <= {holes}\n"
            "spec forall i in P: forall j in P: i != j -> h[i] != h[j]\n")


@pytest.fixture(scope="module")
def hard_spec(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("signals") / "pigeonhole.cltl"
    path.write_text(pigeonhole(HOLES), encoding="utf-8")
    return path


def installed(name: str) -> bool:
    from cosmop_lang.backends.registry import get_backend

    try:
        return get_backend(name).is_installed()
    except Exception:  # noqa: BLE001 - an unknown or broken backend is not installed
        return False


# ---------------------------------------------------------------------------------------------
# processes, from /proc (psutil is not needed)


@dataclass(frozen=True)
class Proc:
    pid: int
    ppid: int
    pgid: int
    state: str
    #: clock ticks after boot: with the pid, tells a process from a later one given its pid
    start: int
    name: str


def processes() -> dict[int, Proc]:
    """Every process now running (or a zombie), from /proc/PID/stat."""
    try:
        import psutil
    except ImportError:
        psutil = None
    out: dict[int, Proc] = {}
    if psutil is not None:
        for p in psutil.process_iter(["pid", "ppid", "status", "create_time", "name"]):
            try:
                out[p.pid] = Proc(p.pid, p.info["ppid"], os.getpgid(p.pid),
                                  "Z" if p.info["status"] == psutil.STATUS_ZOMBIE else "R",
                                  int(p.info["create_time"] * 100), p.info["name"])
            except (psutil.Error, OSError):
                continue
        return out
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        name = stat[stat.index("(") + 1 : stat.rindex(")")]
        fields = stat[stat.rindex(")") + 2 :].split()
        out[int(entry)] = Proc(int(entry), int(fields[1]), int(fields[2]), fields[0],
                               int(fields[19]), name)
    return out


def descendants(pid: int, table: dict[int, Proc]) -> list[Proc]:
    children: dict[int, list[int]] = {}
    for p in table.values():
        children.setdefault(p.ppid, []).append(p.pid)
    out, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.append(table[child])
            todo.append(child)
    return out


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process so far (0 once it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@dataclass
class Run:
    """One `cosmopc` subprocess and every descendant it was seen with."""

    process: subprocess.Popen[str]
    seen: dict[tuple[int, int], Proc] = field(default_factory=dict)

    @property
    def pid(self) -> int:
        return self.process.pid

    def look(self) -> list[Proc]:
        table = processes()
        found = descendants(self.pid, table)
        # its own group too: anything started in it, even if re-parented since
        found += [p for p in table.values() if p.pgid == self.pid and p.pid != self.pid]
        for p in found:
            self.seen[(p.pid, p.start)] = p
        return found

    def wait_for(self, ready, limit: float = START_LIMIT) -> None:
        """Watch the process until `ready(run)`; fail if it exits or the limit passes first."""
        deadline = time.monotonic() + limit
        while time.monotonic() < deadline:
            self.look()
            if self.process.poll() is not None:
                out, err = self.process.communicate()
                pytest.fail(f"cosmopc ended before the signal: exit {self.process.returncode}\n"
                            f"{out}\n{err}")
            if ready(self):
                return
            time.sleep(0.05)
        pytest.fail(f"cosmopc did not reach its solver within {limit} s")

    def wait_exit(self, limit: float) -> bool:
        deadline = time.monotonic() + limit
        while time.monotonic() < deadline:
            self.look()
            if self.process.poll() is not None:
                return True
            time.sleep(0.05)
        return self.process.poll() is not None

    def still_running(self) -> list[Proc]:
        """Those seen that still run (same pid, same start time, not a zombie)."""
        table = processes()
        return [p for key, p in self.seen.items()
                if p.pid in table and table[p.pid].start == p.start and table[p.pid].state != "Z"]

    def kill_everything(self) -> None:
        """Clean up after a failure: SIGKILL this process and whatever it left, by pid."""
        for p in [*self.still_running()]:
            try:
                os.kill(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if self.process.poll() is None:
            self.process.kill()
        try:
            self.process.communicate(timeout=10)
        except (subprocess.TimeoutExpired, ValueError):
            pass


@pytest.fixture
def start() -> Iterator:
    runs: list[Run] = []

    def launch(*args: str | Path, python: tuple[str, ...] = ()) -> Run:
        env = dict(os.environ)
        env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
        env.pop("COSMOP_DEBUG", None)
        process = subprocess.Popen(
            [sys.executable, *python, "-m", "cosmop_lang.cli", *map(str, args)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
            start_new_session=True,  # its own group, as a shell job would be
        )
        run = Run(process)
        runs.append(run)
        return run

    yield launch
    for run in runs:
        run.kill_everything()


# ---------------------------------------------------------------------------------------------
# when is it solving?


def _compile_cpu(spec: Path) -> float:
    """CPU seconds a whole `cosmopc compile` of the spec takes (start-up included)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    before = os.times()
    subprocess.run([sys.executable, "-m", "cosmop_lang.cli", "compile", str(spec), "-o",
                    os.devnull], env=env, check=True, capture_output=True, timeout=120)
    after = os.times()
    return (after.children_user - before.children_user) + (after.children_system
                                                           - before.children_system)


@pytest.fixture(scope="module")
def solving_cpu(hard_spec: Path) -> float:
    """CPU time past which an in-process solve is surely inside the solver."""
    return 1.5 * _compile_cpu(hard_spec) + 1.0


#: backends whose session is a forked child of cosmopc (cosmop_lang.backends.forked)
FORKED = ("cvc5", "pysmt:cvc5")
#: what shows that a run is solving: its solver processes, by name
SOLVER_CHILDREN = {
    "smtlib:z3 -in": ("z3",),
    "yices": ("yices-smt2",),
    "portfolio": ("z3", "cvc5", "yices-smt2"),  # a worker per member: python, and yices-smt2
}


def solving(backend: str, cpu: float):
    if backend == "portfolio":
        # a worker per member (Python processes), yices' binary below one of them, and the
        # in-process members (workers with no child) busy for a while
        def ready(run: Run) -> bool:
            found = run.look()
            workers = [p for p in found if p.ppid == run.pid]
            parents = {p.ppid for p in found}
            busy = all(cpu_seconds(p.pid) > 0.5 for p in workers if p.pid not in parents)
            return len(workers) >= 3 and any(p.name == "yices-smt2" for p in found) and busy
        return ready
    if backend in FORKED:
        # the session's child, past reading the (small) problem: busy in the check
        return lambda run: any(p.ppid == run.pid and cpu_seconds(p.pid) > 0.5
                               for p in run.look())
    names = SOLVER_CHILDREN.get(backend)
    if names is not None:
        return lambda run: any(p.name in names for p in run.look())
    return lambda run: cpu_seconds(run.pid) > cpu


# ---------------------------------------------------------------------------------------------
# the contract


def assert_ended_cleanly(run: Run, how: str) -> None:
    ended = run.wait_exit(GRACE)
    assert ended, f"cosmopc still runs {GRACE} s after {how}"
    out, err = run.process.communicate(timeout=10)
    time.sleep(LINGER)
    left = run.still_running()
    assert "Traceback" not in err, err
    assert run.process.returncode == 3, (run.process.returncode, out, err)
    assert "cosmopc: interrupted" in err or out.startswith("unknown (interrupted)"), (out, err)
    assert not left, f"left running after {how}: " + ", ".join(f"{p.pid} {p.name}" for p in left)


SIGNALS = [pytest.param(signal.SIGINT, id="SIGINT"), pytest.param(signal.SIGTERM, id="SIGTERM")]
#: the same, SIGTERM only in the slow run (for backends whose checks are slow to set up)
SIGNALS_SLOW_TERM = [SIGNALS[0], pytest.param(signal.SIGTERM, id="SIGTERM", marks=pytest.mark.slow)]


def _backend(name: str, *marks) -> object:
    skip = pytest.mark.skipif(not installed(name), reason=f"backend {name} is not installed")
    return pytest.param(name, id=name.replace(" ", "_"), marks=[skip, *marks])


BACKENDS = [
    _backend("z3"),
    _backend("smtlib:z3 -in"),
    _backend("yices"),
    _backend("portfolio"),
]
#: those that keep the GIL during a check, so their session is a forked child
FORKED_BACKENDS = [_backend("cvc5"), _backend("pysmt:cvc5")]


@pytest.mark.parametrize("sig", SIGNALS)
@pytest.mark.parametrize("backend", BACKENDS)
def test_a_signal_to_the_process_ends_solve_cleanly(backend: str, sig: signal.Signals,
                                                    start, hard_spec: Path,
                                                    solving_cpu: float) -> None:
    run = start("solve", hard_spec, "--backend", backend)
    run.wait_for(solving(backend, solving_cpu))
    os.kill(run.pid, sig)
    assert_ended_cleanly(run, f"{sig.name} to cosmopc")


@pytest.mark.slow
@pytest.mark.parametrize("sig", SIGNALS)
@pytest.mark.parametrize("backend", BACKENDS + FORKED_BACKENDS)
def test_a_signal_to_the_process_group_ends_solve_cleanly(backend: str, sig: signal.Signals,
                                                          start, hard_spec: Path,
                                                          solving_cpu: float) -> None:
    """As a terminal's Ctrl-C: the solver children in the group get the signal too."""
    run = start("solve", hard_spec, "--backend", backend)
    run.wait_for(solving(backend, solving_cpu))
    os.killpg(run.pid, sig)
    assert_ended_cleanly(run, f"{sig.name} to cosmopc's process group")


def test_ctrl_c_to_the_group_ends_a_pipe_backend_cleanly(start, hard_spec: Path) -> None:
    run = start("solve", hard_spec, "--backend", "yices")
    run.wait_for(solving("yices", 0))
    os.killpg(run.pid, signal.SIGINT)
    assert_ended_cleanly(run, "SIGINT to cosmopc's process group")


@pytest.mark.parametrize("backend", FORKED_BACKENDS)
def test_cvc5_without_a_timeout_ends_on_sigint(backend: str, start, hard_spec: Path,
                                               solving_cpu: float) -> None:
    """cvc5 keeps the GIL for a whole check; the check runs in a forked child, so the signal is
    seen at once, and the child is killed (cosmop_lang.backends.forked)."""
    run = start("solve", hard_spec, "--backend", backend)
    run.wait_for(solving(backend, solving_cpu))
    os.kill(run.pid, signal.SIGINT)
    assert_ended_cleanly(run, f"SIGINT to cosmopc ({backend})")


@pytest.mark.parametrize("backend", [_backend("cvc5"), _backend("pysmt:cvc5", pytest.mark.slow)])
def test_cvc5_without_a_timeout_ends_on_sigterm(backend: str, start, hard_spec: Path,
                                                solving_cpu: float) -> None:
    run = start("solve", hard_spec, "--backend", backend)
    run.wait_for(solving(backend, solving_cpu))
    os.kill(run.pid, signal.SIGTERM)
    assert_ended_cleanly(run, f"SIGTERM to cosmopc ({backend})")


@pytest.mark.skipif(not installed("cvc5"), reason="backend cvc5 is not installed")
@pytest.mark.parametrize("sig", SIGNALS_SLOW_TERM)
def test_cvc5_with_a_timeout_ends_on_a_signal_long_before_it(sig: signal.Signals, start,
                                                             hard_spec: Path,
                                                             solving_cpu: float) -> None:
    """The signal, not the timeout, ends the check (it once had to wait for the timeout)."""
    timeout = 120.0
    run = start("solve", hard_spec, "--backend", "cvc5", "--timeout", str(timeout))
    run.wait_for(solving("cvc5", solving_cpu))
    os.kill(run.pid, sig)
    sent = time.monotonic()
    assert run.wait_exit(GRACE), f"cvc5 still runs {GRACE} s after {sig.name}"
    assert time.monotonic() - sent < GRACE
    assert_ended_cleanly(run, f"{sig.name} to cosmopc (cvc5, --timeout {timeout})")


@pytest.mark.skipif(not installed("pysmt:yices"), reason="backend pysmt:yices is not installed")
@pytest.mark.parametrize("sig", SIGNALS_SLOW_TERM)
def test_pysmt_yices_ends_cleanly_on_a_signal(sig: signal.Signals, start, hard_spec: Path,
                                              solving_cpu: float) -> None:
    run = start("solve", hard_spec, "--backend", "pysmt:yices")
    run.wait_for(solving("pysmt:yices", solving_cpu))
    os.kill(run.pid, sig)
    assert_ended_cleanly(run, f"{sig.name} to cosmopc (pysmt:yices)")


@pytest.mark.skipif(not installed("pysmt:z3"), reason="backend pysmt:z3 is not installed")
def test_pysmt_z3_ends_cleanly_on_sigterm(start, hard_spec: Path, solving_cpu: float) -> None:
    run = start("solve", hard_spec, "--backend", "pysmt:z3")
    run.wait_for(solving("pysmt:z3", solving_cpu))
    os.kill(run.pid, signal.SIGTERM)
    assert_ended_cleanly(run, "SIGTERM to cosmopc (pysmt:z3)")


def test_sigint_during_start_up_is_clean(start, hard_spec: Path) -> None:
    """Ctrl-C while cosmopc imports and parses its arguments. The delays count from the moment
    cli.py starts to run (seen in `-X importtime`'s report of its first import): before that,
    Python itself is starting (site, runpy), where no program can catch a Ctrl-C, and a loaded
    machine can stretch that past any fixed delay."""
    outcomes = []
    for delay in (0.02, 0.05, 0.1, 0.2, 0.4):
        run = start("solve", hard_spec, "--backend", "z3", python=("-X", "importtime"))
        assert run.process.stderr is not None
        for line in run.process.stderr:
            if line.rstrip().endswith("| cosmop_lang.exitcodes"):
                break
        # keep reading: -X importtime writes tens of kB more, and a child blocked on a full
        # stderr pipe can neither finish importing nor exit
        rest: list[str] = []
        drain = threading.Thread(target=rest.extend, args=(run.process.stderr,), daemon=True)
        drain.start()
        time.sleep(delay)
        run.process.send_signal(signal.SIGINT)
        assert run.wait_exit(GRACE)
        drain.join(10)
        err = "".join(rest)
        outcomes.append((delay, run.process.returncode, "Traceback" in err))
    assert all(code == 3 and not traceback for _, code, traceback in outcomes), outcomes


def test_the_process_table_sees_this_test_and_its_children() -> None:
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"],
                             start_new_session=True)
    try:
        table = processes()
        assert os.getpid() in table
        assert child.pid in {p.pid for p in descendants(os.getpid(), table)}
        assert table[child.pid].pgid == child.pid
    finally:
        child.kill()
        child.wait()
