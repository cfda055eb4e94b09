"""The bad scene and plan corpora: tests/bad/scenes/ and tests/bad/plans/.

Every file there other than `NAME.expected` and README.md (a scene `.toml`/`.json`, a plan
`.json`, or odd things with those names: a directory, a symlink loop, a dangling symlink, another
extension) is
an input that must be rejected with exit 2 and exactly the first stderr line of its
`NAME.expected` (format in tests/bad/README.md; `{FILE}` stands for the path given):

- scenes: `cosmopc check examples/cleanup/task.cltl --scene FILE`, and `load_scene(FILE)` must
  raise a `CosmopError` whose first line is the same;
- plans: `cosmopc plot examples/cleanup/task.cltl --scene examples/cleanup/scene.toml
  -o OUT.svg --plan FILE`.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import run_cli
from test_bad_corpus import GoldenCase, read_case

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
TASK = ROOT / "examples" / "cleanup" / "task.cltl"
SCENE = ROOT / "examples" / "cleanup" / "scene.toml"


def inputs(folder: str) -> list[Path]:
    """The inputs of a corpus folder (symlinks included, whether they resolve or not)."""
    return sorted(p for p in (HERE / "bad" / folder).iterdir()
                  if p.suffix != ".expected" and p.name != "README.md")


def cases(folder: str) -> list:
    params = []
    for path in inputs(folder):
        case = read_case(path, [])
        marks = [pytest.mark.xfail(strict=True, reason=case.xfail)] if case.xfail else []
        params.append(pytest.param(case, id=path.name, marks=marks))
    return params


SCENES = cases("scenes")
PLANS = cases("plans")


def first_line(text: str) -> str:
    return text.splitlines()[0] if text else ""


def test_the_scene_corpus_has_at_least_40_inputs() -> None:
    assert len(SCENES) >= 40


def test_the_whole_bad_corpus_has_at_least_50_inputs() -> None:
    specs = list((HERE / "bad").glob("*.cltl"))
    assert len(specs) + len(SCENES) + len(PLANS) >= 50


@pytest.mark.parametrize("folder", ["scenes", "plans"])
def test_every_input_has_its_expected_output(folder: str) -> None:
    expected = {p.stem for p in (HERE / "bad" / folder).glob("*.expected")}
    assert {p.stem for p in inputs(folder)} == expected


def test_the_corpus_holds_the_odd_files_it_promises() -> None:
    folder = HERE / "bad" / "scenes"
    assert (folder / "a_directory.toml").is_dir()
    loop = folder / "symlink_loop.toml"
    assert loop.is_symlink() and loop.readlink() == Path(loop.name)
    assert (folder / "dangling_symlink.json").is_symlink()
    assert not (folder / "dangling_symlink.json").exists()
    assert b"\x00" in (folder / "binary.toml").read_bytes()


@pytest.mark.parametrize("case", SCENES)
def test_bad_scene_is_rejected_by_check_with_its_message(case: GoldenCase) -> None:
    result = run_cli("check", TASK, "--scene", case.path)
    assert "Traceback" not in result.stderr
    assert first_line(result.stderr) == case.expected.replace("{FILE}", str(case.path))
    assert result.exit_code == 2


@pytest.mark.parametrize("case", SCENES)
def test_bad_scene_is_rejected_by_load_scene_with_its_message(case: GoldenCase) -> None:
    from cosmop_lang.errors import CosmopError
    from cosmop_lang.scene.load import load_scene

    with pytest.raises(CosmopError) as info:
        load_scene(case.path)
    assert info.value.exit_code == 2
    assert first_line(str(info.value)) == case.expected.replace("{FILE}", str(case.path))


@pytest.mark.parametrize("case", PLANS)
def test_bad_plan_is_rejected_by_plot_with_its_message(case: GoldenCase, tmp_path: Path) -> None:
    out = tmp_path / "plan.svg"
    result = run_cli("plot", TASK, "--scene", SCENE, "-o", out, "--plan", case.path)
    assert "Traceback" not in result.stderr
    assert first_line(result.stderr) == case.expected.replace("{FILE}", str(case.path))
    assert result.exit_code == 2
    assert not out.exists()
