"""The Clean Up scene of the paper's Example 1, as shipped in `examples/cleanup/scene.toml`."""

from __future__ import annotations

from pathlib import Path

from ..resources import data_dir
from .load import load_scene
from .model import Scene


def cleanup_scene_path() -> Path:
    """Where this install keeps the Clean Up scene file."""
    return data_dir("examples") / "cleanup" / "scene.toml"


def cleanup_scene() -> Scene:
    """The Clean Up scene: two walls, three push doors, two objects, robot at (-2000, 0, 0)."""
    return load_scene(cleanup_scene_path())
