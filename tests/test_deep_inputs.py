"""Deep and wide inputs: 2,000-deep nesting of every kind and a 100 kB one-line spec compile.

No stage may hit Python's recursion limit (docs/language.md). The texts are generated here;
each is compiled (and most solved) through the CLI, which must exit with the answer's code and
never with an internal error. The 100 kB spec is solved only (solving compiles it).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, run_cli

from cosmop_lang.compiler import load_program

DEPTH = 2000
HEADER = "var p: bool\nvar q: bool\nvar c: int\nvar d: int\nset Objects = {b1}\n"


def nested(open_: str, inner: str, close: str, depth: int = DEPTH) -> str:
    return open_ * depth + inner + close * depth


DEEP = {
    "parentheses": (nested("(", "p", ")"), "sat"),
    "negations": (nested("!", "p", ""), "sat"),
    "strong-nexts": (nested("X (", "p", ")"), "unsat"),
    "weak-nexts": (nested("wX (", "p", ")"), "sat"),
    "untils": (nested("(q U ", "p", ")"), "sat"),
    "sinces-and-triggers": (nested("(q S (p T ", "p", "))", DEPTH // 2), "sat"),
    "conjunctions-to-the-right": (nested("(p & ", "q", ")"), "sat"),
    "implications": (nested("(p -> ", "q", ")"), "sat"),
    "next-terms": (nested("next(", "c", ")") + " > 0 | p", "sat"),
    "wprev-terms": (nested("wprev(", "c", ")") + " > 0", "sat"),
    "sums": (nested("(1 + ", "c", ")") + f" == {DEPTH}", "sat"),
    "negated-terms": (nested("-(", "c", ")") + " == 3", "sat"),
    # z3 takes ~30 s on 2000 nested ites (its own cost, not the encoding's): compile only
    "ites": (nested("ite(p, 1 + ", "c", ", d)") + " > 0", None),
    "quantifiers": (nested("(forall j in Objects: ", "p", ")"), "sat"),
}


def write_spec(tmp_path: Path, formula: str, bound: int = 3) -> Path:
    path = tmp_path / "deep.cltl"
    path.write_text(HEADER + f"bound {bound}\nspec {formula}\n", encoding="utf-8")
    return path


def solved_answer(path: Path) -> tuple[int, str]:
    """The exit code and the first word (`sat`, `unsat`) of `cosmopc solve`."""
    solved = run_cli("solve", path)
    assert "internal error" not in solved.stderr, solved.stderr[:500]
    return solved.exit_code, re.split(r"[\s:]", solved.stdout, maxsplit=1)[0]


@pytest.mark.parametrize("kind", list(DEEP))
def test_a_2000_deep_formula_compiles_and_solves(tmp_path: Path, kind: str) -> None:
    formula, answer = DEEP[kind]
    path = write_spec(tmp_path, formula)
    compiled = run_cli("compile", path)
    assert compiled.exit_code == 0, compiled.stderr[:500]
    assert compiled.stdout.rstrip().endswith("(check-sat)\n(get-model)")
    if answer is not None:
        assert solved_answer(path) == ({"sat": 0, "unsat": 1}[answer], answer)


def test_2000_nested_definitions_compile_and_solve(tmp_path: Path) -> None:
    defs = "def d0 := p\n" + "".join(f"def d{i} := d{i - 1} & q\n" for i in range(1, DEPTH))
    path = tmp_path / "defs.cltl"
    path.write_text(HEADER + defs + f"bound 2\nspec d{DEPTH - 1}\n", encoding="utf-8")
    result = run_cli("solve", path, "--format", "json")
    assert result.exit_code == 0, result.stderr[:500]


def test_a_100_kb_one_line_spec_solves(tmp_path: Path) -> None:
    parts, size, i = [], 0, 0
    while size < 100_000:
        part = f"(p | X(c + {i} > d) | F q)"
        parts.append(part)
        size += len(part) + 3
        i += 1
    line = "spec " + " & ".join(parts)
    assert len(line) >= 100_000 and "\n" not in line
    assert solved_answer(write_spec(tmp_path, line[len("spec "):], bound=2)) == (0, "sat")


def test_an_error_deep_inside_is_located(tmp_path: Path) -> None:
    path = tmp_path / "deep.cltl"
    path.write_text(HEADER + "spec " + nested("(", "p & c", ")") + "\n", encoding="utf-8")
    result = run_cli("check", path)
    assert result.exit_code == 2
    assert result.stderr.startswith(f"{path}:6:{6 + DEPTH + 4}: error: expected a formula")


def test_an_error_at_the_end_of_a_100_kb_line_is_located_and_shown_briefly(
        tmp_path: Path) -> None:
    path = tmp_path / "wide.cltl"
    body = " & ".join(["p"] * 30_000) + " & & q"
    path.write_text(HEADER + "spec " + body + "\n", encoding="utf-8")
    result = run_cli("check", path)
    assert result.exit_code == 2
    first, snippet, caret, *_ = result.stderr.splitlines()
    column = len("spec ") + body.index("& & q") + 3
    assert re.match(rf"{re.escape(str(path))}:6:{column}: error: unexpected `&`", first)
    assert len(snippet) < 300 and caret.strip() == "^"
    assert snippet[caret.index("^")] == "&"


@pytest.mark.slow
@pytest.mark.parametrize("open_, close", [("(", ")"), ("!", "")], ids=["parentheses", "negations"])
def test_100000_deep_nesting_solves(tmp_path: Path, open_: str, close: str) -> None:
    path = write_spec(tmp_path, nested(open_, "p", close, 100_000), bound=2)
    assert solved_answer(path) == (0, "sat")


def test_the_library_loads_a_2000_deep_formula_without_the_cli() -> None:
    # the CLI's big-stack runner raises the recursion limit for the whole process and leaves it
    # raised; put Python's default back for this call so the test does not depend on order
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(1000)
    try:
        program = load_program(HEADER + "spec " + nested("X (", "p", ")") + "\n")
    finally:
        sys.setrecursionlimit(limit)
    assert len(program.constraints) == 1


# ---- a large bound: the encoding is linear in |φ|·K, and so must compiling be ----
_COMPILE_UNDER_A_MEMORY_LIMIT = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (1_500_000_000, 1_500_000_000))
from cosmop_lang.compiler import compile_problem, load_program
program = load_program("var p: bool\\nvar c: int\\nspec " + sys.argv[2])
print(len(compile_problem(program, int(sys.argv[1])).problem.script()))
"""


@pytest.mark.skipif(sys.platform != "linux", reason="needs RLIMIT_AS")
@pytest.mark.parametrize("formula", ["G p", "F(last & H(wprev(c) <= c))"], ids=["G", "H"])
def test_a_bound_of_30000_compiles_within_1_5_gb(formula: str) -> None:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    run = subprocess.run([sys.executable, "-c", _COMPILE_UNDER_A_MEMORY_LIMIT, "30000", formula],
                         check=False, capture_output=True, text=True, timeout=300, env=env)
    assert run.returncode == 0, run.stderr[-500:]
    assert 0 < int(run.stdout) < 5_000_000
