"""The public Python API (`import cosmop_lang as cl`): what the one-pipeline issue promises."""

from __future__ import annotations

import itertools
from fractions import Fraction
from pathlib import Path

import pytest

import cosmop_lang as cl
from cosmop_lang.examples import write_cleanup

COUNTER = "var p: bool\nvar c: int\nbound 5\nspec c == 0 & G(wnext(c) == c + 1 | wnext(c) == c) & F(c >= 3 & p)\n"


def test_the_package_lists_its_public_names() -> None:
    for name in ("solve", "load", "compile", "check", "CosmopError", "SolveResult", "__version__"):
        assert name in cl.__all__
        assert getattr(cl, name) is not None
    assert callable(cl.check) and callable(cl.solve) and callable(cl.compile)


def test_solve_from_text_gives_a_certified_trace_keyed_by_labels() -> None:
    r = cl.solve(text=COUNTER)
    assert (r.status, r.bound, r.exit_code) == ("sat", 5, 0)
    assert len(r.trace) == 6
    assert r.trace[0] == {"p": r.trace[0]["p"], "c": 0}
    # the trace follows the spec step by step: c starts at 0, grows by 0 or 1, reaches 3 with p
    cs = [row["c"] for row in r.trace]
    assert cs[0] == 0 and all(b - a in (0, 1) for a, b in itertools.pairwise(cs))
    assert any(row["c"] >= 3 and row["p"] for row in r.trace)


def test_solve_from_a_path_equals_solve_from_text(tmp_path: Path) -> None:
    path = tmp_path / "counter.cltl"
    path.write_text(COUNTER, encoding="utf-8")
    assert cl.solve(path).trace == cl.solve(text=COUNTER).trace
    assert cl.solve(str(path), bound=2).status == "unsat"


def test_bound_auto_with_a_min_bound() -> None:
    r = cl.solve(text=COUNTER, bound="auto")
    assert r.bound == 3 and [s["bound"] for s in r.search] == [0, 1, 2, 3]
    r = cl.solve(text=COUNTER, bound="auto", min_bound=4, max_bound=6)
    assert r.bound == 4 and len(r.search) == 1
    r = cl.solve(text=COUNTER, bound="auto", max_bound=2)
    assert (r.status, r.bound, r.exit_code) == ("unsat", 2, 1)


def test_a_loaded_program_solves_at_several_bounds() -> None:
    prog = cl.load(text=COUNTER)
    assert [prog.solve(bound=k).status for k in (2, 3, 4)] == ["unsat", "sat", "sat"]
    assert prog.compile(bound=1).startswith("(set-option :produce-models true)\n")


def test_the_plan_entries_are_the_plan_file_entries(tmp_path: Path) -> None:
    from cosmop_lang.model.planfile import plan_document

    write_cleanup(tmp_path)
    r = cl.solve(tmp_path / "task.cltl", scene=tmp_path / "scene.toml", bound=24,
                 consts={"clearance": 100})
    assert r.status == "sat" and len(r.plan) == 24
    document = plan_document(r.program, r.states, r.plan)
    assert document["plan"] == r.plan
    assert document["consts"] == {"clearance": 100}
    assert r.to_json(timings=False)["plan"] == r.plan
    assert r.trace[0]["x"] == Fraction(r.to_json()["trace"][0]["x"])


def test_to_json_is_the_solve_document() -> None:
    r = cl.solve(text=COUNTER, bound=3)
    doc = r.to_json()
    assert doc["status"] == "sat" and doc["bound"] == 3 and len(doc["trace"]) == 4
    assert set(doc["timings"]) == {"parse_s", "compile_s", "solve_s", "certify_s"}
    assert "timings" not in r.to_json(timings=False)


def test_errors_raise_one_root_class_with_the_cli_location() -> None:
    with pytest.raises(cl.CosmopError) as info:
        cl.solve(text="var p: bool\nspec p &&& q", bound=1)
    e = info.value
    assert (e.file, e.line, e.column, e.exit_code) == ("<string>", 2, 8, 2)
    assert isinstance(e, ValueError)
    with pytest.raises(cl.CosmopError, match="no bound"):
        cl.solve(text="var p: bool\nspec p")
    with pytest.raises(cl.CosmopError, match="not both"):
        cl.solve("x.cltl", text="var p: bool")
    with pytest.raises(cl.CosmopError, match="no constant `nope` is declared"):
        cl.solve(text=COUNTER, consts={"nope": 1})


def test_library_messages_name_api_settings_not_cli_flags() -> None:
    with pytest.raises(cl.CosmopError) as info:
        cl.solve(text="var p: bool\nspec p")
    assert "--" not in info.value.message
    with pytest.raises(cl.CosmopError) as info:
        cl.solve(text=COUNTER, bound="auto", min_bound=5, max_bound=2)
    assert "--" not in info.value.message and "5" in info.value.message


def test_check_returns_diagnostics() -> None:
    assert cl.check(text=COUNTER) == []
    (d,) = cl.check(text="var p: bool\nspec F q")
    assert (d.severity, d.file, d.line, d.column) == ("error", "<string>", 2, 8)
    assert "unknown name `q`" in d.message


def test_compile_refuses_a_search() -> None:
    with pytest.raises(cl.CosmopError, match="whole-number bound"):
        cl.compile(text=COUNTER, bound="auto")


def test_explain_gives_a_core_with_locations() -> None:
    r = cl.solve(text=COUNTER, bound=2, explain=True)
    assert r.status == "unsat"
    core = r.explanation.core
    assert core and all(p.file == "<string>" and p.line == 4 for p in core)
    assert r.explanation.sat_at == 3
    assert r.to_json()["explanation"]["core"][0]["label"] == "spec 1"
