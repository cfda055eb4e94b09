"""The scenes of a config as texts that travel with the tasks: the bundled Clean Up example, a
generated rooms scene, or a task and scene file (with the local libraries the task imports).

`checked_case` loads each one on the client, so that a bad task or scene is reported (exit 2)
before anything runs, and fixes the constants and the bound every task of it uses.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from ..errors import CosmopError
from ..resources import data_dir
from ..source import Source
from .tasks import SceneCase, SceneTexts


def cleanup_texts() -> SceneTexts:
    """The bundled Clean Up task and scene."""
    folder = data_dir("examples") / "cleanup"
    return file_texts(folder / "task.cltl", folder / "scene.toml")


def rooms_texts(rooms: int, size_m: float, bound: int | None) -> SceneTexts:
    """A generated rooms scene and its task (bound 6n - 4 unless given), as `cosmopc example
    rooms` writes them."""
    from ..examples import ROOMS_TASK
    from ..scene import rooms as R
    from ..scene.load import dumps_scene

    n = R.rooms_grid(rooms)
    fields = R.rooms_task_fields(rooms, size_m)
    fields["K"] = 6 * n - 4 if bound is None else bound
    scene_text = dumps_scene(R.rooms_scene(rooms, size_m), comment=R.rooms_comment(rooms, size_m))
    return SceneTexts(f"rooms{rooms}/task.cltl", ROOMS_TASK.format(**fields),
                      f"rooms{rooms}/scene.toml", scene_text, "toml", (), rooms, float(size_m))


def file_texts(task: Path, scene: Path) -> SceneTexts:
    """A task file and a scene file, and the texts of the local libraries the task imports."""
    from ..compiler import load_modules
    from ..scene.load import FORMATS

    spec = Source.from_file(task)
    scene_src = Source.from_file(scene)
    fmt = FORMATS.get(scene.suffix.lower())
    if fmt is None:
        from ..errors import SceneError

        raise SceneError(f"unknown scene format {scene.suffix or '(no extension)'!r}",
                         path=str(scene), hint="scene files end in .toml or .json")
    stdlib = data_dir("stdlib").resolve()
    libraries = []
    for module in load_modules(spec)[:-1]:
        path = Path(module.source.name).resolve()
        if path.parent != stdlib:
            libraries.append((path.name, module.source.text))
    return SceneTexts(str(task), spec.text, str(scene), scene_src.text, fmt, tuple(libraries))


def checked_case(name: str, index: int, texts: SceneTexts, consts: tuple[tuple[str, str], ...],
                 bound: int | None, error: Callable[..., CosmopError]) -> SceneCase:
    """Load `texts` as a worker will, check the constants and fix the bound (the entry's, else
    the spec's own); `error(path, message)` makes the located config error for a bad constant."""
    from ..run import RUN_CONSTS
    from ..syntax.numbers import parse_exact
    from .tasks import load_case_program

    for k, v in consts:
        try:
            parse_exact(v)
        except ValueError:
            raise error(("scenes", index, "consts"), f"constant {k}: not a number: {v!r}") from None
    case = SceneCase(name, index, texts, consts, bound)
    try:
        program = load_case_program(case, run=False)
    except CosmopError as e:
        if not e.message.startswith("--const "):
            raise
        raise error(("scenes", index, "consts"), e.message.removeprefix("--const "),
                    e.hint) from None
    declared = program.table.consts
    run_consts = dict(consts)
    for k, v in RUN_CONSTS.items():
        if k in declared and k not in run_consts:
            run_consts[k] = str(v)
    if bound is None:
        if program.default_bound is None:
            raise error(("scenes", index), f"the task {texts.spec_name} has no `bound` line; "
                        "give the scene a `bound`")
        bound = program.default_bound
    return SceneCase(name, index, texts, consts, bound, tuple(run_consts.items()))

