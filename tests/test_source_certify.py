"""Certification from the source program, the plain encoding and the unsat check (issue 12).

The certifier of `certify.source_eval` reads the parsed AST, never the expansion: it must
accept every trace the compiler finds (Clean Up, rooms, primitives with frames), reject a
tampered trace naming the piece and the instant, and agree with the evaluator of the expanded
program on random specs and traces. The unsat check re-decides unsat answers on its own plain
encoding with a second solver; `solve --verify` reports what was checked in JSON.
"""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

import pytest
from conftest import run_cli
from hypothesis import given
from hypothesis import strategies as st
from strategies import core_specs, examples, traces

from cosmop_lang.certify.evaluate import Evaluator
from cosmop_lang.certify.source_eval import (
    certify_source,
    check_plan,
    derive_plan,
)
from cosmop_lang.certify.source_program import read_program
from cosmop_lang.certify.unsat_check import check_unsat, second_solver, solver_family
from cosmop_lang.compiler import load_program, solve
from cosmop_lang.errors import CertificationError
from cosmop_lang.model.plan import extract_plan
from cosmop_lang.scene.load import load_scene
from cosmop_lang.source import Source

ROOT = Path(__file__).resolve().parent.parent
CLEANUP = ROOT / "examples" / "cleanup"
LAMPS = """\
set Lamps = {l1, l2}
var pos: int
var lit[Lamps]: bool
init pos == 0 & forall l in Lamps: !lit[l]
primitive Step := next(pos) == pos + 1 & forall l in Lamps: (X lit[l] <-> lit[l])
primitive Switch[l in Lamps] := X lit[l] & forall o in Lamps: o != l -> (X lit[o] <-> lit[o])
frame !(action == Step) -> next(pos) == pos
bound 3
spec last(pos == 1 & forall l in Lamps: lit[l])
"""


def _solved(source, scene=None, bound=None, consts=None):
    program = load_program(source, scene, consts)
    outcome = solve(program, bound)
    assert outcome.status == "sat"
    return program, outcome.states


def test_the_clean_up_trace_is_certified_from_the_source_and_its_plan_matches() -> None:
    scene = load_scene(CLEANUP / "scene.toml")
    program, trace = _solved(Source.from_file(CLEANUP / "task.cltl"), scene)
    prog = certify_source(program.modules, scene, {}, trace.values, trace.bound)
    assert [m.source.name.rsplit("/", 1)[-1] for m in program.modules] == \
        ["cosmop.cltl", "task.cltl"]  # the library is read through the import
    # one action member per primitive instance, in the compiler's order
    assert list(prog.instances) == list(program.table.enums["Action"].members)
    assert "Push[d1]" in prog.instances and "Leave[b2]" in prog.instances
    check_plan(derive_plan(prog, trace.values, trace.bound), extract_plan(program, trace))


def test_a_const_override_is_judged_with_its_new_value() -> None:
    scene = load_scene(CLEANUP / "scene.toml")
    consts = {"clearance": Fraction(100), "grip_gap": Fraction(100)}
    program, trace = _solved(Source.from_file(CLEANUP / "task.cltl"), scene, 30, consts)
    certify_source(program.modules, scene, consts, trace.values, trace.bound)
    # under the declared values (clearance 0, and so grip gap 0) the robot picks up from
    # 100 mm too far: the same trace fails PickUp
    with pytest.raises(CertificationError, match=r"violates primitive PickUp\[b\d\]"):
        certify_source(program.modules, scene, {}, trace.values, trace.bound)


def test_a_tampered_trace_is_rejected_naming_the_piece_and_the_instant() -> None:
    program, trace = _solved(LAMPS)
    values = {k: list(v) for k, v in trace.values.items()}
    values[("lit", ("l2",))][0] = True
    with pytest.raises(CertificationError) as err:
        certify_source(program.modules, None, {}, values, trace.bound)
    assert str(err.value) == (
        "<string>:4:1: error: certification failed: the solver's model violates init "
        "(<string>:4:1) at instant 0, judged from the source program; this is a bug in "
        "cosmop-lang, please report it with the input files\n"
        "  init pos == 0 & forall l in Lamps: !lit[l]\n"
        "  ^~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~")


def test_a_primitive_instance_is_judged_only_where_the_action_chooses_it() -> None:
    program, trace = _solved(LAMPS)
    values = {k: list(v) for k, v in trace.values.items()}
    k = values[("action", ())].index("Switch[l1]")
    values[("action", ())][k] = "Step"  # Step there leaves pos as it is: Step fails at k only
    with pytest.raises(CertificationError, match=f"violates primitive Step .* at instant {k},"):
        certify_source(program.modules, None, {}, values, trace.bound)


def test_an_action_that_is_no_member_is_rejected() -> None:
    program, trace = _solved(LAMPS)
    values = {k: list(v) for k, v in trace.values.items()}
    values[("action", ())][1] = "Switch[l3]"
    with pytest.raises(CertificationError,
                       match=r"action at instant 1 is 'Switch\[l3\]', not a value of type Action"):
        certify_source(program.modules, None, {}, values, trace.bound)


def test_a_plan_that_differs_from_the_trace_is_rejected() -> None:
    program, trace = _solved(LAMPS)
    prog = read_program(program.modules)
    printed = extract_plan(program, trace)
    assert printed is not None
    check_plan(derive_plan(prog, trace.values, trace.bound), printed)
    printed[1] = {**printed[1], "args": ["l9"]}
    with pytest.raises(CertificationError, match="step 2 of the plan printed does not match"):
        check_plan(derive_plan(prog, trace.values, trace.bound), printed)


@examples(150)
@given(data=st.data(), spec=core_specs(), bound=st.integers(0, 3))
def test_the_source_certifier_agrees_with_the_evaluator_of_the_expanded_program(
        data, spec, bound: int) -> None:
    program = load_program(spec.text)
    values = data.draw(traces(spec.signature, bound))
    enum_index = {m: i for e in program.table.enums.values() for i, m in enumerate(e.members)}
    evaluator = Evaluator(values, bound, enum_index)
    expected = all(evaluator.truth(c.formula)[k] for c in program.constraints
                   for k in ([0] if c.instants == "initial" else range(bound)))
    named = {key: [program.table.enums[program.table.vars[key[0]].type.enum_name].members[v]
                   for v in row] if program.table.vars[key[0]].type.is_enum else row
             for key, row in values.items()}
    try:
        certify_source(program.modules, None, {}, named, bound)
        got = True
    except CertificationError:
        got = False
    assert got == expected


# ---- the unsat check ----
def test_backend_names_map_to_their_solvers() -> None:
    assert [solver_family(n) for n in ("z3", "pysmt:z3", "smtlib:z3 -in", "yices",
                                        "smtlib:yices-smt2 --incremental", "pysmt:cvc5")] == \
        ["z3", "z3", "z3", "yices", "yices", "cvc5"]
    assert second_solver(["yices"]) == "z3"
    assert second_solver(["z3"]) == "yices"
    assert second_solver(["yices", "z3", "cvc5"]) is None


def test_an_unsat_bound_is_checked_by_a_second_solver() -> None:
    program = load_program(LAMPS)
    assert solve(program, 1).status == "unsat"
    assert check_unsat(program.modules, None, {}, 1, ["yices"], 60) == "checked:z3"
    assert check_unsat(program.modules, None, {}, 1, ["z3"], 60) == "checked:yices"
    assert check_unsat(program.modules, None, {}, 1, ["yices", "z3", "cvc5"], 60) == \
        "no second solver"


def test_an_unsat_claim_on_a_satisfiable_bound_is_a_disagreement_naming_both_answers() -> None:
    program = load_program(LAMPS)
    with pytest.raises(CertificationError) as err:
        check_unsat(program.modules, None, {}, 3, ["yices"], 60, answered_by="yices")
    assert str(err.value) == (
        "error: unsat check failed: yices answered unsat within bound 3, but z3 answered sat on "
        "the plain encoding of the source program; its model passes certification from the "
        "source, so the unsat answer is wrong. This is a bug in cosmop-lang, please report it "
        "with the input files")


def test_the_unsat_check_of_clean_up_below_its_bound_agrees() -> None:
    scene = load_scene(CLEANUP / "scene.toml")
    program = load_program(Source.from_file(CLEANUP / "task.cltl"), scene)
    assert check_unsat(program.modules, program.scene, {}, 20, ["z3"], 120) == \
        "checked:yices"


# ---- the CLI ----
@pytest.fixture
def lamps(tmp_path: Path) -> Path:
    path = tmp_path / "lamps.cltl"
    path.write_text(LAMPS, encoding="utf-8")
    return path


def _json(*args) -> tuple[int, dict]:
    result = run_cli("solve", *args, "-f", "json")
    return result.exit_code, json.loads(result.stdout)


def test_json_says_a_sat_answer_is_certified_and_has_no_unsat_entry(lamps: Path) -> None:
    code, data = _json(lamps)
    assert code == 0 and data["verified"] == {"sat": "certified"}


def test_json_says_an_unsat_answer_was_checked_by_the_second_solver(lamps: Path) -> None:
    code, data = _json(lamps, "--bound", "2")
    assert code == 1 and data["verified"] == {"sat": "certified", "unsat": "checked:z3"}
    code, data = _json(lamps, "--bound", "2", "--backend", "z3")
    assert data["verified"]["unsat"] == "checked:yices"
    for mode in ("sat", "none"):
        code, data = _json(lamps, "--bound", "2", "--verify", mode)
        assert code == 1 and data["verified"] == {"sat": "certified", "unsat": "skipped"}


def test_every_unsat_bound_of_the_search_is_checked(lamps: Path) -> None:
    code, data = _json(lamps, "--bound", "auto")
    assert code == 0 and data["bound"] == 3
    assert [(r["bound"], r["status"], r.get("verified")) for r in data["search"]] == \
        [(0, "unsat", "checked:z3"), (1, "unsat", "checked:z3"), (2, "unsat", "checked:z3"),
         (3, "sat", None)]
    assert data["verified"] == {"sat": "certified", "unsat": "checked:z3"}


def test_the_default_rule_skips_a_large_problem_and_all_forces_the_check(tmp_path: Path) -> None:
    from cosmop_lang.pipeline.verify import AUTO_LIMIT

    # n instances x 101 instants x 1 piece is just over the limit; it is unsat at once
    n = AUTO_LIMIT // 101 + 1
    spec = tmp_path / "big.cltl"
    spec.write_text("set Many = {" + ", ".join(f"e{i}" for i in range(n)) + "}\n"
                    "var v[Many]: int\nspec v[e0] > v[e0]\n", encoding="utf-8")
    code, data = _json(spec, "--bound", "100")
    assert code == 1 and data["verified"]["unsat"] == "skipped"
    code, data = _json(spec, "--bound", "100", "--verify", "all")
    assert code == 1 and data["verified"]["unsat"] == "checked:z3"


def test_a_bad_verify_mode_is_a_usage_error(lamps: Path) -> None:
    result = run_cli("solve", lamps, "--verify", "most")
    assert result.exit_code == 2
    assert "error: --verify takes auto, none, sat or all, not 'most'" in result.stderr
    result = run_cli("solve", lamps, "--verify-timeout", "0")
    assert result.exit_code == 2
    assert "--verify-timeout must be a positive number of seconds, not 0.0" in result.stderr


@examples(80)
@given(spec=core_specs(max_depth=3), bound=st.integers(0, 3),
       backend=st.sampled_from(["z3", "yices"]))
def test_the_plain_encoding_gets_the_compilers_answer_and_its_models_certify(
        spec, bound: int, backend: str) -> None:
    from cosmop_lang.certify.source_smt import encode_program
    from cosmop_lang.certify.unsat_check import plain_answer

    program = load_program(spec.text)
    expected = solve(program, bound).status
    prog = read_program(program.modules)
    status, values = plain_answer(prog, encode_program(prog, bound), bound, backend, 60)
    assert status == expected
    if status == "sat":
        certify_source(program.modules, None, {}, values, bound)
