"""The parse tables on disk: one file per grammar (by its hash), written once, read back."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT

from cosmop_lang.source import Source
from cosmop_lang.syntax.build import AstBuilder
from cosmop_lang.syntax.parser import build_parser, grammar_text

PARSE = ("from cosmop_lang.syntax.build import parse_module\n"
         "from cosmop_lang.source import Source\n"
         "print(len(parse_module(Source('t', 'var p: bool\\nspec F p')).decls))\n")


def run_parse(cache: Path) -> str:
    env = dict(os.environ, COSMOP_CACHE_DIR=str(cache), PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-c", PARSE], capture_output=True, text=True,
                          env=env, check=True, timeout=120)
    return done.stdout.strip()


def test_the_first_run_writes_the_tables_once_and_the_next_one_reads_them(tmp_path: Path) -> None:
    assert run_parse(tmp_path) == "2"
    files = sorted(p.name for p in tmp_path.iterdir())
    tables = [name for name in files if name.endswith(".lark")]
    plain = [name for name in files if name.endswith(".tables")]  # the driver's (syntax.tables)
    assert len(tables) == 1 and tables[0].startswith("cltl-")
    assert len(plain) == 1 and plain[0].startswith("cltl-")
    assert files == sorted([tables[0], plain[0], f".{tables[0][:-len('.lark')]}.lock"])
    written = [(tmp_path / name).stat().st_mtime_ns for name in (tables[0], plain[0])]
    assert run_parse(tmp_path) == "2"
    assert sorted(p.name for p in tmp_path.iterdir()) == files
    assert [(tmp_path / name).stat().st_mtime_ns for name in (tables[0], plain[0])] == written


def test_a_changed_grammar_gets_tables_of_its_own(tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("COSMOP_CACHE_DIR", str(tmp_path))
    build_parser()
    changed = grammar_text().replace('"implies"', '"entails"')
    parser = build_parser(AstBuilder(), text=changed)
    assert len(list(tmp_path.glob("cltl-*.lark"))) == 2
    builder = parser.options.transformer
    builder.source, builder.errors = Source("t", "spec p entails q"), []
    assert repr(parser.parse("spec p entails q")[0].formula) == "(entails p q)"


def test_an_unwritable_cache_folder_still_parses(tmp_path: Path) -> None:
    blocked = tmp_path / "file"
    blocked.write_text("not a folder", encoding="utf-8")
    assert run_parse(blocked / "cache") == "2"
