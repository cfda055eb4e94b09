"""One exception root for cosmop-lang, one subclass per discipline.

Every error a user can cause is a `CosmopError` carrying zero or more `Span`s; the CLI renders
them as `FILE:LINE:COL: error: ...` with the source line and a caret, and maps the class to an
exit code (see `cosmop_lang.exitcodes`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .source import Span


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
        from .source import format_error

        return format_error(self)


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


class CertificationError(CosmopError):
    """A solver model failed the independent semantic check: a bug, never the user's fault."""

    exit_code = 4


class InternalError(CosmopError):
    """A bug in cosmop-lang."""

    exit_code = 4
