"""The yices backend's rescue: a check whose integer branch and bound runs away goes to z3.

yices-smt2 2.6.5 rounds for ever on docs/quirks/yices-lira-hang.smt2 (and the spec it came from,
yices-lira-hang.cltl) and on yices-prim-hang.cltl. The default backend must answer them without
a `--timeout`; each test has its own generous safety limit, so a regression fails instead of
hanging the suite.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import threading
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest

from cosmop_lang.backends import get_backend
from cosmop_lang.backends.base import Sort
from cosmop_lang.backends.registry import default_backend
from cosmop_lang.backends.yices_binary import (
    _PROGRESS,
    BRANCH_AND_BOUND_ROUNDS,
    WatchedYicesSession,
    yices_smt2_path,
)

ROOT = Path(__file__).resolve().parents[1]
QUIRK = ROOT / "docs" / "quirks" / "yices-lira-hang.smt2"
QUIRK_SPEC = ROOT / "docs" / "quirks" / "yices-lira-hang.cltl"
PRIM_SPEC = ROOT / "docs" / "quirks" / "yices-prim-hang.cltl"
#: seconds before a test gives up on an answer the rescue gives in well under one
SAFETY = 60.0

pytestmark = pytest.mark.skipif(not get_backend("yices").is_installed() or
                                not get_backend("z3").is_installed(),
                                reason="needs yices-smt2 and z3")


def quirk_problem() -> tuple[list[tuple[str, Sort]], str]:
    text = QUIRK.read_text(encoding="utf-8")
    declarations = [(n, s) for n, s in re.findall(r"\(declare-fun (\S+) \(\) (\w+)\)", text)]
    body = "".join(line + "\n" for line in text.splitlines()
                   if line.startswith(("(define-fun", "(assert")))
    return declarations, body  # type: ignore[return-value]


def within(seconds: float, session: Any, work: Callable[[], Any]) -> Any:
    """`work()`, or a failure after `seconds`: then the session (and its solver) is closed."""
    out: dict[str, Any] = {}

    def run() -> None:
        try:
            out["value"] = work()
        except BaseException as exc:  # noqa: BLE001 - handed to the test thread
            out["error"] = exc

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(seconds)
    if thread.is_alive():
        session.close()  # kills yices-smt2: the check ends with an error
        thread.join(10)
        pytest.fail(f"no answer within {seconds} s")
    if "error" in out:
        raise out["error"]
    return out["value"]


def test_the_default_backend_answers_the_quirk_without_a_timeout() -> None:
    assert default_backend() == "yices"
    declarations, body = quirk_problem()
    models = []
    for _ in range(2):  # the same answer and model on every run
        with get_backend("yices").open("QF_LIRA") as session:
            session.add(declarations, body)
            result = within(SAFETY, session, lambda s=session: s.check())
            assert (result.status, result.winner, session.winner) == ("sat", "z3", "z3")
            models.append(session.values(declarations))
    assert models[0] == models[1]
    model = models[0]
    # the problem's own conditions, checked on the model: the m@k bounds and F p
    assert all(0 <= model[f"m@{k}"] <= 2 for k in range(3))
    assert any(model[f"p@{k}"] for k in range(3))
    assert all(isinstance(model[f"r@{k}"], Fraction) for k in range(3))


def test_the_rescued_session_goes_on_with_z3() -> None:
    declarations, body = quirk_problem()
    with get_backend("yices").open("QF_LIRA") as session:
        session.add(declarations, body)
        assert within(SAFETY, session, session.check).status == "sat"
        session.add([("go", "Bool"), ("stop", "Bool")],
                     "(assert (=> go (> c@0 5)))\n(assert (=> stop (< c@0 3)))\n")
        result = session.check(["go", "stop"], 30)
        assert (result.status, result.winner) == ("unsat", "z3")
        assert set(session.unsat_assumptions()) == {"go", "stop"}
        result = session.check(["go"], 30)
        assert result.status == "sat" and session.values([("c@0", "Int")])["c@0"] > 5


def cosmopc(*args: str | Path, timeout: float) -> subprocess.CompletedProcess[str]:
    """`cosmopc ARGS` in its own process group, all of which is killed after `timeout`."""
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    env.pop("COSMOP_DEBUG", None)
    process = subprocess.Popen([sys.executable, "-m", "cosmop_lang.cli", *map(str, args)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env=env, start_new_session=True)
    try:
        stdout, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)  # cosmopc and the yices-smt2 it started
        process.communicate()
        pytest.fail(f"cosmopc {' '.join(map(str, args))}: no answer within {timeout} s")
    return subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)


@pytest.mark.parametrize("spec, bound", [(QUIRK_SPEC, 2), (PRIM_SPEC, 3)],
                         ids=["frame", "primitives"])
def test_cosmopc_solve_answers_the_quirk_specs_and_says_who_answered(spec: Path,
                                                                     bound: int) -> None:
    run = cosmopc("solve", spec, "--bound", str(bound), "--format", "json", timeout=SAFETY)
    assert run.returncode == 0, run.stderr
    data = json.loads(run.stdout)  # a sat model is certified by the evaluator inside solve
    assert (data["status"], data["backend"], data["winner"]) == ("sat", "yices", "z3")


def test_cosmopc_bound_auto_goes_through_a_runaway_bound() -> None:
    run = cosmopc("solve", PRIM_SPEC, "--bound", "auto", "--format", "json", timeout=SAFETY)
    assert run.returncode == 0, run.stderr
    data = json.loads(run.stdout)
    assert (data["status"], data["bound"]) == ("sat", 2)
    assert [t["status"] for t in data["search"]] == ["unsat", "unsat", "sat"]


def test_the_spec_of_the_quirk_compiles_to_its_problem() -> None:
    from cosmop_lang.compiler import compile_problem, load_program

    problem = compile_problem(load_program(QUIRK_SPEC), 2).problem
    declarations, body = quirk_problem()
    assert (problem.logic, problem.declarations) == ("QF_LIRA", declarations)
    asserts = [line for line in body.splitlines() if line.startswith("(assert")]
    assert [line for line in problem.body.splitlines() if line in asserts] == asserts


#: a small unbounded system that yices-smt2 2.6.5 answers (sat) after 3 rounds
ROUNDS_3: tuple[list[tuple[str, Sort]], str] = (
    [("x0", "Int"), ("x1", "Int"), ("x2", "Int"), ("x3", "Int")],
    ("(assert (= (+ (* 19 x1) (* (- 7) x2) (twice x3)) (- 42)))\n"
     "(assert (> (+ (* (- 1) x2) (* (- 4) x3)) 38))\n"
     "(assert (<= (+ (* (- 13) x0) (* (- 6) x2)) (- 11)))\n"),
)
TWICE = "(define-fun twice ((v Int)) Int (* 2 v))\n"


def check_rounds_3(values: dict[str, Any]) -> None:
    x0, x1, x2, x3 = (values[f"x{i}"] for i in range(4))
    assert 19 * x1 - 7 * x2 + 2 * x3 == -42 and -x2 - 4 * x3 > 38 and -13 * x0 - 6 * x2 <= -11


def test_problems_with_a_few_rounds_stay_with_yices() -> None:
    declarations, body = ROUNDS_3
    with get_backend("yices").open("QF_LIA") as session:
        session.add(declarations, TWICE + body)
        result = session.check((), 30)
        assert (result.status, result.winner, session.winner) == ("sat", "", None)
        check_rounds_3(session.values(declarations))


def test_the_budget_counts_rounds_per_check() -> None:
    """With a budget of one round, a check that needs branch and bound goes to z3, and what
    the session was given before (declarations, macros, assertions) goes with it."""
    path = yices_smt2_path()
    assert path is not None
    session = WatchedYicesSession([path, "--incremental", "--verbosity=3"], "QF_LIA", "yices",
                                  get_backend("z3"), rounds=1)
    declarations, body = ROUNDS_3
    with session:
        session.add(declarations, TWICE + "(assert (> x0 0))\n")
        assert (session.check((), 30).status, session.winner) == ("sat", None)
        session.add([], body)
        result = session.check((), 30)
        assert (result.status, result.winner, session.winner) == ("sat", "z3", "z3")
        values = session.values(declarations)
        check_rounds_3(values)
        assert values["x0"] > 0


def test_the_default_budget_is_far_above_what_answered_checks_used() -> None:
    # measured (docs/backends.md): at most 47 rounds in an answered check of our shapes
    assert BRANCH_AND_BOUND_ROUNDS >= 4 * 47


@pytest.mark.parametrize("line, progress", [
    ("(start:            0          0        0       44       13       39        0        0     0.0)\n", True),
    ("(restart:        122         40        0       46       13       39        2       11     5.5)\n", True),
    ("(reduce:       41605       2453        9      260       17       55      502     6192    12.3)\n", True),
    ("(done:           127       2100       16   127346    22249   158038      123    25156   204.5)\n", True),
    ("(branch & bound: 2 candidates, branch variable = i!17, score = 2147483648)\n", True),
    ("(Created Gomory cut on var i!40)\n", True),
    ("(Failed to create Gomory cut on var i!34)\n", True),
    ("sat\n", False), ("unknown\n", False),
    ("((x 2)\n", False), (" (r (/ 2 3)))\n", False), ("((|goal reached@2| false))\n", False),
    ("(s1 s2)\n", False), ("(branch bound)\n", False), ("(Created Failed)\n", False),
    ('(error "at line 10, column 21: undefined sort: Int")\n', False),
    ('(:reason-unknown "timeout")\n', False),
])
def test_progress_lines_are_told_from_answers(line: str, progress: bool) -> None:
    assert bool(_PROGRESS.match(line)) is progress
