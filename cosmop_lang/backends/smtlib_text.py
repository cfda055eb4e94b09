"""SMT-LIB2 text helpers shared by the backends: symbol quoting and picking commands out of a body.

Symbols may come plain (`c@3`) or quoted (`|c@3|`); both name the same symbol, so backends
compare `bare` names and write `quoted` ones. `macro_definitions` finds the `define-fun`s of a
body with one C-speed regex scan, for solvers whose parser forgets them between calls.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

from .base import Sort

_SIMPLE_SYMBOL = re.compile(r"[A-Za-z~!@$%^&*_+=<>.?/\-][0-9A-Za-z~!@$%^&*_+=<>.?/\-]*\Z")

#: a quoted symbol, a string literal or a comment (skipped whole), or the start of a command
_COMMAND_START = re.compile(
    r'\|[^|]*\||"(?:[^"]|"")*"|;[^\n]*'
    r"|\((define-fun|define-fun-rec|define-const|declare-fun|declare-const|assert)(?![^\s()])"
)


def bare(name: str) -> str:
    """The symbol without its `|...|` quotes, if any."""
    if len(name) >= 2 and name[0] == "|" and name[-1] == "|":
        return name[1:-1]
    return name


def quoted(name: str) -> str:
    """The symbol as SMT-LIB2 text: plain when it is a simple symbol, else inside `|...|`."""
    plain = bare(name)
    return plain if _SIMPLE_SYMBOL.match(plain) else f"|{plain}|"


def declarations_text(declarations: Iterable[tuple[str, Sort]]) -> str:
    """`declare-fun` commands for the given (name, sort) pairs."""
    return "".join(f"(declare-fun {quoted(n)} () {s})\n" for n, s in declarations)


def macro_definitions(body: str) -> str:
    """The `define-fun` commands of `body` in order: the text from each to the next command."""
    starts = [(m.start(), m.group(1)) for m in _COMMAND_START.finditer(body) if m.group(1)]
    pieces = []
    for i, (start, keyword) in enumerate(starts):
        if keyword.startswith("define"):
            end = starts[i + 1][0] if i + 1 < len(starts) else len(body)
            pieces.append(body[start:end].rstrip() + "\n")
    return "".join(pieces)
