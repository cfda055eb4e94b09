"""Character offsets <-> LSP positions (line, column in code units of the negotiated encoding:
UTF-16 by default, as the protocol says; UTF-8 or UTF-32 when the client prefers one)."""

from __future__ import annotations

import bisect
import re

_LINE_END = re.compile(r"\r\n?|\n")


class LineIndex:
    """The line starts of a text, for converting offsets and positions both ways."""

    def __init__(self, text: str, encoding: str = "utf-16") -> None:
        self.text = text
        self.starts = [0, *(m.end() for m in _LINE_END.finditer(text))]
        self.encoding = encoding if encoding in ("utf-8", "utf-32") else "utf-16"

    def _units(self, ch: str) -> int:
        if self.encoding == "utf-32":
            return 1
        if self.encoding == "utf-8":
            return len(ch.encode("utf-8", "surrogatepass"))
        return 2 if ord(ch) > 0xFFFF else 1

    def position(self, offset: int) -> tuple[int, int]:
        """(0-based line, UTF-16 column) of a character offset."""
        offset = max(0, min(offset, len(self.text)))
        line = bisect.bisect_right(self.starts, offset) - 1
        prefix = self.text[self.starts[line]:offset]
        if self.encoding == "utf-32":
            return line, len(prefix)
        if self.encoding == "utf-8":
            return line, len(prefix.encode("utf-8", "surrogatepass"))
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
            units += self._units(ch)
            i += 1
        return i
