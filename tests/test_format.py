"""`cosmopc fmt`: the canonical layout, kept comments, meaning and stability, the command.

Every `.cltl` of the repository and of the test corpora (those that parse) and random specs of
the whole core, with comments sprinkled in, must keep their AST, all their comments, and be
stable (formatting twice changes nothing); the shipped stdlib and examples are formatted.
"""

from __future__ import annotations

import os
import random
import re
import stat
from pathlib import Path

import pytest
from conftest import ROOT, run_cli
from hypothesis import given
from hypothesis import strategies as st
from strategies import core_specs, examples

from cosmop_lang.errors import CosmopError, InternalError
from cosmop_lang.format.comments import scan_comments
from cosmop_lang.format.files import format_checked
from cosmop_lang.format.layout import WIDTH
from cosmop_lang.source import Source

SHIPPED = sorted([*ROOT.glob("stdlib/*.cltl"), *ROOT.glob("examples/**/*.cltl")])
CORPORA = sorted(p for p in ROOT.glob("tests/*/*.cltl") if p.is_file())


def fmt(text: str) -> str:
    return format_checked(Source("t.cltl", text))


def test_the_shipped_stdlib_and_examples_are_formatted() -> None:
    assert SHIPPED
    for path in SHIPPED:
        text = path.read_text(encoding="utf-8")
        assert fmt(text) == text, f"{path} is not formatted: run cosmopc fmt {path}"


def test_the_generated_rooms_task_is_formatted(tmp_path: Path) -> None:
    from cosmop_lang.examples import write_rooms

    task = write_rooms(25, 32, tmp_path)[0]
    text = task.read_text(encoding="utf-8")
    assert fmt(text) == text


@pytest.mark.parametrize("path", CORPORA, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_corpus_file_keeps_its_meaning_and_comments(path: Path) -> None:
    try:
        source = Source.from_file(path)
        out = format_checked(source)  # raises InternalError if the AST changed or not stable
    except InternalError:
        raise
    except CosmopError:
        return  # a file of the bad corpus that does not parse: nothing to format
    assert [c.text.replace("\r\n", "\n").replace("\r", "\n")
            for c in scan_comments(source.text)] == [c.text for c in scan_comments(out)]


def sprinkle_comments(text: str, seed: int) -> str:
    """`text` with line and block comments, some on lines of their own, at random spaces."""
    rng = random.Random(seed)
    spots = [m.start() for m in re.finditer(" ", text)]
    for n, pos in enumerate(sorted(rng.sample(spots, min(len(spots), 5)), reverse=True)):
        comment = rng.choice([f"// c{n}\n", f"/* b{n} */", f"\n// own{n}\n", "\n\n/* x\n y */"])
        text = text[:pos] + " " + comment + text[pos:]
    return text


@examples(120)
@given(core_specs(max_depth=5), st.integers(0, 2**16), st.booleans())
def test_random_specs_keep_their_ast_comments_and_are_stable(spec, seed: int,
                                                             comments: bool) -> None:
    text = sprinkle_comments(spec.text, seed) if comments else spec.text
    out = fmt(text)  # the AST and stability checks are inside
    assert sorted(c.text for c in scan_comments(text)) == sorted(
        c.text for c in scan_comments(out))
    if not comments:
        assert all(len(line) <= WIDTH for line in out.splitlines()
                   if len(line.strip()) < WIDTH - 20), out


def comment_after_tokens(path: Path, step: int) -> None:
    """A comment after every `step`-th token of a file, one at a time: a block comment, a line
    comment, one on a line of its own. Each must keep the AST (checked inside `fmt`), be kept,
    and formatting must be stable."""
    from cosmop_lang.syntax.parser import build_parser

    text = path.read_text(encoding="utf-8")
    tokens = list(build_parser().lex(text))
    assert len(tokens) > 100
    for tok in tokens[::step]:
        for comment in ("/* c */", "// c\n", "\n// own\n"):
            changed = text[:tok.end_pos] + " " + comment + text[tok.end_pos:]
            out = fmt(changed)
            assert sorted(c.text for c in scan_comments(changed)) == sorted(
                c.text for c in scan_comments(out)), (tok, comment)


def test_a_comment_after_every_100th_token_of_the_stdlib_is_kept() -> None:
    comment_after_tokens(ROOT / "stdlib" / "cosmop.cltl", 100)


@pytest.mark.slow
def test_a_comment_after_every_token_of_the_stdlib_and_of_every_keyword_is_kept() -> None:
    comment_after_tokens(ROOT / "stdlib" / "cosmop.cltl", 1)
    comment_after_tokens(ROOT / "tests" / "editors" / "all_tokens.cltl", 1)


# ---- the layout ----
def test_operators_are_spaced_and_take_their_symbol_form() -> None:
    assert fmt("var p:bool\nvar q :bool\nvar c:int\n"
               "spec always(p implies eventually q)and not(c>0)or c+1*2<=3 until p\n") == (
        "var p: bool\nvar q: bool\nvar c: int\n"
        "spec G(p -> F q) & !(c > 0) | c + 1 * 2 <= 3 U p\n")


@pytest.mark.parametrize("formula", [
    "(forall j in Objs: p) & q", "p & forall j in Objs: q | p", "F(forall j in Objs: p) & q",
    "a - (b - c) == a - b - c", "(p -> q) -> p", "p -> q -> p", "p <-> (q <-> p)",
    "(p U q) U p", "p U q S p", "-(a + b) * 2 > -a", "a * (b / 2) >= 0", "p & q | (p | q)",
    "!(exists j in {b1}: p) | q", "X(p & q) & wX !p", "a < b <-> b >= a",
])
def test_parentheses_are_kept_where_the_grammar_needs_them(formula: str) -> None:
    head = "var p: bool\nvar q: bool\nvar a: int\nvar b: int\nvar c: int\nset Objs = {b1}\n"
    out = fmt(head + f"spec {formula}\n")
    assert out == head + f"spec {formula}\n"


def test_parentheses_the_grammar_does_not_need_go() -> None:
    head = "var p: bool\nvar q: bool\nvar a: int\n"
    assert fmt(head + "spec ((p & q)) | ((a < 1)) | (F (p))\n") == (
        head + "spec p & q | a < 1 | F p\n")


def test_a_long_formula_breaks_at_its_loosest_operator_with_hanging_operators() -> None:
    conj = " & ".join(f"c{i} >= {i} * 1000" for i in range(5))
    text = "".join(f"var c{i}: int\n" for i in range(5)) + f"spec {conj} | c0 == c1 -> c2 > 0\n"
    assert fmt(text).splitlines()[5:] == [
        ("spec c0 >= 0 * 1000 & c1 >= 1 * 1000 & c2 >= 2 * 1000 & c3 >= 3 * 1000 & c4 >= 4 * 1000"
         " | c0 == c1"),
        "  -> c2 > 0",
    ]


def test_a_broken_chain_inside_a_broken_chain_gets_parentheses_and_its_own_column() -> None:
    long_or = " | ".join(f"c > {10 ** 6 + i}" for i in range(8))
    text = f"var c: int\nvar p: bool\nspec p -> {long_or}\n"
    assert fmt(text) == (
        "var c: int\nvar p: bool\n"
        "spec p\n"
        "  -> (c > 1000000\n"
        "    | c > 1000001\n" + "".join(f"    | c > {10 ** 6 + i}\n" for i in range(2, 7)) +
        "    | c > 1000007)\n")


def test_a_quantifier_that_does_not_fit_puts_its_body_on_the_next_line() -> None:
    body = " & ".join(f"v[j] != {i}" for i in range(12))
    text = f"set Objs = {{a, b}}\nvar v[Objs]: int\ndef all_apart := forall j in Objs: {body}\n"
    assert fmt(text) == (
        "set Objs = {a, b}\nvar v[Objs]: int\n"
        "def all_apart :=\n"
        "    forall j in Objs:\n"
        "        v[j] != 0\n" + "".join(f"      & v[j] != {i}\n" for i in range(1, 12)))


def test_blank_lines_between_statements_collapse_to_one_and_none_are_added() -> None:
    assert fmt("\n\nvar p: bool\nvar q: bool\n\n\n\nspec p\n\n") == (
        "var p: bool\nvar q: bool\n\nspec p\n")


def test_comments_stay_before_statements_after_lines_and_between_operands() -> None:
    text = (
        "// header\n"
        "var p: bool   // the p\n"
        "var c: int\n"
        "\n"
        "/* block\n   over lines */\n"
        "spec p   // why p\n"
        "   & c > 0  // why c\n"
        "   // before the last\n"
        "   & c < 9\n"
        "// the end\n")
    assert fmt(text) == (
        "// header\n"
        "var p: bool  // the p\n"
        "var c: int\n"
        "\n"
        "/* block\n   over lines */\n"
        "spec p  // why p\n"
        "   & c > 0  // why c\n"
        "   // before the last\n"
        "   & c < 9\n"
        "// the end\n")


def test_a_comment_after_a_head_moves_the_body_to_the_next_line() -> None:
    assert fmt("var p: bool\nset Objs = {a}\ndef f := // note\n p\n"
               "spec forall j in Objs: // each j\n p\n") == (
        "var p: bool\nset Objs = {a}\ndef f :=  // note\n    p\n"
        "spec forall j in Objs:  // each j\n    p\n")


def test_a_statement_with_a_comment_that_has_no_place_is_kept_as_written() -> None:
    text = "var c: int\nspec max(c, /* the floor */ 0) > 1\nvar /* odd */ p: bool\n"
    assert fmt(text) == text


def test_a_file_with_crlf_line_ends_keeps_them() -> None:
    assert fmt("var p:bool\r\n// c\r\nspec G p\r\n") == "var p: bool\r\n// c\r\nspec G p\r\n"
    assert fmt("var p:bool\nspec G p\r\n") == "var p: bool\nspec G p\n"


def test_numbers_keep_their_spelling() -> None:
    assert fmt("var r: real\nspec r == 1.50 + 007\n") == "var r: real\nspec r == 1.50 + 007\n"


# ---- the command ----
UGLY = "var p:bool\nspec  G( p&F p )\n"
PRETTY = "var p: bool\nspec G(p & F p)\n"


def test_fmt_rewrites_a_file_in_place_and_keeps_its_permissions(tmp_path: Path) -> None:
    path = tmp_path / "a.cltl"
    path.write_text(UGLY, encoding="utf-8")
    path.chmod(0o640)
    result = run_cli("fmt", path)
    assert result.exit_code == 0
    assert result.stdout == f"{path}: reformatted\n"
    assert path.read_text(encoding="utf-8") == PRETTY
    assert stat.S_IMODE(path.stat().st_mode) == 0o640
    assert [p.name for p in tmp_path.iterdir()] == ["a.cltl"]  # no temporary file left
    again = run_cli("fmt", path)
    assert (again.exit_code, again.stdout) == (0, "")


def test_fmt_writes_through_a_symlink_to_its_target(tmp_path: Path) -> None:
    target = tmp_path / "real.cltl"
    target.write_text(UGLY, encoding="utf-8")
    link = tmp_path / "link.cltl"
    link.symlink_to(target)
    assert run_cli("fmt", link).exit_code == 0
    assert link.is_symlink() and target.read_text(encoding="utf-8") == PRETTY


def test_fmt_check_exits_1_naming_the_files_that_would_change(tmp_path: Path) -> None:
    ugly, pretty = tmp_path / "ugly.cltl", tmp_path / "pretty.cltl"
    ugly.write_text(UGLY, encoding="utf-8")
    pretty.write_text(PRETTY, encoding="utf-8")
    result = run_cli("fmt", "--check", ugly, pretty)
    assert result.exit_code == 1
    assert result.stdout == f"{ugly}: would reformat\n"
    assert ugly.read_text(encoding="utf-8") == UGLY
    assert run_cli("fmt", "--check", pretty).exit_code == 0


def test_fmt_diff_prints_a_unified_diff_and_writes_nothing(tmp_path: Path) -> None:
    path = tmp_path / "a.cltl"
    path.write_text(UGLY, encoding="utf-8")
    result = run_cli("fmt", "--diff", path)
    assert result.exit_code == 0
    assert result.stdout.splitlines() == [
        f"--- {path} (original)", f"+++ {path} (formatted)", "@@ -1,2 +1,2 @@",
        "-var p:bool", "-spec  G( p&F p )", "+var p: bool", "+spec G(p & F p)"]
    assert path.read_text(encoding="utf-8") == UGLY


def test_fmt_of_a_file_that_does_not_parse_exits_2_with_a_located_error(tmp_path: Path) -> None:
    bad, good = tmp_path / "bad.cltl", tmp_path / "good.cltl"
    bad.write_text("var p: bool\nspec p &\n", encoding="utf-8")
    good.write_text(UGLY, encoding="utf-8")
    result = run_cli("fmt", bad, good)
    assert result.exit_code == 2
    assert result.stderr.startswith(f"{bad}:2:8: error: unexpected end of input")
    assert "Traceback" not in result.stderr
    assert bad.read_text(encoding="utf-8") == "var p: bool\nspec p &\n"
    assert good.read_text(encoding="utf-8") == PRETTY  # the other files are still formatted


def test_fmt_of_a_missing_or_non_utf8_file_exits_2(tmp_path: Path) -> None:
    binary = tmp_path / "latin1.cltl"
    binary.write_bytes(b"spec caf\xe9\n")
    result = run_cli("fmt", binary, tmp_path / "missing.cltl")
    assert result.exit_code == 2
    assert f"{binary}: error: not valid UTF-8 (byte 0xe9 at offset 8)" in result.stderr
    assert f"{tmp_path / 'missing.cltl'}: error: no such file" in result.stderr


def test_fmt_writes_nothing_and_exits_4_when_its_output_would_change_the_meaning(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The self-check, with a formatter bug injected: it drops the last operand."""
    from cosmop_lang.format import files, layout

    real = layout.format_source
    monkeypatch.setattr(files, "format_source",
                        lambda source, module=None: real(source, module).replace(" & F p", ""))
    path = tmp_path / "a.cltl"
    path.write_text(UGLY, encoding="utf-8")
    result = run_cli("fmt", path)
    assert result.exit_code == 4
    assert result.stderr.startswith(f"{path}: error: the formatter's output for this file has "
                                    "another meaning (AST); nothing was written")
    assert path.read_text(encoding="utf-8") == UGLY


def check_deep_and_wide(tmp_path: Path, kinds: tuple[str, ...], operands: int) -> None:
    from test_deep_inputs import DEEP, HEADER

    for kind in kinds:
        path = tmp_path / f"{kind}.cltl"
        path.write_text(HEADER + f"spec {DEEP[kind][0]}\n", encoding="utf-8")
        assert run_cli("fmt", path).exit_code == 0, kind
        assert run_cli("fmt", "--check", path).exit_code == 0, kind
    wide = " & ".join(f"(p | X(c + {i} > d) | F q)" for i in range(operands))
    path = tmp_path / "wide.cltl"
    path.write_text(HEADER + f"spec {wide}\n", encoding="utf-8")
    assert run_cli("fmt", path).exit_code == 0
    lines = path.read_text(encoding="utf-8").splitlines()
    assert lines[5:7] == ["spec (p | X(c + 0 > d) | F q)", "   & (p | X(c + 1 > d) | F q)"]
    assert len(lines) == 5 + operands and max(map(len, lines)) <= WIDTH


def test_fmt_formats_2000_deep_parentheses_and_a_400_operand_line(tmp_path: Path) -> None:
    check_deep_and_wide(tmp_path, ("parentheses", "negations"), 400)


@pytest.mark.slow
def test_fmt_formats_every_2000_deep_nesting_and_a_100_kb_line(tmp_path: Path) -> None:
    from test_deep_inputs import DEEP

    check_deep_and_wide(tmp_path, tuple(DEEP), 4000)


def test_fmt_keeps_a_files_mode_bits_when_the_folder_is_read_only(tmp_path: Path) -> None:
    if os.geteuid() == 0:
        pytest.skip("root writes into read-only folders")
    folder = tmp_path / "ro"
    folder.mkdir()
    path = folder / "a.cltl"
    path.write_text(UGLY, encoding="utf-8")
    folder.chmod(0o500)
    try:
        result = run_cli("fmt", path)
    finally:
        folder.chmod(0o700)
    assert result.exit_code == 2
    assert result.stderr.startswith(f"{path}: error: cannot write file")
    assert path.read_text(encoding="utf-8") == UGLY
