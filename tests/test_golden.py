"""Golden files per pass: the IR after expansion and after lowering, for small examples.

Each folder of tests/golden/ holds a `spec.cltl` (and a `scene.toml` when the spec takes one).
`expanded.txt` is the typed core IR of every constraint (ir.nodes.to_sexpr with types and
spans); `lowered.txt` is what the temporal lowering makes of it at the spec's bound, instant by
instant, as SMT-LIB terms (no templates, no invariants: the lowering alone). A change to one pass
shows in the golden file of that pass. After a change that is meant, regenerate with

    COSMOP_UPDATE_GOLDEN=1 python -m pytest tests/test_golden.py

and read the diff before committing it.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from cosmop_lang.compiler import Program, load_program
from cosmop_lang.ir.nodes import to_sexpr
from cosmop_lang.scene.load import load_scene
from cosmop_lang.smt.terms import SmtPrinter
from cosmop_lang.temporal.lower import Lowering

GOLDEN = Path(__file__).parent / "golden"
EXAMPLES = sorted(p.name for p in GOLDEN.iterdir() if (p / "spec.cltl").is_file())
UPDATE = os.environ.get("COSMOP_UPDATE_GOLDEN") == "1"


def _load(folder: Path) -> Program:
    scene = folder / "scene.toml"
    return load_program(folder / "spec.cltl", load_scene(scene) if scene.is_file() else None)


def _where(program: Program, span) -> str:
    return "" if span is None else f" @{span.line}:{span.column}"


def expanded_text(program: Program) -> str:
    """The symbol table's variables and every constraint's core formula, typed, with spans."""
    lines = []
    for info in program.table.vars.values():
        sets = f"[{', '.join(info.index_set_names)}]" if info.index_sets else ""
        lines.append(f"var {info.name}{sets}: {info.type!r}")
    for c in program.constraints:
        lines.append(f";; {c.name} ({c.instants}){_where(program, c.span)}")
        lines.append(to_sexpr(c.formula, with_spans=True, with_types=True))
    return "\n".join(lines) + "\n"


def lowered_text(program: Program) -> str:
    """Declarations, domain constraints and each constraint at each of its instants."""
    K = program.default_bound
    assert K is not None, "a golden example declares its bound"
    lowering = Lowering(program.table, None, K)
    lines = [f";; bound {K}"]
    lines += [f"(declare-fun {name} () {sort})" for name, sort in lowering.declarations()]
    printer = SmtPrinter(inline_all=True)
    for term in lowering.domain_constraints():
        lines.append(f"(domain {printer.text(term)})")
    for c in program.constraints:
        values = lowering.at(c.formula)
        instants = [0] if c.instants == "initial" else range(K)
        lines.append(f";; {c.name}")
        lines += [f"@{k} {printer.text(values[k])}" for k in instants]
    return "\n".join(lines) + "\n"


PASSES = {"expanded": expanded_text, "lowered": lowered_text}


@pytest.mark.parametrize("stage", sorted(PASSES))
@pytest.mark.parametrize("example", EXAMPLES)
def test_pass_output_matches_its_golden_file(example: str, stage: str) -> None:
    folder = GOLDEN / example
    got = PASSES[stage](_load(folder))
    path = folder / f"{stage}.txt"
    if UPDATE:
        path.write_text(got, encoding="utf-8")
    assert path.is_file(), f"no golden file {path}: run with COSMOP_UPDATE_GOLDEN=1"
    assert got == path.read_text(encoding="utf-8")


def test_there_are_golden_examples_for_each_kind_of_input() -> None:
    assert EXAMPLES == ["counter", "grab_primitives", "rooms_quantified", "windows"]
