"""The newcomer's path (issue 14), through the CLI: examples that never overwrite edited files,
usage errors for missing solvers, errors located in the user's file, the plan table, the Stay
step, what `run` says, singular and plural, the backends listing and the --backend help."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import run_cli

from cosmop_lang.backends.registry import default_backend
from cosmop_lang.model.plan_table import heading_text, plan_table
from cosmop_lang.run import standing_distance_line

ROOT = Path(__file__).resolve().parent.parent
CLEANUP = ROOT / "examples" / "cleanup"
COUNTER = "var c: int\nbound 3\nspec c == 0 & G(wnext(c) == c + 1 | wnext(c) == c) & F(c >= 2)\n"


# -- 2: `example` never overwrites a file the user changed -------------------------------------
def test_example_twice_is_fine_and_leaves_the_files_as_they_were(tmp_path: Path) -> None:
    out = tmp_path / "cleanup"
    first = run_cli("example", "cleanup", "-o", out)
    again = run_cli("example", "cleanup", "-o", out)
    assert first.exit_code == again.exit_code == 0
    assert again.stdout == f"{out / 'task.cltl'}\n{out / 'scene.toml'}\n{out / 'cosmop.toml'}\n"
    assert (out / "task.cltl").read_bytes() == (CLEANUP / "task.cltl").read_bytes()


def test_example_refuses_to_overwrite_an_edited_task(tmp_path: Path) -> None:
    out = tmp_path / "cleanup"
    run_cli("example", "cleanup", "-o", out)
    task, scene = out / "task.cltl", out / "scene.toml"
    task.write_text("// my own task\n", encoding="utf-8")
    scene.unlink()
    result = run_cli("example", "cleanup", "-o", out)
    assert result.exit_code == 2 and result.stdout == ""
    assert result.stderr == (f"{task}: error: exists and differs from the bundled example; "
                             "not overwritten\n  hint: pass --force to overwrite it, or -o "
                             "another folder\n")
    assert task.read_text(encoding="utf-8") == "// my own task\n"
    assert not scene.exists()  # refused before anything was written


def test_example_force_overwrites(tmp_path: Path) -> None:
    out = tmp_path / "cleanup"
    run_cli("example", "cleanup", "-o", out)
    (out / "task.cltl").write_text("// mine\n", encoding="utf-8")
    assert run_cli("example", "cleanup", "-o", out, "--force").exit_code == 0
    assert (out / "task.cltl").read_bytes() == (CLEANUP / "task.cltl").read_bytes()
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == []  # no temp files


def test_example_rooms_refuses_to_overwrite_an_edited_scene(tmp_path: Path) -> None:
    out = tmp_path / "rooms"
    assert run_cli("example", "rooms", "-o", out).exit_code == 0
    assert run_cli("example", "rooms", "-o", out).exit_code == 0
    (out / "scene.toml").write_text("# edited\n", encoding="utf-8")
    result = run_cli("example", "rooms", "-o", out, "--rooms", "25")
    assert result.exit_code == 2
    assert result.stderr.startswith(f"{out / 'task.cltl'}: error: exists and differs from the "
                                    "generated example")
    assert (out / "scene.toml").read_text(encoding="utf-8") == "# edited\n"


# -- 3: a solver that is not there is a usage error -------------------------------------------
def test_a_missing_smtlib_program_is_a_usage_error(spec_file) -> None:
    result = run_cli("solve", spec_file(COUNTER), "--backend", "smtlib:nosuchbin")
    assert result.exit_code == 2
    assert result.stderr.splitlines()[0] == ("error: backend smtlib:nosuchbin: cannot find the "
                                             "program 'nosuchbin'")


def test_a_portfolio_with_a_missing_member_is_a_usage_error(spec_file) -> None:
    result = run_cli("solve", spec_file(COUNTER), "--backend", "portfolio:z3,smtlib:nosuchbin")
    assert result.exit_code == 2
    assert result.stderr.splitlines()[0] == ("error: backend portfolio:z3,smtlib:nosuchbin: not "
                                             "installed here: smtlib:nosuchbin")


# -- 7: a missing --scene is reported in the user's file --------------------------------------
def test_a_missing_scene_is_reported_at_the_users_scene_line() -> None:
    result = run_cli("check", CLEANUP / "task.cltl")
    assert result.exit_code == 2
    assert result.stderr.splitlines() == [
        (f"{CLEANUP / 'task.cltl'}:5:7: error: this spec uses the scene `world`: pass one with "
         "--scene FILE"), "  scene world", "        ^~~~~"]


def test_a_missing_scene_is_reported_at_the_import_without_a_scene_line(spec_file) -> None:
    spec = spec_file("import cosmop\nbound 2\nspec F(x == 0)\n")
    result = run_cli("solve", spec)
    assert result.exit_code == 2
    assert result.stderr.splitlines()[:3] == [
        f"{spec}:1:8: error: this spec uses the scene `world`: pass one with --scene FILE",
        "  import cosmop", "         ^~~~~~"]
    assert "stdlib" not in result.stderr


# -- 8, 9: the plan table and the Stay step -----------------------------------------------------
STAY_TASK = """\
import cosmop_stay
scene world
var waits: int
bound 28
init waits == 0
spec G(wnext(waits) == waits + ite(action == Stay, 1, 0))
def in_temp(b) := -1500 <= bx[b] <= -500 & -2500 <= by[b] <= -1000 & !carried[b]
def at_goal(b, gx, gy) := bx[b] == gx & by[b] == gy & !carried[b]
spec forall b in world.objects: F in_temp(b)
spec last(at_goal(b1, 1900, 1000) & at_goal(b2, 2000, 1000))
spec F(action == Stay & X(action == Stay & X(action == Stay & !last)))
"""


@pytest.fixture(scope="module")
def stay_plan(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str, dict]:
    """The Clean Up task with the Stay library, three waits in a row, at clearance 100 (what
    `run` needs): the folder, the text output, and the plan file."""
    folder = tmp_path_factory.mktemp("stay")
    (folder / "task.cltl").write_text(STAY_TASK, encoding="utf-8")
    result = run_cli("solve", folder / "task.cltl", "--scene", CLEANUP / "scene.toml",
                     "--const", "clearance=100", "--plan-out", folder / "plan.json")
    assert result.exit_code == 0, result.stderr
    return folder, result.stdout, json.loads((folder / "plan.json").read_text(encoding="utf-8"))


def test_the_plan_table_has_headers_units_and_a_legend(stay_plan) -> None:
    _, text, _ = stay_plan
    lines = text.splitlines()
    assert lines[0] == "sat within bound 28 (yices)"
    assert lines[1].split() == ["step", "primitive", "x", "(mm)", "y", "(mm)", "heading",
                                "(deg)", "waits"]
    assert lines[-2:] == [
        "x, y in mm; heading in degrees (0 = +x, counter-clockwise), shown in [0, 360);",
        "after a GoTo or a Push the heading is free unless the next step needs one"]


def test_the_plan_table_shows_the_specs_own_variable(stay_plan) -> None:
    """`waits` counts the Stay steps: it is a column, so three waits in a row are three rows
    (each changes `waits`; only steps that change nothing share a row)."""
    _, text, plan = stay_plan
    steps = plan["plan"]
    rows = [line.split() for line in text.splitlines()[2:-2]]
    assert [r[0] for r in rows] == [str(s["step"]) for s in steps]
    stays = 0
    for row, s in zip(rows, steps):
        stays += s["primitive"] == "Stay"
        assert row[-1] == str(stays), row
    assert stays >= 3


def test_a_plan_with_stay_runs_to_completion_and_run_says_what_it_wrote(stay_plan) -> None:
    folder, _, _ = stay_plan
    log = folder / "run.json"
    result = run_cli("run", folder / "task.cltl", "--scene", CLEANUP / "scene.toml",
                     "--plan", folder / "plan.json", "--log", log)
    assert result.exit_code == 0, result.stdout + result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].startswith("completed: 28/28 steps in ")
    assert " s of simulated time, 0 safety violations, 0 replans, " in lines[0]
    assert lines[-1] == f"wrote the cycle-by-cycle log: {log}"
    steps = json.loads(log.read_text(encoding="utf-8"))["steps"]
    assert {s["status"] for s in steps if s["primitive"] == "Stay"} == {"done"}


def test_a_stay_that_moves_is_a_plan_error(stay_plan, tmp_path: Path) -> None:
    folder, _, plan = stay_plan
    k = next(i for i, s in enumerate(plan["plan"]) if s["primitive"] == "Stay")
    plan["plan"][k]["pose"][0] += 300
    bad = tmp_path / "plan.json"
    bad.write_text(json.dumps(plan), encoding="utf-8")
    result = run_cli("run", folder / "task.cltl", "--scene", CLEANUP / "scene.toml",
                     "--plan", bad)
    assert result.exit_code == 2
    assert f"step {k + 1} (Stay): field 'pose': a Stay keeps the pose" in result.stderr


def test_headings_are_shown_in_0_to_360() -> None:
    assert [heading_text(h) for h in (-1, 0, 90, 360, 450, "1/3", "-90")] == [
        "359", "0", "90", "0", "90", "0.33", "270"]


def test_a_plan_table_collapses_unchanged_steps_only() -> None:
    def step(k: int, prim: str, x: int, args: list[str] | None = None) -> dict:
        return {"step": k, "primitive": prim, "args": args or [], "pose": [x, 0, 0],
                "objects": {"b1": {"x": 5, "y": 0, "carried": False}}}

    plan = [step(1, "GoTo", 10), step(2, "Stay", 10), step(3, "Stay", 10), step(4, "Stay", 10),
            step(5, "Push", 20, ["d1"]), step(6, "Push", 10, ["d1"]), step(7, "Push", 20, ["d1"])]
    assert plan_table(plan).splitlines()[:6] == [
        "step  primitive       x (mm)  y (mm)  heading (deg)",
        "   1  GoTo                10       0              0",
        " 2-4  Stay (3 steps)      10       0              0",
        "   5  Push[d1]            20       0              0",
        "   6  Push[d1]            10       0              0",
        "   7  Push[d1]            20       0              0"]


def test_the_paper_library_is_untouched_by_the_stay_module(tmp_path: Path) -> None:
    """`import cosmop` has no Stay: its action enum (and so its SMT text) is the paper's."""
    result = run_cli("compile", CLEANUP / "task.cltl", "--scene", CLEANUP / "scene.toml",
                     "-o", tmp_path / "c.smt2")
    assert result.exit_code == 0
    assert "Stay" not in (ROOT / "stdlib" / "cosmop.cltl").read_text(encoding="utf-8")
    check = run_cli("check", CLEANUP / "task.cltl", "--scene", CLEANUP / "scene.toml")
    assert check.stdout.endswith("ok (7 variables, 13 constraints)\n")


# -- 11: what `run` says of people near a standing robot ----------------------------------------
def test_people_walking_into_a_standing_robot_are_explained_not_alarming() -> None:
    assert standing_distance_line(-442.5, 11.7) == (
        "people walked into the robot while it stood still (by up to 442.5 mm), which passive "
        "safety allows: it asks only that the robot not move into anyone")
    assert standing_distance_line(3.0, 11.7) == (
        "people came within 3.0 mm of the robot while it stood still, which passive safety "
        "allows")
    assert standing_distance_line(11.7, 11.7) is None


# -- 13: words, the backends listing, the --backend help ----------------------------------------
def test_check_says_1_constraint_and_1_variable(spec_file) -> None:
    spec = spec_file("var p: bool\nspec p\n")
    assert run_cli("check", spec).stdout == f"{spec}: ok (1 variable, 1 constraint)\n"


def test_backends_has_a_header_and_marks_the_default() -> None:
    result = run_cli("backends")
    lines = result.stdout.splitlines()
    assert result.exit_code == 0
    assert lines[0].split() == ["backend", "state", "version", "logics"]
    marked = [line.split()[0] for line in lines if "(default)" in line]
    assert marked == [default_backend()]


@pytest.mark.parametrize("command", ["solve", "plot", "run"])
def test_every_backend_option_lists_the_backends_and_the_default(command: str) -> None:
    help_text = " ".join(run_cli(command, "--help").stdout.split())
    assert "-b, --backend" in help_text
    assert "solver [default: yices, else z3]: yices, z3, cvc5," in help_text
    assert "smtlib:CMD" in help_text and "portfolio:A,B" in help_text
