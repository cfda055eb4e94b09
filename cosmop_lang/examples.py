"""`cosmopc example`: write the bundled Clean Up example, or generate a rooms benchmark."""

from __future__ import annotations

import shutil
from pathlib import Path

from .errors import FileError
from .resources import data_dir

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


def write_cleanup(out_dir: Path) -> list[Path]:
    """Copy the Clean Up task and scene into `out_dir`."""
    src = data_dir("examples") / "cleanup"
    out = _mkdir(out_dir)
    written = []
    for name in ("task.cltl", "scene.toml"):
        shutil.copyfile(src / name, out / name)
        written.append(out / name)
    return written


def write_rooms(rooms: int, size_m: float, out_dir: Path, bound: int | None = None) -> list[Path]:
    """Generate a rooms scene and its task into `out_dir`."""
    from .scene import rooms as R

    n = R.rooms_grid(rooms)
    fields = R.rooms_task_fields(rooms, size_m)
    fields["K"] = 6 * n - 4 if bound is None else bound
    out = _mkdir(out_dir)
    scene_path = out / "scene.toml"
    R.dump_scene(R.rooms_scene(rooms, size_m), scene_path, comment=R.rooms_comment(rooms, size_m))
    task_path = out / "task.cltl"
    try:
        task_path.write_text(ROOMS_TASK.format(**fields), encoding="utf-8")
    except OSError as e:
        raise FileError(f"cannot write file: {e.strerror or e}", path=str(task_path)) from None
    return [task_path, scene_path]


def _mkdir(path: Path) -> Path:
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise FileError(f"cannot create folder: {e.strerror or e}", path=str(path)) from None
    return path
