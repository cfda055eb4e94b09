"""The front end as one call: parse a file and its imports, collect, check and expand them.

`load_program` gives the `Program` every later stage reads; `check_bound` is the rule for a
bound (a whole number from 0 to `MAX_BOUND`) wherever one comes from.
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path
from typing import Any

from ..checks.names import check_definition_names
from ..checks.symbols import collect, suggest
from ..deep import deep
from ..errors import UsageError
from ..imports import load_modules
from ..ir.constraints import Constraint, Program
from ..scene.model import Scene
from ..source import Source, Span
from .expand import Expander
from .primitives import declare_actions, expand_primitives
from .semantics import check_infinite, resolve_semantics

MAX_BOUND = 100_000


@deep
def load_program(source: Source | str | Path, scene: Scene | dict[str, Scene] | None = None,
                 consts: dict[str, Any] | None = None, semantics: str | None = None) -> Program:
    """Parse, check and expand a program (from a `Source`, a path, or `.cltl` text).

    `consts` overrides declared constants by name (e.g. `{"clearance": 50}`); `semantics`
    (`finite` | `infinite`) overrides the program's `semantics` statement."""
    if isinstance(source, Path):
        source = Source.from_file(source)
    elif isinstance(source, str):
        source = Source("<string>", source)
    modules = load_modules(source)
    table = collect(modules, scene)
    declare_actions(table)
    overrides: dict[str, Fraction] = {}
    for name, value in (consts or {}).items():
        if name not in table.consts:
            raise UsageError(f"cannot override the constant `{name}`: no constant `{name}` is "
                             f"declared{suggest(name, list(table.consts))}")
        overrides[name] = value
    expander = Expander(table, overrides)
    check_definition_names(table)
    # every constant is checked, used or not
    constants = {name: expander.named_constant(name, decl.span)
                 for name, decl in table.consts.items()}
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
    properties = [Constraint(decl.name, decl.span,
                             expander.formula(decl.formula, {}, f"in property `{decl.name}`"),
                             "initial")
                  for decl in table.properties]
    kind = resolve_semantics(table.semantics, semantics)
    if kind == "infinite":
        check_infinite(constraints + properties, modules)
    return Program(source, table, constraints, default_bound, expander.types,
                   dict(expander.overrides), constants, expander.quantified, modules,
                   properties, semantics=kind)


def check_bound(value: Any, span: Span | None = None) -> int:
    """A bound must be a whole number from 0 to MAX_BOUND."""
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
    """The bound given, else the program's `bound K` line."""
    if bound is not None:
        return check_bound(bound)
    if program.default_bound is None:
        raise UsageError(f"no bound: give one (`bound=K`) or a `bound K` line in "
                         f"{program.source.name}")
    return program.default_bound
