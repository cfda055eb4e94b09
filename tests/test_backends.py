"""The solver backends: one catalogue of small problems with known answers, run on every
installed backend, plus timeouts, process hygiene, the portfolio and the yices loader."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import pytest

from cosmop_lang.backends import SmtProblem, all_backends, get_backend
from cosmop_lang.backends.base import Sort, Value
from cosmop_lang.backends.listing import backend_table
from cosmop_lang.backends.registry import default_backend
from cosmop_lang.backends.sexpr import SexprReader, parse, to_value
from cosmop_lang.backends.smtlib_text import macro_definitions, quoted
from cosmop_lang.backends.z3_native import Z3Session
from cosmop_lang.errors import BackendError, UsageError

REPO = Path(__file__).resolve().parents[1]
INSTALLED = [b.name for b in all_backends() if b.is_installed()]
BACKENDS = [
    pytest.param(b.name, marks=pytest.mark.skipif(not b.is_installed(), reason="not installed"))
    for b in all_backends()
]


@dataclass(frozen=True)
class Step:
    """Declarations and commands to add, then one check and what it must give."""

    declarations: list[tuple[str, Sort]]
    body: str
    status: str
    values: dict[str, Value] = field(default_factory=dict)
    assumptions: tuple[str, ...] = ()
    #: assumptions every unsat core must contain (each is needed for unsat)
    needed: frozenset[str] = frozenset()


@dataclass(frozen=True)
class Case:
    name: str
    logic: str
    steps: tuple[Step, ...]


def one(name: str, logic: str, declarations: list[tuple[str, Sort]], body: str, status: str,
        values: dict[str, Value] | None = None, **more: object) -> Case:
    return Case(name, logic, (Step(declarations, body, status, values or {}, **more),))  # type: ignore[arg-type]


CATALOGUE = [
    one("lia-unique", "QF_LIA", [("x", "Int"), ("y", "Int")],
        "(assert (= (+ x y) 10))\n(assert (= (- x y) 4))\n", "sat", {"x": 7, "y": 3}),
    one("lia-unsat-parity", "QF_LIA", [("x", "Int")], "(assert (= (* 2 x) 3))\n", "unsat"),
    one("lia-negative", "QF_LIA", [("x", "Int"), ("y", "Int")],
        "(assert (= (+ x 12) 5))\n(assert (= (* (- 3) y) 12))\n", "sat", {"x": -7, "y": -4}),
    one("lia-big-integers", "QF_LIA", [("x", "Int")],
        "(assert (= (* 3 x) 3541774862152233910272))\n", "sat", {"x": 2**70}),
    one("lra-one-third", "QF_LRA", [("r", "Real")], "(assert (= (* 3.0 r) 1.0))\n", "sat",
        {"r": Fraction(1, 3)}),
    one("lra-negative-fractions", "QF_LRA", [("s", "Real"), ("t", "Real")],
        "(assert (= (* 7.0 s) (- 2.0)))\n(assert (= t (- 1.25)))\n", "sat",
        {"s": Fraction(-2, 7), "t": Fraction(-5, 4)}),
    one("lra-strict-unsat", "QF_LRA", [("r", "Real"), ("s", "Real")],
        "(assert (< r s))\n(assert (< s r))\n", "unsat"),
    one("lira-to-real", "QF_LIRA", [("x", "Int"), ("y", "Int"), ("r", "Real")],
        "(assert (= (to_real x) (* 2.0 r)))\n(assert (= r 1.5))\n"
        "(assert (< (to_real y) 0.5))\n(assert (> (to_real y) (- 0.5)))\n", "sat",
        {"x": 3, "y": 0, "r": Fraction(3, 2)}),
    one("lira-unsat", "QF_LIRA", [("x", "Int"), ("r", "Real")],
        "(assert (= (to_real x) r))\n(assert (= (* 2.0 r) 1.0))\n", "unsat"),
    one("uf-bool-sat", "QF_UF", [("a", "Bool"), ("b", "Bool"), ("c", "Bool")],
        "(assert (xor a b))\n(assert b)\n(assert (=> b c))\n", "sat",
        {"a": False, "b": True, "c": True}),
    one("uf-bool-unsat", "QF_UF", [("a", "Bool"), ("b", "Bool")],
        "(assert (or a b))\n(assert (not a))\n(assert (not b))\n", "unsat"),
    one("define-fun-macros", "QF_LIA", [("x", "Int"), ("y", "Int")],
        "(define-fun d () Int (- x y))\n(define-fun pos ((v Int)) Bool (> v 0))\n"
        "(assert (pos d))\n(assert (= (+ d y) 4))\n(assert (= y 3))\n"
        "(assert (not (pos (- d 1))))\n",
        "sat", {"x": 4, "y": 3}),
    one("compiler-symbol-names", "QF_LIA",
        [("c@3", "Int"), ("|carried.b1@0|", "Bool"), ("_t12", "Int"), ("|goal reached@2|", "Bool")],
        "(assert (= c@3 (- 2)))\n(assert |carried.b1@0|)\n(assert (= _t12 (+ |c@3| 1)))\n"
        "(assert (not |goal reached@2|))\n", "sat",
        {"c@3": -2, "|carried.b1@0|": True, "_t12": -1, "|goal reached@2|": False}),
    one("irrelevant-symbols-get-values", "QF_LIRA",
        [("x", "Int"), ("free_i", "Int"), ("free_r", "Real"), ("free_b", "Bool")],
        "(assert (= x 1))\n", "sat", {"x": 1}),
    Case("assumptions-and-core", "QF_LIA", (
        Step([("x", "Int"), ("y", "Int"), ("s1", "Bool"), ("s2", "Bool"), ("s3", "Bool")],
             "(assert (=> s1 (> x 5)))\n(assert (=> s2 (< x 3)))\n(assert (=> s3 (= y 1)))\n",
             "unsat", assumptions=("s1", "s2", "s3"), needed=frozenset({"s1", "s2"})),
        Step([], "", "sat", {"y": 1}, assumptions=("s1", "s3")),
        Step([], "", "sat", assumptions=()),
    )),
    Case("incremental-adds-see-earlier-macros", "QF_LIRA", (
        Step([("x@0", "Int"), ("v@0", "Real")],
             "(define-fun step@0 () Real (+ (to_real x@0) v@0))\n"
             "(assert (= x@0 2))\n(assert (= v@0 0.5))\n", "sat",
             {"x@0": 2, "v@0": Fraction(1, 2)}),
        Step([("x@1", "Int"), ("go@1", "Bool")],
             "(define-fun step@1 () Real (+ step@0 (to_real x@1)))\n"
             "(assert (=> go@1 (= step@1 (- 0.5))))\n", "sat", {"x@1": -3, "go@1": True},
             assumptions=("go@1",)),
        Step([], "(assert (> step@1 0.0))\n", "unsat", assumptions=("go@1",),
             needed=frozenset({"go@1"})),
    )),
]


def run_case(session, case: Case) -> None:  # type: ignore[no-untyped-def]
    declared: list[tuple[str, Sort]] = []
    for number, step in enumerate(case.steps):
        session.add(step.declarations, step.body)
        declared += step.declarations
        result = session.check(step.assumptions, 30)
        assert result.status == step.status, f"step {number}: {result}"
        if result.status == "sat":
            values = session.values(declared)
            assert set(values) == {n for n, _ in declared}
            for name, sort in declared:
                expected_type = {"Bool": bool, "Int": int, "Real": Fraction}[sort]
                assert type(values[name]) is expected_type, (name, values[name])
            for name, expected in step.values.items():
                assert values[name] == expected, (step, name, values[name])
        if result.status == "unsat" and step.assumptions:
            core = session.unsat_assumptions()
            assert set(core) <= set(step.assumptions)
            assert step.needed <= set(core)


@pytest.mark.parametrize("case", CATALOGUE, ids=lambda c: c.name)
@pytest.mark.parametrize("backend", BACKENDS)
def test_catalogue_answers_on_every_backend(backend: str, case: Case) -> None:
    with get_backend(backend).open(case.logic) as session:
        run_case(session, case)


def test_one_shot_solve_returns_every_declared_value() -> None:
    problem = SmtProblem("QF_LRA", [("r", "Real"), ("q", "Real")],
                         "(assert (= (* 3.0 r) 1.0))\n(assert (= q (+ r r)))\n")
    result, values = get_backend("z3").solve(problem)
    assert result.status == "sat"
    assert values == {"r": Fraction(1, 3), "q": Fraction(2, 3)}


@pytest.mark.parametrize("case", [c for c in CATALOGUE if len(c.steps) > 1], ids=lambda c: c.name)
def test_z3_without_parser_scope_resends_declarations_and_macros(case: Case) -> None:
    with Z3Session(case.logic, keep_scope=False) as session:
        run_case(session, case)


@pytest.mark.parametrize("backend", BACKENDS)
def test_undeclared_symbol_is_a_backend_error(backend: str) -> None:
    with get_backend(backend).open("QF_LIA") as session, pytest.raises(BackendError):
        session.add([("x", "Int")], "(assert (< x undeclared_y))\n")
        session.check((), 30)


def test_unknown_backend_name_lists_the_known_ones() -> None:
    with pytest.raises(UsageError) as caught:
        get_backend("mathsat")
    assert "z3" in (caught.value.hint or "") and "smtlib:CMD" in (caught.value.hint or "")


def pigeonhole(holes: int) -> SmtProblem:
    """holes + 1 integers in [1, holes], pairwise distinct: unsat, and hard for all solvers here."""
    declarations: list[tuple[str, Sort]] = [(f"p{i}", "Int") for i in range(holes + 1)]
    body = "".join(f"(assert (and (<= 1 p{i}) (<= p{i} {holes})))\n" for i in range(holes + 1))
    body += "(assert (distinct " + " ".join(n for n, _ in declarations) + "))\n"
    return SmtProblem("QF_LIA", declarations, body)


def child_pids() -> set[int]:
    """Live (non-zombie) children of this test process."""
    children = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == os.getpid() and fields[0] != "Z":
            children.add(int(stat.parent.name))
    return children


def processes_running(marker: str) -> list[int]:
    """Processes anywhere whose command line contains `marker`."""
    found = []
    for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            text = cmdline.read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if marker in text and int(cmdline.parent.name) != os.getpid():
            found.append(int(cmdline.parent.name))
    return found


def test_z3_timeout_answers_unknown_timeout() -> None:
    started = time.monotonic()
    result, values = get_backend("z3").solve(pigeonhole(8), timeout=0.5)
    assert (result.status, result.reason, values) == ("unknown", "timeout", {})
    assert time.monotonic() - started < 3


@pytest.mark.skipif("smtlib:z3 -in" not in INSTALLED, reason="no z3 binary")
def test_smtlib_timeout_kills_the_solver_and_the_session_goes_on() -> None:
    before = child_pids()
    with get_backend("smtlib:z3 -in").open("QF_LIA") as session:
        hard = pigeonhole(8)
        session.add(hard.declarations, hard.body)
        started = time.monotonic()
        result = session.check((), timeout=0.5)
        assert (result.status, result.reason) == ("unknown", "timeout")
        assert time.monotonic() - started < 2
        assert child_pids() == before  # killed and reaped at the deadline
        # the next check restarts the solver and replays the problem
        session.add([("go", "Bool")], "(assert (=> go (= p0 p1)))\n")
        assert session.check(["go"], timeout=5).status == "unsat"
        assert session.unsat_assumptions() == ["go"]
    assert child_pids() == before


@pytest.mark.skipif("smtlib:z3 -in" not in INSTALLED, reason="no z3 binary")
def test_smtlib_interrupt_leaves_no_process() -> None:
    before = child_pids()
    session = get_backend("smtlib:z3 -in").open("QF_LIA")
    hard = pigeonhole(10)  # minutes for z3; the solver starts (and parses) at the add already
    session.add(hard.declarations, hard.body)
    main = threading.main_thread().ident
    assert main is not None
    timer = threading.Timer(0.3, signal.pthread_kill, (main, signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        session.check((), timeout=60)  # not for ever if the interrupt never comes
    timer.join()
    assert child_pids() == before
    session.close()


@pytest.mark.skipif("portfolio" not in INSTALLED, reason="no portfolio members")
def test_portfolio_answers_names_a_winner_and_kills_the_rest() -> None:
    before = child_pids()
    backend = get_backend("portfolio:z3,smtlib:sleep 977")  # `sleep` never answers
    assert not backend.deterministic
    with backend.open("QF_LRA") as session:
        session.add([("r", "Real")], "(assert (= (* 3.0 r) 1.0))\n")
        result = session.check((), timeout=20)
        assert (result.status, result.winner, session.winner) == ("sat", "z3", "z3")
        assert session.values([("r", "Real")]) == {"r": Fraction(1, 3)}
    assert child_pids() == before
    assert processes_running("sleep 977") == []


@pytest.mark.skipif("portfolio" not in INSTALLED, reason="no portfolio members")
def test_default_portfolio_times_out_without_leftovers() -> None:
    before = child_pids()
    result, _ = get_backend("portfolio").solve(pigeonhole(8), timeout=0.5)
    assert (result.status, result.reason) == ("unknown", "timeout")
    assert child_pids() == before


def test_portfolio_cannot_nest() -> None:
    with pytest.raises(UsageError):
        get_backend("portfolio:z3,portfolio")


def test_broken_yices_library_leaves_other_backends_working() -> None:
    script = (
        "from cosmop_lang.backends import SmtProblem, get_backend\n"
        "from pysmt.environment import Environment\n"
        "Environment().factory.all_solvers()\n"  # discovery imports yices_api: must not crash
        "assert not get_backend('pysmt:yices').is_installed()\n"
        "p = SmtProblem('QF_LIA', [('x', 'Int')], '(assert (= x 4))')\n"
        "for name in ('z3', 'pysmt:z3'):\n"
        "    result, values = get_backend(name).solve(p)\n"
        "    assert (result.status, values) == ('sat', {'x': 4}), (name, result, values)\n"
        "print('ok')\n"
    )
    environment = {**os.environ, "PYTHONPATH": str(REPO),
                   "COSMOP_YICES_LIBRARY": "/nonexistent/libyices.so.2.6.5"}
    run = subprocess.run([sys.executable, "-c", script], env=environment, capture_output=True,
                         text=True, timeout=60, check=False)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "ok"


def test_without_the_loader_pysmt_discovery_crashes_on_yices() -> None:
    """Why the loader exists: plain pysmt cannot find the wheel's libyices and dies for all."""
    import ctypes.util

    if ctypes.util.find_library("yices") is not None:
        pytest.skip("a system libyices is installed")
    script = "from pysmt.environment import Environment\nEnvironment().factory.all_solvers()\n"
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=60, env={**os.environ, "PYTHONPATH": ""}, check=False)
    assert run.returncode != 0 and "YicesAPIException" in run.stderr


def test_backend_table_lists_and_probes_every_backend() -> None:
    rows = {row["name"]: row for row in backend_table()}
    assert set(rows) == {b.name for b in all_backends()}
    assert rows["z3"]["installed"] and rows["z3"]["working"] and rows["z3"]["version"]
    for row in rows.values():
        assert set(row) == {"name", "default", "installed", "working", "version", "logics",
                            "description", "problem"}
        assert row["working"] == (row["installed"] and row["problem"] is None)
    assert [name for name, row in rows.items() if row["default"]] == [default_backend()]


def test_the_help_texts_backend_names_are_the_registrys() -> None:
    from cosmop_lang import backend_names
    from cosmop_lang.backends import registry

    assert list(backend_names.FIXED_NAMES) == list(registry._FIXED)
    assert registry.DEFAULT_BACKEND in backend_names.FIXED_NAMES


def test_reader_cuts_output_into_whole_expressions() -> None:
    reader = SexprReader()
    for chunk in ['sat\n((x (- 1))\n', ' (|c@3| (/ 1 3)))\n(error "line 1:\nbad")\n', "unsat"]:
        reader.feed(chunk)
    assert reader.pop() == "sat"
    assert parse(reader.pop() or "") == [["x", ["-", "1"]], ["|c@3|", ["/", "1", "3"]]]
    assert reader.pop() == '(error "line 1:\nbad")'
    assert reader.pop() is None  # "unsat" may still be growing
    reader.feed("\n")
    assert reader.pop() == "unsat"


@pytest.mark.parametrize("text, sort, value", [
    ("2", "Int", 2), ("(- 3)", "Int", -3), ("1/3", "Real", Fraction(1, 3)),
    ("(/ 1 3)", "Real", Fraction(1, 3)), ("(- (/ 1.0 3.0))", "Real", Fraction(-1, 3)),
    ("(/ (- 2) 4)", "Real", Fraction(-1, 2)), ("0.25", "Real", Fraction(1, 4)),
    ("2.0", "Real", Fraction(2)), ("true", "Bool", True),
])
def test_solver_values_are_read_exactly(text: str, sort: Sort, value: Value) -> None:
    read = to_value(parse(text), sort)
    assert read == value and type(read) is type(value)


def test_macro_definitions_are_picked_out_of_a_body() -> None:
    body = ('(define-fun m () Int (+ x 1))\n(assert (> m 0)) ; (define-fun fake\n'
            '(define-fun |(assert x| () Bool true)\n(assert |(assert x|)\n')
    assert macro_definitions(body) == (
        "(define-fun m () Int (+ x 1))\n(define-fun |(assert x| () Bool true)\n")
    assert quoted("c@3") == "c@3" and quoted("|a b|") == "|a b|" and quoted("a b") == "|a b|"
