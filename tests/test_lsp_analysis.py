"""The editor's analysis as a library (no server): the scene-finding rule, per-statement
diagnostics, and the reuse of a library primitive's check only while nothing it reaches changed.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import ROOT, run_cli
from hypothesis import given
from hypothesis import strategies as st

from cosmop_lang.lsp.analysis import INFORMATION, Workspace
from cosmop_lang.lsp.positions import LineIndex
from cosmop_lang.scene.locate import locate_scene

SCENE = ROOT / "examples" / "cleanup" / "scene.toml"


def test_the_scene_is_found_by_setting_comment_then_cosmop_toml(tmp_path: Path) -> None:
    spec = tmp_path / "task.cltl"
    (tmp_path / "cosmop.toml").write_text('scene = "from-config.toml"\n', encoding="utf-8")
    assert locate_scene(spec, "spec true\n").path == tmp_path / "from-config.toml"
    assert locate_scene(spec, "// scene: sub/s.toml\nspec true\n").path == tmp_path / "sub/s.toml"
    given = locate_scene(spec, "// scene: sub/s.toml\n", Path("/elsewhere.toml"))
    assert (given.path, given.how) == (Path("/elsewhere.toml"), "given")
    assert locate_scene(tmp_path / "nothing" / "t.cltl", "spec true\n") is None


def test_cosmopc_example_writes_a_cosmop_toml_and_check_finds_the_scene(tmp_path: Path) -> None:
    made = run_cli("example", "cleanup", "-o", tmp_path)
    assert made.stdout.splitlines() == [str(tmp_path / n) for n in
                                        ("task.cltl", "scene.toml", "cosmop.toml")]
    checked = run_cli("check", tmp_path / "task.cltl")
    assert (checked.exit_code, checked.stdout) == (
        0, f"{tmp_path / 'task.cltl'}: ok (7 variables, 13 constraints)\n")


def test_a_library_primitive_is_checked_again_when_a_definition_it_uses_changes(
        tmp_path: Path) -> None:
    (tmp_path / "moves.cltl").write_text(
        "var pos: int\nprimitive Step := next(pos) == pos + step\n", encoding="utf-8")
    spec = tmp_path / "main.cltl"
    ws = Workspace()
    good = "import moves\ndef step := 1\nbound 2\nspec pos == 0\n"
    assert ws.analyse(spec, good).diagnostics == []
    assert ws.analyse(spec, good).diagnostics == []  # from the cache: still nothing
    bad = ws.analyse(spec, good.replace("def step := 1", "def step := pos > 0"))
    assert [(d.start, d.message.split(":")[0]) for d in bad.diagnostics] == [
        (7, "in the imported library `moves`")]
    assert "moves.cltl:2:" in bad.diagnostics[0].message


def test_without_a_scene_one_information_on_the_scene_line(tmp_path: Path) -> None:
    spec = tmp_path / "task.cltl"
    text = "import cosmop\nscene world\nbound 2\nspec F(x > 0) & G(y >= undefined_name)\n"
    [info] = Workspace().analyse(spec, text).diagnostics
    assert (info.severity, text[info.start:info.end]) == (INFORMATION, "scene world")
    with_scene = Workspace()
    with_scene.settings["scene"] = str(SCENE)
    [error] = with_scene.analyse(spec, text).diagnostics
    assert text[error.start:error.end] == "undefined_name"


def test_every_statement_with_a_syntax_error_gets_a_diagnostic(tmp_path: Path) -> None:
    """With the parser's statement-wise recovery (`parse_module_all`), one error per broken
    statement, and no cascade of unknown names from the statements that did not parse."""
    import importlib.util

    if importlib.util.find_spec("cosmop_lang.syntax.recover") is None:
        pytest.skip("this parser reports the first syntax error only (no parse_module_all)")
    text = ("var p: bool\nspec p &\nvar q: bool\nspec q ||| p\nspec G p\n"
            "var r: int &\nspec F(r > 0)\nspec F(s > 0)\n")
    diags = Workspace().analyse(tmp_path / "t.cltl", text).diagnostics
    # the broken `var r` is reported, the use of `r` is not, the unknown `s` is
    assert [(text.count("\n", 0, d.start), text[d.start:d.end]) for d in diags] == [
        (2, "var"), (3, "||"), (5, "&"), (7, "s")]


def test_cosmopc_check_reads_a_scene_comment_and_an_explicit_scene_wins(tmp_path: Path) -> None:
    spec = tmp_path / "task.cltl"
    spec.write_text(f"// scene: {SCENE}\nimport cosmop\nscene world\nbound 2\n"
                    "spec F(x == world.robot.at.x)\n", encoding="utf-8")
    checked = run_cli("check", spec)
    assert (checked.exit_code, checked.stdout) == (0, f"{spec}: ok (7 variables, 12 constraints)\n")
    missing = run_cli("check", spec, "--scene", tmp_path / "none.toml")
    assert missing.exit_code == 2 and "no such file" in missing.stderr


@given(st.text(st.sampled_from(["a", "é", "𝄞", "\n", "\r", " ", "\udcff"]), max_size=40),
       st.sampled_from(["utf-8", "utf-16", "utf-32"]))
def test_offsets_and_positions_convert_both_ways(text: str, encoding: str) -> None:
    lines = LineIndex(text, encoding)
    for offset in range(len(text) + 1):
        if offset and text[offset - 1] == "\r" and text[offset:offset + 1] == "\n":
            continue  # between the CR and LF of one line end: not a position
        line, column = lines.position(offset)
        assert lines.offset(line, column) == offset
