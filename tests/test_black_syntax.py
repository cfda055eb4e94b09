"""benchmarks/black_syntax.py: BLACK's formula syntax, parsed as BLACK parses it, as `.cltl`."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

from black_syntax import Unsupported, translate

import cosmop_lang as cl


def spec_line(text: str, sort: str = "int") -> str:
    out = translate(text, sort)
    return out.splitlines()[-1]


@pytest.mark.parametrize(("black", "cltl"), [
    # BLACK: `->` (40) binds tighter than `&` (30), which binds tighter than `|` (20)
    ("a & b -> c", "spec a & (b -> c)"),
    ("a -> b & c", "spec (a -> b) & c"),
    ("a | b & c", "spec a | b & c"),
    # all of BLACK's binary operators are left-associative
    ("a -> b -> c", "spec (a -> b) -> c"),
    ("a U b U c", "spec (a U b) U c"),
    ("a <-> b <-> c", "spec a <-> b <-> c"),
    # a prefix operator takes one primary
    ("G a & b", "spec G a & b"),
    ("G (a & b)", "spec G (a & b)"),
    ("X a U b", "spec X a U b"),
    ("a U X (b | c)", "spec a U X (b | c)"),
    # the spellings: ~, !, NOT; &&, AND; ||; =>, THEN; <=>, IFF; V is R; True, False
    ("~a && NOT b || c => d", "spec !a & !b | (c -> d)"),
    ("(a <=> b) IFF (c V d)", "spec a <-> b <-> c R d"),
    ("True -> wX False", "spec true -> wX false"),
    ("Z H O Y a S b T c", "spec (Z H O Y a S b) T c"),
    ("a W (b M c)", "spec a W b M c"),
])
def test_operators_parse_as_black_parses_them(black: str, cltl: str) -> None:
    assert spec_line(black) == cltl


@pytest.mark.parametrize(("black", "cltl"), [
    ("(x = 0) & G(wnext(x) = x + 1) & F(x = 10)",
     "spec x == 0 & G wnext(x) == x + 1 & F x == 10"),
    ("x != y & x <= 2 & y >= 3 & x < y & y > x",
     "spec x != y & x <= 2 & y >= 3 & x < y & y > x"),
    # BLACK's unary minus takes the whole term after it
    ("-x + 1 > 0", "spec -(x + 1) > 0"),
    ("(-x) + 1 > 0", "spec -x + 1 > 0"),
    ("x - (y - 1) = 2 * (x + y)", "spec x - (y - 1) == 2 * (x + y)"),
    ("x - y - 1 = 0", "spec x - y - 1 == 0"),
    ("next(prev(x)) = wprev(x) / 2.5", "spec next(prev(x)) == wprev(x) / 2.5"),
])
def test_terms_and_relations(black: str, cltl: str) -> None:
    assert spec_line(black) == cltl


def test_declarations_names_and_sorts() -> None:
    out = translate("p & x > 0 & G({raw name} | last | in)", "real")
    assert out == (
        "var p: bool\nvar x: real\nvar q_raw_name: bool\nvar q_last: bool\nvar q_in: bool\n"
        "spec p & x > 0 & G (q_raw_name | q_last | q_in)\n")


@pytest.mark.parametrize(("black", "why"), [
    ("f(x) = 0", "uninterpreted functions"),
    ("r(x, y)", "uninterpreted"),
    ("x * y > 0", "not linear"),
    ("1.0 / c > 0", "not linear"),
    ("exists x : Int . x > 0", "exists"),
    ("p &", "BLACK would reject"),
    ("p q", "BLACK would reject"),
    ("p # q", "unrecognized input character"),
    ("p = q & p", "used both as a proposition and as a term"),
])
def test_what_cannot_be_said_is_refused(black: str, why: str) -> None:
    with pytest.raises(Unsupported, match=why):
        translate(black)


def test_deep_nesting_translates() -> None:
    # (parentheses cost BLACK's parser, and this one, quadratic time: each one first tries
    # to read a relational atom through all those inside it)
    parens, chain = 500, 20_000
    out = spec_line("(" * parens + "p" + ")" * parens + " & " + "X " * chain + "q")
    assert out == "spec p & " + "X " * chain + "q"


@pytest.mark.parametrize(("black", "sort", "K", "status", "bound"), [
    # BLACK's scalable-1-10: x counts up to 10, which takes 11 states
    ("(x = 0) & G(wnext(x) = x + 1) & F(x = 10)", "int", 10, "sat", 10),
    ("(x = 0) & G(wnext(x) = x + 1) & F(x = 10)", "int", 9, "unsat", 9),
    ("c = 1.0 & G wnext(c) = 10.0 * c & X X(x = c & G wnext(x) = x / 10.0 & F x = 1.0)",
     "real", 5, "sat", 4),
    # `a & b -> c` is `a & (b -> c)`: sat with b false
    ("a & b -> c & !c", "int", 0, "sat", 0),
    ("G a & F !a", "int", 5, "unsat", 5),
])
def test_translations_answer_as_black_does(black: str, sort: str, K: int, status: str,
                                           bound: int) -> None:
    result = cl.solve(text=translate(black, sort), bound="auto", min_bound=0, max_bound=K)
    assert (result.status, result.bound) == (status, bound)
