"""The `z3` backend: z3 in-process, the problem read by z3's own SMT-LIB2 parser.

The body goes to `Solver.from_string` in one call, so building a problem costs no Python work per
node. Recent z3 keeps one parser scope per solver, so later `add`s see earlier declarations and
`define-fun`s; on a z3 whose `from_string` starts afresh each time, earlier declarations and
macros are re-sent in front of each new piece of text (`_parser_keeps_scope` checks which, once).
"""

from __future__ import annotations

import importlib.util
from collections.abc import Sequence
from fractions import Fraction
from functools import cache
from typing import Any

from ..errors import BackendError, ResourceError, UsageError
from .base import Backend, CheckResult, Session, Sort, Value
from .smtlib_text import bare, declarations_text, macro_definitions

#: z3 logic names for ours; Bool-only problems use QF_UF, which z3 takes as is
_Z3_LOGICS = {"QF_LIA": "QF_LIA", "QF_LRA": "QF_LRA", "QF_LIRA": "QF_LIRA", "QF_UF": "QF_UF"}


class Z3Backend(Backend):
    name = "z3"
    description = "z3 in-process; the problem parsed by z3's own SMT-LIB2 reader (fast path)"

    def is_installed(self) -> bool:
        return importlib.util.find_spec("z3") is not None

    def version(self) -> str | None:
        if not self.is_installed():
            return None
        import z3

        return z3.get_version_string()

    def open(self, logic: str) -> Session:
        if logic not in self.logics:
            raise UsageError(f"the z3 backend does not take logic {logic!r}")
        if not self.is_installed():
            raise BackendError("z3 is not installed (pip install z3-solver)")
        return Z3Session(logic)


@cache
def _parser_keeps_scope() -> bool:
    """Whether `Solver.from_string` remembers declarations from earlier calls on that solver."""
    import z3

    probe = z3.Solver(ctx=z3.Context())
    probe.from_string("(declare-fun |cosmop probe| () Bool)")
    try:
        probe.from_string("(assert |cosmop probe|)")
    except z3.Z3Exception:
        return False
    return True


class Z3Session(Session):
    """One z3 solver in its own context, so sessions in different threads stay apart."""

    def __init__(self, logic: str, *, keep_scope: bool | None = None) -> None:
        import z3

        self._z3 = z3
        self._ctx = z3.Context()
        self._solver = z3.SolverFor(_Z3_LOGICS[logic], ctx=self._ctx)
        self._keep_scope = _parser_keeps_scope() if keep_scope is None else keep_scope
        self._prefix: list[str] = []  # declarations and macros, re-sent when the scope is not kept
        self._consts: dict[str, Any] = {}
        self._by_bare: dict[str, str] = {}
        self._last: str | None = None
        self._assumed: dict[str, str] = {}
        from .. import procs

        procs.register(self)  # Ctrl-C and the run's limits interrupt z3 inside its C code

    def interrupt(self) -> None:
        """Make z3 stop what it is doing (a check answers `unknown`); safe from any thread."""
        ctx = self._ctx
        if ctx is not None:
            ctx.interrupt()

    def add(self, declarations: Sequence[tuple[str, Sort]], commands: str) -> None:
        z3 = self._z3
        sorts = {"Bool": z3.BoolSort(self._ctx), "Int": z3.IntSort(self._ctx),
                 "Real": z3.RealSort(self._ctx)}
        new_declarations = declarations_text(declarations)
        try:
            if self._keep_scope:
                self._solver.from_string(new_declarations + commands)
            else:
                text = "".join(self._prefix) + new_declarations + commands
                self._solver.add(z3.parse_smt2_string(text, ctx=self._ctx))
                self._prefix += [new_declarations, macro_definitions(commands)]
        except z3.Z3Exception as exc:
            raise BackendError(f"z3 rejected the problem: {_message(exc)}") from exc
        for name, sort in declarations:
            self._consts[bare(name)] = z3.Const(bare(name), sorts[sort])
        self._last = None

    def check(self, assumptions: Sequence[str] = (), timeout: float | None = None) -> CheckResult:
        z3 = self._z3
        self._last = None
        literals = [self._const(a) for a in assumptions]
        self._assumed = {bare(a): a for a in assumptions}
        milliseconds = 4294967295 if timeout is None else max(1, int(timeout * 1000))
        self._solver.set("timeout", milliseconds)
        try:
            answer = self._solver.check(*literals)
        except z3.Z3Exception as exc:
            message = _message(exc)
            if "memory" in message:
                raise ResourceError(f"z3 ran out of memory: {message}") from exc
            raise BackendError(f"z3 failed: {message}") from exc
        self._last = str(answer)
        if answer == z3.unknown:
            return CheckResult("unknown", _reason(self._solver.reason_unknown()))
        return CheckResult(self._last)  # type: ignore[arg-type]

    def values(self, symbols: Sequence[tuple[str, Sort]]) -> dict[str, Value]:
        if self._last != "sat":
            raise BackendError("no model: the last check did not answer sat")
        model = self._solver.model()
        out: dict[str, Value] = {}
        for name, sort in symbols:
            value = model.eval(self._const(name), model_completion=True)
            out[name] = _python_value(self._z3, value, sort, name)
        return out

    def unsat_assumptions(self) -> list[str]:
        if self._last != "unsat":
            raise BackendError("no unsat assumptions: the last check did not answer unsat")
        return [self._assumed.get(str(e), str(e)) for e in self._solver.unsat_core()]

    def close(self) -> None:
        from .. import procs

        procs.unregister(self)
        self._solver = None  # type: ignore[assignment]
        self._consts.clear()

    def _const(self, name: str) -> Any:
        try:
            return self._consts[bare(name)]
        except KeyError:
            raise BackendError(f"symbol {name!r} was never declared in this session") from None


def _python_value(z3: Any, value: Any, sort: Sort, name: str) -> Value:
    if sort == "Bool":
        if z3.is_true(value) or z3.is_false(value):
            return z3.is_true(value)
    elif sort == "Int" and z3.is_int_value(value):
        return value.as_long()
    elif sort == "Real" and z3.is_rational_value(value):
        return Fraction(value.numerator_as_long(), value.denominator_as_long())
    raise BackendError(f"z3 gave {name} the value {value}, which is not a {sort} constant")


def _reason(words: str) -> str:
    if "timeout" in words or "canceled" in words:
        return "timeout"
    if "interrupted" in words:
        return "interrupted"
    if "incomplete" in words:
        return "incomplete"
    return words


def _message(exc: Exception) -> str:
    value = getattr(exc, "value", exc)
    text = value.decode(errors="replace") if isinstance(value, bytes) else str(value)
    return text.strip()
