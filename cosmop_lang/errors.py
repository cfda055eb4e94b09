"""One exception root for cosmop-lang, one subclass per discipline.

Every error a user can cause is a `CosmopError` carrying zero or more `Span`s; the CLI renders
them as `FILE:LINE:COL: error: ...` with the source line and a caret, and maps the class to an
exit code (see `cosmop_lang.exitcodes`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

#: a `source.Span` (this module is below `source`, which raises these errors)
Span = Any


class CosmopError(Exception):
    """Root of every error cosmop-lang raises on purpose."""

    #: exit code the CLI uses for this class of error
    exit_code = 2

    def __init__(
        self,
        message: str,
        spans: Sequence[Span] | Span | None = None,
        *,
        path: str | None = None,
        hint: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        if spans is None:
            self.spans: tuple[Span, ...] = ()
        elif isinstance(spans, (list, tuple)):
            self.spans = tuple(s for s in spans if s is not None)
        else:
            self.spans = (spans,)
        self.path = path
        self.hint = hint

    def __str__(self) -> str:
        return format_error(self)

    @property
    def file(self) -> str | None:
        """The file the error is about (its first location's, else the whole file's)."""
        return self.spans[0].source.name if self.spans else self.path

    @property
    def line(self) -> int | None:
        return self.spans[0].line if self.spans else None

    @property
    def column(self) -> int | None:
        return self.spans[0].column if self.spans else None

    def to_json(self) -> dict[str, Any]:
        """`{"file", "line", "column", "message"}` (and `"hint"` when there is one)."""
        data: dict[str, Any] = {"file": self.file, "line": self.line, "column": self.column,
                                "message": self.message}
        if self.hint:
            data["hint"] = self.hint
        return data


class InputError(CosmopError, ValueError):
    """Bad input of any kind: syntax, names, types, files, scenes, plans."""


class SyntaxError_(InputError):
    """The text does not follow the grammar."""


class NameError_(InputError):
    """Unknown or duplicate names."""


class TypeError_(InputError):
    """Ill-typed or non-linear terms, wrong arity."""


class FileError(InputError):
    """A file cannot be read: missing, a directory, not UTF-8, binary."""


class SceneError(InputError):
    """A scene file does not follow the schema."""


class PlanError(InputError):
    """A plan file is malformed or does not fit the scene."""


class UsageError(InputError):
    """A command-line usage error (bad flag values, a missing bound)."""


class ResourceError(CosmopError):
    """A resource limit was hit: timeout, encoding size, memory."""

    exit_code = 3


class BackendError(CosmopError):
    """A solver backend is missing, broken, or answered something we cannot read."""

    exit_code = 4


class SolverCrash(BackendError):
    """A solver process died on a signal (a crash, the OOM killer): no answer, exit 3."""

    exit_code = 3


class CertificationError(CosmopError):
    """A solver model failed the independent semantic check: a bug, never the user's fault."""

    exit_code = 4


class InternalError(CosmopError):
    """A bug in cosmop-lang."""

    exit_code = 4


def format_error(err: CosmopError, severity: str = "error") -> str:
    """Render an error: located (`FILE:LINE:COL: error: ...` + snippet) or whole-file."""
    lines: list[str] = []
    if err.spans:
        first, *rest = err.spans
        lines.append(f"{first.location()}: {severity}: {err.message}")
        lines.append(first.snippet())
        for s in rest:
            lines.append(f"{s.location()}: note: here")
            lines.append(s.snippet())
    elif err.path is not None:
        lines.append(f"{err.path}: {severity}: {err.message}")
    else:
        lines.append(f"{severity}: {err.message}")
    if err.hint:
        lines.append(f"  hint: {err.hint}")
    return "\n".join(lines)
