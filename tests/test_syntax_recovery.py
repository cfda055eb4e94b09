"""`parse_module_all`: every syntax error the front end can recover from, at least one per
statement, each located as `parse_module` would locate it, and the statements that parsed."""

from __future__ import annotations

import pytest
from ast_dump import dump_error, dump_value
from strategies import random_mutation

from cosmop_lang.errors import CosmopError, SyntaxError_
from cosmop_lang.source import Source
from cosmop_lang.syntax.build import parse_module
from cosmop_lang.syntax.recover import parse_module_all, statement_starts

EXPECTED_FORMULA = ("unexpected end of input; expected a formula or term (a name, a number, "
                    "`(`, or an operator such as `!` or `F`)")


def errors_of(text: str) -> list[tuple[int, int, str]]:
    _, errors = parse_module_all(Source("spec.cltl", text))
    return [(e.spans[0].line, e.spans[0].column, e.message) for e in errors]


def test_one_error_in_each_of_several_statements_is_reported_for_each() -> None:
    text = ("var p: bool\nvar q bool\nspec p &&\nconst K = 2\nspec p # q\nvar set: int\n"
            "spec p & q\nspec (p\n")
    assert errors_of(text) == [
        (2, 7, "unexpected `bool`; expected `:` or `[`"),
        (3, 8, "`&&` is not cosmop-lang syntax"),
        (5, 8, "unexpected character `#`"),
        (6, 5, "`set` is a reserved word and cannot be used as a name"),
        (8, 7, "unexpected end of input; expected `)`"),
    ]


def test_the_statements_that_parse_are_kept_in_order() -> None:
    module, errors = parse_module_all(Source("s", "var p: bool\nspec p &\nspec F p\nbound 3"))
    assert len(errors) == 1 and module is not None
    assert [type(d).__name__ for d in module.decls] == ["VarDecl", "SpecDecl", "BoundDecl"]
    assert module.decls[1].span.line == 3


def test_a_statement_cut_short_by_the_next_one_says_what_came() -> None:
    assert errors_of("var p: bool\nspec p &\nspec p") == [
        (3, 1, EXPECTED_FORMULA.replace("end of input", "`spec`"))]


def test_statement_words_in_comments_do_not_begin_statements() -> None:
    text = "var p: bool // spec var\n/* bound\nspec */ spec p &\n"
    assert [w for _, w in statement_starts(text)] == ["var", "spec"]
    assert errors_of(text) == [(3, 16, EXPECTED_FORMULA)]


def test_a_valid_text_gives_the_module_of_parse_module_and_no_error() -> None:
    text = "var p: bool\nvar c: int\nbound 3\nspec G (p -> F c > 2)\n"
    module, errors = parse_module_all(Source("s", text))
    assert errors == [] and module is not None
    assert ([dump_value(d) for d in module.decls]
            == [dump_value(d) for d in parse_module(Source("s", text)).decls])


def test_every_number_too_large_is_reported() -> None:
    big = "1" * 100_001
    found = errors_of(f"var c: int\nspec c < {big}\nspec c > {big}\n")
    assert [(line, col) for line, col, _ in found] == [(2, 10), (3, 10)]
    assert all("more than 100000 digits" in m for _, _, m in found)


def test_a_text_where_no_statement_parses_has_no_module() -> None:
    module, errors = parse_module_all(Source("s", "spec &\nvar 1: bool"))
    assert module is None and len(errors) == 2


def test_fifty_broken_statements_give_fifty_errors() -> None:
    text = "".join(f"var p{i}: bool\nspec p{i} & \n" for i in range(50)) + "spec p0"
    found = errors_of(text)
    assert len(found) == 50
    assert [line for line, _, _ in found] == [2 * i + 3 for i in range(50)]


@pytest.mark.parametrize("seed", range(200))
def test_the_first_error_is_the_one_parse_module_reports(seed: int) -> None:
    source = Source("m.cltl", random_mutation(seed))
    module, errors = parse_module_all(source)
    try:
        expected = parse_module(source)
    except CosmopError as e:
        assert errors and dump_error(errors[0]) == dump_error(e)
        assert all(err.spans for err in errors)
        starts = [err.spans[0].start for err in errors]
        assert starts == sorted(starts)
        assert all(isinstance(err, SyntaxError_) for err in errors[:1]) or not isinstance(
            e, SyntaxError_)
    else:
        assert errors == [] and module is not None
        assert [dump_value(d) for d in module.decls] == [dump_value(d) for d in expected.decls]
