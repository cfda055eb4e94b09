"""The VS Code package (editors/vscode): its TextMate grammar tokenizes the stdlib, the examples
and a file of every keyword and operator as intended, under node with npm's vscode-textmate
and vscode-oniguruma (VS Code's own tokenizer); `vsce package` builds the extension (slow).

The expected scope of every token comes from the project's own lexer (Lark, grammar/cltl.lark),
so each keyword, operator, number and name of those files is checked, and every character of
every comment must be in a comment scope. npm packages are installed once into a cache folder
(COSMOP_NPM_CACHE, default ~/.cache/cosmop-lang/npm); without node and npm the tests skip.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest
from conftest import ROOT

from cosmop_lang.format.comments import scan_comments
from cosmop_lang.syntax.parser import build_parser

EDITOR = ROOT / "editors" / "vscode"
GRAMMAR = EDITOR / "syntaxes" / "cltl.tmLanguage.json"
TOKENIZE = ROOT / "tests" / "editors" / "tokenize.js"
FILES = sorted([*ROOT.glob("stdlib/*.cltl"), *ROOT.glob("examples/**/*.cltl"),
                ROOT / "tests" / "editors" / "all_tokens.cltl"])
TEXTMATE = ("vscode-textmate@9.2.0", "vscode-oniguruma@2.0.1")

DECLARATION = {"var", "const", "set", "enum", "bound", "semantics", "finite", "infinite", "def",
               "spec", "import", "scene",
               "primitive", "frame", "init"}
TEMPORAL = {"X", "wX", "Y", "Z", "F", "G", "O", "H", "U", "W", "R", "M", "S", "T", "until",
            "since", "release", "eventually", "always", "once", "historically", "last"}
LOGICAL = {"not", "and", "or", "implies", "iff", "!", "&", "|", "->", "<->"}
BUILTIN = {"next", "prev", "wnext", "wprev", "min", "max", "abs", "ite"}
NAME_SCOPES = {"variable.other.cltl", "variable.other.declaration.cltl",
               "entity.name.function.cltl", "entity.name.function.call.cltl",
               "entity.name.type.cltl"}


def expected_scope(kind: str, value: str) -> set[str] | None:
    """The scopes a token of the project's lexer may get; None for punctuation."""
    if kind == "NAME":
        return NAME_SCOPES
    if kind == "NUMBER":
        return {"constant.numeric.cltl"}
    table = [(DECLARATION, "keyword.declaration.cltl"), ({"bool", "int", "real"},
             "storage.type.cltl"), ({"forall", "exists", "in"}, "keyword.control.quantifier.cltl"),
             (TEMPORAL, "keyword.operator.temporal.cltl"),
             (LOGICAL, "keyword.operator.logical.cltl"),
             ({"true", "false"}, "constant.language.boolean.cltl"),
             (BUILTIN, "support.function.builtin.cltl"),
             ({"==", "!=", "<=", ">=", "<", ">"}, "keyword.operator.comparison.cltl"),
             ({"+", "-", "*", "/"}, "keyword.operator.arithmetic.cltl"),
             ({":=", "="}, "keyword.operator.assignment.cltl")]
    for words, scope in table:
        if value in words:
            return {scope}
    return None


def npm_folder(packages: tuple[str, ...], name: str) -> Path:
    """A folder with `packages` installed by npm (installed once, then reused)."""
    if shutil.which("node") is None or shutil.which("npm") is None:
        pytest.skip("node and npm are not installed: the editor package is not checked")
    cache = Path(os.environ.get("COSMOP_NPM_CACHE", Path.home() / ".cache" / "cosmop-lang" / "npm"))
    folder = cache / name
    marker = folder / ".installed"
    if marker.is_file() and marker.read_text() == " ".join(packages):
        return folder
    folder.mkdir(parents=True, exist_ok=True)
    done = subprocess.run(["npm", "install", "--no-audit", "--no-fund", "--prefix", str(folder),
                           *packages], check=False, capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        pytest.skip(f"npm could not install {' '.join(packages)}: {done.stderr[-300:]}")
    marker.write_text(" ".join(packages))
    return folder


@pytest.fixture(scope="module")
def tokens() -> dict[str, list[Any]]:
    folder = npm_folder(TEXTMATE, "textmate")
    done = subprocess.run(["node", str(TOKENIZE), str(GRAMMAR), *map(str, FILES)],
                          check=False, capture_output=True, text=True, timeout=120,
                          env={**os.environ, "NODE_PATH": str(folder / "node_modules")})
    assert done.returncode == 0, done.stderr
    return {d["file"]: d["tokens"] for d in map(json.loads, done.stdout.splitlines())}


def scope_at(line_tokens: list[Any], column: int) -> list[str]:
    """The scopes of the TextMate token covering a UTF-16 column of a line."""
    at = 0
    for _, text, scopes in line_tokens:
        if at <= column < at + len(text.encode("utf-16-le")) // 2:
            return scopes
        at += len(text.encode("utf-16-le")) // 2
    return []


def by_line(file_tokens: list[Any]) -> dict[int, list[Any]]:
    out: dict[int, list[Any]] = {}
    for token in file_tokens:
        out.setdefault(token[0], []).append(token)
    return out


def utf16_column(line: str, column: int) -> int:
    return len(line[:column].encode("utf-16-le")) // 2


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_every_token_gets_the_scope_intended(tokens: dict[str, list[Any]], path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    lines = text.split("\n")
    per_line = by_line(tokens[str(path)])
    checked = 0
    for tok in build_parser().lex(text):
        wanted = expected_scope(tok.type, str(tok))
        line = text.count("\n", 0, tok.start_pos)
        column = tok.start_pos - (text.rfind("\n", 0, tok.start_pos) + 1)
        scopes = scope_at(per_line.get(line, []), utf16_column(lines[line], column))
        if wanted is None:
            assert not any(s.startswith(("keyword", "constant", "comment")) for s in scopes), (
                tok, scopes)
            continue
        assert wanted & set(scopes), f"{path.name}:{line + 1}:{column + 1} {str(tok)!r}: {scopes}"
        checked += 1
    assert checked  # every file has keywords, names or numbers


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_every_comment_character_is_in_a_comment_scope(tokens: dict[str, list[Any]],
                                                       path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    lines = text.split("\n")
    per_line = by_line(tokens[str(path)])
    comments = scan_comments(text)
    assert comments
    for c in comments:
        for offset in range(c.start, c.end):
            if text[offset] == "\n":
                continue
            line = text.count("\n", 0, offset)
            column = offset - (text.rfind("\n", 0, offset) + 1)
            scopes = scope_at(per_line.get(line, []), utf16_column(lines[line], column))
            assert any(s.startswith("comment.") for s in scopes), (path.name, line, column)


def test_the_grammar_and_the_language_configuration_are_registered_in_package_json() -> None:
    package = json.loads((EDITOR / "package.json").read_text(encoding="utf-8"))
    [language] = package["contributes"]["languages"]
    assert (language["id"], language["extensions"]) == ("cltl", [".cltl"])
    config = json.loads((EDITOR / language["configuration"]).read_text(encoding="utf-8"))
    assert config["comments"] == {"lineComment": "//", "blockComment": ["/*", "*/"]}
    [grammar] = package["contributes"]["grammars"]
    assert (EDITOR / grammar["path"]).resolve() == GRAMMAR
    assert json.loads(GRAMMAR.read_text(encoding="utf-8"))["scopeName"] == grammar["scopeName"]
    assert package["dependencies"] == {"vscode-languageclient": "^9.0.1"}


@pytest.mark.slow
def test_vsce_packages_the_extension(tmp_path: Path) -> None:
    """`vsce package` on a copy of editors/vscode with its npm dependency installed."""
    tools = npm_folder(("@vscode/vsce@3",), "vsce")
    work = tmp_path / "vscode"
    shutil.copytree(EDITOR, work, ignore=shutil.ignore_patterns("node_modules", "*.vsix"))
    done = subprocess.run(["npm", "install", "--no-audit", "--no-fund", "--omit=dev"], cwd=work,
                          check=False, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    vsce = tools / "node_modules" / ".bin" / "vsce"
    done = subprocess.run([str(vsce), "package", "--out", "cosmop.vsix"], cwd=work,
                          check=False, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    listing = subprocess.run([str(vsce), "ls"], cwd=work, check=False, capture_output=True,
                             text=True, timeout=300).stdout.split()
    assert (work / "cosmop.vsix").stat().st_size > 10_000
    for needed in ("extension.js", "package.json", "language-configuration.json",
                   "syntaxes/cltl.tmLanguage.json"):
        assert needed in listing, listing
