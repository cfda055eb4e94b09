"""Writing files without losing a user's work: atomic replacement, and no silent overwrite.

`write_atomic` (`outputs.write_text_atomic`) puts the text in a temporary file in the same
folder, fsyncs it and renames it over the target, so a crash leaves the old one whole.
`write_new_files` writes a set of generated files, refusing (before writing any of them) when
one already exists with other content, unless told to overwrite.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from .errors import FileError


def write_atomic(path: Path, text: str) -> None:
    """Replace `path` by `text` (UTF-8) atomically: temp file + fsync + os.replace."""
    from .outputs import write_text_atomic

    write_text_atomic(path, text)


def _differs(path: Path, text: str) -> bool:
    """Whether `path` exists and holds something other than `text`."""
    if not path.exists() and not path.is_symlink():
        return False
    try:
        return path.read_bytes() != text.encode("utf-8")
    except OSError:
        return True  # a folder, or unreadable: not ours to replace


def write_new_files(files: Mapping[Path, str], *, force: bool = False,
                    what: str = "the generated file") -> list[Path]:
    """Write every file of `files` (path -> text) atomically and return the paths.

    A file that already exists with the same text is left as it is; one with other text is a
    `FileError` naming it (nothing is written) unless `force`. `what` names the new content in
    that message.
    """
    paths = {Path(p): text for p, text in files.items()}
    for path, text in paths.items():
        if path.is_dir():
            raise FileError("is a folder; cannot write a file there", path=str(path))
        if not force and _differs(path, text):
            raise FileError(f"exists and differs from {what}; not overwritten",
                            path=str(path),
                            hint="pass --force to overwrite it, or -o another folder")
    for path, text in paths.items():
        if force or _differs(path, text) or not path.exists():
            write_atomic(path, text)
    return list(paths)
