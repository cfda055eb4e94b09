"""What every solver backend provides: a problem in SMT-LIB2 text in, a status and values out.

The compiler hands a backend an `SmtProblem`: the logic, the declared symbols with their sorts,
and a body of SMT-LIB2 commands (`define-fun` macros and `assert`s only). A backend opens a
`Session` on it; sessions are incremental (`add` more commands, `check` under assumption
literals, read `values`, ask for the `unsat_assumptions`), which is what `--bound auto` and
`--explain` need. Values come back as Python `bool`, `int` or `fractions.Fraction`.
"""

from __future__ import annotations

import abc
from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Literal, Self

Status = Literal["sat", "unsat", "unknown"]
Sort = Literal["Bool", "Int", "Real"]
Value = bool | int | Fraction


@dataclass
class SmtProblem:
    """A quantifier-free SMT problem as text.

    `declarations` lists every free symbol (name, sort) in declaration order; `body` holds
    `define-fun` and `assert` commands that mention only those symbols and earlier macros.
    """

    logic: str
    declarations: list[tuple[str, Sort]]
    body: str
    #: assumption literals (declared Bool symbols) a `check` may pass, e.g. for unsat cores
    selectors: list[str] = field(default_factory=list)

    def declarations_text(self) -> str:
        return "".join(f"(declare-fun {n} () {s})\n" for n, s in self.declarations)

    def script(self, *, get_model: bool = True) -> str:
        """The whole problem as one SMT-LIB2 script that any solver binary accepts."""
        parts = [
            "(set-option :produce-models true)\n",
            f"(set-logic {self.logic})\n",
            self.declarations_text(),
            self.body,
            "(check-sat)\n",
        ]
        if get_model:
            parts.append("(get-model)\n")
        return "".join(parts)


@dataclass
class CheckResult:
    status: Status
    #: why the answer is unknown: "timeout", "interrupted", "incomplete", or the solver's words
    reason: str = ""
    #: a portfolio's member that gave this answer ("" for single backends)
    winner: str = ""


class Session(abc.ABC):
    """An open, incremental solver context."""

    @abc.abstractmethod
    def add(self, declarations: Sequence[tuple[str, Sort]], commands: str) -> None:
        """Declare more symbols and add more `define-fun`/`assert` commands."""

    @abc.abstractmethod
    def check(self, assumptions: Sequence[str] = (), timeout: float | None = None) -> CheckResult:
        """Check satisfiability under the given Bool symbols assumed true."""

    @abc.abstractmethod
    def values(self, symbols: Sequence[tuple[str, Sort]]) -> dict[str, Value]:
        """After `sat`: the model's value of each symbol (every one must get a value)."""

    @abc.abstractmethod
    def unsat_assumptions(self) -> list[str]:
        """After `unsat` under assumptions: a subset of them that is already unsat."""

    @abc.abstractmethod
    def close(self) -> None:
        """Free the solver (and end any subprocess)."""

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class Backend(abc.ABC):
    """A solver: how to tell whether it is there, and how to open a session on it."""

    name: str
    description: str = ""
    logics: frozenset[str] = frozenset({"QF_LIA", "QF_LRA", "QF_LIRA", "QF_UF"})
    #: same answers and models on every run (a portfolio is not)
    deterministic: bool = True

    @abc.abstractmethod
    def is_installed(self) -> bool:
        """Whether the solver can be used, found without importing heavy modules if possible."""

    @abc.abstractmethod
    def version(self) -> str | None:
        """The solver's version string, or None when it is not installed."""

    @abc.abstractmethod
    def open(self, logic: str) -> Session:
        """A fresh session for problems in `logic`."""

    def solve(self, problem: SmtProblem, timeout: float | None = None) -> tuple[CheckResult, dict[str, Value]]:
        """One-shot solve: status and, when sat, the values of every declared symbol."""
        with self.open(problem.logic) as session:
            session.add(problem.declarations, problem.body)
            result = session.check((), timeout)
            values = session.values(problem.declarations) if result.status == "sat" else {}
            return result, values
