"""Solver sessions in a forked child process (`cosmop_lang.backends.forked`): `cvc5` and
`pysmt:cvc5`, which keep the GIL during a check, must still end at once on Ctrl-C.

Each session is one child, gone at `close`; it answers incrementally (several adds and checks,
values, unsat assumptions); an interrupt, a timeout, or a child that dies leaves no process
behind, and the next call starts a new child with everything added so far. The failure paths
run on a stand-in session whose check hangs, exits or kills itself in the child.
"""

from __future__ import annotations

import gc
import os
import signal
import threading
import time
from collections.abc import Sequence
from fractions import Fraction

import pytest
from test_backends import child_pids, pigeonhole

from cosmop_lang import procs
from cosmop_lang.backends import forked, get_backend
from cosmop_lang.backends.base import CheckResult, Session, Sort, Value
from cosmop_lang.deep import run_deep
from cosmop_lang.errors import BackendError


def _installed(name: str) -> bool:
    return get_backend(name).is_installed()


FORKED = [pytest.param(name, marks=pytest.mark.skipif(not _installed(name),
                                                      reason=f"{name} is not installed"))
          for name in ("cvc5", "pysmt:cvc5")]
#: what a check may take after an interrupt, and past a time limit (a loaded machine)
PROMPT = 5.0


@pytest.fixture
def no_leftovers():
    before = child_pids()
    yield
    assert child_pids() == before


@pytest.mark.parametrize("backend", FORKED)
def test_a_session_is_one_child_process_gone_at_close(backend: str, no_leftovers) -> None:
    before = child_pids()
    with get_backend(backend).open("QF_LIA") as session:
        assert isinstance(session, forked.ForkedSession)
        assert len(child_pids() - before) == 1
        session.add([("x", "Int")], "(assert (= x 4))\n")
        assert session.check().status == "sat"
    assert child_pids() == before


@pytest.mark.parametrize("backend", FORKED)
def test_several_adds_and_checks_answer_as_in_process(backend: str, no_leftovers) -> None:
    with get_backend(backend).open("QF_LIRA") as session:
        session.add([("x", "Int"), ("r", "Real"), ("a", "Bool"), ("b", "Bool")],
                    "(assert (= (to_real x) (* 2.0 r)))\n(assert (=> a (> x 10)))\n"
                    "(assert (=> b (< r 3.0)))\n")
        assert session.check(["a", "b"]).status == "unsat"
        assert set(session.unsat_assumptions()) == {"a", "b"}
        assert session.check(["b"]).status == "sat"
        values = session.values([("x", "Int"), ("r", "Real"), ("b", "Bool")])
        assert values["b"] is True and type(values["x"]) is int
        assert type(values["r"]) is Fraction and values["r"] * 2 == values["x"] < 6
        session.add([("c", "Bool")], "(assert (=> c (= r 2.5)))\n")
        assert session.check(["c"]).status == "sat"
        assert session.values([("x", "Int"), ("r", "Real")]) == {"x": 5, "r": Fraction(5, 2)}
        assert session.check(["a", "c"]).status == "unsat"
        assert session.unsat_assumptions() and set(session.unsat_assumptions()) <= {"a", "c"}
        with pytest.raises(BackendError, match="no model"):
            session.values([("x", "Int")])


def _hard_check_then_sigint(session: Session) -> threading.Timer:
    """Add a problem that takes cvc5 minutes, and send SIGINT to the main thread in 0.5 s."""
    hard = pigeonhole(10)
    session.add(hard.declarations, hard.body)
    main = threading.main_thread().ident
    assert main is not None
    timer = threading.Timer(0.5, signal.pthread_kill, (main, signal.SIGINT))
    timer.start()
    return timer


@pytest.mark.parametrize("backend", FORKED)
def test_ctrl_c_ends_a_check_at_once_and_the_session_goes_on(backend: str,
                                                             no_leftovers) -> None:
    with get_backend(backend).open("QF_LIA") as session:
        timer = _hard_check_then_sigint(session)
        started = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            session.check((), timeout=120)
        assert time.monotonic() - started < 0.5 + PROMPT
        timer.join()
        # a new child, the problem added again
        session.add([("go", "Bool")], "(assert (=> go (= p0 p1)))\n")
        assert session.check(["go"], timeout=30).status == "unsat"
        assert session.unsat_assumptions() == ["go"]


@pytest.mark.parametrize("backend", FORKED)
def test_ctrl_c_reaches_a_check_on_the_pipeline_thread(backend: str, no_leftovers) -> None:
    """As in cosmopc: the check waits on `deep`'s thread, the main thread gets the signal and
    `procs.kill_all` ends the child; the check on the other thread answers unknown."""
    answers: list[CheckResult] = []
    with get_backend(backend).open("QF_LIA") as session:
        timer = _hard_check_then_sigint(session)
        started = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            run_deep(lambda: answers.append(session.check()))
        assert time.monotonic() - started < 0.5 + PROMPT
        timer.join()
        deadline = time.monotonic() + PROMPT
        while not answers and time.monotonic() < deadline:
            time.sleep(0.01)
        assert [(a.status, a.reason) for a in answers] == [("unknown", "interrupted")]


@pytest.mark.parametrize("backend", FORKED)
def test_the_solvers_own_timeout_still_answers_unknown(backend: str, no_leftovers) -> None:
    with get_backend(backend).open("QF_LIA") as session:
        hard = pigeonhole(10)
        session.add(hard.declarations, hard.body)
        started = time.monotonic()
        result = session.check((), timeout=0.5)
        assert (result.status, result.reason) == ("unknown", "timeout")
        assert time.monotonic() - started < 0.5 + forked.GRACE + PROMPT
        session.add([("go", "Bool")], "(assert (=> go (= p0 p1)))\n")
        assert session.check(["go"], timeout=30).status == "unsat"


@pytest.mark.parametrize("backend", FORKED)
def test_kill_all_ends_an_idle_child_and_the_session_refuses_more(backend: str,
                                                                  no_leftovers) -> None:
    """`procs.kill_all` means cosmopc is ending (Ctrl-C, SIGTERM, exit): no new child."""
    before = child_pids()
    with get_backend(backend).open("QF_LIA") as session:
        session.add([("x", "Int")], "(assert (> x 4))\n")
        assert session.check().status == "sat"
        procs.kill_all()
        assert child_pids() == before
        with pytest.raises(BackendError, match="ended by an interrupt"):
            session.values([("x", "Int")])  # the model went with the child
        with pytest.raises(BackendError, match="ended by an interrupt"):
            session.check()
        assert child_pids() == before


@pytest.mark.parametrize("backend", FORKED)
def test_a_child_that_died_is_replaced_with_everything_added(backend: str,
                                                              no_leftovers) -> None:
    with get_backend(backend).open("QF_LIA") as session:
        session.add([("x", "Int")], "(assert (> x 4))\n")
        session.add([("y", "Int")], "(assert (= y (* 2 x)))\n(assert (< y 12))\n")
        assert session.check().status == "sat"
        worker = session._worker
        assert worker is not None
        os.kill(worker.child.pid, signal.SIGKILL)  # as the OOM killer would
        worker.child.wait()
        assert session.check().status == "sat"
        assert session.values([("x", "Int"), ("y", "Int")]) == {"x": 5, "y": 10}


@pytest.mark.parametrize("backend", FORKED)
def test_a_session_opened_on_a_thread_that_ended_still_works(backend: str,
                                                              no_leftovers) -> None:
    """The child dies with the thread that forked it (PR_SET_PDEATHSIG on Linux); the next
    call from another thread starts a new one."""
    box: list[Session] = []

    def opener() -> None:
        session = get_backend(backend).open("QF_LIA")
        session.add([("x", "Int")], "(assert (= (* 3 x) 12))\n")
        box.append(session)

    thread = threading.Thread(target=opener)
    thread.start()
    thread.join()
    with box[0] as session:
        assert session.check().status == "sat"
        assert session.values([("x", "Int")]) == {"x": 4}


def test_a_dropped_session_ends_its_child(no_leftovers) -> None:
    if not _installed("cvc5"):
        pytest.skip("cvc5 is not installed")
    session = get_backend("cvc5").open("QF_LIA")
    session.add([("x", "Int")], "(assert (= x 1))\n")
    del session
    gc.collect()


def test_without_fork_the_session_is_in_process(monkeypatch: pytest.MonkeyPatch) -> None:
    from cosmop_lang.backends.cvc5_native import Cvc5Session
    from cosmop_lang.backends.pysmt_solvers import PysmtSession

    monkeypatch.setattr(forked, "ENABLED", False)
    for name, kind in (("cvc5", Cvc5Session), ("pysmt:cvc5", PysmtSession)):
        if not _installed(name):
            continue
        with get_backend(name).open("QF_LIA") as session:
            assert type(session) is kind
            session.add([("x", "Int")], "(assert (= x 2))\n")
            assert session.check().status == "sat"
            assert session.values([("x", "Int")]) == {"x": 2}


# ---------------------------------------------------------------------------------------------
# failures, on a stand-in session


class Stand_in(Session):
    """Counts its adds; `check` does what its one assumption says, in the child."""

    def __init__(self) -> None:
        self.added = 0

    def add(self, declarations: Sequence[tuple[str, Sort]], commands: str) -> None:
        if commands == "refuse":
            raise BackendError("refused")
        if commands == "sleep":
            time.sleep(0.3)
        self.added += 1

    def check(self, assumptions: Sequence[str] = (), timeout: float | None = None) -> CheckResult:
        what = assumptions[0] if assumptions else ""
        if what == "hang":
            time.sleep(600)
        elif what == "exit":
            os._exit(3)
        elif what in ("SIGKILL", "SIGTERM", "SIGINT"):
            os.kill(os.getpid(), getattr(signal, what))
            time.sleep(600)
        elif what == "raise":
            raise ValueError("no such thing")
        return CheckResult("sat", f"{self.added} added")

    def values(self, symbols: Sequence[tuple[str, Sort]]) -> dict[str, Value]:
        return {name: Fraction(1, 3) for name, _ in symbols}

    def unsat_assumptions(self) -> list[str]:
        return []

    def close(self) -> None:
        pass


@pytest.fixture
def stand_in(no_leftovers):
    session = forked.ForkedSession(Stand_in, "stand-in")
    session.add([], "one")
    session.add([], "two")
    yield session
    session.close()


def test_a_check_past_its_limit_is_killed_and_answers_unknown(stand_in) -> None:
    started = time.monotonic()
    assert stand_in.check(["hang"], timeout=0.2) == CheckResult("unknown", "timeout")
    assert time.monotonic() - started < 0.2 + forked.GRACE + PROMPT
    with pytest.raises(BackendError, match="no model"):
        stand_in.values([("x", "Real")])
    # a new child with both adds
    assert stand_in.check() == CheckResult("sat", "2 added")
    assert stand_in.values([("x", "Real")]) == {"x": Fraction(1, 3)}


@pytest.mark.parametrize(("how", "said"), [("exit", "exit status 3"),
                                           ("SIGKILL", "killed by SIGKILL")])
def test_a_child_that_dies_is_a_backend_error_naming_how(stand_in, how: str,
                                                         said: str) -> None:
    with pytest.raises(BackendError, match=said):
        stand_in.check([how])
    assert stand_in.check() == CheckResult("sat", "2 added")


@pytest.mark.parametrize("how", ["SIGINT", "SIGTERM"])
def test_a_child_ended_by_an_interrupt_answers_unknown_interrupted(stand_in, how: str) -> None:
    assert stand_in.check([how]) == CheckResult("unknown", "interrupted")
    with pytest.raises(BackendError, match="ended by an interrupt"):
        stand_in.check()


def test_errors_in_the_child_come_back_as_backend_errors(stand_in) -> None:
    with pytest.raises(BackendError, match="stand-in failed: ValueError: no such thing"):
        stand_in.check(["raise"])
    assert stand_in.check() == CheckResult("sat", "2 added")  # the child lives on


def test_an_add_does_not_wait_its_error_comes_with_the_next_answer(stand_in) -> None:
    stand_in.add([], "refuse")
    stand_in.add([], "three")
    with pytest.raises(BackendError, match="refused"):
        stand_in.check()
    assert stand_in.check() == CheckResult("sat", "3 added")
    with pytest.raises(BackendError, match="exit status 3"):
        stand_in.check(["exit"])
    # a new child gets the adds that were not refused
    assert stand_in.check() == CheckResult("sat", "3 added")


def test_a_closed_session_refuses_calls(stand_in) -> None:
    stand_in.close()
    with pytest.raises(BackendError, match="closed"):
        stand_in.check()


def test_many_adds_are_answered_on_the_way_and_given_again_to_a_new_child(stand_in) -> None:
    for _ in range(3 * forked._MOST_PENDING):
        stand_in.add([], "more")
    total = 2 + 3 * forked._MOST_PENDING
    assert stand_in.check() == CheckResult("sat", f"{total} added")
    with pytest.raises(BackendError, match="exit status 3"):
        stand_in.check(["exit"])
    assert stand_in.check() == CheckResult("sat", f"{total} added")


def test_adds_not_answered_when_the_child_dies_are_given_to_the_next(stand_in) -> None:
    stand_in.add([], "sleep")
    stand_in.add([], "four")
    os.kill(stand_in._worker.child.pid, signal.SIGKILL)  # while it sleeps in the first
    with pytest.raises(BackendError, match="killed by SIGKILL"):
        stand_in.check()
    assert stand_in.check() == CheckResult("sat", "4 added")
