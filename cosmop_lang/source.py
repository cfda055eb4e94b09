"""Source texts, spans into them, and rendering of located diagnostics.

A `Span` is a half-open character range of a `Source` with 1-based line and column of its start;
`Span.location` and `Span.snippet` give `FILE:LINE:COL` and the source line with a caret.
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass, field
from pathlib import Path

_LINE_END = re.compile(r"\r\n?|\n")


@dataclass(eq=False)
class Source:
    """A named text: a file's contents or a string given on the API."""

    name: str
    text: str
    _line_starts: list[int] = field(default_factory=list, repr=False)

    def __post_init__(self) -> None:
        # a line ends at LF, CRLF or a lone CR (old Mac files), as in editors and the lexer
        self._line_starts = [0, *(m.end() for m in _LINE_END.finditer(self.text))]

    @classmethod
    def from_file(cls, path: str | Path) -> Source:
        """Read a UTF-8 text file, turning every way it can fail into a `FileError`."""
        from .errors import FileError

        p = Path(path)
        name = str(path)
        if p.is_dir():
            raise FileError("is a directory, not a file", path=name)
        try:
            data = p.read_bytes()
        except FileNotFoundError:
            raise FileError("no such file", path=name) from None
        except OSError as e:
            raise FileError(f"cannot read file: {e.strerror or e}", path=name) from None
        if b"\x00" in data:
            raise FileError("binary file (contains NUL bytes), not a text file", path=name)
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as e:
            raise FileError(
                f"not valid UTF-8 (byte 0x{data[e.start]:02x} at offset {e.start})", path=name
            ) from None
        text = text.removeprefix("\ufeff")
        return cls(name, text)

    def line_col(self, offset: int) -> tuple[int, int]:
        """1-based (line, column) of a character offset."""
        line = bisect.bisect_right(self._line_starts, offset) - 1
        return line + 1, offset - self._line_starts[line] + 1

    def line_text(self, line: int) -> str:
        """The text of a 1-based line, without its newline."""
        start = self._line_starts[line - 1]
        found = _LINE_END.search(self.text, start)
        return self.text[start : found.start() if found else len(self.text)]

    def span(self, start: int, end: int) -> Span:
        return Span(self, start, max(start, end))


@dataclass(frozen=True, eq=False)
class Span:
    """A half-open range [start, end) of character offsets in a `Source`."""

    source: Source
    start: int
    end: int

    @property
    def line(self) -> int:
        return self.source.line_col(self.start)[0]

    @property
    def column(self) -> int:
        return self.source.line_col(self.start)[1]

    def location(self) -> str:
        line, col = self.source.line_col(self.start)
        return f"{self.source.name}:{line}:{col}"

    def snippet(self) -> str:
        """The source line and a caret (with tildes to the end of the span on that line)."""
        line, col = self.source.line_col(self.start)
        text = self.source.line_text(line)
        shown = text if len(text) <= 200 else _window(text, col)
        caret_col = col if len(text) <= 200 else min(col, 81)
        end_line, end_col = self.source.line_col(max(self.start, self.end - 1))
        width = (end_col - col + 1) if end_line == line and self.end > self.start else 1
        width = max(1, min(width, len(shown) - caret_col + 2))
        return f"  {shown}\n  {' ' * (caret_col - 1)}^{'~' * (width - 1)}"

    def __repr__(self) -> str:
        return f"<{self.location()}>"

    def join(self, other: Span | None) -> Span:
        if other is None or other.source is not self.source:
            return self
        return Span(self.source, min(self.start, other.start), max(self.end, other.end))


def _window(text: str, col: int) -> str:
    """A window of a very long line around a column, so 100 kB lines print readably."""
    lo = max(0, col - 81)
    return text[lo : lo + 160]
