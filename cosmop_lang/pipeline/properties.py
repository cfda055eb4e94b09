"""Checking `property NAME := φ` statements on every trace of the model (`cosmopc verify`).

The model is the program without its properties (specs, `init`, primitives, frames). A property
holds at bound K when no trace of the model with exactly K+1 instants violates it: model ∧ ¬φ is
unsat at K. Each property is one request to the one solve path (`pipeline.solve`) on the model
with ¬φ added as one more spec, both to the expanded program and to the source modules, so a
counterexample comes back certified (by the evaluator and from the source) to satisfy the model
and violate φ, and an unsat answer is checked on the independent path when `verify` says so
(`pipeline.verify`). With a range 0..K (`max_bound`) the scan is `smallest_bound`: the
violation reported is the one at the smallest bound. Whether the model itself has a trace at
each bound is asked first: where it has none, every property holds vacuously (`vacuous`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from .. import exitcodes, limits
from ..backends.registry import default_backend, get_backend
from ..deep import deep
from ..errors import InputError, UsageError
from ..ir import program as P
from ..ir.constraints import Constraint, Program
from ..ir.nodes import Node
from ..ir.types import BOOL
from ..passes.load import check_bound, resolve_bound
from .encoding import MAX_TERMS, Encoding
from .request import SolveRequest, SolveResult, normalize_timeout
from .solve import solve

#: a property's verdict -> the strength of the summary (violated beats unknown beats holds)
_ORDER = ("holds", "unknown", "violated")


@dataclass(frozen=True)
class VerifyRequest:
    """What `verify` is asked: one bound K, or every bound 0..`max_bound`."""

    #: a fixed bound K; None: the program's `bound` line (ignored when `max_bound` is given)
    bound: int | None = None
    #: check every bound 0..max_bound instead of one
    max_bound: int | None = None
    backend: str | None = None
    #: seconds per solve (one per property, and one for the model's bounds)
    timeout: float | None = None
    max_terms: int = MAX_TERMS
    #: which unsat answers (properties that hold) are checked again (`pipeline.verify`)
    verify: str = "sat"
    verify_timeout: float | None = 60.0


@dataclass
class PropertyVerdict:
    """One property: holds, violated (with its certified counterexample) or unknown."""

    name: str
    constraint: Constraint
    status: str  # "holds" | "violated" | "unknown"
    #: the solve of model ∧ ¬φ that decided it
    result: SolveResult

    @property
    def counterexample(self) -> SolveResult | None:
        return self.result if self.status == "violated" else None

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {"name": self.name, "status": self.status}
        cex = self.counterexample
        if cex is not None:
            assert cex.states is not None
            found: dict[str, Any] = {"bound": cex.bound, "trace": cex.states.to_json()}
            if cex.states.loop is not None:  # a lasso (infinite semantics)
                found["loop"] = cex.states.loop
            if cex.plan is not None:
                found["plan"] = cex.plan
            data["counterexample"] = found
        return data


@dataclass
class VerifyResult:
    """Every property's verdict at `bound` (or at every bound 0..`bound` with `scan`)."""

    status: str  # "holds" | "violated" | "unknown"
    bound: int
    scan: bool
    properties: list[PropertyVerdict] = field(default_factory=list)
    #: the bounds checked at which the model itself has no trace (properties hold vacuously)
    vacuous: list[int] = field(default_factory=list)

    @property
    def exit_code(self) -> int:
        """0 every property holds, 1 one is violated ("the answer is no"), 3 unknown."""
        return {"holds": exitcodes.SUCCESS, "violated": exitcodes.UNSAT,
                "unknown": exitcodes.UNKNOWN}[self.status]

    def to_json(self) -> dict[str, Any]:
        """The document `cosmopc verify --format json` prints."""
        return {"status": self.status, "bound": self.bound,
                "properties": [p.to_json() for p in self.properties]}


def negated_program(program: Program, prop: Constraint) -> Program:
    """The model with ¬φ of one property as one more spec, in the expanded program and in the
    source modules the certifier reads (the program given is not changed)."""
    decl = _property_decl(program, prop.name)
    negation = Constraint(f"the negation of property {prop.name}", prop.span,
                          Node("not", (prop.formula,), None, prop.span, BOOL), "initial")
    spec = P.SpecDecl(decl.span, Node("not", (decl.formula,), None, decl.span))
    main = program.modules[-1]
    modules = [*program.modules[:-1], P.Module(main.source, [*main.decls, spec])]
    return dataclasses.replace(program, constraints=[*program.constraints, negation],
                               modules=modules, properties=[])


def _property_decl(program: Program, name: str) -> P.PropertyDecl:
    for decl in program.table.properties:
        if decl.name == name:
            return decl  # type: ignore[no-any-return]
    raise UsageError(f"no property `{name}`")  # pragma: no cover - names come from the program


@deep
def verify_properties(program: Program, request: VerifyRequest | None = None) -> VerifyResult:
    """Check every property of `program` as `request` says (see the module docstring)."""
    request = request or VerifyRequest()
    if not program.properties:
        raise InputError("no property to check: add one, e.g. `property safe := G !collision`",
                         path=program.source.name)
    scan = request.max_bound is not None
    if scan:
        top = check_bound(request.max_bound)
        bounds = list(range(top + 1))
    else:
        top = resolve_bound(program, request.bound)
        bounds = [top]
    backend = request.backend or default_backend()
    vacuous = model_without_trace(program, bounds, backend, request)
    verdicts = []
    for prop in program.properties:
        solve_request = SolveRequest(
            bound=None if scan else top, search=(0, top) if scan else None, backend=backend,
            timeout=request.timeout, max_terms=request.max_terms, verify=request.verify,
            verify_timeout=request.verify_timeout)
        result = solve(negated_program(program, prop), solve_request)
        status = {"sat": "violated", "unsat": "holds"}.get(result.status, "unknown")
        verdicts.append(PropertyVerdict(prop.name, prop, status, result))
    summary = max((v.status for v in verdicts), key=_ORDER.index)
    return VerifyResult(summary, top, scan, verdicts, vacuous)


def model_without_trace(program: Program, bounds: list[int], backend: str,
                        request: VerifyRequest) -> list[int]:
    """The bounds (of those given) at which the model has no trace: one session, each bound
    added under its selector as in `smallest_bound`, every one checked."""
    encoding = Encoding(program, max_terms=request.max_terms)
    timeout = normalize_timeout(request.timeout)
    empty = []
    with get_backend(backend).open(encoding.logic) as session:
        for K in bounds:
            selector = encoding.add_bound(session, K, reach_upto=bounds[-1])
            if session.check([selector], limits.cap(timeout)).status == "unsat":
                empty.append(K)
    return empty
