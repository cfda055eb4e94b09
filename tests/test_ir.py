"""The typed IR: `Type` values, types and spans on the nodes, and rule tables that cover exactly
the operators of each stage (a missing rule is an internal error, exit 4, never a user error)."""

from __future__ import annotations

import pickle
from fractions import Fraction
from pathlib import Path

import pytest
from conftest import run_cli

from cosmop_lang.certify import evaluate
from cosmop_lang.certify.evaluate import Evaluator
from cosmop_lang.compiler import load_program
from cosmop_lang.errors import InternalError
from cosmop_lang.ir.nodes import CORE_OPS, SURFACE_OPS, Node, to_sexpr, walk_postorder
from cosmop_lang.ir.types import BOOL, INT, REAL, Type, enum_type
from cosmop_lang.passes import expand
from cosmop_lang.passes.expand import Expander
from cosmop_lang.temporal import lower
from cosmop_lang.temporal.lower import Lowering

GOLDEN = Path(__file__).parent / "golden"


# ---- Type ----
def test_types_describe_themselves_as_the_messages_do() -> None:
    assert [t.describe() for t in (BOOL, INT, REAL, enum_type("Mode"))] == [
        "a formula (bool)", "an int term", "a real term", "a value of enum `Mode`"]


def test_enum_types_are_equal_by_name_and_hash_alike() -> None:
    assert enum_type("Mode") == enum_type("Mode") != enum_type("Action")
    assert {enum_type("Mode"): 1}[enum_type("Mode")] == 1
    assert enum_type("Mode").enum_name == "Mode" and INT.enum_name is None
    assert pickle.loads(pickle.dumps(enum_type("Mode"))) == enum_type("Mode")


def test_numeric_types_and_sorts() -> None:
    assert [t.is_numeric for t in (BOOL, INT, REAL, enum_type("E"))] == [False, True, True, False]
    assert [t.sort for t in (BOOL, INT, REAL, enum_type("E"))] == ["Bool", "Int", "Real", "Int"]


def test_a_type_compared_with_a_string_is_a_loud_bug() -> None:
    # types used to be the strings "int", "enum:NAME": a leftover comparison must not pass silently
    with pytest.raises(TypeError, match="compared with the string 'int'"):
        _ = INT == "int"
    with pytest.raises(TypeError):
        _ = "bool" in (BOOL,)


def test_a_type_is_one_of_four_kinds() -> None:
    with pytest.raises(ValueError):
        Type("float")
    with pytest.raises(ValueError):
        Type("enum")


# ---- types on the nodes ----
def test_every_core_node_carries_its_type() -> None:
    program = load_program(GOLDEN / "rooms_quantified" / "spec.cltl")
    seen = {}
    for c in program.constraints:
        for n in walk_postorder(c.formula):
            assert isinstance(n.type, Type), to_sexpr(n)
            seen[to_sexpr(n)] = n.type
    assert seen["mode"] == seen["busy"] == enum_type("Mode")
    assert seen["t"] == REAL and seen["visited[r1]"] == BOOL
    assert seen["(shift wnext t)"] == REAL


def test_the_lowering_ignores_the_old_types_argument() -> None:
    # pipeline/encoding.py still passes `program.types` (now None); the nodes carry the types
    program = load_program("var c: int\nspec c > 0\n")
    assert program.types is None
    term = Lowering(program.table, program.types, 1).at(program.constraints[0].formula)[0]
    assert term.op == "cmp"


# ---- spans per occurrence ----
SHARED = "var p: bool\nvar q: bool\nbound 3\nspec q -> F p\nspec G !p\nspec q & F p\n"


def test_equal_subformulas_of_two_specs_keep_their_own_locations() -> None:
    program = load_program(SHARED)
    first, _, third = (c.formula for c in program.constraints)
    f1 = next(n for n in walk_postorder(first) if n.op == "F")
    f3 = next(n for n in walk_postorder(third) if n.op == "F")
    assert to_sexpr(f1) == to_sexpr(f3) == "(F p)"
    assert (f1.span.line, f1.span.column) == (4, 11)
    assert (f3.span.line, f3.span.column) == (6, 10)
    q3 = third.args[0]
    assert (q3.span.line, q3.span.column) == (6, 6)


def test_one_occurrence_expanded_twice_is_still_shared() -> None:
    # a definition inlined at two calls is one piece of source: one node
    program = load_program("var p: bool\ndef fp := F p\nspec fp | G p\nspec fp & X p\n")
    a, b = (c.formula for c in program.constraints)
    assert a.args[0] is b.args[0]
    assert (a.args[0].span.line, a.args[0].span.column) == (2, 11)


def test_explain_shows_each_piece_at_its_own_spec(tmp_path: Path) -> None:
    spec = tmp_path / "shared.cltl"
    spec.write_text(SHARED)
    result = run_cli("solve", spec, "--explain")
    assert result.exit_code == 1, result.stderr
    # the piece `q` of spec 3 used to point at the `q` of spec 1 (4:6), the first one interned
    assert f"{spec}:6:6: note: spec 3\n  spec q & F p\n       ^\n" in result.stderr
    assert f"{spec}:4:6: note: spec 1\n" in result.stderr


# ---- rule tables ----
def test_the_expander_has_a_rule_for_exactly_the_surface_operators() -> None:
    assert set(expand._HANDLERS) == SURFACE_OPS


def test_the_lowering_has_a_rule_for_exactly_the_core_operators() -> None:
    assert set(lower._RULES) == CORE_OPS


def test_the_certifier_has_a_rule_for_exactly_the_core_operators() -> None:
    assert set(evaluate._FORMULA_RULES) | evaluate.TERM_OPS == CORE_OPS


@pytest.mark.parametrize("example", ["counter", "rooms_quantified"])
def test_expansion_leaves_only_core_operators(example: str) -> None:
    program = load_program(GOLDEN / example / "spec.cltl")
    ops = {n.op for c in program.constraints for n in walk_postorder(c.formula)}
    assert ops <= CORE_OPS, ops - CORE_OPS


# ---- a missing rule is an internal error ----
def test_a_node_the_lowering_does_not_know_is_an_internal_error() -> None:
    program = load_program("var p: bool\n")
    with pytest.raises(InternalError, match="no lowering rule for the core node `bogus`") as e:
        Lowering(program.table, None, 2).at(Node("bogus", (), None, None, BOOL))
    assert e.value.exit_code == 4


def test_a_formula_the_certifier_does_not_know_is_an_internal_error() -> None:
    with pytest.raises(InternalError, match="no rule for `bogus`"):
        Evaluator({}, 2, {}).truth(Node("bogus", (), None, None, BOOL))


def test_a_term_the_certifier_does_not_know_is_an_internal_error() -> None:
    one = Node("num", (), Fraction(1), None, INT)
    atom = Node("cmp", (Node("bogus", (), None, None, INT), one), "<", None, BOOL)
    with pytest.raises(InternalError, match="no rule for `bogus`"):
        Evaluator({}, 2, {}).truth(atom)


def test_a_surface_node_the_expander_does_not_know_is_an_internal_error() -> None:
    program = load_program("var p: bool\n")
    with pytest.raises(InternalError, match="no expansion rule for `bogus`") as e:
        Expander(program.table).formula(Node("bogus"))
    assert e.value.exit_code == 4
