"""The parser's output, pinned: the AST (with every span) of every `.cltl` in the repository and
of a few hundred generated texts, against `tests/golden/syntax/ast.txt`.

The golden file was made with the parser of before the rewrite of `syntax/` (a walk over Lark's
parse tree); the transformer that replaced it must give the same declarations, nodes and spans,
and the same first error for a text that does not parse. To accept an intended change:
`python tests/test_syntax_golden.py --update`, and read the diff.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
if __name__ == "__main__":  # pragma: no cover - the update command
    sys.path[:0] = [str(HERE.parent), str(HERE)]

from ast_dump import dump_corpus
from strategies import random_core_spec, random_mutation

from cosmop_lang.syntax.build import parse_module

GOLDEN = HERE / "golden" / "syntax" / "ast.txt"
ROOT = HERE.parent

#: spellings from other tools and other small texts the generators do not make
HAND_WRITTEN = [
    "var p: bool\nvar q: bool\nspec p && q",
    "var p: bool\nvar q: bool\nspec p || q",
    "var p: bool\nvar q: bool\nspec p => q",
    "var p: bool\nvar q: bool\nspec p <=> q",
    "var p: bool\nspec [] p",
    "var p: bool\nspec <> p",
    "var p: bool\nspec ~p",
    "var p: bool\nspec Always p",
    "var p: bool\nspec Eventually p",
    "var p: bool\nspec Globally p",
    "var p: bool\nvar q: bool\nspec p Until q",
    "var p: bool\nvar q: bool\nspec p untill q",
    "var p: bool\nspec next(p)",
    "var X: bool",
    "var p: X",
    "var p: bool\nspec (p) & ((p))",
    "var c: int\nspec -(c) + (-c) * 2 == ((1)) / 3",
    "set S1 = {}\nset S2 = {a}\nenum E { A, B }\nvar v[S2, world.doors]: E",
    "primitive go[b in Objects, r in {x, y}] := X p",
    "def f() := true\ndef g(a, b) := a & b\nspec g(f(), true)",
    "spec forall i in S, j in {a, b}: exists k in {}: p[i, j].x",
    "spec last & last(p) & next(c) > prev(c) & wnext(c) >= wprev(c)",
    "spec min(1, 2) < max(c) <= abs(c) < ite(p, 1, 2)",
    "spec 1 < 2 <= 3 == 4 != 5 > 6 >= 7",
    "import cosmop\nscene world\nframe p\ninit !p\nbound 3\nconst K = 2.50",
    "spec p U q W r R s M t S u T v until w since x release y",
    "spec p & q and r | s or t -> u implies v <-> w iff z",
    "spec ! not X wX Y Z F G O H eventually always once historically p",
    "spec F[0, N] p & G[1,2] q | O[a, b + 1] r -> H[0,0] s",
    "spec p U[1, 3] q R[0,2] r S[N, Nb] s T[0, 1] t until[2, 4] u",
    "spec eventually[1,2] always[0,1] once[1,1] historically[2,3] p",
    "spec X[1,2] p",
    "spec p W[1,2] q",
    "spec F[1] p",
    "property safe := G !collision\nproperty reach := F[0, 10] goal",
    "property := p",
    "spec 1" + "0" * 100_001,
    "/* a */ var p: bool // b\r\nspec /* c\n */ p\r",
    "",
]


def corpus() -> list[tuple[str, str]]:
    """(name, text) of every case, in a fixed order."""
    cases = []
    for folder in ("stdlib", "examples", "tests/good", "tests/bad"):
        for path in sorted((ROOT / folder).rglob("*.cltl")):
            if path.is_file() and not path.is_symlink():
                data = path.read_bytes()
                if b"\0" not in data:
                    try:
                        text = data.decode("utf-8").removeprefix("\ufeff")
                    except UnicodeDecodeError:
                        continue
                    cases.append((str(path.relative_to(ROOT)), text))
    cases += [(f"hand-{i}", text) for i, text in enumerate(HAND_WRITTEN)]
    cases += [(f"core-{seed}", random_core_spec(seed, 4).with_bound(3)) for seed in range(80)]
    cases += [(f"mutation-{seed}", random_mutation(seed)) for seed in range(300)]
    return cases


def test_the_ast_of_every_corpus_text_is_the_golden_one() -> None:
    expected = GOLDEN.read_text(encoding="utf-8").split("\n== ")
    actual = dump_corpus(corpus(), parse_module).split("\n== ")
    assert len(actual) == len(expected)
    for want, got in zip(expected, actual, strict=True):
        assert got == want


def test_the_reserved_words_are_the_grammar_words_docs_language_md_lists() -> None:
    from cosmop_lang.syntax.build import _engine
    from cosmop_lang.syntax.parser import reserved_words, statement_words

    docs = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
    listed = docs[docs.index("- Reserved words"):docs.index("Single capital letters")]
    words = {w for chunk in re.findall(r"`([^`]+)`", listed) for w in chunk.split()}
    parser = _engine().parser
    assert reserved_words(parser) == words
    assert statement_words(parser) == {"var", "const", "set", "enum", "bound", "semantics", "def",
                                       "spec", "import", "scene", "primitive", "frame", "init",
                                       "property"}


if __name__ == "__main__":  # pragma: no cover
    if sys.argv[1:] == ["--update"]:
        GOLDEN.write_text(dump_corpus(corpus(), parse_module), encoding="utf-8")
