"""A plan padded to a fixed bound that holds a shorter one: `solve` says so, exactly.

The shorter trace is the found one with its detours (back to a state it was in) cut out, and it
is judged by the certifier's evaluator from the source program, so the note is never a guess.
"""

from __future__ import annotations

from pathlib import Path

from conftest import run_cli

from cosmop_lang.pipeline.shorter import _detours, _kept

HINT = "hint: --bound auto finds the smallest bound"


def test_detours_are_erased_loops_and_the_last_instant_stays() -> None:
    assert _detours(list("ABAC")) == [(0, 2)]
    assert _detours(list("ABCBAD")) == [(0, 4)]
    assert _detours(list("AAA")) == [(0, 1), (1, 2)]
    assert _detours(list("ABCD")) == []
    assert _kept(5, [(0, 4)]) == [4, 5]


def test_a_padded_trace_gets_the_note_with_the_shorter_bound(tmp_path: Path) -> None:
    spec = tmp_path / "pad.cltl"
    spec.write_text("var c: int\nvar p: bool\ninit c == 0\nspec G (c == 0)\nspec F p\nbound 5\n")
    result = run_cli("solve", spec, "--backend", "z3")
    assert result.exit_code == 0, result.stderr
    assert result.stderr.splitlines() == [
        "note: a trace within bound 1 meets the spec too (this one with its detours back to an "
        "earlier state cut out)", HINT]


def test_no_note_when_every_cut_breaks_the_spec(tmp_path: Path) -> None:
    # the trace must have 4 instants: all states are alike, and no cut keeps `Y Y Y true`
    spec = tmp_path / "long.cltl"
    spec.write_text("var p: bool\nspec G !p\nspec F (Y Y Y true)\nbound 3\n")
    result = run_cli("solve", spec, "--backend", "z3")
    assert result.exit_code == 0, result.stderr
    assert result.stderr == ""


def test_the_clean_up_plan_at_its_bound_gets_no_note() -> None:
    example = Path(__file__).resolve().parent.parent / "examples" / "cleanup"
    result = run_cli("solve", example / "task.cltl", "--scene", example / "scene.toml")
    assert result.exit_code == 0, result.stderr
    assert HINT not in result.stderr


def test_the_nine_room_plan_at_the_papers_bound_is_padded(tmp_path: Path) -> None:
    out = tmp_path / "r9"
    assert run_cli("example", "rooms", "--rooms", "9", "-o", out).exit_code == 0
    result = run_cli("solve", out / "task.cltl", "--scene", out / "scene.toml", "--bound", "30")
    assert result.exit_code == 0, result.stderr
    first, hint = result.stderr.splitlines()
    assert first.startswith("note: a plan of ") and hint == HINT
    steps = int(first.split()[4])
    assert 9 <= steps < 30  # the smallest is 4n - 3 = 9 (docs/benchmarks.md)
    # and a plan of that many steps exists indeed
    again = run_cli("solve", out / "task.cltl", "--scene", out / "scene.toml", "--bound",
                    str(steps))
    assert again.exit_code == 0


def test_json_output_pays_nothing(tmp_path: Path) -> None:
    spec = tmp_path / "pad.cltl"
    spec.write_text("var p: bool\nspec F p\nbound 4\n")
    result = run_cli("solve", spec, "--format", "json")
    assert result.exit_code == 0 and result.stderr == ""
