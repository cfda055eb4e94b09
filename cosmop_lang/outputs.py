"""Writing the files cosmop-lang produces: atomically, and never over one of the run's inputs.

`write_text_atomic` / `write_bytes_atomic` write to a temporary file in the target's folder,
flush and fsync it, then `os.replace` it over the target: a reader (or a crash, a kill, a full
disk) sees the old file or the new one, never a part. The temporary file is removed on any
failure or interrupt; one left by a SIGKILL (`.NAME.PID.XXXX.tmp.EXT`) is removed by the
next write of the same target once its process is gone. An existing target keeps its
permissions; a symlink keeps pointing where it did (the file it points to is replaced).
Targets that are not regular files (`/dev/null`, a FIFO) are written in place.

`atomic_path` gives a temporary path for writers that want a file name (matplotlib, Pillow).
`refuse_overwriting_inputs` is the check that an output is none of the inputs (symlinks and
hard links followed: same device and inode), a usage error naming both paths.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from .errors import FileError, UsageError

_TMP_SUFFIX = ".tmp"


def write_text_atomic(path: str | Path, text: str, *, encoding: str = "utf-8") -> None:
    """Replace `path` by a file holding `text`, atomically (a `FileError` if it cannot)."""
    write_bytes_atomic(path, text.encode(encoding))


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Replace `path` by a file holding `data`, atomically (a `FileError` if it cannot)."""
    with atomic_path(path) as tmp:
        if tmp is None:  # not a regular file: write in place
            _write_in_place(Path(path), data)
            return
        try:
            with open(tmp, "wb") as f:
                f.write(data)
        except OSError as e:
            raise cannot_write(path, e) from None


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path | None]:
    """A temporary file next to `path` to write; on a clean exit it is synced and renamed over
    `path`, on any exception (an interrupt included) removed. Yields None when `path` exists
    and is not a regular file (a device, a FIFO): the caller writes to it directly."""
    target = _real_target(Path(path))
    mode = _target_mode(target)
    if mode is None:
        yield None
        return
    folder = target.parent
    _remove_stale_temporaries(folder, target.name)
    try:
        # the target's extension last: writers that pick a format by the name (Pillow) see it
        fd, name = tempfile.mkstemp(prefix=f".{target.name}.{os.getpid()}.",
                                    suffix=_TMP_SUFFIX + target.suffix, dir=folder)
    except OSError as e:
        raise cannot_write(path, e) from None
    tmp = Path(name)
    try:
        os.close(fd)
        yield tmp
        try:
            os.chmod(tmp, mode)
            with open(tmp, "rb+") as f:
                os.fsync(f.fileno())
            os.replace(tmp, target)
        except OSError as e:
            raise cannot_write(path, e) from None
        _sync_folder(folder)
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink()


def cannot_write(path: str | Path, err: OSError) -> FileError:
    """The `FILE: error: cannot write: REASON` error of a failed write."""
    reason = err.strerror or str(err)
    return FileError(f"cannot write: {reason}", path=str(path))


def _real_target(path: Path) -> Path:
    """The file a write of `path` replaces: a symlink's (final) target, else `path`."""
    if path.is_symlink():
        return Path(os.path.realpath(path))
    return path


def _target_mode(target: Path) -> int | None:
    """Permissions the new file gets: the old file's, or the umask's for a new one; None when
    the target is not a regular file. A folder or a missing folder is a `FileError`."""
    try:
        st = os.stat(target)
    except FileNotFoundError:
        if not target.parent.is_dir():
            raise cannot_write(target, OSError(errno.ENOENT, os.strerror(errno.ENOENT))) from None
        return 0o666 & ~_umask()
    except OSError as e:
        raise cannot_write(target, e) from None
    if stat.S_ISDIR(st.st_mode):
        raise cannot_write(target, OSError(errno.EISDIR, os.strerror(errno.EISDIR))) from None
    if not stat.S_ISREG(st.st_mode):
        return None
    return stat.S_IMODE(st.st_mode)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _write_in_place(path: Path, data: bytes) -> None:
    try:
        with open(path, "wb") as f:
            f.write(data)
    except OSError as e:
        raise cannot_write(path, e) from None


def _sync_folder(folder: Path) -> None:
    """Make the rename durable (best effort: some file systems refuse to sync a folder)."""
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _remove_stale_temporaries(folder: Path, name: str) -> None:
    """Remove `.NAME.PID.*.tmp` files left next to the target by processes that were killed."""
    prefix = f".{name}."
    suffix = _TMP_SUFFIX + Path(name).suffix
    try:
        entries = [e for e in os.listdir(folder) if e.startswith(prefix) and e.endswith(suffix)]
    except OSError:
        return
    for entry in entries:
        pid_text = entry[len(prefix):].split(".", 1)[0]
        if not pid_text.isdigit() or _alive(int(pid_text)):
            continue
        with contextlib.suppress(OSError):
            os.unlink(folder / entry)


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True  # someone else's: leave it
    return True


# ---- outputs must not be inputs ---------------------------------------------------------------


def refuse_overwriting_inputs(inputs: Iterable[str | Path | None],
                              outputs: Iterable[str | Path | None]) -> None:
    """A `UsageError` (exit 2) naming both paths when an output is one of the inputs: the same
    file after following symlinks, or a hard link to it (same device and inode). Outputs that
    do not exist yet cannot be inputs; None entries are skipped."""
    seen: dict[tuple[int, int], str] = {}
    for item in inputs:
        if item is None:
            continue
        identity = _identity(item)
        if identity is not None:
            seen.setdefault(identity, str(item))
    for item in outputs:
        if item is None:
            continue
        identity = _identity(item)
        if identity is not None and identity in seen:
            raise UsageError(f"this output is also an input of the run ({seen[identity]}): "
                             "refusing to overwrite it", path=str(item),
                             hint="write the output to another file")


def _identity(path: str | Path) -> tuple[int, int] | None:
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    if not stat.S_ISREG(st.st_mode):
        return None  # /dev/null and friends are outputs and inputs at once, harmlessly
    return st.st_dev, st.st_ino


def program_files(program: Any) -> list[str]:
    """The files a loaded program was read from: its spec and every library it imports that
    declares something (found from the spans of its declarations)."""
    files = [program.source.name]
    table = program.table
    groups: list[Iterable[Any]] = [table.vars.values(), table.consts.values(),
                                   table.sets.values(), table.enums.values(),
                                   table.defs.values(), table.primitives, table.frames,
                                   table.inits, table.specs,
                                   (decl for decl, _ in table.scenes.values())]
    for group in groups:
        for item in group:
            span = getattr(item, "span", None)
            name = getattr(getattr(span, "source", None), "name", None)
            if name is not None and name not in files:
                files.append(name)
    return files
