"""Every class of input error, through the CLI: exit code 2, `FILE:LINE:COL: error: MESSAGE`.

Each case gives a spec, the command, the 1-based line and column (in characters) of the error,
and a fragment of its message; the first stderr line must be exactly the location, `error:`,
and a message containing the fragment, followed by the source line and a caret, and no Python
traceback. Whole-file errors (missing, a directory, binary, not UTF-8) are `FILE: error: ...`.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from conftest import CliResult, run_cli
from hypothesis import given
from strategies import examples, mutated_specs


def located(text: str, tmp_path: Path, *args: str) -> tuple[CliResult, Path]:
    path = tmp_path / "spec.cltl"
    path.write_text(text, encoding="utf-8")
    return run_cli(*(args or ("check",)), path), path


def assert_error_at(result: CliResult, path: Path, line: int, col: int, fragment: str) -> None:
    assert result.exit_code == 2, result.stderr
    first, *rest = result.stderr.splitlines()
    prefix = f"{path}:{line}:{col}: error: "
    assert first.startswith(prefix), first
    assert fragment in first[len(prefix):], first
    # the source line, then a caret under the column
    assert rest and rest[1].index("^") - 2 == col - 1, result.stderr
    assert "Traceback" not in result.stderr
    assert result.stdout == ""


def error_case(id: str, text: str, line: int, col: int, fragment: str, *args: str):
    return pytest.param(text, args, line, col, fragment, id=id)


SYNTAX = [
    error_case("end-of-input-says-a-formula-was-expected", "var p: bool\nspec p &", 2, 8,
               "unexpected end of input; expected a formula or term"),
    error_case("a-doubled-operator-says-what-may-follow", "var p: bool\nspec p & & p", 2, 10,
               "unexpected `&`; expected a formula or term (a name, a number, `(`, or an operator"),
    error_case("an-unclosed-parenthesis-expects-a-closing-one", "var p: bool\nspec (p & p", 2, 11,
               "unexpected end of input; expected `)`"),
    error_case("an-extra-closing-parenthesis", "var p: bool\nspec p)", 2, 7, "unexpected `)`"),
    error_case("an-unknown-character", "var p: bool\nspec p # p", 2, 8,
               "unexpected character `#`"),
    error_case("a-declaration-without-its-type", "var p\nspec p", 2, 1,
               "unexpected `spec`; expected `:` or `[`"),
    error_case("a-statement-must-begin-with-its-keyword", "var p: bool\np & p", 2, 1,
               "unexpected `p`; expected `bound`, `const`"),
    error_case("an-unterminated-block-comment", "var p: bool\n/* hello\nspec p", 2, 1,
               "unterminated block comment `/*`"),
    error_case("an-unterminated-block-comment-after-code", "var p: bool\nspec p & /* open",
               2, 10, "unterminated block comment `/*`"),
    error_case("a-double-ampersand", "var p: bool\nspec p && p", 2, 8,
               "`&&` is not cosmop-lang syntax"),
    error_case("a-single-equals-sign", "var c: int\nspec c = 1", 2, 8, "unexpected `=`"),
    error_case("a-name-cannot-start-with-a-digit", "var 1p: bool", 1, 5,
               "unexpected `1`; expected a name"),
    error_case("an-empty-enum", "enum Mode { }", 1, 13, "unexpected `}`; expected a name"),
    error_case("a-set-needs-braces", "set Objs = a, b", 1, 12, "unexpected `a`; expected `{`"),
    error_case("a-definition-needs-colon-equals", "def f = true", 1, 7,
               "unexpected `=`; expected `(` or `:=`"),
    error_case("a-quantifier-needs-in", "var p: bool\nspec forall j: p", 2, 14,
               "unexpected `:`; expected `in`"),
    error_case("an-empty-spec", "spec", 1, 4, "unexpected end of input"),
    error_case("next-takes-one-argument", "var c: int\nspec next(c, c) > 0", 2, 12,
               "unexpected `,`; expected `)`"),
    error_case("a-trailing-decimal-point", "var c: int\nspec c == 1.", 2, 12,
               "unexpected `.`"),
    error_case("columns-count-tabs-as-one-character", "var p: bool\nspec\tp &\t& p", 2, 10,
               "unexpected `&`"),
    error_case("columns-count-characters-not-bytes", "var p: bool\n// é\nspec p & é", 3, 10,
               "unexpected character `é`"),
]

NAMES = [
    error_case("an-unknown-name", "var p: bool\nspec p & qq", 2, 10, "unknown name `qq`"),
    error_case("an-unknown-name-with-a-suggestion", "var pp: bool\nspec p", 2, 6,
               "unknown name `p`; did you mean `pp`?"),
    error_case("an-unknown-definition", "var c: int\nspec foo(1) > 0", 2, 6,
               "unknown definition `foo`"),
    error_case("an-unknown-set", "var p: bool\nspec forall j in Q: p", 2, 18, "unknown set `Q`"),
    error_case("an-unknown-type", "var p: colour", 1, 8, "unknown type `colour`"),
    error_case("an-unknown-library", "import nosuchlib", 1, 8, "cannot find library `nosuchlib`"),
    error_case("an-unknown-enum-member", "enum Mode { A, B }\nvar m: Mode\nspec m == Q", 3, 11,
               "unknown name `Q`"),
    error_case("an-unknown-element-in-a-set-literal", "var p: bool\nspec forall j in {zz}: p",
               2, 19, "`zz` is not an element of any set"),
    error_case("a-duplicate-variable", "var p: bool\nvar p: int", 2, 5,
               "`p` is already declared (as a variable)"),
    error_case("a-duplicate-enum-member-across-enums", "enum A1 { x, y }\nenum B1 { y, z }",
               2, 11, "`y` is already declared (as an enum member)"),
    error_case("a-variable-named-like-an-enum-member", "enum Mode { Idle }\nvar Idle: bool",
               2, 5, "`Idle` is already declared (as an enum member)"),
    error_case("a-duplicate-set-element", "set Objs = {a, a}", 1, 16,
               "`a` appears twice in set `Objs`"),
    error_case("an-element-in-two-sets", "set A1 = {a}\nset B1 = {a}", 2, 11,
               "`a` is already declared (as a set element)"),
    error_case("a-duplicate-definition", "var p: bool\ndef f := p\ndef f := p", 3, 5,
               "`f` is already declared (as a definition)"),
    error_case("a-duplicate-parameter", "def f(a, a) := true", 1, 10,
               "parameter `a` appears twice"),
    error_case("a-second-bound", "var p: bool\nbound 1\nbound 2", 3, 1, "a second `bound`"),
    error_case("a-direct-recursive-definition", "var c: int\ndef f(a) := f(a) > 0\nspec f(c)",
               2, 5, "recursive definition: f -> f"),
    error_case("a-mutually-recursive-definition", "var p: bool\ndef f := g\ndef g := f & p\n"
               "spec f", 2, 5, "recursive definition: f -> g -> f"),
    error_case("a-recursive-constant", "const A = B\nconst B = A + 1\nspec A > 0", 1, 7,
               "constant `A` is defined in terms of itself"),
]

RESERVED = [
    error_case(f"{word}-is-reserved-as-a-{kind}", text, line, col,
               f"`{word}` is a reserved word and cannot be used as a name")
    for word, kind, text, line, col in [
        ("X", "variable", "var X: bool", 1, 5),
        ("wX", "variable", "var wX: bool", 1, 5),
        ("next", "variable", "var next: int", 1, 5),
        ("until", "variable", "var until: bool", 1, 5),
        ("S", "set", "set S = {a}", 1, 5),
        ("M", "enum", "enum M { A }", 1, 6),
        ("last", "enum-member", "enum Mode { Idle, last }", 1, 19),
        ("F", "set-element", "set Objs = {a, F}", 1, 16),
        ("bound", "constant", "const bound = 3", 1, 7),
        ("eventually", "definition", "def eventually := true", 1, 5),
        ("G", "parameter", "var c: int\ndef f(G) := c > 0", 2, 7),
        ("U", "quantified-variable", "var p: bool\nset Objs = {a}\nspec forall U in Objs: p",
         3, 13),
        ("in", "quantified-variable", "var p: bool\nset Objs = {a}\nspec forall in in Objs: p",
         3, 13),
    ]
]

TYPES = [
    error_case("a-bool-where-a-number-is-expected", "var p: bool\nvar c: int\nspec c + p > 0",
               3, 10, "expected a number (int or real) as an operand of `+`, but `p` is a "
               "formula (bool)"),
    error_case("an-int-used-as-a-formula", "var c: int\nspec c & true", 2, 6,
               "expected a formula (bool) as an operand of `&`, but `c` is an int term"),
    error_case("an-int-as-a-whole-spec", "var c: int\nspec c", 2, 6,
               "expected a formula (bool) as a spec, but `c` is an int term"),
    error_case("a-number-under-F", "spec F 3", 1, 8,
               "expected a formula (bool) as an operand of `F`, but `3` is an int term"),
    error_case("a-term-under-X", "var c: int\nspec X c", 2, 8,
               "expected a formula (bool) as an operand of `X`"),
    error_case("a-term-in-last", "var c: int\nspec last(c)", 2, 11,
               "expected a formula (bool) as the argument of `last`"),
    error_case("unary-minus-on-a-bool", "var p: bool\nspec -p", 2, 7,
               "expected a number (int or real) as an operand of `-`"),
    error_case("booleans-are-not-compared-with-equals", "var p: bool\nvar q: bool\nspec p == q",
               3, 6, "`p` is a formula (bool) and cannot be compared with `==`"),
    error_case("a-bool-in-a-chain", "var p: bool\nvar c: int\nspec 0 < c < p", 3, 14,
               "`p` is a formula (bool) and cannot be compared with `<`"),
    error_case("next-of-a-formula", "var p: bool\nspec next(p)", 2, 6,
               "`next` shifts int, real and enum terms; `p` is a formula: use `X` for formulas"),
    error_case("an-int-as-the-condition-of-ite", "var c: int\nspec ite(c, c, c) > 0", 2, 10,
               "expected a formula (bool) as the condition of `ite`"),
    error_case("a-bool-as-a-branch-of-ite", "var p: bool\nvar c: int\nspec ite(p, p, c) > 0",
               3, 13, "expected a number (int or real) in a branch of `ite`"),
    error_case("a-bool-as-an-argument-of-min", "var p: bool\nvar c: int\nspec min(p, c) > 0",
               3, 10, "expected a number (int or real) as an argument of `min`"),
    error_case("an-enum-under-abs", "enum Mode { A }\nvar m: Mode\nspec abs(m) > 0", 3, 10,
               "expected a number (int or real) as an argument of `abs`, but `m` is a value of "
               "enum `Mode`"),
    error_case("enum-arithmetic", "enum Mode { A, B }\nvar m: Mode\nspec m + 1 > 0", 3, 6,
               "expected a number (int or real) as an operand of `+`"),
    error_case("enums-are-not-ordered", "enum Mode { A, B }\nvar m: Mode\nspec m < A", 3, 6,
               "enum values are compared with == and != only, not `<`"),
    error_case("members-of-another-enum", "enum Mode { A, B }\nenum Nd { C }\nvar m: Mode\n"
               "spec m == C", 4, 11, "cannot compare a value of enum `Mode` with a value of "
               "enum `Nd`"),
    error_case("an-enum-against-a-number", "enum Mode { A, B }\nvar m: Mode\nspec m == 1", 3, 11,
               "cannot compare a value of enum `Mode` with an int term"),
    error_case("an-enum-type-as-a-value", "enum Mode { A }\nspec Mode == A", 2, 6,
               "`Mode` is an enum type, not a value"),
    error_case("a-set-as-a-value", "set Objs = {a}\nspec Objs", 2, 6, "`Objs` is a set"),
    error_case("a-set-element-as-a-formula", "set Objs = {a}\nspec a", 2, 6,
               "`a` is the set element `a`, not a term or formula"),
    error_case("a-set-element-against-a-number", "set Objs = {a}\nspec forall j in Objs: j == 1",
               2, 29, "a set element can only be compared with another set element"),
    error_case("a-quantifier-body-that-is-an-int", "set Objs = {a}\nvar c: int\n"
               "spec forall j in Objs: c", 3, 24,
               "expected a formula (bool) as the body of a quantifier"),
    error_case("calling-a-variable", "var c: int\nspec c(1) > 0", 2, 6,
               "`c` is not a definition and cannot be called"),
    error_case("an-enum-as-a-branch-of-ite", "enum Mode { A, B }\nvar m: Mode\nvar p: bool\n"
               "spec ite(p, m, A) == A", 4, 13,
               "expected a number (int or real) in a branch of `ite`, but `m` is a value of enum"),
    error_case("set-elements-are-not-ordered", "set Objs = {a, b}\nspec forall j in Objs: j < a",
               2, 24, "set elements are compared with == and != only, not `<`"),
    error_case("a-number-as-an-index", "set Objs = {a}\nvar v[Objs]: bool\nspec v[1]", 3, 8,
               "an index of `v` must be an element of Objs, not `1`"),
    error_case("an-unknown-set-as-an-index-set", "var v[Nope]: bool", 1, 7, "unknown set `Nope`"),
    error_case("a-boolean-constant-compared", "const T1 = true\nvar c: int\nspec c > T1", 3, 10,
               "`T1` is a formula (bool) and cannot be compared with `>`"),
]

ARITY = [
    error_case("a-definition-with-too-many-arguments", "var c: int\ndef f(a) := a > 0\n"
               "spec f(c, c)", 3, 6, "definition `f` takes 1 argument(s), but 2 were given"),
    error_case("a-definition-with-no-arguments", "var c: int\ndef f(a) := a > 0\nspec f()", 3, 6,
               "definition `f` takes 1 argument(s), but 0 were given"),
    error_case("a-definition-used-without-its-arguments", "var c: int\ndef f(a) := a > 0\n"
               "spec f", 3, 6, "definition `f` takes 1 argument(s): write `f(a)`"),
    error_case("a-parameterless-definition-called", "var p: bool\ndef f := p\nspec f(p)", 3, 6,
               "definition `f` takes 0 argument(s), but 1 were given"),
    error_case("min-with-one-argument", "var c: int\nspec min(c) > 0", 2, 6,
               "`min` takes 2 argument(s), but 1 were given"),
    error_case("abs-with-two-arguments", "var c: int\nspec abs(c, c) > 0", 2, 6,
               "`abs` takes 1 argument(s), but 2 were given"),
    error_case("ite-with-two-arguments", "var c: int\nvar p: bool\nspec ite(p, c) > 0", 3, 6,
               "`ite` takes 3 argument(s), but 2 were given"),
    error_case("an-indexed-variable-without-its-index", "set Objs = {a, b}\nvar v[Objs]: bool\n"
               "spec v", 3, 6, "`v` is indexed by Objs; write `v[...]`"),
    error_case("an-indexed-variable-with-two-indexes", "set Objs = {a, b}\nvar v[Objs]: bool\n"
               "spec v[a, b]", 3, 6, "`v` takes 1 index(es), but 2 were given"),
    error_case("an-index-on-a-plain-variable", "var v: bool\nset Objs = {a}\nspec v[a]", 3, 6,
               "variable `v` is not indexed"),
    error_case("an-index-outside-its-set", "set Objs = {a, b}\nset Tt = {z}\n"
               "var v[Objs]: bool\nspec v[z]", 4, 8, "index `z` is outside the set Objs of `v`"),
    error_case("a-quantified-index-outside-its-set", "set Objs = {a, b}\nset Tt = {z}\n"
               "var v[Objs]: bool\nspec forall j in Tt: v[j]", 4, 24,
               "index `z` is outside the set Objs of `v`"),
    error_case("a-term-as-an-index", "set Objs = {a, b}\nvar v[Objs]: bool\nvar c: int\n"
               "spec v[c]", 4, 8, "an index of `v` must be an element of Objs, not `c`"),
]

LINEARITY = [
    error_case("a-product-of-two-variables", "var c: int\nvar d: int\nspec c * d > 0", 3, 6,
               "this term is not linear: `c * d` multiplies two variable terms"),
    error_case("a-product-with-a-shifted-variable", "var c: int\nspec next(c) * c > 0", 2, 6,
               "this term is not linear: `next(c) * c`"),
    error_case("a-product-of-abs", "var c: int\nspec abs(c) * c > 0", 2, 6,
               "this term is not linear: `abs(c) * c`"),
    error_case("a-product-of-ite", "var c: int\nvar p: bool\nspec ite(p, 1, 2) * c > 0", 3, 6,
               "this term is not linear: `ite(p, 1, 2) * c`"),
    error_case("a-product-inside-a-definition", "var c: int\ndef sq(a) := a * a\n"
               "spec sq(c) > 0", 2, 14, "this term is not linear: `a * a`"),
    error_case("a-division-by-a-variable", "var c: int\nvar d: int\nspec c / d > 0", 3, 6,
               "this term is not linear: `c / d` divides by the non-constant `d`"),
    error_case("a-division-of-a-constant-by-a-real", "var r: real\nspec 1 / r > 0", 2, 6,
               "this term is not linear: `1 / r`"),
    error_case("a-division-by-zero", "var c: int\nspec c / 0 > 0", 2, 10, "division by zero"),
    error_case("a-division-by-a-zero-constant", "const Z0 = 0\nvar c: int\nspec c / Z0 > 0", 3, 10,
               "division by zero"),
    error_case("a-division-by-a-zero-expression", "var c: int\nspec c / (1 - 1) > 0", 2, 11,
               "division by zero"),
]

CHAINS = [
    error_case("a-chain-changing-direction", "var c: int\nspec 0 < c > 1", 2, 6,
               "a chain of relations must keep one direction (all `<`/`<=` or all `>`/`>=`), "
               "not `< >`"),
    error_case("a-chain-of-equalities", "var c: int\nvar d: int\nspec 0 == c == d", 3, 6,
               "a chain of relations must keep one direction"),
    error_case("a-chain-ending-in-equality", "var c: int\nvar d: int\nspec c < d == 1", 3, 6,
               "not `< ==`"),
    error_case("a-chain-of-differences", "var c: int\nvar d: int\nspec c != d != 1", 3, 6,
               "not `!= !=`"),
]

BOUNDS = [
    error_case("a-negative-bound", "var p: bool\nbound -1\nspec p", 2, 7,
               "the bound must be 0 or more, not -1"),
    error_case("a-fractional-bound", "var p: bool\nbound 1.5\nspec p", 2, 7,
               "the bound must be a whole number, not 3/2"),
    error_case("a-fractional-bound-expression", "var p: bool\nbound 7 / 2\nspec p", 2, 7,
               "the bound must be a whole number, not 7/2"),
    error_case("an-absurdly-large-bound", "var p: bool\nbound 100000000\nspec p", 2, 7,
               "the bound 100000000 is too large (at most 100000)"),
    error_case("a-bound-just-over-the-limit", "var p: bool\nbound 100001\nspec p", 2, 7,
               "is too large"),
    error_case("a-bound-that-is-a-variable", "var p: bool\nvar c: int\nbound c\nspec p", 3, 7,
               "the bound must be a constant number, not `c`"),
    error_case("a-bound-that-is-a-formula", "var p: bool\nbound true\nspec p", 2, 7,
               "the bound must be a constant number, not `true`"),
    error_case("a-negative-bound-constant", "const KK = 0 - 2\nvar p: bool\nbound KK\nspec p",
               3, 7, "the bound must be 0 or more, not -2"),
    error_case("a-negative-bound-on-solve", "var p: bool\nbound -1\nspec p", 2, 7,
               "the bound must be 0 or more", "solve"),
    error_case("a-negative-bound-on-compile", "var p: bool\nbound -1\nspec p", 2, 7,
               "the bound must be 0 or more", "compile"),
]


@pytest.mark.parametrize("text, args, line, col, fragment",
                         SYNTAX + NAMES + RESERVED + TYPES + ARITY + LINEARITY + CHAINS + BOUNDS)
def test_error_is_located_and_explained(tmp_path: Path, text: str, args: tuple[str, ...],
                                        line: int, col: int, fragment: str) -> None:
    result, path = located(text, tmp_path, *args)
    assert_error_at(result, path, line, col, fragment)


# ---- spellings of other tools: the error names ours ----
FOREIGN = [
    pytest.param(text, line, col, spelling, ours, id=spelling)
    for text, line, col, spelling, ours in [
        ("var p: bool\nvar q: bool\nspec p && q", 3, 8, "&&", "`&` (or `and`)"),
        ("var p: bool\nvar q: bool\nspec p || q", 3, 8, "||", "`|` (or `or`)"),
        ("var p: bool\nvar q: bool\nspec p => q", 3, 8, "=>", "`->` (or `implies`)"),
        ("var p: bool\nvar q: bool\nspec p <=> q", 3, 8, "<=>", "`<->` (or `iff`)"),
        ("var p: bool\nspec [] p", 2, 6, "[]", "`G` (or `always`)"),
        ("var p: bool\nspec G p & [ ] p", 2, 12, "[ ]", "`G` (or `always`)"),
        ("var p: bool\nspec <> p", 2, 6, "<>", "`F` (or `eventually`)"),
        ("var c: int\nspec c <> 0", 2, 8, "<>", "`!=`"),
        ("var p: bool\nspec ~p", 2, 6, "~", "`!` (or `not`)"),
        ("var p: bool\nspec Always p", 2, 6, "Always", "`G` (or `always`)"),
        ("var p: bool\nspec Globally p", 2, 6, "Globally", "`G` (or `always`)"),
        ("var p: bool\nspec Eventually p", 2, 6, "Eventually", "`F` (or `eventually`)"),
        ("var p: bool\nvar q: bool\nspec p Until q", 3, 8, "Until", "`U` (or `until`)"),
        ("var p: bool\nvar q: bool\nspec p untill q", 3, 8, "untill", "`U` (or `until`)"),
    ]
]


@pytest.mark.parametrize("text, line, col, spelling, ours", FOREIGN)
def test_a_spelling_of_another_tool_gets_a_hint_naming_ours(
        tmp_path: Path, text: str, line: int, col: int, spelling: str, ours: str) -> None:
    result, path = located(text, tmp_path)
    assert_error_at(result, path, line, col, f"`{spelling}` is not cosmop-lang syntax")
    caret, hint = result.stderr.splitlines()[2:4]
    assert caret.strip() == "^" + "~" * (len(spelling) - 1)
    assert hint.startswith(f"  hint: write {ours} for ")


@pytest.mark.parametrize("word, ours", [("Always", "G"), ("Eventually", "F"), ("Until", "U")])
def test_an_operator_word_of_another_tool_called_like_a_definition_gets_the_hint(
        tmp_path: Path, word: str, ours: str) -> None:
    result, path = located(f"var p: bool\nspec {word}(p)", tmp_path)
    assert_error_at(result, path, 2, 6, f"unknown definition `{word}`")
    assert result.stderr.splitlines()[3].startswith(f"  hint: write `{ours}`")


def test_a_declared_name_like_always_is_still_told_the_operator(tmp_path: Path) -> None:
    result, path = located("var Always: bool\nvar p: bool\nspec Always p", tmp_path)
    assert_error_at(result, path, 3, 6, "`Always` is not cosmop-lang syntax")


# ---- errors whose place or wording the grammar alone gets wrong (regression tests) ----
def test_a_reserved_word_declared_and_used_is_reported_at_the_declaration(tmp_path: Path) -> None:
    result, path = located("var X: bool\nspec X", tmp_path)
    assert_error_at(result, path, 1, 5, "`X` is a reserved word")


def test_a_missing_type_is_reported_where_the_type_should_be(tmp_path: Path) -> None:
    result, path = located("var p:\nspec true", tmp_path)
    assert_error_at(result, path, 2, 1, "unexpected `spec`")


def test_a_constant_without_equals_says_equals_was_expected(tmp_path: Path) -> None:
    result, path = located("const L 3", tmp_path)
    assert_error_at(result, path, 1, 9, "unexpected `3`; expected ")
    assert "`=`" in result.stderr and "operator" not in result.stderr


def test_a_quantifier_without_colon_says_colon_was_expected(tmp_path: Path) -> None:
    result, path = located("var p: bool\nset Objs = {a}\nspec forall j in Objs p", tmp_path)
    assert_error_at(result, path, 3, 23, "unexpected `p`; expected ")
    assert "`:`" in result.stderr and "operator" not in result.stderr


def test_a_constant_that_depends_on_a_variable_is_an_error_even_unused(tmp_path: Path) -> None:
    result, path = located("var c: int\nconst L = c + 1\nspec true", tmp_path)
    assert_error_at(result, path, 2, 11, "must have a value known at compile time")


@pytest.mark.parametrize("args", [("check",), ("solve", "--bound", "0"), ("solve", "--bound", "1")],
                         ids=["check", "bound-0", "bound-1"])
def test_a_division_by_a_shifted_zero_is_an_error_whatever_the_bound(
        tmp_path: Path, args: tuple[str, ...]) -> None:
    result, path = located("var c: int\nspec c / wnext(0) > 0", tmp_path, *args)
    assert_error_at(result, path, 2, 10, "division by zero")


def test_a_bad_definition_argument_is_reported_at_the_call(tmp_path: Path) -> None:
    text = "set Objs = {a}\nvar v[Objs]: bool\nvar c: int\ndef f(j) := v[j]\nspec f(c)"
    result, path = located(text, tmp_path)
    assert result.exit_code == 2
    first = result.stderr.splitlines()[0]
    assert first.startswith(f"{path}:5:") and "`c`" in first, first


# ---- whole-file errors ----
def assert_file_error(result: CliResult, path: Path, fragment: str) -> None:
    assert result.exit_code == 2, result.stderr
    first = result.stderr.splitlines()[0]
    assert first.startswith(f"{path}: error: "), first
    assert fragment in first
    assert "Traceback" not in result.stderr


def test_a_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "missing.cltl"
    assert_file_error(run_cli("check", path), path, "no such file")


def test_a_directory(tmp_path: Path) -> None:
    assert_file_error(run_cli("check", tmp_path), tmp_path, "is a directory")


def test_a_binary_file(tmp_path: Path) -> None:
    path = tmp_path / "spec.cltl"
    path.write_bytes(b"var p\x00: bool\n")
    assert_file_error(run_cli("check", path), path, "binary file")


def test_a_file_that_is_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "spec.cltl"
    path.write_bytes(b"var p: bool\nspec p \xff\n")
    assert_file_error(run_cli("check", path), path, "not valid UTF-8 (byte 0xff at offset 19)")


def test_a_latin1_file_is_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "spec.cltl"
    path.write_bytes("var p: bool // caf\u00e9\n".encode("latin-1"))
    assert_file_error(run_cli("solve", path, "--bound", "1"), path, "not valid UTF-8")


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0,
                    reason="needs a user that file permissions apply to")
def test_an_unreadable_file(tmp_path: Path) -> None:
    path = tmp_path / "spec.cltl"
    path.write_text("var p: bool\n", encoding="utf-8")
    path.chmod(0)
    assert_file_error(run_cli("check", path), path, "cannot read file")


def test_a_utf8_byte_order_mark_is_allowed(tmp_path: Path) -> None:
    path = tmp_path / "spec.cltl"
    path.write_bytes("\ufeffvar p: bool\nspec p\n".encode("utf-8"))
    assert run_cli("check", path).exit_code == 0


# ---- the bound on the command line ----
def test_no_bound_anywhere_is_an_error_that_says_so(tmp_path: Path) -> None:
    path = tmp_path / "spec.cltl"
    path.write_text("var p: bool\nspec p\n", encoding="utf-8")
    for command in ("solve", "compile"):
        result = run_cli(command, path)
        assert result.exit_code == 2
        assert result.stderr.startswith("error: no bound: give one with --bound K")


@pytest.mark.parametrize("flag, fragment", [
    ("-1", "the bound must be 0 or more, not -1"),
    ("1.5", "--bound takes a whole number or `auto`, not '1.5'"),
    ("abc", "--bound takes a whole number or `auto`, not 'abc'"),
    ("10000000", "the bound 10000000 is too large (at most 100000)"),
], ids=["negative", "not-an-integer", "not-a-number", "absurdly-large"])
def test_a_bad_bound_flag(tmp_path: Path, flag: str, fragment: str) -> None:
    path = tmp_path / "spec.cltl"
    path.write_text("var p: bool\nspec p\n", encoding="utf-8")
    result = run_cli("solve", path, "--bound", flag)
    assert result.exit_code == 2
    assert fragment in result.stderr.splitlines()[0]
    assert "Traceback" not in result.stderr


def test_compile_refuses_bound_auto(tmp_path: Path) -> None:
    path = tmp_path / "spec.cltl"
    path.write_text("var p: bool\nspec p\n", encoding="utf-8")
    result = run_cli("compile", path, "--bound", "auto")
    assert result.exit_code == 2
    assert "compile needs a number for --bound" in result.stderr


@pytest.mark.parametrize("value", ["0", "-1"])
def test_a_timeout_must_be_positive(tmp_path: Path, value: str) -> None:
    path = tmp_path / "spec.cltl"
    path.write_text("var p: bool\nspec p\n", encoding="utf-8")
    result = run_cli("solve", path, "--bound", "1", "--timeout", value)
    assert result.exit_code == 2
    assert "--timeout must be a positive number of seconds" in result.stderr


def test_an_unknown_backend(tmp_path: Path) -> None:
    path = tmp_path / "spec.cltl"
    path.write_text("var p: bool\nspec p\n", encoding="utf-8")
    result = run_cli("solve", path, "--bound", "1", "--backend", "nope")
    assert result.exit_code == 2
    assert "unknown backend 'nope'" in result.stderr


def test_an_unwritable_output_file(tmp_path: Path) -> None:
    path = tmp_path / "spec.cltl"
    path.write_text("var p: bool\nspec p\n", encoding="utf-8")
    result = run_cli("compile", path, "--bound", "1", "-o", tmp_path)
    assert result.exit_code == 2
    assert result.stderr.startswith(f"{tmp_path}: error: cannot write: Is a directory")


# ---- as a real process: exit code 2, no traceback ----
@pytest.mark.parametrize("text", [
    "var p: bool\nspec p &",
    "var c: int\nvar d: int\nspec c * d > 0",
    "var p: bool\ndef f := g\ndef g := f & p\nspec f",
], ids=["syntax", "non-linear", "recursive"])
def test_a_real_process_exits_2_without_a_traceback(cosmopc, tmp_path: Path, text: str) -> None:
    (tmp_path / "spec.cltl").write_text(text, encoding="utf-8")
    result = cosmopc("solve", "spec.cltl", "--bound", "2", cwd=tmp_path)
    assert result.exit_code == 2
    assert result.stderr.startswith("spec.cltl:")
    assert "Traceback" not in result.stderr


def test_a_real_process_reports_a_binary_file_as_a_whole_file_error(cosmopc,
                                                                     tmp_path: Path) -> None:
    (tmp_path / "spec.cltl").write_bytes(bytes(range(256)))
    result = cosmopc("check", "spec.cltl", cwd=tmp_path)
    assert result.exit_code == 2
    assert result.stderr.startswith("spec.cltl: error: ")
    assert "Traceback" not in result.stderr


# ---- any input: a located error or an answer, never an internal error ----
@examples(100)
@given(text=mutated_specs())
def test_a_randomly_broken_spec_gets_an_answer_or_an_input_error(tmp_path_factory,
                                                                  text: str) -> None:
    path = tmp_path_factory.mktemp("broken") / "spec.cltl"
    path.write_text(text, encoding="utf-8")
    for args in (("check",), ("solve", "--bound", "1")):
        result = run_cli(*args, path)
        assert result.exit_code in (0, 1, 2), result.stderr
        assert "Traceback" not in result.stderr and "internal error" not in result.stderr
        if result.exit_code == 2:
            first = result.stderr.splitlines()[0]
            assert first.startswith((f"{path}:", "error: ")), first
