"""Resource limits: `--timeout` on every installed backend, and the encoding-size limit.

A pigeonhole problem in integers (11 pigeons, 10 holes) that no backend answers within minutes
must come back `unknown` with reason `timeout`, exit 3, within the timeout plus a margin, and
leave no solver process behind. Timeouts that never fire (huge ones, `inf`) must not break an
easy solve. `--max-terms N` makes compile and solve fail early, exit 3, with the size reached.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import run_cli, run_cosmopc
from test_signals import descendants, installed, pigeonhole, processes

ROOT = Path(__file__).resolve().parent.parent

TIMEOUT = 2.0
#: what a call may take beyond --timeout (in-process: no interpreter start-up in it)
MARGIN = 3.0
#: a portfolio's workers get TIMEOUT each, plus up to 2 s to start (portfolio._START_UP)
PORTFOLIO_MARGIN = MARGIN + 2.0

BACKENDS = ["z3", "cvc5", "yices", "smtlib:z3 -in", "smtlib:yices-smt2 --incremental",
            "portfolio", "pysmt:z3", "pysmt:cvc5", "pysmt:yices"]


def backend_param(name: str, *marks) -> object:
    skip = pytest.mark.skipif(not installed(name), reason=f"backend {name} is not installed")
    return pytest.param(name, id=name.replace(" ", "_"), marks=[skip, *marks])


@pytest.fixture(scope="module")
def hard_spec(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("limits") / "pigeonhole.cltl"
    path.write_text(pigeonhole(10), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def easy_spec(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("limits") / "easy.cltl"
    path.write_text("var c: int\nbound 1\nspec F c == 3\n", encoding="utf-8")
    return path


def live_children() -> set[tuple[int, int]]:
    """(pid, start) of every live descendant of this test process."""
    return {(p.pid, p.start) for p in descendants(os.getpid(), processes()) if p.state != "Z"}


# ---------------------------------------------------------------------------------------------
# --timeout


@pytest.mark.parametrize("backend", [backend_param(b) for b in BACKENDS])
def test_timeout_gives_unknown_exit_3_in_time(backend: str, hard_spec: Path) -> None:
    before = live_children()
    started = time.monotonic()
    result = run_cli("solve", hard_spec, "--backend", backend, "--timeout", str(TIMEOUT),
                     "--format", "json")
    took = time.monotonic() - started
    assert result.exit_code == 3, (result.stdout, result.stderr)
    assert "Traceback" not in result.stderr
    answer = json.loads(result.stdout)
    assert answer["status"] == "unknown" and answer["reason"] == "timeout"
    assert answer["backend"] == backend
    margin = PORTFOLIO_MARGIN if backend == "portfolio" else MARGIN
    assert took <= TIMEOUT + margin, f"{backend}: {took:.2f} s for --timeout {TIMEOUT}"
    assert answer["timings"]["solve_s"] <= TIMEOUT + margin
    time.sleep(0.5)
    left = live_children() - before
    assert not left, f"{backend} left processes running after its timeout: {left}"


@pytest.mark.parametrize("backend", [backend_param("z3"), backend_param("smtlib:z3 -in")])
def test_timeout_through_a_real_subprocess(backend: str, hard_spec: Path) -> None:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    started = time.monotonic()
    run = subprocess.run([sys.executable, "-m", "cosmop_lang.cli", "solve", str(hard_spec),
                          "--backend", backend, "--timeout", str(TIMEOUT)],
                         capture_output=True, text=True, env=env, timeout=120, check=False)
    took = time.monotonic() - started
    assert run.returncode == 3 and "Traceback" not in run.stderr, run.stderr
    # --timeout is the whole run's: on a busy machine start-up may use it all before the solver
    assert run.stdout.startswith("unknown (timeout)") or run.stderr.startswith(
        f"error: timeout: the run took longer than --timeout {TIMEOUT:g} s (stopped while "), \
        (run.stdout, run.stderr)
    # start-up of the interpreter and the imports come on top; generous on a busy machine
    assert took <= TIMEOUT + MARGIN + 15


def test_timeout_with_bound_auto_stops_at_the_first_unknown_bound(hard_spec: Path) -> None:
    started = time.monotonic()
    result = run_cli("solve", hard_spec, "--bound", "auto", "--max-bound", "5", "--timeout",
                     str(TIMEOUT), "--backend", "z3", "--format", "json")
    assert result.exit_code == 3, result.stderr
    assert json.loads(result.stdout)["status"] == "unknown"
    assert time.monotonic() - started <= TIMEOUT + MARGIN


@pytest.mark.parametrize("value", ["0", "-1", "nan", "-inf", "soon"])
def test_a_timeout_that_is_not_a_positive_number_is_a_usage_error(value: str,
                                                                  easy_spec: Path) -> None:
    result = run_cli("solve", easy_spec, f"--timeout={value}")
    assert result.exit_code == 2 and "Traceback" not in result.stderr


def _huge_timeout_cases() -> list[object]:
    return [pytest.param(backend, value, id=f"{backend.replace(' ', '_')}-{value}",
                         marks=pytest.mark.skipif(not installed(backend),
                                                  reason=f"{backend} is not installed"))
            for backend in BACKENDS for value in ("inf", "3000000", "1e10", "1e300")]


@pytest.mark.parametrize(("backend", "value"), _huge_timeout_cases())
def test_a_timeout_that_never_fires_does_not_break_an_easy_solve(backend: str, value: str,
                                                                 easy_spec: Path) -> None:
    """A huge --timeout is no limit at all (or, for `inf`, may be refused as a usage error)."""
    args = ("solve", easy_spec, "--backend", backend, "--timeout", value)
    # pysmt:yices times out from a timer thread, whose traceback only a real stderr shows
    result = run_cosmopc(*args) if backend == "pysmt:yices" else run_cli(*args)
    assert "Traceback" not in result.stderr, result.stderr
    if value == "inf" and result.exit_code == 2:
        assert result.stderr.startswith("error: --timeout"), result.stderr
        return
    assert result.exit_code == 0, (result.exit_code, result.stdout, result.stderr)
    assert result.stdout.startswith("sat")


# ---------------------------------------------------------------------------------------------
# --max-terms


def _has_max_terms() -> bool:
    result = run_cli("compile", "--help")
    return "--max-terms" in result.stdout


needs_max_terms = pytest.mark.skipif(not _has_max_terms(),
                                     reason="this cosmopc has no --max-terms option yet")
GROWING = "var c: int\nvar p: bool\nspec G(p -> F(c > 0)) & (p U X c < 3)\n"
LIMIT_MESSAGE = re.compile(r"encoding grew past the limit of ([\d,]+) terms \(([\d,]+) so far "
                           r"at bound (\d+)\)")


@pytest.fixture(scope="module")
def growing_spec(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("limits") / "growing.cltl"
    path.write_text(GROWING, encoding="utf-8")
    return path


@needs_max_terms
@pytest.mark.parametrize("command", ["compile", "solve"])
def test_max_terms_fails_with_exit_3_and_the_size_reached(command: str,
                                                          growing_spec: Path) -> None:
    result = run_cli(command, growing_spec, "--bound", "1000", "--max-terms", "5000")
    assert result.exit_code == 3, (result.stdout, result.stderr)
    assert "Traceback" not in result.stderr
    found = LIMIT_MESSAGE.search(result.stderr)
    assert found, result.stderr
    limit, size, bound = (int(g.replace(",", "")) for g in found.groups())
    assert limit == 5000 and size > limit and bound == 1000
    assert result.stdout == ""


@needs_max_terms
def test_max_terms_fails_early_on_a_huge_bound(growing_spec: Path) -> None:
    """At the largest bound the limit stops lowering long before the whole encoding exists."""
    started = time.monotonic()
    result = run_cli("compile", growing_spec, "--bound", "100000", "--max-terms", "5000")
    assert result.exit_code == 3
    size = int(LIMIT_MESSAGE.search(result.stderr).group(2).replace(",", ""))
    assert size < 10 * 100_000  # one subformula's worth, not the whole encoding
    assert time.monotonic() - started < 30


@needs_max_terms
def test_max_terms_with_bound_auto_fails_with_exit_3(growing_spec: Path) -> None:
    result = run_cli("solve", growing_spec, "--bound", "auto", "--min-bound", "200",
                     "--max-bound", "300", "--max-terms", "500")
    assert result.exit_code == 3, (result.stdout, result.stderr)
    assert LIMIT_MESSAGE.search(result.stderr)


@needs_max_terms
def test_a_max_terms_above_the_size_changes_nothing(growing_spec: Path) -> None:
    plain = run_cli("compile", growing_spec, "--bound", "20")
    limited = run_cli("compile", growing_spec, "--bound", "20", "--max-terms", "1000000")
    assert plain.exit_code == limited.exit_code == 0
    assert plain.stdout == limited.stdout


# ---------------------------------------------------------------------------------------------
# exact numbers (cosmop_lang.syntax.numbers): bounded, so none takes minutes to build or print


def test_a_number_literal_past_max_digits_is_a_located_error(tmp_path: Path) -> None:
    from cosmop_lang.syntax.numbers import MAX_DIGITS

    spec = tmp_path / "long.cltl"
    spec.write_text(f"var r: real\nspec r <= 0.{'3' * MAX_DIGITS}\n", encoding="utf-8")
    result = run_cli("check", spec)
    assert result.exit_code == 2
    assert result.stderr.startswith(f"{spec}:2:11: error: this number has more than "
                                    f"{MAX_DIGITS} digits")


def test_a_constant_that_doubles_its_digits_is_stopped_where_it_passes_the_limit(
        tmp_path: Path) -> None:
    """A30 = 10**(10 * 2**30) would take forever; the first fold past the limit is the error."""
    lines = ["const A0 = 10000000000"] + [f"const A{i} = A{i - 1} * A{i - 1}"
                                          for i in range(1, 31)]
    spec = tmp_path / "doubling.cltl"
    spec.write_text("\n".join([*lines, "var c: int", "spec c <= A30", ""]), encoding="utf-8")
    started = time.monotonic()
    result = run_cli("check", spec)
    assert time.monotonic() - started < 10
    assert result.exit_code == 2
    assert result.stderr.startswith(f"{spec}:15:13: error: the exact value of `A13 * A13` has "
                                    "more than 100000 digits")


@pytest.mark.parametrize(("text", "value"), [
    ("12", "12"), ("-2.5", "-5/2"), (".5", "1/2"), ("5.", "5"), ("1e3", "1000"),
    ("2.5E-3", "1/400"), ("1/3", "1/3"), (" -3/4 ", "-3/4"), ("0e99999999999", "0"),
])
def test_parse_exact_reads_decimals_exponents_and_ratios(text: str, value: str) -> None:
    from fractions import Fraction

    from cosmop_lang.syntax.numbers import parse_exact

    assert parse_exact(text) == Fraction(value)


@pytest.mark.parametrize("text", ["", ".", "e3", "1e", "inf", "nan", "1/0", "3/-4", "1.5/2"])
def test_parse_exact_refuses_what_is_not_a_number(text: str) -> None:
    from cosmop_lang.syntax.numbers import NumberTooLarge, parse_exact

    with pytest.raises(ValueError) as info:
        parse_exact(text)
    assert not isinstance(info.value, NumberTooLarge)


@pytest.mark.parametrize("text", ["1e99999999", "1e100000", "1e-100001", "7" * 100_001,
                                  "1/" + "7" * 100_001, "1e" + "9" * 5000])
def test_parse_exact_refuses_huge_numbers_before_building_them(text: str) -> None:
    from cosmop_lang.syntax.numbers import NumberTooLarge, parse_exact

    started = time.monotonic()
    with pytest.raises(NumberTooLarge):
        parse_exact(text)
    assert time.monotonic() - started < 0.5


def test_parse_exact_reads_numbers_past_pythons_4300_digits_whatever_the_limit() -> None:
    from cosmop_lang.syntax.numbers import parse_exact

    assert parse_exact("1" + "0" * 5000) == 10**5000
