"""The `pysmt:z3`, `pysmt:cvc5` and `pysmt:yices` backends: the same text through pysmt.

pysmt's `SmtLibParser` turns the text into formulas of an explicit `Environment` (never pysmt's
global one) and a pysmt `Solver` converts them node by node for the native solver. This is
slower than the native readers and exists as a cross-check and as the documented pysmt path.
A `pysmt:cvc5` session lives in a forked child process (`forked`), as the `cvc5` backend's does.
"""

from __future__ import annotations

import importlib.util
import io
import threading
import time
from collections.abc import Callable, Sequence
from fractions import Fraction
from typing import Any

from ..errors import BackendError, UsageError
from . import forked, yices_loader
from .base import Backend, CheckResult, Session, Sort, Value
from .smtlib_text import bare, declarations_text

#: our logic names -> pysmt's (pysmt has no QF_LIRA; QF_UFLIRA contains it)
_PYSMT_LOGICS = {"QF_LIA": "QF_LIA", "QF_LRA": "QF_LRA", "QF_LIRA": "QF_UFLIRA", "QF_UF": "QF_UF"}
#: the module each pysmt solver wraps
_NATIVE_MODULES = {"z3": "z3", "cvc5": "cvc5", "yices": "yices_api"}


def new_environment() -> Any:
    """A fresh pysmt Environment whose solver discovery survives a broken yices."""
    yices_loader.install()
    from pysmt.environment import Environment

    return Environment()


class PysmtBackend(Backend):
    def __init__(self, solver: str) -> None:
        if solver not in _NATIVE_MODULES:
            raise UsageError(f"pysmt:{solver} is not supported; use one of "
                             + ", ".join(f"pysmt:{s}" for s in _NATIVE_MODULES))
        self.solver = solver
        self.name = f"pysmt:{solver}"
        self.description = f"{solver} through pysmt: SmtLibParser, then pysmt's {solver} solver"
        if solver == "cvc5":
            self.description += ", in a forked child process"

    def is_installed(self) -> bool:
        if importlib.util.find_spec("pysmt") is None:
            return False
        if importlib.util.find_spec(_NATIVE_MODULES[self.solver]) is None:
            return False
        if self.solver == "yices":
            return yices_loader.probably_loadable() or yices_loader.load_yices_api() is not None
        return True

    def version(self) -> str | None:
        if not self.is_installed():
            return None
        import pysmt

        if self.solver == "z3":
            import z3

            native = z3.get_version_string()
        elif self.solver == "cvc5":
            import cvc5

            native = cvc5.Solver(cvc5.TermManager()).getVersion()
            native = native.decode() if isinstance(native, bytes) else native
        else:
            native = yices_loader.load_yices_api().yices_version  # type: ignore[union-attr]
        return f"pysmt {pysmt.__version__}, {self.solver} {native}"

    def open(self, logic: str) -> Session:
        if logic not in self.logics:
            raise UsageError(f"the {self.name} backend does not take logic {logic!r}")
        if not self.is_installed():
            reason = yices_loader.load_error() if self.solver == "yices" else None
            raise BackendError(f"{self.name} is not installed" + (f": {reason}" if reason else ""))
        if self.solver == "cvc5" and forked.ENABLED:
            # cvc5 keeps the GIL during a check: the session lives in a child process
            return forked.ForkedSession(lambda: PysmtSession("cvc5", logic), self.name)
        return PysmtSession(self.solver, logic)


class PysmtSession(Session):
    def __init__(self, solver: str, logic: str) -> None:
        from pysmt.smtlib.parser import SmtLibParser

        self._solver_name = solver
        self._logic = _PYSMT_LOGICS[logic]
        self._env = new_environment()
        if solver not in self._env.factory.all_solvers():
            raise BackendError(f"pysmt cannot find {solver}: {yices_loader.load_error() or ''}")
        self._parser = SmtLibParser(environment=self._env)
        self._assertions: list[Any] = []
        self._symbols: dict[str, Any] = {}
        self._solver = self._new_solver()
        if solver == "yices":
            _yices_session_opened()
        self._broken = False  # an interrupted yices context is rebuilt before further use
        self._last: str | None = None
        self._assumed: list[str] = []
        self._last_timeout: float | None = None

    def _new_solver(self) -> Any:
        options: dict[str, Any] = {}
        if self._solver_name == "cvc5":
            # pysmt turns on ite-simp, which cvc5 refuses together with unsat assumptions
            options["solver_options"] = {"produce-unsat-assumptions": "true", "ite-simp": "false"}
        solver = self._env.factory.Solver(name=self._solver_name, logic=self._logic,
                                          generate_models=True, incremental=True, **options)
        for formula in self._assertions:
            solver.add_assertion(formula)
        return solver

    def _usable_solver(self) -> Any:
        if self._broken:
            self._solver.exit()
            self._solver = self._new_solver()
            self._broken = False
        return self._solver

    def add(self, declarations: Sequence[tuple[str, Sort]], commands: str) -> None:
        solver = self._usable_solver()
        text = io.StringIO(declarations_text(declarations) + commands)
        try:
            for command in self._parser.get_command_generator(text):
                if command.name == "assert":
                    self._assertions.append(command.args[0])
                    solver.add_assertion(command.args[0])
        except Exception as exc:  # pysmt's parser also leaks AttributeError on unknown symbols
            raise BackendError(
                f"{self._solver_name} through pysmt rejected the problem: {exc}") from exc
        types = self._env.type_manager
        sorts = {"Bool": types.BOOL(), "Int": types.INT(), "Real": types.REAL()}
        for name, sort in declarations:
            self._symbols[bare(name)] = self._env.formula_manager.Symbol(bare(name), sorts[sort])
        self._last = None

    def _solve(self, assumptions: Sequence[str], timeout: float | None) -> CheckResult:
        """One pysmt solve under native time limits; an interrupted yices answers unknown."""
        from pysmt.exceptions import PysmtException, SolverReturnedUnknownResultError

        solver = self._usable_solver()
        literals = [self._symbol(a) for a in assumptions]
        fired = threading.Event()
        timer = self._arm_timeout(solver, timeout, fired)
        started = time.monotonic()
        try:
            answer = solver.solve(literals if literals else None)
        except SolverReturnedUnknownResultError:
            timed_out = timeout is not None and time.monotonic() - started >= timeout * 0.95
            if timed_out or fired.is_set():
                return CheckResult("unknown", "timeout")
            if self._solver_name == "z3" and "interrupted" in solver.z3.reason_unknown():
                return CheckResult("unknown", "interrupted")  # Ctrl-C, which z3 catches itself
            return CheckResult("unknown", "incomplete")
        except (PysmtException, AssertionError, RuntimeError) as exc:
            if fired.is_set():  # yices_stop_search makes pysmt trip on STATUS_INTERRUPTED
                self._broken = True
                return CheckResult("unknown", "timeout")
            raise BackendError(f"{self._solver_name} through pysmt failed: {exc}") from exc
        finally:
            if timer is not None:
                timer.cancel()
        if fired.is_set():  # the answer of an interrupted yices search cannot be trusted
            self._broken = True
            return CheckResult("unknown", "timeout")
        return CheckResult("sat" if answer else "unsat")

    def _arm_timeout(self, solver: Any, timeout: float | None, fired: threading.Event
                     ) -> threading.Timer | None:
        milliseconds = 0 if timeout is None else max(1, int(timeout * 1000))
        if self._solver_name == "z3":
            solver.z3.set("timeout", milliseconds or 4294967295)
        elif self._solver_name == "cvc5":
            solver.cvc5.setOption("tlimit-per", str(milliseconds))
        elif timeout is not None:
            yices_api = yices_loader.load_yices_api()
            context = solver.yices

            def stop() -> None:
                fired.set()
                yices_api.yices_stop_search(context)  # type: ignore[union-attr]

            timer = threading.Timer(timeout, stop)
            timer.daemon = True
            timer.start()
            return timer
        return None

    def check(self, assumptions: Sequence[str] = (), timeout: float | None = None) -> CheckResult:
        self._last = None
        result = self._solve(assumptions, timeout)
        self._last = result.status
        self._assumed = list(assumptions)
        self._last_timeout = timeout
        return result

    def values(self, symbols: Sequence[tuple[str, Sort]]) -> dict[str, Value]:
        if self._last != "sat":
            raise BackendError("no model: the last check did not answer sat")
        out: dict[str, Value] = {}
        for name, sort in symbols:
            constant = self._solver.get_value(self._symbol(name)).constant_value()
            if sort == "Bool":
                out[name] = bool(constant)
            elif sort == "Int":
                out[name] = int(constant)
            else:
                out[name] = Fraction(int(constant.numerator), int(constant.denominator))
        return out

    def unsat_assumptions(self) -> list[str]:
        if self._last != "unsat":
            raise BackendError("no unsat assumptions: the last check did not answer unsat")
        if not self._assumed:
            return []
        by_bare = {bare(a): a for a in self._assumed}
        native = _NATIVE_CORES.get(self._solver_name)
        if native is not None:
            return [by_bare.get(n, n) for n in native(self._solver)]
        return self._shrink_core(self._assumed)

    def _shrink_core(self, assumptions: list[str]) -> list[str]:
        """Deletion-based core: drop each assumption the rest stays unsat without.

        Each trial gets the last check's time limit; one that runs out keeps its assumption.
        """
        core = list(assumptions)
        for dropped in list(core):
            trial = [a for a in core if a != dropped]
            if self._solve(trial, self._last_timeout).status == "unsat":
                core = trial
        return core

    def close(self) -> None:
        if self._solver is not None:
            self._solver.exit()
            self._solver = None
            if self._solver_name == "yices":
                _yices_session_closed()

    def _symbol(self, name: str) -> Any:
        try:
            return self._symbols[bare(name)]
        except KeyError:
            raise BackendError(f"symbol {name!r} was never declared in this session") from None


# pysmt frees the whole of libyices at exit (`atexit` -> `yices_exit`). After a Ctrl-C the check
# can still be running on the pipeline thread, and freeing the library under it is a SIGSEGV on
# the way out. Our own exit hook frees it only when no pysmt:yices session is open.
_yices_lock = threading.Lock()
_yices_open_sessions = 0
#: pysmt's own exit hook, once ours has taken its place
_pysmt_yices_cleanup: Callable[[], None] | None = None


def _yices_session_opened() -> None:
    global _yices_open_sessions, _pysmt_yices_cleanup
    with _yices_lock:
        _yices_open_sessions += 1
        if _pysmt_yices_cleanup is None:
            import atexit

            import pysmt.solvers.yices as pysmt_yices

            _pysmt_yices_cleanup = pysmt_yices.cleanup
            atexit.unregister(pysmt_yices.cleanup)
            atexit.register(_exit_yices)


def _yices_session_closed() -> None:
    global _yices_open_sessions
    with _yices_lock:
        _yices_open_sessions -= 1


def _exit_yices() -> None:
    """pysmt's exit hook, skipped while a session may still be inside libyices."""
    with _yices_lock:
        if _yices_open_sessions > 0 or _pysmt_yices_cleanup is None:
            return  # the process is ending: leaving the library allocated costs nothing
    _pysmt_yices_cleanup()


def _z3_core(solver: Any) -> list[str]:
    return [str(t.decl().name()) for t in solver.z3.unsat_core()]


def _cvc5_core(solver: Any) -> list[str]:
    return [t.getSymbol() for t in solver.cvc5.getUnsatAssumptions()]


#: solvers whose native unsat core over the assumptions pysmt leaves reachable
_NATIVE_CORES: dict[str, Callable[[Any], list[str]]] = {"z3": _z3_core, "cvc5": _cvc5_core}
