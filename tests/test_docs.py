"""Every `console` example of README.md and docs/*.md, run through the CLI: the output shown is
the output printed (format of the examples: tests/doc_examples.py)."""

from __future__ import annotations

from pathlib import Path

import pytest
from doc_examples import (
    DOCUMENTS,
    ROOT,
    cosmopc,
    filtered,
    matches,
    normalised,
    prepare_folder,
    read_steps,
)

WITH_EXAMPLES = [d for d in DOCUMENTS if any(s.commands for s in read_steps(d))]


def run_document(document: Path, folder: Path, monkeypatch: pytest.MonkeyPatch, *,
                 slow: bool) -> int:
    """Run the document's steps in `folder`; the number of commands run."""
    prepare_folder(folder)
    monkeypatch.chdir(folder)
    ran = 0
    for step in read_steps(document):
        if step.file is not None:
            name, text = step.file
            (folder / name).parent.mkdir(parents=True, exist_ok=True)
            (folder / name).write_text(text, encoding="utf-8")
            continue
        if step.slow and not slow:
            continue
        for command in step.commands:
            code, output = cosmopc(command.args)
            output = filtered(output, command.grep)
            where = f"{document.relative_to(ROOT)}:{command.line}: $ {command.text}"
            assert matches(command.expected, output), (
                f"{where}\n--- shown in the document\n{normalised(chr(10).join(command.expected))}"
                f"\n--- printed\n{normalised(output)}")
            assert code == command.exit_code, (
                f"{where}: exit {code}, the document says {command.exit_code}")
            ran += 1
    return ran


@pytest.mark.parametrize("document", WITH_EXAMPLES, ids=lambda d: str(d.relative_to(ROOT)))
def test_the_documents_examples_print_what_they_show(document: Path, tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    assert run_document(document, tmp_path, monkeypatch, slow=False) > 0


@pytest.mark.slow
@pytest.mark.parametrize("document", WITH_EXAMPLES, ids=lambda d: str(d.relative_to(ROOT)))
def test_the_documents_examples_slow_ones_included(document: Path, tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    assert run_document(document, tmp_path, monkeypatch, slow=True) > 0


def test_the_readme_tour_is_checked() -> None:
    """The README's tour is console blocks (run above), and uses the venv's cosmopc."""
    steps = read_steps(ROOT / "README.md")
    commands = [c for s in steps for c in s.commands]
    assert len(commands) >= 8
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "source .venv/bin/activate" in text


def shift_rule_rows() -> list[tuple[str, str]]:
    """(spec, first line printed) of the table of the shift rule in docs/language.md §8."""
    text = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
    table = text.split("Each line below is a spec added to", 1)[1].split("\n## ", 1)[0]
    rows = []
    for line in table.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 2 and cells[0].startswith("`") and cells[1].startswith("`"):
            rows.append((cells[0].split("`")[1], cells[1].strip("`")))
    return rows


def test_the_shift_rule_table_is_what_solve_prints(tmp_path: Path) -> None:
    rows = shift_rule_rows()
    assert len(rows) >= 15
    for spec, shown in rows:
        path = tmp_path / "shift.cltl"
        path.write_text(f"var c: int\nvar p: bool\nbound 3\nspec {spec}\n", encoding="utf-8")
        _, output = cosmopc(["solve", str(path)])
        assert output.splitlines()[0] == shown, spec
