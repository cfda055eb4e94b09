"""Formatting text and files: self-verified like Black, written atomically.

`format_checked` formats a source, re-parses the result and compares the ASTs (spans aside)
and formats it again (it must not change): any difference is an `InternalError` and nothing is
written. `format_paths` is `cosmopc fmt`: in place, `--check` or `--diff`.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

from .. import exitcodes
from ..errors import CosmopError, InternalError
from ..outputs import write_text_atomic
from ..source import Source
from .layout import format_source
from .verify import module_key


def format_checked(source: Source) -> str:
    """The canonical text of `source`, verified: same AST, and formatting it changes nothing.

    Lines end as the source's first line does (LF, or CRLF). Raises the parser's located error
    for a source that does not parse, and `InternalError` (naming the file) when the
    formatter's output fails either check."""
    from ..syntax.build import parse_module

    module = parse_module(source)
    before = module_key(module)
    text = format_source(source, module)
    again = Source(source.name, text)
    try:
        reparsed = parse_module(again)
        after = module_key(reparsed)
    except CosmopError as e:
        raise InternalError(f"the formatter's output for this file does not parse ({e.message}); "
                            "nothing was written: this is a bug in cosmop-lang",
                            path=source.name) from None
    if after != before:
        raise InternalError("the formatter's output for this file has another meaning (AST); "
                            "nothing was written: this is a bug in cosmop-lang", path=source.name)
    if format_source(again, reparsed) != text:
        raise InternalError("the formatter's output for this file changes when formatted again; "
                            "nothing was written: this is a bug in cosmop-lang", path=source.name)
    first_break = source.text.find("\n")
    if first_break > 0 and source.text[first_break - 1] == "\r":
        text = text.replace("\n", "\r\n")  # a file with CRLF line ends keeps them
    return text


def write_atomically(path: Path, text: str) -> None:
    """Replace the file at `path` (a symlink's target) with `text`, atomically, its permissions
    kept (`outputs.write_text_atomic`)."""
    write_text_atomic(path, text)


@dataclass
class FormatResult:
    """What `cosmopc fmt` did to one file."""

    path: Path
    changed: bool = False
    error: CosmopError | None = None


def format_paths(paths: Iterable[Path], *, check: bool = False, diff: bool = False,
                 out: Callable[[str], None] = print, err: Callable[[str], None] = print
                 ) -> int:
    """Format files in place (or, with `check` / `diff`, only report); the exit code.

    4 if the formatter failed its own check on a file, else 2 if a file could not be read or
    parsed, else 1 with `check` if a file would change, else 0. Every file is tried."""
    results = []
    for path in paths:
        result = FormatResult(path)
        try:
            source = Source.from_file(path)
            text = format_checked(source)
            original = path.read_bytes().decode("utf-8")
            result.changed = text != original
            if result.changed:
                if diff:
                    out("".join(difflib.unified_diff(
                        original.splitlines(keepends=True), text.splitlines(keepends=True),
                        f"{path} (original)", f"{path} (formatted)")).rstrip("\n"))
                if check:
                    out(f"{path}: would reformat")
                elif not diff:
                    write_atomically(path, text)
                    out(f"{path}: reformatted")
        except CosmopError as e:
            result.error = e
            err(str(e))
        results.append(result)
    if any(isinstance(r.error, InternalError) for r in results):
        return exitcodes.INTERNAL
    if any(r.error is not None for r in results):
        return max(r.error.exit_code for r in results if r.error is not None)
    if check and any(r.changed for r in results):
        return exitcodes.UNSAT
    return exitcodes.SUCCESS
