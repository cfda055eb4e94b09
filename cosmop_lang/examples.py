"""`cosmopc example`: write the bundled Clean Up or patrol example, or generate a rooms benchmark, each
with a `cosmop.toml` naming its scene.

A file already there with other content (a task the user edited) is never overwritten
unless asked (`force`); the same content is fine, so the command can be run again.
"""

from __future__ import annotations

from pathlib import Path

from .errors import FileError
from .resources import data_dir
from .safe_write import write_new_files

#: The rooms task: be in the goal square (the centre of the top-right room) at the last instant.
ROOMS_TASK = """\
// The rooms benchmark of the CoSMoP paper (§VI): {rooms} rooms ({n} x {n}) in a {size_m} x {size_m} m
// square. The robot starts in the bottom-left room and must end in the centre of the top-right
// one. The default bound is the paper's K = 6n - 4; the smallest is 4n - 3 (--bound auto).
// Solve:  cosmopc solve task.cltl --scene scene.toml
import cosmop
scene world
bound {K}

spec last({xmin} <= x <= {xmax} & {ymin} <= y <= {ymax})
"""

#: the `cosmop.toml` beside an example's task: the CLI and the language server find the scene
#: by it (`scene.locate`)
CONFIG = '# cosmopc and its language server read the scene of task.cltl here\nscene = "scene.toml"\n'


def write_cleanup(out_dir: Path, *, force: bool = False) -> list[Path]:
    """Copy the Clean Up task and scene into `out_dir` (see `write_new_files` for `force`)."""
    src = data_dir("examples") / "cleanup"
    out = _mkdir(out_dir)
    files = {out / name: (src / name).read_text(encoding="utf-8")
             for name in ("task.cltl", "scene.toml")}
    files[out / "cosmop.toml"] = CONFIG
    return write_new_files(files, force=force, what="the bundled example")


def write_patrol(out_dir: Path, *, force: bool = False) -> list[Path]:
    """Copy the patrol task (infinite semantics: a lasso plan) and its scene into `out_dir`."""
    src = data_dir("examples") / "patrol"
    out = _mkdir(out_dir)
    files = {out / name: (src / name).read_text(encoding="utf-8")
             for name in ("task.cltl", "scene.toml")}
    files[out / "cosmop.toml"] = CONFIG
    return write_new_files(files, force=force, what="the bundled example")


def write_rooms(rooms: int, size_m: float, out_dir: Path, bound: int | None = None, *,
                force: bool = False) -> list[Path]:
    """Generate a rooms scene and its task into `out_dir` (see `write_new_files` for `force`)."""
    from .scene import rooms as R
    from .scene.load import dumps_scene

    n = R.rooms_grid(rooms)
    fields = R.rooms_task_fields(rooms, size_m)
    fields["K"] = 6 * n - 4 if bound is None else bound
    scene_text = dumps_scene(R.rooms_scene(rooms, size_m), "toml",
                             R.rooms_comment(rooms, size_m))
    out = _mkdir(out_dir)  # only once the scene is known to be valid
    files = {out / "task.cltl": ROOMS_TASK.format(**fields), out / "scene.toml": scene_text,
             out / "cosmop.toml": CONFIG}
    return write_new_files(files, force=force, what="the generated example")


def _mkdir(path: Path) -> Path:
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise FileError(f"cannot create folder: {e.strerror or e}", path=str(path)) from None
    return path
