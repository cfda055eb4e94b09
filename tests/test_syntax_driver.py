"""The plain tables' driver (`syntax.driver`) gives what Lark's own LALR loop gives: the same
declarations, spans and errors on every spec of the repository, on texts with a syntax error,
and on large random formulas; and a parse that goes well does not import Lark."""

from __future__ import annotations

import os
import random
import subprocess
import sys
from pathlib import Path

import pytest
from ast_dump import dump_error, dump_value
from conftest import ROOT

from cosmop_lang.source import Source
from cosmop_lang.syntax.build import _fast, _parse_with_lark, parse_decls
from cosmop_lang.syntax.driver import NotParsed

SPECS = sorted(p for folder in ("tests", "stdlib", "examples")
               for p in (ROOT / folder).rglob("*.cltl") if p.is_file())


def lark_dump(source: Source) -> str:
    decls, errors = _parse_with_lark(source, None)
    return dump(decls, errors)


def dump(decls: list, errors: list) -> str:
    return "\n".join([*(dump_value(d) for d in decls), *(dump_error(e) for e in errors)])


def driver_dump(source: Source) -> str | None:
    fast = _fast()
    assert fast is not None
    driver, builder = fast
    builder.source, builder.errors = source, []
    try:
        decls = driver.parse(source.text)
    except NotParsed:
        return None
    errors, builder.errors = builder.errors, []
    return dump(decls, errors)


@pytest.mark.parametrize("path", SPECS, ids=lambda p: str(p.relative_to(ROOT)))
def test_the_driver_parses_every_spec_as_lark_does(path: Path) -> None:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        pytest.skip("not UTF-8: never parsed")
    source = Source(str(path), text)
    expected = lark_dump(source)
    got = driver_dump(source)
    if got is None:  # not in the grammar: Lark must find a syntax error there too
        assert _parse_with_lark(source, None)[1][0].__class__.__name__ == "SyntaxError_"
    else:
        assert got == expected


def test_a_syntax_error_is_lark_s_own() -> None:
    source = Source("t.cltl", "var p: bool\nspec p & & q\n")
    assert driver_dump(source) is None
    _, errors = parse_decls(source)
    _, expected = _parse_with_lark(source, None)
    assert [dump_error(e) for e in errors] == [dump_error(e) for e in expected]
    assert errors[0].spans[0].start == len("var p: bool\nspec p & ")


UNARY = ("!", "X", "wX", "Y", "Z", "F", "G", "O", "H", "not", "eventually")
BINARY = ("U", "S", "R", "T", "W", "M", "->", "<->", "&", "|", "until", "implies")


def random_formula(rng: random.Random, size: int) -> str:
    parts = [rng.choice(["p", "q", "x > 1", "next(x) == x + 2", "true", "last",
                         "min(x, 3) <= -y * 2", "(p)", "f(p, q)"]) for _ in range(size)]
    while len(parts) > 1:
        a, b = parts.pop(), parts.pop()
        r = rng.random()
        if r < 0.3:
            parts.insert(0, f"{rng.choice(UNARY)} ({a}) {rng.choice(BINARY)} {b}")
        elif r < 0.6:
            parts.insert(0, f"({a} {rng.choice(BINARY)} {b})")
        else:
            parts.insert(0, f"{a} {rng.choice(BINARY)} {b}")
    return parts[0]


@pytest.mark.parametrize("seed", range(20))
def test_the_driver_parses_random_formulas_as_lark_does(seed: int) -> None:
    rng = random.Random(seed)
    text = "".join(f"spec {random_formula(rng, 60)}\n" for _ in range(5))
    source = Source("r.cltl", text)
    assert driver_dump(source) == lark_dump(source)


def test_a_parse_that_goes_well_does_not_import_lark(tmp_path: Path) -> None:
    code = ("import sys\nfrom cosmop_lang.syntax.build import parse_module\n"
            "from cosmop_lang.source import Source\n"
            "m = parse_module(Source('t', 'var p: bool\\nspec F p'))\n"
            "print(len(m.decls), 'lark' in sys.modules)\n")
    env = dict(os.environ, COSMOP_CACHE_DIR=str(tmp_path), PYTHONPATH=str(ROOT))
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env=env, check=True, timeout=120).stdout.split() for _ in range(2)]
    assert runs == [["2", "True"], ["2", "False"]]  # the first run makes the tables with Lark
