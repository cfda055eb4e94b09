"""Reading what an SMT-LIB2 solver prints: whole s-expressions out of a stream, and their values.

`SexprReader` cuts a solver's output into complete top-level expressions as it arrives (answers
can span lines, and error strings can hold newlines); `parse` turns one into nested lists of
atoms; `to_value` reads a value term (`2`, `(- 3)`, `(/ 1 3)`, `1/3`, `0.5`, `true`).
"""

from __future__ import annotations

import re
from fractions import Fraction

from ..errors import BackendError
from .base import Sort, Value

Tree = str | list["Tree"]

_TOKEN = re.compile(
    r'(?P<space>\s+)|(?P<comment>;[^\n]*\n)|(?P<open>\()|(?P<close>\))'
    r'|(?P<string>"(?:[^"]|"")*")|(?P<symbol>\|[^|]*\|)|(?P<atom>[^\s()";|]+)'
)
_NUMBER = re.compile(r"-?\d+(?:\.\d*)?(?:/\d+)?\Z")


class SexprReader:
    """Collects output text and hands back each complete top-level s-expression or atom."""

    def __init__(self) -> None:
        self._buffer = ""
        self._pos = 0
        self._start: int | None = None
        self._depth = 0

    def feed(self, text: str) -> None:
        self._buffer += text

    def pop(self) -> str | None:
        """The next complete expression, or None when more text is needed."""
        buffer = self._buffer
        while True:
            match = _TOKEN.match(buffer, self._pos)
            at_end = match is not None and match.end() == len(buffer)
            if match is None or (at_end and match.lastgroup in ("atom", "space")):
                return None  # an unfinished token: wait for more text
            kind, self._pos = match.lastgroup, match.end()
            if kind in ("space", "comment"):
                continue
            if self._start is None:
                self._start = match.start()
            if kind == "open":
                self._depth += 1
            elif kind == "close":
                self._depth -= 1
            if self._depth <= 0:
                text = buffer[self._start : self._pos]
                self._buffer = buffer[self._pos :]
                self._pos, self._start, self._depth = 0, None, 0
                return text

    def pending(self) -> str:
        """Text received but not yet returned (for error messages)."""
        return self._buffer


def parse(text: str) -> Tree:
    """One s-expression as nested lists of atom strings (quoted symbols keep their bars)."""
    stack: list[list[Tree]] = [[]]
    for match in _TOKEN.finditer(text):
        kind = match.lastgroup
        if kind in ("space", "comment"):
            continue
        if kind == "open":
            stack.append([])
        elif kind == "close":
            if len(stack) == 1:
                raise BackendError(f"unbalanced ')' in solver output: {text[:200]!r}")
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(match.group())
    if len(stack) != 1 or len(stack[0]) != 1:
        raise BackendError(f"cannot read solver output: {text[:200]!r}")
    return stack[0][0]


def string_contents(atom: Tree) -> str:
    """The text of a string literal atom (doubled quotes undone), or the atom itself."""
    if isinstance(atom, str) and len(atom) >= 2 and atom[0] == atom[-1] == '"':
        return atom[1:-1].replace('""', '"')
    return atom if isinstance(atom, str) else " ".join(map(str, atom))


def _number(tree: Tree) -> Fraction:
    if isinstance(tree, str):
        if _NUMBER.match(tree):
            return Fraction(tree)
    elif len(tree) == 2 and tree[0] == "-":
        return -_number(tree[1])
    elif len(tree) == 3 and tree[0] == "/":
        return _number(tree[1]) / _number(tree[2])
    elif len(tree) == 2 and tree[0] == "to_real":
        return _number(tree[1])
    raise BackendError(f"cannot read a number from the solver's value {tree!r}")


def to_value(tree: Tree, sort: Sort) -> Value:
    """A solver's value term as a Python value of the declared sort."""
    if sort == "Bool":
        if tree in ("true", "false"):
            return tree == "true"
        raise BackendError(f"expected a Bool value from the solver, got {tree!r}")
    number = _number(tree)
    if sort == "Int":
        if number.denominator != 1:
            raise BackendError(f"expected an Int value from the solver, got {tree!r}")
        return int(number)
    return number
