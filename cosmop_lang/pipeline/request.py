"""What a solve is asked (`SolveRequest`) and what it answers (`SolveResult`).

Every caller, the CLI, `plot`, `run`, the replanner, the benchmark and the Python API, fills in a
request and reads a result; `SolveResult.exit_code` is the one place where an answer becomes an
exit code (`exitcodes.for_status`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .. import exitcodes
from ..errors import UsageError
from ..ir.constraints import Constraint, Program
from ..model.trace import Trace
from .encoding import MAX_TERMS

#: the longest timeout handed to a solver (~11 days): longer ones overflow some solvers' timers
MAX_TIMEOUT = 1_000_000.0


def normalize_timeout(seconds: float | None) -> float | None:
    """None for no limit (also for infinity), else at most `MAX_TIMEOUT` seconds."""
    if seconds is None or seconds == float("inf"):
        return None
    if not seconds > 0:
        raise UsageError(f"the timeout must be a positive number of seconds, not {seconds}")
    return min(float(seconds), MAX_TIMEOUT)


@dataclass(frozen=True)
class SolveRequest:
    """One solve: which bound (a number, the program's, or the smallest in a range), which
    backend, which limits, and what to return besides the answer."""

    #: a fixed bound K; None: the program's `bound` line (ignored when `search` is given)
    bound: int | None = None
    #: search the smallest sat bound in min..max (inclusive) instead of one fixed bound
    search: tuple[int, int] | None = None
    #: backend name; None: the registry's default
    backend: str | None = None
    #: seconds for the solver: per check, and for the whole search
    timeout: float | None = None
    #: stop early (a ResourceError, exit 3) once the encoding holds more terms than this
    max_terms: int = MAX_TERMS
    #: on unsat, a minimal core of the program's pieces (`Explanation`)
    explain: bool = False
    #: which answers to check besides certifying sat ones (`pipeline.verify`): "sat" (none),
    #: "none" (the same), "all" (every unsat bound), "auto" (unsat bounds of small programs)
    verify: str = "sat"
    #: seconds per check of an unsat bound
    verify_timeout: float | None = 60.0


@dataclass
class Piece:
    """A piece of an unsat core: a constraint (or part of one) and where it was written."""

    label: str
    file: str | None
    line: int | None
    column: int | None
    #: "spec" for the user's own files, "library" for pieces of an imported library
    origin: str = "spec"
    #: the source line and caret, for the text report
    snippet: str = ""

    def to_json(self) -> dict[str, Any]:
        return {"file": self.file, "line": self.line, "column": self.column,
                "label": self.label, "origin": self.origin}


@dataclass
class Explanation:
    """Why there is no trace within `bound`: a minimal set of pieces that cannot hold together
    (`core` None: the pieces were not found unsat within the limits)."""

    bound: int
    core: list[Piece] | None
    #: the smallest bound (tried a few upwards) at which the same pieces are sat, if found
    sat_at: int | None = None

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {"bound": self.bound,
                                "core": None if self.core is None else
                                [p.to_json() for p in self.core]}
        if self.sat_at is not None:
            data["sat_at"] = self.sat_at
        return data


@dataclass
class SolveResult:
    """The answer of a solve: status, bound, the certified trace (and plan), timings, which
    solver answered, warnings, the explanation of an unsat answer."""

    status: str  # "sat" | "unsat" | "unknown"
    bound: int
    backend: str
    #: the solver that answered, when not `backend` itself (a rescue, a portfolio's member)
    winner: str = ""
    #: why the answer is unknown ("timeout", "interrupted", the solver's words)
    reason: str = ""
    #: the decoded and certified model (None unless sat)
    states: Trace | None = None
    #: the plan entries of a program with primitives (None otherwise or unless sat)
    plan: list[dict[str, Any]] | None = None
    timings: dict[str, float] = field(default_factory=dict)
    #: the bounds a search tried, in order: {"bound", "status", "seconds"[, "winner"]}
    search: list[dict[str, Any]] | None = None
    explanation: Explanation | None = None
    warnings: list[str] = field(default_factory=list)
    program: Program | None = field(default=None, repr=False)
    #: what was checked: {"sat": "certified"[, "unsat": "checked:z3" | "skipped" | ...]}
    verified: dict[str, str] | None = None

    @property
    def exit_code(self) -> int:
        return exitcodes.for_status(self.status)

    @property
    def trace(self) -> list[dict[str, Any]] | None:
        """One dict per instant 0..K keyed by the text table's labels (`p`, `bx[b1]`)."""
        return None if self.states is None else self.states.rows()

    @property
    def loop(self) -> int | None:
        """On a lasso (infinite semantics): the state the last one is followed by."""
        return None if self.states is None else self.states.loop

    @property
    def answered_by(self) -> str:
        """`yices`, or `yices, answered by z3` after a rescue or a portfolio."""
        return f"{self.backend}, answered by {self.winner}" if self.winner else self.backend

    def to_json(self, *, timings: bool = True) -> dict[str, Any]:
        """The document `cosmopc solve --format json` prints."""
        data: dict[str, Any] = {"status": self.status, "bound": self.bound,
                                "backend": self.backend}
        if self.reason:
            data["reason"] = self.reason
        if self.search is not None:
            data["search"] = self.search
        if self.winner:
            data["winner"] = self.winner
        if self.verified is not None:
            data["verified"] = self.verified
        if self.states is not None:
            if self.states.loop is not None:
                data["loop"] = self.states.loop
            data["trace"] = self.states.to_json()
        if self.plan is not None:
            data["plan"] = self.plan
        if self.explanation is not None:
            data["explanation"] = self.explanation.to_json()
        if self.warnings:
            data["warnings"] = list(self.warnings)
        if timings:
            data["timings"] = {k: round(v, 6) for k, v in self.timings.items()}
        return data


def piece_of(constraint: Constraint, user_files: set[str]) -> Piece:
    """A core piece with its location; pieces outside the user's files are the library's."""
    span = constraint.span
    if span is None:
        return Piece(constraint.name, None, None, None, "library")
    name = span.source.name
    origin = "spec" if name in user_files else "library"
    return Piece(constraint.name, name, span.line, span.column, origin, span.snippet())

