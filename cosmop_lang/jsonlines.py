"""JSON Lines result files (a campaign's results): appended one record per line, read back
with a torn last line (a run killed mid-write) ignored and reported.

`JsonLinesWriter.append` writes one line and flushes it (and fsyncs with `sync=True`), so a
kill loses at most the line being written; opening a file to append to it (a resumed campaign)
first cuts such a torn last line. `read_json_lines` returns the whole records and the
text of a torn last line, if any; a bad line elsewhere is a `FileError` naming its line.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, Self

from .errors import FileError
from .outputs import cannot_write


class JsonLinesWriter:
    """Appends records to a JSON Lines file, one flushed line each."""

    def __init__(self, path: str | Path, *, sync: bool = False) -> None:
        self.path = Path(path)
        self.sync = sync
        try:
            self._file: IO[str] = open(self.path, "a", encoding="utf-8")  # noqa: SIM115 - closed by close()
        except OSError as e:
            raise cannot_write(self.path, e) from None
        if self._file.tell() > 0:
            _drop_torn_tail(self.path, self._file)

    def append(self, record: Any) -> None:
        """Write `record` as one line (compact JSON, sorted keys) and flush it."""
        self._write(json.dumps(record, sort_keys=True, separators=(",", ":"),
                               allow_nan=False) + "\n")

    def _write(self, text: str) -> None:
        try:
            self._file.write(text)
            self._file.flush()
            if self.sync:
                os.fsync(self._file.fileno())
        except OSError as e:
            raise cannot_write(self.path, e) from None

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass
class JsonLines:
    """What a JSON Lines file holds: its whole records, and a torn last line if there was one."""

    records: list[Any] = field(default_factory=list)
    torn: str | None = None  #: the text of an incomplete last line (ignored)
    torn_line: int | None = None  #: its line number


def read_json_lines(path: str | Path) -> JsonLines:
    """Read the records of `path`; a last line that is not complete JSON (no newline at its end
    and not parseable) is set aside in `torn`; any other bad line is a `FileError`."""
    from .source import Source

    text = Source.from_file(Path(path)).text
    out = JsonLines()
    lines = text.split("\n")
    complete = text.endswith("\n")
    for number, line in enumerate(lines, start=1):
        last = number == len(lines)
        if not line.strip():
            continue
        try:
            out.records.append(json.loads(line))
        except ValueError as e:
            if last and not complete:
                out.torn, out.torn_line = line, number
                break
            raise FileError(f"line {number} is not valid JSON: {e}", path=str(path)) from None
    return out


def _drop_torn_tail(path: Path, file: IO[str]) -> None:
    """Cut a torn last line (what follows the last newline: a killed run's partial record, which
    `read_json_lines` reports) so that the next record starts a line of its own."""
    with open(path, "rb") as f:
        data = f.read()
    keep = data.rfind(b"\n") + 1
    if keep < len(data):
        try:
            os.truncate(path, keep)
        except OSError as e:
            raise cannot_write(path, e) from None
        file.seek(0, os.SEEK_END)
