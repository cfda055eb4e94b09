"""The comments of a `.cltl` text (which the parser skips), with their offsets.

The language has no string literals, so a left-to-right scan finds every comment exactly as the
lexer does: `//` to the end of the line, `/*` to the first `*/`.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Comment:
    """One comment: its text (delimiters included) and its [start, end) offsets."""

    text: str
    start: int
    end: int

    @property
    def is_line(self) -> bool:
        return self.text.startswith("//")


def scan_comments(text: str) -> list[Comment]:
    """Every comment of `text`, in order (an unclosed `/*` runs to the end of the text)."""
    found: list[Comment] = []
    i = 0
    n = len(text)
    while i < n:
        j = text.find("/", i)
        if j < 0 or j + 1 >= n:
            break
        nxt = text[j + 1]
        if nxt == "/":
            end = j + 2
            while end < n and text[end] not in "\r\n":
                end += 1
            found.append(Comment(text[j:end], j, end))
            i = end
        elif nxt == "*":
            close = text.find("*/", j + 2)
            end = n if close < 0 else close + 2
            found.append(Comment(text[j:end], j, end))
            i = end
        else:
            i = j + 1
    return found


def has_newline(text: str, start: int, end: int) -> bool:
    """Whether text[start:end] holds a line break."""
    return "\n" in text[start:end] or "\r" in text[start:end]
