"""Character offsets <-> LSP positions (line, UTF-16 code unit), the protocol's default encoding."""

from __future__ import annotations

import bisect
import re

_LINE_END = re.compile(r"\r\n?|\n")


class LineIndex:
    """The line starts of a text, for converting offsets and positions both ways."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.starts = [0, *(m.end() for m in _LINE_END.finditer(text))]

    def position(self, offset: int) -> tuple[int, int]:
        """(0-based line, UTF-16 column) of a character offset."""
        offset = max(0, min(offset, len(self.text)))
        line = bisect.bisect_right(self.starts, offset) - 1
        prefix = self.text[self.starts[line]:offset]
        # a lone surrogate (text that came from bytes that are not UTF-8) is one code unit
        return line, len(prefix.encode("utf-16-le", "surrogatepass")) // 2

    def offset(self, line: int, character: int) -> int:
        """The character offset of an LSP position (clamped into the text)."""
        if line < 0:
            return 0
        if line >= len(self.starts):
            return len(self.text)
        start = self.starts[line]
        end = self.starts[line + 1] if line + 1 < len(self.starts) else len(self.text)
        units = 0
        i = start
        while i < end and units < character:
            ch = self.text[i]
            if ch in "\r\n":
                break
            units += 2 if ord(ch) > 0xFFFF else 1
            i += 1
        return i
