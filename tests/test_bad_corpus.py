"""The golden corpora: tests/bad/ (rejected inputs and their first stderr line) and tests/good/.

Each `NAME.cltl` has a `NAME.expected` (format in tests/bad/README.md): `# args: ...` and
`# xfail: ...` directives, then one expected line. A bad input must exit 2 with exactly that
first stderr line, `{FILE}` standing for its path, and no traceback; a good one must give the
expected status (`sat` exit 0, `unsat` exit 1, `ok` from `check` exit 0).
"""

from __future__ import annotations

import shlex
from dataclasses import dataclass
from pathlib import Path

import pytest
from conftest import run_cli

HERE = Path(__file__).resolve().parent


@dataclass
class GoldenCase:
    path: Path
    args: list[str]
    expected: str
    xfail: str | None


def read_case(path: Path, default_args: list[str]) -> GoldenCase:
    expected_file = path.with_suffix(".expected")
    args, xfail, lines = default_args, None, []
    for line in expected_file.read_text(encoding="utf-8").splitlines():
        if line.startswith("# args:"):
            args = shlex.split(line[len("# args:"):])
        elif line.startswith("# xfail:"):
            xfail = line[len("# xfail:"):].strip()
        elif line.strip():
            lines.append(line)
    assert len(lines) == 1, f"{expected_file}: one expected line, not {len(lines)}"
    return GoldenCase(path, args, lines[0], xfail)


def cases(folder: str, default_args: list[str]) -> list:
    params = []
    for path in sorted((HERE / folder).glob("*.cltl")):
        case = read_case(path, default_args)
        marks = [pytest.mark.xfail(strict=True, reason=case.xfail)] if case.xfail else []
        params.append(pytest.param(case, id=path.stem, marks=marks))
    return params


BAD = cases("bad", ["check"])
GOOD = cases("good", ["solve"])


def test_the_bad_corpus_has_at_least_40_inputs() -> None:
    assert len(BAD) >= 40


def test_every_bad_input_has_its_expected_output() -> None:
    folder = HERE / "bad"
    assert {p.stem for p in folder.glob("*.cltl")} == {p.stem for p in folder.glob("*.expected")}


@pytest.mark.parametrize("case", BAD)
def test_bad_input_is_rejected_with_its_message(case: GoldenCase) -> None:
    result = run_cli(*case.args, case.path)
    assert "Traceback" not in result.stderr
    first = result.stderr.splitlines()[0] if result.stderr else ""
    assert first == case.expected.replace("{FILE}", str(case.path))
    assert result.exit_code == 2


@pytest.mark.parametrize("case", GOOD)
def test_good_input_gives_its_expected_answer(case: GoldenCase) -> None:
    args = ["check"] if case.expected == "ok" and case.args == ["solve"] else case.args
    result = run_cli(*args, case.path)
    # nothing on stderr but, at a fixed bound, the note that a shorter trace would do
    shorter = ("note: a trace within bound ", "hint: --bound auto finds the smallest bound")
    assert [line for line in result.stderr.splitlines() if not line.startswith(shorter)] == []
    if case.expected == "ok":
        assert result.exit_code == 0 and result.stdout.startswith(f"{case.path}: ok")
    else:
        assert result.stdout.startswith(case.expected)
        assert result.exit_code == {"sat": 0, "unsat": 1}[case.expected]
