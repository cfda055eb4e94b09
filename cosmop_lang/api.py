"""The public Python API: load, check, compile and solve specifications (see docs/api.md).

    import cosmop_lang as cl
    r = cl.solve("task.cltl", scene="scene.toml", bound=24, consts={"clearance": 100})
    r.status, r.bound, r.trace, r.plan, r.to_json()

A spec is a path, `text=` (a string of `.cltl`), or a program returned by `load`. Errors are
raised as `CosmopError`s, with the file, line, column and message the CLI prints.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from .errors import CosmopError, UsageError
from .ir.constraints import Program
from .pipeline.encoding import MAX_TERMS
from .pipeline.request import SolveRequest, SolveResult
from .scene.model import Scene
from .source import Source

#: the default range of `bound="auto"`
AUTO_RANGE = (0, 100)


@dataclass
class Diagnostic:
    """An error or warning about a spec, with where it is."""

    severity: str  # "error" | "warning" | "information"
    message: str
    file: str | None = None
    line: int | None = None
    column: int | None = None
    hint: str | None = None

    @classmethod
    def of(cls, err: CosmopError, severity: str = "error") -> Diagnostic:
        return cls(severity, err.message, err.file, err.line, err.column, err.hint)

    def __str__(self) -> str:
        where = ":".join(str(x) for x in (self.file, self.line, self.column) if x is not None)
        return f"{where + ': ' if where else ''}{self.severity}: {self.message}"


@dataclass
class Loaded:
    """A loaded (parsed, checked, expanded) program, ready to be solved at several bounds."""

    program: Program
    #: seconds spent parsing, checking and expanding (the `parse_s` of a solve's timings)
    load_s: float = 0.0

    def solve(self, **options: Any) -> SolveResult:
        """`cosmop_lang.solve` of this program (the same keyword options, scene and consts
        aside: they were given to `load`)."""
        return solve(self, **options)

    def compile(self, bound: int | None = None, **options: Any) -> str:
        """`cosmop_lang.compile` of this program."""
        return compile(self, bound=bound, **options)

    @property
    def source(self) -> Source:
        return self.program.source


def _source(spec: Any, text: str | None) -> Source:
    if text is not None:
        if spec is not None:
            raise UsageError("give a spec path or `text=`, not both")
        return Source("<string>", text)
    if spec is None:
        raise UsageError("no spec: give a path or `text=`")
    return Source.from_file(spec)


def _scene(scene: str | Path | Scene | None) -> Scene | None:
    if scene is None or isinstance(scene, Scene):
        return scene
    from .scene.load import load_scene

    return load_scene(Path(scene))


def _consts(consts: dict[str, Any] | None) -> dict[str, Fraction]:
    from .syntax.numbers import parse_exact

    out: dict[str, Fraction] = {}
    for name, value in (consts or {}).items():
        if isinstance(value, bool) or not isinstance(value, (int, float, Fraction, str)):
            raise UsageError(f"the constant `{name}` must be a number, not {value!r}")
        try:
            out[name] = parse_exact(value) if isinstance(value, str) else Fraction(value)
        except (ValueError, OverflowError):
            raise UsageError(f"the constant `{name}` must be a number, not {value!r}") from None
    return out


def load(spec: str | Path | Source | None = None, *, text: str | None = None,
         scene: str | Path | Scene | None = None, consts: dict[str, Any] | None = None,
         semantics: str | None = None) -> Loaded:
    """Parse, check and expand a spec (a path, a `Source`, or `text=`) with its scene;
    `semantics` ("finite" | "infinite") overrides the spec's `semantics` statement."""
    from .passes.load import load_program

    source = spec if isinstance(spec, Source) else _source(spec, text)
    scene_obj = _scene(scene)
    start = time.perf_counter()
    program = load_program(source, scene_obj, _consts(consts), semantics=semantics)
    return Loaded(program, time.perf_counter() - start)


def _loaded(spec: Any, text: str | None, scene: Any, consts: Any,
            semantics: str | None = None) -> Loaded:
    if isinstance(spec, Loaded):
        if scene is not None or consts is not None or semantics is not None:
            raise UsageError("a loaded program has its scene, constants and semantics: give "
                             "them to load()")
        return spec
    if isinstance(spec, Program):
        if semantics is not None and semantics != spec.semantics:
            raise UsageError("a loaded program has its semantics: give it to load()")
        return Loaded(spec)
    return load(spec, text=text, scene=scene, consts=consts, semantics=semantics)


def request_for(bound: int | str | None = None, *, min_bound: int | None = None,
                max_bound: int | None = None, backend: str | None = None,
                timeout: float | None = None, explain: bool = False,
                max_terms: int = MAX_TERMS, verify: str = "sat",
                verify_timeout: float | None = 60.0) -> SolveRequest:
    """The `SolveRequest` of the API's (and the CLI's) solve options."""
    checks = {"verify": verify, "verify_timeout": verify_timeout}
    if bound == "auto":
        low = AUTO_RANGE[0] if min_bound is None else min_bound
        high = AUTO_RANGE[1] if max_bound is None else max_bound
        return SolveRequest(search=(low, high), backend=backend, timeout=timeout,
                            explain=explain, max_terms=max_terms, **checks)
    if isinstance(bound, str):
        raise UsageError(f"the bound is a whole number or 'auto', not {bound!r}")
    if min_bound is not None or max_bound is not None:
        raise UsageError("min_bound and max_bound apply to bound='auto' only")
    return SolveRequest(bound=bound, backend=backend, timeout=timeout, explain=explain,
                        max_terms=max_terms, **checks)


def solve(spec: Any = None, *, text: str | None = None, scene: str | Path | Scene | None = None,
          consts: dict[str, Any] | None = None, bound: int | str | None = None,
          min_bound: int | None = None, max_bound: int | None = None,
          backend: str | None = None, timeout: float | None = None, explain: bool = False,
          max_terms: int = MAX_TERMS, verify: str = "auto",
          verify_timeout: float | None = 60.0, semantics: str | None = None) -> SolveResult:
    """Solve a spec: at `bound` (default: the spec's `bound` line), or with `bound="auto"` the
    smallest bound in `min_bound..max_bound` (0..100) that has a trace. A sat answer is
    certified and, for a spec with primitives, carries its plan. `verify` as `cosmopc solve
    --verify`: "auto" (the default) also checks an unsat answer of a small problem on an
    independent path, "all" every unsat answer, "sat"/"none" none. `semantics="infinite"`
    reads the spec over lassos (`result.loop` is the loop's state)."""
    from .pipeline.solve import solve as solve_request

    loaded = _loaded(spec, text, scene, consts, semantics)
    request = request_for(bound, min_bound=min_bound, max_bound=max_bound, backend=backend,
                          timeout=timeout, explain=explain, max_terms=max_terms, verify=verify,
                          verify_timeout=verify_timeout)
    result = solve_request(loaded.program, request)
    if loaded.load_s:
        result.timings = {"parse_s": loaded.load_s, **result.timings}
    return result


def verify_request(request: SolveRequest, max_bound: int | None = None) -> Any:
    """The `VerifyRequest` of a solve request's options (bound, backend, limits, checks), with
    `max_bound` for a check of every bound 0..max_bound."""
    from .pipeline.properties import VerifyRequest

    return VerifyRequest(bound=request.bound, max_bound=max_bound, backend=request.backend,
                         timeout=request.timeout, max_terms=request.max_terms,
                         verify=request.verify, verify_timeout=request.verify_timeout)


def verify(spec: Any = None, *, text: str | None = None, scene: str | Path | Scene | None = None,
           consts: dict[str, Any] | None = None, bound: int | str | None = None,
           max_bound: int | None = None, backend: str | None = None,
           timeout: float | None = None, max_terms: int = MAX_TERMS, verify: str = "auto",
           verify_timeout: float | None = 60.0, semantics: str | None = None) -> Any:
    """Check each `property NAME := φ` of a spec on every trace of its model: at `bound`
    (default: the spec's `bound` line), or with `bound="auto"` at every bound 0..`max_bound`.
    Returns a `VerifyResult`: `.status` ("holds", "violated", "unknown"), `.properties` (each
    with `.name`, `.status` and, when violated, a certified `.counterexample`, a
    `SolveResult`), `.vacuous` (the bounds where the model has no trace), `.to_json()`.
    `verify` as for `solve`: which properties that hold are checked again independently;
    `semantics="infinite"` checks them on every lasso (a counterexample has `.loop`)."""
    from .pipeline.properties import verify_properties

    if bound == "auto":
        if max_bound is None:
            raise UsageError("verify with bound='auto' needs max_bound: it checks every bound "
                             "0..max_bound")
        bound = None
    elif max_bound is not None:
        raise UsageError("max_bound applies to bound='auto' only")
    loaded = _loaded(spec, text, scene, consts, semantics)
    request = request_for(bound, backend=backend, timeout=timeout, max_terms=max_terms,
                          verify=verify, verify_timeout=verify_timeout)
    return verify_properties(loaded.program, verify_request(request, max_bound))


def compile(spec: Any = None, *, text: str | None = None,
            scene: str | Path | Scene | None = None, consts: dict[str, Any] | None = None,
            bound: int | None = None, max_terms: int = MAX_TERMS,
            semantics: str | None = None) -> str:
    """The SMT-LIB2 script of a spec at one bound (default: the spec's `bound` line)."""
    from .compiler import compile_problem

    if isinstance(bound, str):
        raise UsageError(f"compile takes a whole-number bound, not {bound!r} (a search would "
                         "compile one problem per bound it tries)")
    loaded = _loaded(spec, text, scene, consts, semantics)
    return compile_problem(loaded.program, bound, max_terms=max_terms).problem.script()


def check(spec: Any = None, *, text: str | None = None,
          scene: str | Path | Scene | None = None, consts: dict[str, Any] | None = None,
          semantics: str | None = None) -> list[Diagnostic]:
    """The diagnostics of a spec: empty when it parses, type-checks and expands."""
    try:
        _loaded(spec, text, scene, consts, semantics)
    except CosmopError as e:
        return [Diagnostic.of(e)]
    return []
