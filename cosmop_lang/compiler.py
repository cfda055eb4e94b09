"""The pipeline, end to end: load -> check/expand -> lower -> SMT problem -> solve -> certify.

`load_program` parses a file and its imports and expands every spec (types checked on the way);
`compile_problem` lowers it for a bound K into an `SmtProblem`; `solve` runs a backend, reads
the model into a `Trace` and certifies it with the semantic evaluator before returning.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .backends.base import SmtProblem
from .certify.evaluate import Evaluator
from .check.names import check_definition_names
from .check.symbols import SymbolTable, collect, find_import
from .deep import deep
from .errors import CertificationError, UsageError
from .ir import program as P
from .ir.nodes import Node
from .model.trace import Trace
from .passes.expand import Expander
from .scene.model import Scene
from .smt.terms import SmtPrinter, Term, TermBuilder
from .source import Source, Span
from .syntax.build import parse_module
from .temporal.lower import Lowering

MAX_BOUND = 100_000
#: default limit on the number of distinct SMT terms an encoding may build (`--max-terms`)
MAX_TERMS = 20_000_000
#: the longest timeout handed to a solver (~11 days): longer ones overflow some solvers' timers
MAX_TIMEOUT = 1_000_000.0


def normalize_timeout(seconds: float | None) -> float | None:
    """None for no limit (also for infinity), else at most `MAX_TIMEOUT` seconds."""
    if seconds is None or seconds == float("inf"):
        return None
    return min(float(seconds), MAX_TIMEOUT)


@dataclass
class Constraint:
    """A named piece of the problem: a spec line, the initial state, a primitive, a frame."""

    name: str
    span: Span | None
    formula: Node
    #: instants at which `formula` must hold
    instants: str = "initial"  # 'initial' | 'steps' (0..K-1)


@dataclass
class Program:
    """A checked and expanded program: its symbols and its constraints as core formulas."""

    source: Source
    table: SymbolTable
    expander: Expander
    constraints: list[Constraint]
    default_bound: int | None = None

    @property
    def types(self) -> dict[int, str]:
        return self.expander.types


def load_modules(source: Source) -> list[P.Module]:
    """Parse a source and, depth first, the libraries it imports (each once)."""
    modules: list[P.Module] = []
    seen: set[str] = set()

    def visit(src: Source) -> None:
        module = parse_module(src)
        for decl in module.decls:
            if isinstance(decl, P.ImportDecl):
                path = find_import(decl.name, src, decl.span)
                key = str(path.resolve())
                if key in seen:
                    continue
                seen.add(key)
                visit(Source.from_file(path))
        modules.append(module)

    seen.add(str(Path(source.name).resolve()))
    visit(source)
    return modules


@deep
def load_program(source: Source | str | Path, scene: Scene | dict[str, Scene] | None = None,
                 consts: dict[str, Any] | None = None) -> Program:
    """Parse, check and expand a program (from a `Source`, a path, or `.cltl` text).

    `consts` overrides declared constants by name (`--const clearance=50`)."""
    if isinstance(source, Path):
        source = Source.from_file(source)
    elif isinstance(source, str):
        source = Source("<string>", source)
    modules = load_modules(source)
    table = collect(modules, scene)
    from .passes.primitives import declare_actions, expand_primitives

    declare_actions(table)
    overrides = {}
    for name, value in (consts or {}).items():
        if name not in table.consts:
            from .check.symbols import suggest

            raise UsageError(f"--const {name}: no constant `{name}` is declared"
                             f"{suggest(name, list(table.consts))}")
        overrides[name] = value
    expander = Expander(table, overrides)
    check_definition_names(table)
    for name, decl in table.consts.items():
        expander._const(name, decl.span)  # every constant is checked, used or not
    constraints: list[Constraint] = []
    for decl in table.inits:
        f = expander.formula(decl.formula, {}, "in `init`")
        constraints.append(Constraint("init", decl.span, f, "initial"))
    for i, decl in enumerate(table.specs, 1):
        f = expander.formula(decl.formula, {}, "as a spec")
        constraints.append(Constraint(f"spec {i}", decl.span, f, "initial"))
    constraints.extend(expand_primitives(table, expander))
    default_bound = None
    if table.bound is not None:
        default_bound = check_bound(expander.constant(table.bound.value, "the bound"),
                                    table.bound.value.span)
    return Program(source, table, expander, constraints, default_bound)


def check_bound(value: Any, span: Span | None = None) -> int:
    """A bound must be a whole number from 0 to MAX_BOUND."""
    from fractions import Fraction

    if isinstance(value, bool) or not isinstance(value, (int, Fraction)):
        raise UsageError(f"the bound must be a whole number, not {value!r}", span)
    if Fraction(value).denominator != 1:
        raise UsageError(f"the bound must be a whole number, not {value}", span)
    k = int(value)
    if k < 0:
        raise UsageError(f"the bound must be 0 or more, not {k}", span)
    if k > MAX_BOUND:
        raise UsageError(f"the bound {k} is too large (at most {MAX_BOUND})", span)
    return k


def resolve_bound(program: Program, bound: int | None) -> int:
    if bound is not None:
        return check_bound(bound)
    if program.default_bound is None:
        raise UsageError(
            f"no bound: give one with --bound K or a `bound K` line in {program.source.name}")
    return program.default_bound


@dataclass
class CompiledProblem:
    program: Program
    bound: int
    problem: SmtProblem
    lowering: Lowering
    #: the assertion roots per constraint (for --explain)
    roots: list[tuple[Constraint, Term]] = field(default_factory=list)
    seconds: float = 0.0


def logic_for(table: SymbolTable, program: Program | None = None) -> str:
    """The SMT logic: by the variables' types, and real-valued terms of an int-only spec."""
    types = {v.type for v in table.vars.values()}
    has_int = "int" in types or any(t.startswith("enum:") for t in types)
    has_real = "real" in types
    if program is not None and has_int and not has_real:
        has_real = _has_real_terms(program)
    if has_int and has_real:
        return "QF_LIRA"
    if has_real:
        return "QF_LRA"
    if has_int:
        return "QF_LIA"
    return "QF_UF"


def _has_real_terms(program: Program) -> bool:
    """Whether a non-constant term is real-valued (`ite(p, c, 0.5)`, `c / 2`)."""
    from .ir.nodes import walk_postorder

    types = program.types
    for c in program.constraints:
        for n in walk_postorder(c.formula):
            if n.op != "num" and types.get(id(n)) == "real":
                return True
    return False


def lower_constraints(program: Program, lowering: Lowering, *, combine_steps: bool = False
                      ) -> list[tuple[Constraint, Term]]:
    """Each constraint as one Boolean term: at instant 0, or conjoined over steps 0..K-1.

    With `combine_steps`, the step-local constraints (temporal.templates) become one template,
    a transition relation applied once per step, and one entry "the step constraints"."""
    from .temporal.templates import templates_of

    b = lowering.b
    templates = templates_of(b)
    out = []
    local: list[Constraint] = []
    for c in program.constraints:
        if c.instants == "initial":
            out.append((c, lowering.at(c.formula)[0]))
        elif templates.is_local(c.formula):
            if combine_steps:
                local.append(c)
                continue
            steps = [templates.apply(lowering, c.formula, k) for k in range(lowering.K)]
            out.append((c, b.and_(steps)))
        else:
            out.append((c, b.and_(lowering.at(c.formula)[: lowering.K])))
    if local:
        formulas = [c.formula for c in local]
        steps = [templates.apply_all(lowering, formulas, k) for k in range(lowering.K)]
        out.append((Constraint("the step constraints", None, b.true, "steps"), b.and_(steps)))
    return out


def invariant_commands(compiled: CompiledProblem) -> str:
    """The step invariants (temporal.reach) of a compiled problem, as SMT-LIB commands."""
    return step_invariants(compiled.program, compiled.lowering, compiled.bound)


def step_invariants(program: Program, lowering: Lowering, K: int) -> str:
    """"State k lies in one of the boxes reachable at k", for k = 0..K, as `assert`s (after
    the `define-fun` they share)."""
    from .temporal.reach import invariant_preamble, invariant_texts, reachable

    reach = reachable(program, lowering, K)
    if reach is None:
        return ""
    texts = invariant_texts(reach, K)
    return invariant_preamble(reach, K) + "".join(f"(assert {t})\n" for t in texts)


@deep
def compile_problem(program: Program, bound: int | None = None,
                    named: bool = False, max_terms: int | None = MAX_TERMS,
                    invariants: bool = True) -> CompiledProblem:
    """Lower a program for bound K into an SMT-LIB problem.

    With `named`, each constraint is guarded by a selector symbol (for unsat cores), and the
    step invariants (temporal.reach) are left out, so that a core names the pieces it needs."""
    start = time.perf_counter()
    K = resolve_bound(program, bound)
    builder = TermBuilder()
    lowering = Lowering(program.table, program.types, K, builder, max_terms)
    roots = lower_constraints(program, lowering, combine_steps=not named)
    domain = lowering.domain_constraints()
    printer = SmtPrinter()
    selectors: list[str] = []
    asserted: list[Term] = []
    for i, (c, term) in enumerate(roots):
        if named:
            sel = builder.bvar(f"_sel{i}")
            selectors.append(f"_sel{i}")
            asserted.append(builder.implies(sel, term))
        else:
            asserted.append(term)
    asserted.extend(domain)
    printer.count(asserted)
    body_parts = []
    for term in asserted:
        if term is builder.true:
            continue
        text = printer.text(term)
        body_parts.append(f"(assert {text})\n")
    decls = lowering.declarations() + [(s, "Bool") for s in selectors]
    if invariants and not named:
        body_parts.append(step_invariants(program, lowering, K))
    body = "".join(builder.preamble) + "".join(printer.defs) + "".join(body_parts)
    problem = SmtProblem(logic_for(program.table, program), decls, body, selectors)
    return CompiledProblem(program, K, problem, lowering, roots, time.perf_counter() - start)


@deep
def certify(program: Program, trace: Trace) -> None:
    """Check every constraint on the trace with the semantic evaluator; raise if one fails."""
    enum_index = {m: i for e in program.table.enums.values() for i, m in enumerate(e.members)}
    values = trace.numeric_values()
    for key, row in values.items():
        info = program.table.vars[key[0]]
        for k, v in enumerate(row):
            if info.type.startswith("enum:"):
                n = len(program.table.enums[info.type[5:]].members)
                if not (isinstance(v, int) and 0 <= v < n):
                    raise CertificationError(
                        f"certification failed: {key[0]} at instant {k} is {v!r}, not a member")
    evaluator = Evaluator(values, trace.bound, enum_index)
    for c in program.constraints:
        truth = evaluator.truth(c.formula)
        instants = [0] if c.instants == "initial" else list(range(trace.bound))
        for k in instants:
            if not truth[k]:
                raise CertificationError(
                    f"certification failed: the solver's model violates {c.name} "
                    f"({c.span.location() if c.span else program.source.name}) at instant {k}; "
                    "this is a bug in cosmop-lang, please report it with the input files",
                    c.span)


@dataclass
class SolveOutcome:
    status: str
    bound: int
    backend: str
    trace: Trace | None = None
    reason: str = ""
    timings: dict[str, float] = field(default_factory=dict)
    compiled: CompiledProblem | None = None
    extra: dict[str, Any] = field(default_factory=dict)


@deep
def solve(program: Program, bound: int | None = None, backend: str | None = None,
          timeout: float | None = None, max_terms: int | None = MAX_TERMS) -> SolveOutcome:
    """Solve for bound K; a sat answer comes back with a certified trace."""
    from .backends.registry import default_backend, get_backend

    backend = backend or default_backend()
    timeout = normalize_timeout(timeout)
    compiled = compile_problem(program, bound, max_terms=max_terms, invariants=False)
    solver = get_backend(backend)
    start = time.perf_counter()
    problem = compiled.problem
    with solver.open(problem.logic) as session:
        # the solver reads the problem (a pipe: in a thread) while the invariants are computed
        session.add(problem.declarations, problem.body)
        t0 = time.perf_counter()
        session.add([], invariant_commands(compiled))
        invariants_s = time.perf_counter() - t0
        result = session.check((), timeout)
        model = session.values(problem.declarations) if result.status == "sat" else {}
    compiled.seconds += invariants_s
    solve_s = time.perf_counter() - start - invariants_s
    outcome = SolveOutcome(result.status, compiled.bound, backend, None, result.reason,
                           {"compile_s": compiled.seconds, "solve_s": solve_s}, compiled)
    winner = getattr(result, "winner", "")
    if winner:
        outcome.extra["winner"] = winner
    if result.status == "sat":
        trace = Trace.from_model(program.table, compiled.bound, model)
        start = time.perf_counter()
        certify(program, trace)
        outcome.timings["certify_s"] = time.perf_counter() - start
        outcome.trace = trace
    return outcome
