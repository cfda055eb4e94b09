"""Where a spec's scene file is, when no `--scene` is given: one rule for the CLI and the editor.

In this order: the file given (`--scene`, or the editor's `cosmop.scene` setting); a
`// scene: PATH` comment in the spec (relative to the spec's folder); a `cosmop.toml` beside the
spec with `scene = "scene.toml"` (relative to that file). `cosmopc example` writes the latter.
A `cosmop.toml` may also hold `[const]` overrides (`clearance = 100`), as `--const` would.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from ..errors import FileError

CONFIG_NAME = "cosmop.toml"
_SCENE_COMMENT = re.compile(r"^[ \t]*//[ \t]*scene:[ \t]*(\S[^\r\n]*?)[ \t]*$", re.MULTILINE)


@dataclass(frozen=True)
class SceneLocation:
    """A scene file and how it was found: `given`, `comment` or `cosmop.toml`."""

    path: Path
    how: str


def scene_comment(text: str) -> str | None:
    """The PATH of the first `// scene: PATH` comment line of a spec, if any."""
    found = _SCENE_COMMENT.search(text)
    return found[1] if found else None


def read_config(folder: Path) -> dict[str, Any]:
    """The `cosmop.toml` of a folder as a table (empty when there is none)."""
    path = folder / CONFIG_NAME
    if not path.is_file():
        return {}
    import tomllib  # (a few ms of start-up, only where there is a cosmop.toml)

    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
        raise FileError(f"cannot read {CONFIG_NAME}: {e}", path=str(path)) from None


def locate_scene(spec: Path | None, text: str, given: Path | None = None) -> SceneLocation | None:
    """The scene file of the spec at `spec` (whose text is `text`), by the rule above."""
    if given is not None:
        return SceneLocation(Path(given), "given")
    folder = spec.parent if spec is not None else Path.cwd()
    named = scene_comment(text)
    if named is not None:
        return SceneLocation(folder / named, "comment")
    scene = read_config(folder).get("scene") if spec is not None else None
    if isinstance(scene, str):
        return SceneLocation(folder / scene, CONFIG_NAME)
    if scene is not None:
        raise FileError(f"`scene` must be a path (a string), not {scene!r}",
                        path=str(folder / CONFIG_NAME))
    return None


def config_consts(spec: Path | None) -> dict[str, Fraction]:
    """The `[const]` overrides of the `cosmop.toml` beside a spec (numbers, exact)."""
    if spec is None:
        return {}
    table = read_config(spec.parent).get("const", {})
    if not isinstance(table, dict):
        return {}
    out = {}
    for name, value in table.items():
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            out[str(name)] = Fraction(str(value)) if isinstance(value, float) else Fraction(value)
    return out
