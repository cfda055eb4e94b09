"""The `cvc5` backend: cvc5 in-process, the problem read by cvc5's own SMT-LIB2 `InputParser`.

One `SymbolManager` lives as long as the session, so every `add` sees the declarations and
`define-fun`s of the earlier ones. Each command is parsed and run in C++; Python only loops once
per command, never per node. The session lives in a forked child process (`forked`): cvc5 holds
the GIL for a whole check, and Ctrl-C and SIGTERM must end one at once.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Sequence
from fractions import Fraction
from typing import Any

from ..errors import BackendError, UsageError
from . import forked
from .base import Backend, CheckResult, Session, Sort, Value
from .smtlib_text import bare, declarations_text

_REASONS = {"TIMEOUT": "timeout", "INTERRUPTED": "interrupted", "INCOMPLETE": "incomplete",
            "RESOURCEOUT": "resource limit", "MEMOUT": "memory limit"}


class Cvc5Backend(Backend):
    name = "cvc5"
    description = ("cvc5 through its Python API, in a forked child process; the problem "
                   "parsed by cvc5's own SMT-LIB2 InputParser")

    def is_installed(self) -> bool:
        return importlib.util.find_spec("cvc5") is not None

    def version(self) -> str | None:
        if not self.is_installed():
            return None
        import cvc5

        return _text(cvc5.Solver(cvc5.TermManager()).getVersion())

    def open(self, logic: str) -> Session:
        if logic not in self.logics:
            raise UsageError(f"the cvc5 backend does not take logic {logic!r}")
        if not self.is_installed():
            raise BackendError("cvc5 is not installed (pip install cvc5)")
        if forked.ENABLED:  # cvc5 keeps the GIL during a check: it runs in a child process
            return forked.ForkedSession(lambda: Cvc5Session(logic), "cvc5")
        return Cvc5Session(logic)


def _text(value: str | bytes) -> str:
    return value.decode() if isinstance(value, bytes) else value


class Cvc5Session(Session):
    def __init__(self, logic: str) -> None:
        import cvc5

        self._cvc5 = cvc5
        self._terms_manager = cvc5.TermManager()
        self._solver = cvc5.Solver(self._terms_manager)
        for option in ("produce-models", "incremental", "produce-unsat-assumptions"):
            self._solver.setOption(option, "true")
        self._solver.setLogic(logic)
        self._symbols = cvc5.SymbolManager(self._terms_manager)
        self._terms: dict[str, Any] = {}
        self._last: Any = None
        self._assumed: dict[str, str] = {}

    def add(self, declarations: Sequence[tuple[str, Sort]], commands: str) -> None:
        cvc5 = self._cvc5
        parser = cvc5.InputParser(self._solver, self._symbols)
        parser.setStringInput(
            cvc5.InputLanguage.SMT_LIB_2_6, declarations_text(declarations) + commands, "problem"
        )
        try:
            while True:
                command = parser.nextCommand()
                if command.isNull():
                    break
                output = command.invoke(self._solver, self._symbols)
                if output and output.lstrip().startswith("(error"):
                    raise BackendError(f"cvc5 rejected the problem: {output.strip()}")
        except RuntimeError as exc:
            raise BackendError(f"cvc5 rejected the problem: {exc}") from exc
        if declarations:
            self._terms = {t.getSymbol(): t for t in self._symbols.getDeclaredTerms()}
        self._last = None

    def check(self, assumptions: Sequence[str] = (), timeout: float | None = None) -> CheckResult:
        self._last = None
        literals = [self._term(a) for a in assumptions]
        self._assumed = {bare(a): a for a in assumptions}
        milliseconds = 0 if timeout is None else max(1, int(timeout * 1000))  # 0: no limit
        self._solver.setOption("tlimit-per", str(milliseconds))
        try:
            solver = self._solver
            result = solver.checkSatAssuming(*literals) if literals else solver.checkSat()
        except RuntimeError as exc:
            raise BackendError(f"cvc5 failed: {exc}") from exc
        self._last = result
        if result.isSat():
            return CheckResult("sat")
        if result.isUnsat():
            return CheckResult("unsat")
        explanation = str(result.getUnknownExplanation()).rsplit(".", 1)[-1]
        return CheckResult("unknown", _REASONS.get(explanation, explanation.lower()))

    def values(self, symbols: Sequence[tuple[str, Sort]]) -> dict[str, Value]:
        if self._last is None or not self._last.isSat():
            raise BackendError("no model: the last check did not answer sat")
        out: dict[str, Value] = {}
        for name, sort in symbols:
            value = self._solver.getValue(self._term(name))
            if sort == "Bool":
                out[name] = value.getBooleanValue()
            elif sort == "Int":
                out[name] = int(value.getIntegerValue())
            else:
                out[name] = Fraction(value.getRealValue())
        return out

    def unsat_assumptions(self) -> list[str]:
        if self._last is None or not self._last.isUnsat():
            raise BackendError("no unsat assumptions: the last check did not answer unsat")
        if not self._assumed:
            return []
        return [self._assumed.get(t.getSymbol(), t.getSymbol())
                for t in self._solver.getUnsatAssumptions()]

    def close(self) -> None:
        self._terms.clear()
        self._solver = None  # type: ignore[assignment]

    def _term(self, name: str) -> Any:
        try:
            return self._terms[bare(name)]
        except KeyError:
            raise BackendError(f"symbol {name!r} was never declared in this session") from None
