"""`cosmopc check / compile / solve`: outputs, JSON shape, exit codes 0/1/2/3, bound override.

Most runs are in-process (typer's CliRunner, with the real exit code); a few start a real
process to check stdout/stderr separation and the exit status the shell sees.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from conftest import run_cli

from cosmop_lang.backends.registry import default_backend

COUNTER = """\
// the README's counter
var p: bool
var c: int
bound 5
spec c == 0 & G(wnext(c) == c + 1 | wnext(c) == c) & F(c >= 3 & p)
"""

EVERY_TYPE = """\
var p: bool
var c: int
var r: real
enum Mode { Idle, Move, Grab }
var m: Mode
set Objects = {b1, b2}
var carried[Objects]: bool
bound 2
spec p & c == 0 - 2 & r == 1/3 & m == Grab & carried[b2] & !carried[b1]
spec G(wnext(c) == c + 1) & X(r == 0.5)
"""


def pigeonhole(holes: int) -> str:
    """Pigeons into too few holes: unsat, and exponentially hard for CDCL solvers."""
    pigeons = ", ".join(f"q{i}" for i in range(holes + 1))
    hole_names = ", ".join(f"h{i}" for i in range(holes))
    return (f"set Pigeons = {{{pigeons}}}\nset Holes = {{{hole_names}}}\n"
            "var sits[Pigeons, Holes]: bool\nbound 0\n"
            "spec forall i in Pigeons: exists h in Holes: sits[i, h]\n"
            "spec forall h in Holes, i in Pigeons, j in Pigeons: "
            "(i != j -> !(sits[i, h] & sits[j, h]))\n")


@pytest.fixture
def counter(spec_file) -> Path:
    return spec_file(COUNTER, "counter.cltl")


@pytest.fixture
def every_type(spec_file) -> Path:
    return spec_file(EVERY_TYPE, "types.cltl")


def solve_json(*args: str | Path) -> tuple[int, dict]:
    result = run_cli("solve", *args, "--format", "json")
    return result.exit_code, json.loads(result.stdout)


# ---- check ----
def test_check_reports_ok_with_counts_and_exits_0(every_type: Path) -> None:
    result = run_cli("check", every_type)
    assert result.exit_code == 0
    assert result.stdout.strip() == f"{every_type}: ok (5 variables, 2 constraints)"
    assert result.stderr == ""


def test_check_needs_no_bound(spec_file) -> None:
    assert run_cli("check", spec_file("var p: bool\nspec p\n")).exit_code == 0


def test_check_does_not_solve(spec_file) -> None:
    result = run_cli("check", spec_file("var p: bool\nspec p & !p\nbound 1\n"))
    assert result.exit_code == 0


# ---- compile ----
def test_compile_writes_an_smtlib_script_to_stdout(counter: Path) -> None:
    result = run_cli("compile", counter, "--bound", "2")
    assert result.exit_code == 0
    text = result.stdout
    assert re.search(r"^\(set-logic QF_LIA\)$", text, re.MULTILINE)
    assert text.rstrip().endswith("(check-sat)\n(get-model)")
    assert "(assert " in text
    declared = re.findall(r"^\(declare-fun (\S+) \(\) (Bool|Int|Real)\)$", text, re.MULTILINE)
    assert sorted(declared) == sorted([(f"p@{k}", "Bool") for k in range(3)]
                                      + [(f"c@{k}", "Int") for k in range(3)])


def test_compile_bound_flag_overrides_the_file_bound(counter: Path) -> None:
    default = run_cli("compile", counter).stdout
    overridden = run_cli("compile", counter, "-k", "1").stdout
    assert "c@5" in default and "c@6" not in default
    assert "c@1" in overridden and "c@2" not in overridden


def test_compile_output_option_writes_the_file(counter: Path, tmp_path: Path) -> None:
    out = tmp_path / "out.smt2"
    result = run_cli("compile", counter, "-o", out)
    assert result.exit_code == 0
    assert result.stdout == ""
    assert out.read_text(encoding="utf-8") == run_cli("compile", counter).stdout


def test_compile_picks_the_logic_from_the_variables(spec_file) -> None:
    cases = {"var p: bool\nspec p": "QF_UF", "var r: real\nspec r > 0": "QF_LRA",
             "var c: int\nvar r: real\nspec r > c": "QF_LIRA"}
    for text, logic in cases.items():
        script = run_cli("compile", spec_file(text + "\n"), "-k", "0").stdout
        assert f"(set-logic {logic})" in script, text


# ---- solve: text ----
def test_solve_prints_a_table_with_one_row_per_instant(counter: Path) -> None:
    result = run_cli("solve", counter)
    assert result.exit_code == 0
    lines = result.stdout.splitlines()
    assert lines[0] == f"sat within bound 5 ({default_backend()})"
    assert lines[1].split() == ["k", "p", "c"]
    rows = [line.split() for line in lines[2:]]
    assert [row[0] for row in rows] == ["0", "1", "2", "3", "4", "5"]
    assert rows[0][2] == "0"
    assert all(row[1] in ("T", ".") for row in rows)


def test_solve_table_has_a_column_per_indexed_instance(every_type: Path) -> None:
    lines = run_cli("solve", every_type).stdout.splitlines()
    assert lines[1].split() == ["k", "p", "c", "r", "m", "carried[b1]", "carried[b2]"]
    assert lines[2].split() == ["0", "T", "-2", "1/3", "Grab", ".", "T"]


def test_solve_unsat_says_no_trace_and_exits_1(counter: Path) -> None:
    result = run_cli("solve", counter, "--bound", "2")
    assert result.exit_code == 1
    assert result.stdout.strip() == "unsat: no trace within bound 2"


# ---- solve: json ----
def test_solve_json_has_status_bound_backend_and_trace(counter: Path) -> None:
    code, data = solve_json(counter)
    assert code == 0
    assert {"status", "bound", "backend", "trace"} <= set(data)
    assert (data["status"], data["bound"], data["backend"]) == ("sat", 5, default_backend())
    assert len(data["trace"]) == 6
    assert all(set(state) == {"p", "c"} for state in data["trace"])


def test_solve_json_values_have_their_documented_shapes(every_type: Path) -> None:
    code, data = solve_json(every_type)
    assert code == 0
    first, second, third = data["trace"]
    assert first == {"p": True, "c": -2, "r": "1/3", "m": "Grab",
                     "carried": {"b1": False, "b2": True}}
    assert second["r"] == 0.5 and second["c"] == -1 and third["c"] == 0
    for state in data["trace"]:
        assert isinstance(state["p"], bool)
        assert isinstance(state["c"], int) and not isinstance(state["c"], bool)
        assert state["m"] in ("Idle", "Move", "Grab")
        assert set(state["carried"]) == {"b1", "b2"}


def test_solve_json_unsat_has_no_trace_and_exits_1(counter: Path) -> None:
    code, data = solve_json(counter, "--bound", "2")
    assert code == 1
    assert data["status"] == "unsat" and data["bound"] == 2
    assert "trace" not in data


def test_solve_bound_flag_overrides_the_file_bound(counter: Path) -> None:
    code, data = solve_json(counter, "--bound", "3")
    assert code == 0
    assert data["bound"] == 3 and len(data["trace"]) == 4


def test_solve_bound_0_gives_one_state(spec_file) -> None:
    code, data = solve_json(spec_file("var p: bool\nspec p\n"), "-k", "0")
    assert code == 0 and data["trace"] == [{"p": True}]


@pytest.mark.parametrize("backend", ["z3", "cvc5", "yices"])
def test_solve_names_the_backend_it_used(counter: Path, backend: str) -> None:
    from cosmop_lang.backends.registry import get_backend

    if not get_backend(backend).is_installed():
        pytest.skip(f"{backend} is not installed")
    code, data = solve_json(counter, "--backend", backend)
    assert code == 0
    assert data["backend"] == backend and len(data["trace"]) == 6


def test_solve_json_has_timings(counter: Path) -> None:
    _, data = solve_json(counter)
    assert {"compile_s", "solve_s"} <= set(data["timings"])


def test_cvc5_solves_an_int_spec_with_a_real_valued_ite(spec_file) -> None:
    path = spec_file("var c: int\nvar p: bool\nbound 0\nspec ite(p, c, 0.5) > 0\n")
    code, data = solve_json(path, "--backend", "cvc5")
    assert code == 0 and data["status"] == "sat"


def test_a_long_finite_decimal_is_an_exact_json_number(spec_file) -> None:
    from decimal import Decimal

    path = spec_file("var r: real\nbound 0\nspec r == 0.1234567890123456789\n")
    result = run_cli("solve", path, "--format", "json")
    data = json.loads(result.stdout, parse_float=Decimal)
    assert data["trace"][0]["r"] == Decimal("0.1234567890123456789")


# ---- exit code 3 ----
def test_a_tiny_timeout_on_a_hard_problem_exits_3(spec_file) -> None:
    path = spec_file(pigeonhole(9), "pigeons.cltl")
    result = run_cli("solve", path, "--timeout", "0.2", "--format", "json")
    assert result.exit_code == 3
    data = json.loads(result.stdout)
    if data["status"] == "error":  # --timeout is the whole run's: it may end before solving
        assert data["exit_code"] == 3
        assert data["errors"][0]["message"].startswith("timeout: the run took longer than")
        return
    assert data["status"] == "unknown" and "trace" not in data


def test_a_tiny_timeout_in_text_says_unknown(spec_file) -> None:
    path = spec_file(pigeonhole(9), "pigeons.cltl")
    result = run_cli("solve", path, "--timeout", "0.2")
    assert result.exit_code == 3
    assert result.stdout.startswith("unknown") or result.stderr.startswith(
        "error: timeout: the run took longer than --timeout 0.2 s (stopped while ")


# ---- as a real process ----
def test_a_real_process_keeps_json_on_stdout_and_exits_with_the_status(cosmopc,
                                                                        counter: Path) -> None:
    sat = cosmopc("solve", counter.name, "--format", "json", cwd=counter.parent)
    assert sat.exit_code == 0 and sat.stderr == ""
    assert json.loads(sat.stdout)["status"] == "sat"
    unsat = cosmopc("solve", counter.name, "--bound", "1", cwd=counter.parent)
    assert unsat.exit_code == 1


def test_help_lists_the_commands_and_exit_codes() -> None:
    result = run_cli("--help")
    assert result.exit_code == 0
    for word in ("check", "compile", "solve", "Exit codes"):
        assert word in result.stdout


# ---- --bound auto ----
def test_bound_auto_finds_the_smallest_bound_and_reports_the_search(spec_file) -> None:
    path = spec_file(COUNTER.replace("bound 5\n", ""), "counter.cltl")
    code, data = solve_json(path, "--bound", "auto")
    assert code == 0
    assert data["bound"] == 3 and len(data["trace"]) == 4
    assert [(r["bound"], r["status"]) for r in data["search"]] == \
        [(0, "unsat"), (1, "unsat"), (2, "unsat"), (3, "sat")]


def test_bound_auto_without_an_answer_up_to_max_bound_is_unsat(counter: Path) -> None:
    result = run_cli("solve", counter, "--bound", "auto", "--max-bound", "2")
    assert result.exit_code == 1
    assert result.stdout.splitlines()[-1] == "unsat: no trace within bound 2"


def test_bound_auto_with_min_above_max_is_a_usage_error(counter: Path) -> None:
    result = run_cli("solve", counter, "--bound", "auto", "--min-bound", "5", "--max-bound", "2")
    assert result.exit_code == 2
    assert "--min-bound 5 is above --max-bound 2" in result.stderr


# ---- --const ----
CONSTANT = "const L = 2\nvar c: int\nvar r: real\nbound 0\nspec c == L & r == L / 2\n"


def test_const_flag_replaces_a_constant(spec_file) -> None:
    code, data = solve_json(spec_file(CONSTANT), "--const", "L=5")
    assert code == 0 and data["trace"] == [{"c": 5, "r": 2.5}]


def test_const_flag_takes_exact_fractions(spec_file) -> None:
    path = spec_file(CONSTANT.replace("c == L & ", ""))
    code, data = solve_json(path, "--const", "L=2/3")
    assert code == 0 and data["trace"][0]["r"] == "1/3"


def test_const_flag_for_an_undeclared_constant_suggests_one(spec_file) -> None:
    result = run_cli("solve", spec_file(CONSTANT), "--const", "LL=3")
    assert result.exit_code == 2
    assert "--const LL: no constant `LL` is declared; did you mean `L`?" in result.stderr


def test_const_flag_needs_name_equals_number(spec_file) -> None:
    result = run_cli("check", spec_file(CONSTANT), "--const", "L=abc")
    assert result.exit_code == 2
    assert "--const takes NAME=NUMBER, not 'L=abc'" in result.stderr


# ---- exit code 4 ----
def test_a_model_that_fails_certification_exits_4_and_says_so(counter: Path, monkeypatch) -> None:
    from cosmop_lang.certify.evaluate import Evaluator

    def always_false(self, formula):  # an evaluator that rejects every model
        return [False] * (self.K + 1)

    monkeypatch.setattr(Evaluator, "truth", always_false)
    result = run_cli("solve", counter)
    assert result.exit_code == 4
    assert "certification failed" in result.stderr
    assert "Traceback" not in result.stderr


def test_an_unexpected_exception_exits_4_without_a_traceback(counter: Path, monkeypatch) -> None:
    from cosmop_lang.pipeline import encoding

    def broken(*args, **kwargs):
        raise RuntimeError("boom")

    monkeypatch.delenv("COSMOP_DEBUG", raising=False)
    monkeypatch.setattr(encoding.Encoding, "problem", broken)
    result = run_cli("solve", counter)
    assert result.exit_code == 4
    assert result.stderr.startswith("internal error: RuntimeError: boom")
    assert "Traceback" not in result.stderr


# ---- the default backend ----
def test_the_default_backend_is_one_deterministic_solver() -> None:
    from cosmop_lang.backends.registry import get_backend

    backend = get_backend(default_backend())
    assert backend.deterministic and backend.is_installed()
    assert not default_backend().startswith("portfolio")


def test_the_default_backend_gives_the_same_trace_every_time(every_type: Path) -> None:
    runs = [solve_json(every_type)[1]["trace"] for _ in range(3)]
    assert runs[0] == runs[1] == runs[2]
