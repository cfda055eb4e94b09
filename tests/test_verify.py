"""`property NAME := φ` and `cosmopc verify`: verdicts, counterexamples, bounds, exit codes.

The model here is deterministic (p toggles from false, q becomes true after the first p), so
its one trace at each bound is known and every counterexample is checked exactly, step by step.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

import cosmop_lang as cl

MODEL = """\
var p: bool
var q: bool
init !p & !q
frame (X p) <-> !p
frame (X q) <-> (q | p)
"""
PROPERTIES = """\
property never_p := G !p
property q_after_p := G (p -> X q | last)
property p_soon := F[0,1] p
property past := G (q -> O[1,2] p)
"""


def the_trace(K: int) -> dict[str, list[bool]]:
    """The model's only trace with K+1 instants."""
    p = [k % 2 == 1 for k in range(K + 1)]
    q = [k >= 2 for k in range(K + 1)]
    return {"p": p, "q": q}


def satisfies_the_model(trace: dict[str, list[bool]]) -> bool:
    p, q = trace["p"], trace["q"]
    steps = range(len(p) - 1)
    return (not p[0] and not q[0] and all(p[k + 1] == (not p[k]) for k in steps)
            and all(q[k + 1] == (q[k] or p[k]) for k in steps))


def rows(counterexample: dict) -> dict[str, list[bool]]:
    return {v: [s[v] for s in counterexample["trace"]] for v in ("p", "q")}


@pytest.fixture
def spec(spec_file):
    return spec_file(MODEL + PROPERTIES)


def test_a_violated_property_has_the_exact_counterexample(cli, spec: Path) -> None:
    run = cli("verify", spec, "--bound", "3", "-f", "json")
    assert run.exit_code == 1
    doc = json.loads(run.stdout)
    assert doc["status"] == "violated" and doc["bound"] == 3
    verdicts = {p["name"]: p["status"] for p in doc["properties"]}
    assert verdicts == {"never_p": "violated", "q_after_p": "holds", "p_soon": "holds",
                        "past": "holds"}
    (cex,) = [p["counterexample"] for p in doc["properties"] if "counterexample" in p]
    assert cex["bound"] == 3
    trace = rows(cex)
    assert trace == the_trace(3)
    assert satisfies_the_model(trace)  # init and every step, checked here by hand
    assert any(trace["p"])  # and it violates G !p


def test_the_json_document_has_the_documented_shape(cli, spec_file) -> None:
    path = spec_file(MODEL + "property never_p := G !p\nproperty fine := G !(p & q) | true\n")
    doc = json.loads(cli("verify", path, "--bound", "1", "-f", "json").stdout)
    assert doc == {"status": "violated", "bound": 1, "properties": [
        {"name": "never_p", "status": "violated", "counterexample": {
            "bound": 1, "trace": [{"p": False, "q": False}, {"p": True, "q": False}]}},
        {"name": "fine", "status": "holds"}]}


def test_the_text_output_is_one_line_per_property_then_the_tables(cli, spec: Path) -> None:
    run = cli("verify", spec, "--bound", "3", "--verify", "none")
    assert run.stdout.splitlines() == [
        "property never_p: violated at bound 3",
        "property q_after_p: holds at bound 3",
        "property p_soon: holds at bound 3",
        "property past: holds at bound 3",
        "",
        "counterexample to never_p (bound 3):",
        "k  p  q",
        "0  .  .",
        "1  T  .",
        "2  .  T",
        "3  T  T",
    ]


def test_auto_reports_each_violation_at_its_smallest_bound(cli, spec: Path) -> None:
    run = cli("verify", spec, "--bound", "auto", "--max-bound", "4", "-f", "json")
    assert run.exit_code == 1
    doc = json.loads(run.stdout)
    assert doc["bound"] == 4
    found = {p["name"]: p.get("counterexample") for p in doc["properties"]}
    # F[0,1] p is false at K = 0 only (no instant 1); G !p fails first at K = 1
    assert found["p_soon"]["bound"] == 0 and rows(found["p_soon"]) == the_trace(0)
    assert found["never_p"]["bound"] == 1 and rows(found["never_p"]) == the_trace(1)
    assert found["q_after_p"] is None and found["past"] is None


def test_every_property_holding_exits_0_and_the_unsat_answers_are_checked(cli, spec_file
                                                                        ) -> None:
    path = spec_file(MODEL + "property q_after_p := G (p -> X q | last)\n"
                     "property window := G (q -> O[1,2] p)\n")
    run = cli("verify", path, "--bound", "auto", "--max-bound", "3", "--verify", "all")
    assert run.exit_code == 0, run.stderr
    lines = run.stdout.splitlines()
    assert len(lines) == 2
    assert lines[0].startswith("property q_after_p: holds at every bound 0..3 (unsat checked by ")
    assert lines[1].startswith("property window: holds at every bound 0..3 (unsat checked by ")


def test_a_model_without_a_trace_warns_that_properties_hold_vacuously(cli, spec_file) -> None:
    path = spec_file(MODEL + "spec F[5,6] p\nproperty never_p := G !p\n")
    run = cli("verify", path, "--bound", "3")
    assert run.exit_code == 0
    assert run.stdout.splitlines() == ["property never_p: holds at bound 3 (unsat checked by "
                                       + run.stdout.split("checked by ")[1].split(")")[0] + ")"]
    assert run.stderr == (f"{path}: warning: the model (specs, init and primitives) has no trace "
                          "at bound 3: every property holds there vacuously\n")


def test_auto_names_the_bounds_where_the_model_has_no_trace(cli, spec_file) -> None:
    path = spec_file(MODEL + "spec F[2,2] q\nproperty never_p := G !p\n")
    run = cli("verify", path, "--bound", "auto", "--max-bound", "3")
    assert run.exit_code == 1
    assert "has no trace at bounds 0, 1: every property holds there vacuously" in run.stderr
    assert run.stdout.splitlines()[0] == "property never_p: violated at bound 2"


def test_a_counterexample_of_a_program_with_primitives_is_a_plan(spec_file) -> None:
    path = spec_file("var x: int\ninit x == 0\nprimitive Inc := next(x) == x + 1\n"
                     "primitive Stay := next(x) == x\nproperty small := G (x <= 1)\n")
    result = cl.verify(path, bound="auto", max_bound=3)
    (verdict,) = result.properties
    cex = verdict.counterexample
    assert verdict.status == "violated" and cex.bound == 2
    assert [s["primitive"] for s in cex.plan] == ["Inc", "Inc"]
    assert [row["x"] for row in cex.trace] == [0, 1, 2]
    assert result.to_json()["properties"][0]["counterexample"]["plan"] == cex.plan


def test_the_api_returns_the_verdicts(spec_file) -> None:
    result = cl.verify(text=MODEL + PROPERTIES, bound=2, verify="none")
    assert result.status == "violated" and result.exit_code == 1
    assert [(p.name, p.status) for p in result.properties] == [
        ("never_p", "violated"), ("q_after_p", "holds"), ("p_soon", "holds"), ("past", "holds")]
    assert result.properties[0].counterexample.trace == [
        {"p": False, "q": False}, {"p": True, "q": False}, {"p": False, "q": True}]
    assert result.vacuous == []


def test_solve_ignores_properties_and_says_how_many(cli, spec: Path) -> None:
    run = cli("solve", spec, "--bound", "2")
    assert run.exit_code == 0
    assert run.stderr == (f"note: solve ignores the 4 property statements of {spec}; check them "
                          "with `cosmopc verify`\n")


def test_a_property_with_an_undeclared_name_is_a_located_error(cli, spec_file) -> None:
    path = spec_file(MODEL + "property bad := G (p -> F r)\n")
    run = cli("verify", path, "--bound", "2")
    assert run.exit_code == 2
    assert run.stderr == (f"{path}:6:27: error: unknown name `r`\n"
                          "  property bad := G (p -> F r)\n"
                          "                            ^\n")


def test_usage_errors_exit_2(cli, spec_file, spec: Path) -> None:
    run = cli("verify", spec, "--bound", "auto")
    assert run.exit_code == 2
    assert "verify --bound auto needs --max-bound K" in run.stderr
    bare = spec_file(MODEL, "bare.cltl")
    run = cli("verify", bare, "--bound", "2")
    assert run.exit_code == 2
    # the `FILE: error:` form (found by benchmarks/fuzz_cli: it was `error: FILE declares ...`)
    assert run.stderr == (f"{bare}: error: no property to check: add one, e.g. "
                          "`property safe := G !collision`\n")
    twice = spec_file(MODEL + "property a := p\nproperty a := q\n", "twice.cltl")
    run = cli("verify", twice, "--bound", "2")
    assert run.exit_code == 2
    assert f"{twice}:7:10: error: property `a` is already declared" in run.stderr


def test_property_is_a_reserved_word(cli, spec_file) -> None:
    path = spec_file("var property: bool\n")
    run = cli("check", path)
    assert run.exit_code == 2
    assert "`property` is a reserved word and cannot be used as a name" in run.stderr


def test_the_help_states_the_exit_codes(cli) -> None:
    text = " ".join(cli("verify", "--help").stdout.split())
    assert ("Exit 0 every property holds, 1 some property is violated, 2 usage or input error, "
            "3 unknown or timeout, 4 internal error or certification failure.") in text


def test_a_resource_limit_exits_3(cli, spec: Path) -> None:
    run = cli("verify", spec, "--bound", "3", "--max-terms", "5")
    assert run.exit_code == 3
    # (how many terms: the bound-by-bound encoding's count, pipeline.incremental)
    assert re.fullmatch(r"error: the encoding grew past the limit of 5 terms \(\d+ so far at "
                        r"bound 3\); raise it with --max-terms N or lower the bound\n", run.stderr)


def test_the_spec_bound_line_is_the_default_bound(cli, spec_file) -> None:
    path = spec_file(MODEL + "bound 2\nproperty never_p := G !p\n")
    doc = json.loads(cli("verify", path, "-f", "json").stdout)
    assert doc["bound"] == 2
    assert rows(doc["properties"][0]["counterexample"]) == the_trace(2)
