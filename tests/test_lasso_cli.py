"""Infinite semantics through the CLI and the API: the `semantics` statement and
`--semantics`, JSON `loop`, the text table's loop marks, plan files, plots, `--bound auto`,
`--explain`, the finite-trace-trap warning, and the located errors of bad input."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import pytest
from conftest import ROOT, run_cli

import cosmop_lang as cl

TOGGLE = """\
var p: bool
semantics infinite
bound 3
spec G F p & G F !p & G(p -> X !p)
"""


def test_json_has_the_loop_and_k_plus_1_states(spec_file) -> None:
    result = run_cli("solve", spec_file(TOGGLE), "--format", "json", "--backend", "z3")
    assert result.exit_code == 0
    data = json.loads(result.stdout)
    assert data["status"] == "sat" and len(data["trace"]) == 4
    loop = data["loop"]
    ps = [s["p"] for s in data["trace"]]
    word = ps + ps[loop:] * 3  # the lasso, unrolled: p recurs and never twice in a row
    assert any(word[loop:]) and not all(word[loop:])
    assert not any(a and b for a, b in itertools.pairwise(word))


def test_the_text_table_marks_the_loop(spec_file) -> None:
    out = run_cli("solve", spec_file(TOGGLE), "--backend", "z3").stdout
    loop = cl.solve(text=TOGGLE, backend="z3").loop
    lines = out.splitlines()
    assert lines[1] == f"a lasso: states 0..3, then {loop}..3 again forever"
    assert lines[3 + loop].endswith("<- loop")
    assert lines[3 + 3].endswith(f"-> back to {loop}") or loop == 3


def test_the_flag_overrides_the_statement(spec_file) -> None:
    path = spec_file(TOGGLE)
    assert run_cli("solve", path, "--semantics", "finite").exit_code == 1
    assert run_cli("solve", path).exit_code == 0
    finite = spec_file(TOGGLE.replace("semantics infinite\n", ""), "finite.cltl")
    assert run_cli("solve", finite, "--semantics", "infinite").exit_code == 0
    assert run_cli("check", finite, "--semantics", "infinite").exit_code == 0


def test_the_api_takes_semantics_and_results_have_the_loop() -> None:
    text = TOGGLE.replace("semantics infinite\n", "")
    assert cl.solve(text=text).status == "unsat"
    assert cl.solve(text=text).loop is None
    r = cl.solve(text=text, semantics="infinite", bound=1)
    assert r.status == "sat" and r.loop == 0 and r.to_json()["loop"] == 0
    assert cl.load(text=text, semantics="infinite").program.semantics == "infinite"


def test_bound_auto_finds_the_smallest_bound_with_a_lasso(spec_file) -> None:
    result = run_cli("solve", spec_file(TOGGLE), "--bound", "auto", "--format", "json")
    data = json.loads(result.stdout)
    assert [s["status"] for s in data["search"]] == ["unsat", "sat"]
    assert data["bound"] == 1 and data["loop"] == 0


def test_explain_works_on_lassos(spec_file) -> None:
    result = run_cli("solve", spec_file(TOGGLE), "--bound", "0", "--explain")
    assert result.exit_code == 1
    assert "explain: these pieces hold together within bound 1: the bound 0 is too short" \
        in result.stderr


def test_agreeing_semantics_statements_may_repeat_across_imports(tmp_path: Path) -> None:
    (tmp_path / "lib.cltl").write_text("semantics infinite\ndef often(a) := G F a\n")
    (tmp_path / "task.cltl").write_text("import lib\nsemantics infinite\nvar p: bool\n"
                                       "spec often(p) & often(!p)\n")
    assert run_cli("solve", tmp_path / "task.cltl", "--bound", "1").exit_code == 0


# ---- bad input: exact located messages ----
def test_conflicting_semantics_statements_are_a_located_error(spec_file) -> None:
    path = spec_file("semantics infinite\nvar p: bool\nsemantics finite\nspec p\n", "c.cltl")
    result = run_cli("check", path)
    assert result.exit_code == 2
    assert result.stderr == (
        f"{path}:3:1: error: `semantics finite` conflicts with `semantics infinite` at "
        f"{path}:1:1; a program is read over one kind of trace\n"
        "  semantics finite\n  ^~~~~~~~~~~~~~~~\n"
        f"{path}:1:1: note: here\n  semantics infinite\n  ^~~~~~~~~~~~~~~~~~\n")


def test_a_conflict_across_an_import_points_at_both(tmp_path: Path) -> None:
    (tmp_path / "lib.cltl").write_text("semantics finite\n")
    task = tmp_path / "task.cltl"
    task.write_text("import lib\nsemantics infinite\nvar p: bool\nspec p\n")
    result = run_cli("check", task)
    assert result.exit_code == 2
    assert result.stderr.startswith(
        f"{task}:2:1: error: `semantics infinite` conflicts with `semantics finite` at "
        f"{tmp_path / 'lib.cltl'}:1:1; a program is read over one kind of trace\n")


def test_last_under_infinite_semantics_is_a_located_error(spec_file) -> None:
    path = spec_file("var p: bool\nsemantics infinite\nspec F(p & last)\n", "l.cltl")
    result = run_cli("solve", path)
    assert result.exit_code == 2
    assert result.stderr == (
        f"{path}:3:12: error: `last` has no meaning under `semantics infinite`: an infinite "
        "trace has no last instant; use `semantics finite`, or say it with F/G\n"
        "  spec F(p & last)\n             ^~~~\n")


def test_last_of_a_formula_under_the_flag_is_a_located_error(spec_file) -> None:
    path = spec_file("var p: bool\nbound 2\nspec last(p)\n", "l.cltl")
    assert run_cli("solve", path).exit_code == 0
    result = run_cli("solve", path, "--semantics", "infinite")
    assert result.exit_code == 2
    assert result.stderr.startswith(f"{path}:3:6: error: `last(φ)` has no meaning under ")


def test_last_inside_an_imported_library_points_at_it_and_names_the_import(
        tmp_path: Path) -> None:
    lib, task = tmp_path / "mylib.cltl", tmp_path / "task.cltl"
    lib.write_text("def done(x) := last(x)\n")
    task.write_text("import mylib\nvar p: bool\nsemantics infinite\nspec done(p)\n")
    result = run_cli("check", task)
    assert result.exit_code == 2
    assert result.stderr == (
        f"{lib}:1:16: error: `last(φ)` has no meaning under `semantics infinite`: an infinite "
        f"trace has no last instant (in the library `mylib`, imported at {task}:1:8); use "
        "`semantics finite`, or say it with F/G\n"
        "  def done(x) := last(x)\n                 ^~~~~~~\n"
        f"{task}:1:8: note: here\n  import mylib\n         ^~~~~\n")


def test_the_semantics_words_are_reserved(spec_file) -> None:
    for word in ("semantics", "finite", "infinite"):
        result = run_cli("check", spec_file(f"var {word}: bool\n", "r.cltl"))
        assert result.exit_code == 2
        assert f"`{word}` is a reserved word and cannot be used as a name" in result.stderr


def test_a_bad_semantics_word_and_flag(spec_file) -> None:
    result = run_cli("check", spec_file("semantics forever\n", "s.cltl"))
    assert result.exit_code == 2 and "expected `finite` or `infinite`" in result.stderr
    result = run_cli("check", spec_file("var p: bool\n", "t.cltl"), "--semantics", "lasso")
    assert result.exit_code == 2
    assert result.stderr == "error: the semantics must be `finite` or `infinite`, not 'lasso'\n"


# ---- the finite-trace trap ----
TRAP = "var p: bool\nvar q: bool\nbound 3\nspec G F p & G(p -> F q)\nspec F G q\n"


def test_g_f_and_f_g_under_finite_semantics_warn_with_their_location(spec_file) -> None:
    path = spec_file(TRAP, "trap.cltl")
    result = run_cli("solve", path)
    assert result.exit_code == 0  # unchanged
    warnings = [line for line in result.stderr.splitlines() if ": warning: " in line]
    assert [w.split(": warning: ")[0] for w in warnings] == [f"{path}:4:6", f"{path}:5:6"]
    assert warnings[0].split(": warning: ")[1] == (
        "`G F φ` under finite semantics only asks φ at the last instant K (a trace 0..K has no "
        "recurrence); for \"infinitely often\" or \"from some instant on, forever\" write "
        "`semantics infinite` (or pass --semantics infinite)")
    assert "`F G φ`" in warnings[1]
    assert "  spec G F p & G(p -> F q)\n       ^~~~~" in result.stderr


def test_the_api_result_carries_the_trap_warnings() -> None:
    r = cl.solve(text=TRAP)
    assert [w.split(": ")[0] for w in r.warnings] == ["<string>:4:6", "<string>:5:6"]
    assert r.to_json()["warnings"] == r.warnings
    assert cl.solve(text=TRAP, semantics="infinite").warnings == []


def test_g_of_p_implies_f_q_gets_no_warning_and_infinite_gets_none(spec_file) -> None:
    assert "warning" not in run_cli("solve", spec_file("var p: bool\nvar q: bool\nbound 3\n"
                                                       "spec G(p -> F q)\n")).stderr
    assert "warning" not in run_cli("solve", spec_file(TRAP, "t.cltl"), "--semantics",
                                    "infinite").stderr


# ---- the patrol example: solve, plan file, plot ----
@pytest.fixture(scope="module")
def patrol(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("patrol")
    assert run_cli("example", "patrol", "-o", out).exit_code == 0
    return out


def test_patrol_solves_with_a_lasso_plan_of_k_plus_1_steps(patrol: Path) -> None:
    result = run_cli("solve", patrol / "task.cltl", "--plan-out", patrol / "plan.json",
                     "--format", "json")
    assert result.exit_code == 0
    data = json.loads(result.stdout)
    K, loop = data["bound"], data["loop"]
    assert len(data["plan"]) == K + 1 and len(data["trace"]) == K + 1
    # the last step ends where the loop starts
    last, start = data["plan"][-1]["pose"][:2], data["trace"][loop]
    assert last == [start["x"], start["y"]]
    document = json.loads((patrol / "plan.json").read_text())
    assert document["loop"] == loop and len(document["plan"]) == K + 1


def test_patrol_plot_draws_the_loop(patrol: Path) -> None:
    if not (patrol / "plan.json").exists():
        run_cli("solve", patrol / "task.cltl", "--plan-out", patrol / "plan.json")
    out = patrol / "plan.svg"
    result = run_cli("plot", patrol / "task.cltl", "--scene", patrol / "scene.toml", "--plan",
                     patrol / "plan.json", "-o", out)
    assert result.exit_code == 0
    assert 'id="loop"' in out.read_text()


def test_the_bundled_patrol_example_is_the_one_written() -> None:
    assert (ROOT / "examples" / "patrol" / "task.cltl").read_text().count("semantics infinite")


def test_a_plan_file_with_a_bad_loop_is_refused(patrol: Path, tmp_path: Path) -> None:
    if not (patrol / "plan.json").exists():
        run_cli("solve", patrol / "task.cltl", "--plan-out", patrol / "plan.json")
    document = json.loads((patrol / "plan.json").read_text())
    document["loop"] = document["bound"] + 1
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(document))
    result = run_cli("plot", patrol / "task.cltl", "--scene", patrol / "scene.toml", "--plan",
                     bad, "-o", tmp_path / "x.svg")
    assert result.exit_code == 2
    assert f"'loop' must be an integer from 0 to the bound {document['bound']}" in result.stderr


# ---- cosmopc verify on lassos ----
PROPERTIES = """\
var p: bool
semantics infinite
bound 2
spec G(p <-> X !p)
property recurs := G F p
property never := G !p
"""


def test_verify_checks_properties_on_every_lasso(spec_file) -> None:
    result = run_cli("verify", spec_file(PROPERTIES, "v.cltl"), "--format", "json")
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert [(p["name"], p["status"]) for p in data["properties"]] == [
        ("recurs", "holds"), ("never", "violated")]
    cex = data["properties"][1]["counterexample"]
    ps = [s["p"] for s in cex["trace"]]
    assert cex["bound"] == 2 and 0 <= cex["loop"] <= 2 and any(ps[cex["loop"]:])
    finite = run_cli("verify", spec_file(PROPERTIES, "v.cltl"), "--semantics", "finite")
    assert "property recurs: violated at bound 2" in finite.stdout
    assert "`G F φ` under finite semantics" in finite.stderr


def test_the_api_verifies_on_lassos() -> None:
    text = PROPERTIES.replace("semantics infinite\n", "")
    result = cl.verify(text=text, semantics="infinite")
    assert [p.status for p in result.properties] == ["holds", "violated"]
    assert result.properties[1].counterexample.loop is not None
    assert [p.status for p in cl.verify(text=text).properties] == ["violated", "violated"]
