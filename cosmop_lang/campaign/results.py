"""The results file: one JSON record per finished task, appended and flushed as it completes.

A client that dies loses at most the line it was writing: `read_results` ignores a torn line
(one that is not a whole JSON object) and says so, and `ResultsWriter` starts a resumed file
on a fresh line, so the torn text never runs into the next record. `--resume` skips the keys
already in the file; without it, an existing file is refused (it is never overwritten).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, Self

from ..errors import UsageError


@dataclass
class ExistingResults:
    """The records of a results file, by key (the first record of a key wins), and the lines
    that were not whole records (1-based line numbers)."""

    records: dict[str, dict[str, Any]] = field(default_factory=dict)
    torn: list[int] = field(default_factory=list)
    duplicates: list[str] = field(default_factory=list)


def read_results(path: Path) -> ExistingResults:
    """Read a results file; a missing file has no records."""
    out = ExistingResults()
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return out
    except OSError as e:
        raise UsageError(f"cannot read {path}: {e.strerror or e}") from None
    for number, line in enumerate(data.split(b"\n"), 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError):
            out.torn.append(number)
            continue
        if not isinstance(record, dict) or not isinstance(record.get("key"), str):
            out.torn.append(number)
            continue
        if record["key"] in out.records:
            out.duplicates.append(record["key"])
            continue
        out.records[record["key"]] = record
    return out


def check_out_path(path: Path, resume: bool) -> None:
    """Refuse to write into an existing results file unless resuming (exit 2, naming it)."""
    if path.exists() and not resume:
        raise UsageError(f"{path} exists; pass --resume to continue it, or choose another --out",
                         hint="a results file is never overwritten")
    if path.is_dir():
        raise UsageError(f"{path} is a directory, not a results file")


class ResultsWriter:
    """Appends records to the results file, one line each, flushed and synced as written."""

    def __init__(self, path: Path) -> None:
        self.path = path
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            self._file: IO[bytes] = open(path, "ab")  # noqa: SIM115 - closed by close()
        except OSError as e:
            raise UsageError(f"cannot write {path}: {e.strerror or e}") from None
        if self._file.tell() > 0:
            with open(path, "rb") as f:
                f.seek(-1, os.SEEK_END)
                if f.read(1) != b"\n":  # a torn last line: end it, keep it (it is ignored)
                    self._write(b"\n")

    def _write(self, data: bytes) -> None:
        self._file.write(data)
        self._file.flush()
        os.fsync(self._file.fileno())

    def append(self, record: dict[str, Any]) -> None:
        line = json.dumps(record, sort_keys=True, allow_nan=False, separators=(",", ":"))
        self._write(line.encode("utf-8") + b"\n")

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def comparable(record: dict[str, Any]) -> dict[str, Any]:
    """A record without what differs between two runs of the same task (timings, worker,
    retried): two executions of one task give equal `comparable` records."""
    return {k: v for k, v in record.items() if k not in ("timings", "worker", "retried")}
