"""The semantics a program is read over: `semantics finite` (the default) or `infinite`.

`resolve_semantics` picks the caller's choice over the program's `semantics` statement;
`check_infinite` rejects what has no meaning on an infinite trace (`last`, `last(φ)`), at the
line that says it, naming the import that brought a library's line in.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError, UsageError
from ..ir import program as P
from ..ir.constraints import Constraint
from ..ir.nodes import walk_postorder
from ..source import Span

SEMANTICS = ("finite", "infinite")


def resolve_semantics(declared: P.SemanticsDecl | None, override: str | None) -> str:
    """The caller's semantics (`--semantics`, `semantics=`) if given, else the statement's."""
    if override is not None:
        if override not in SEMANTICS:
            raise UsageError(f"the semantics must be `finite` or `infinite`, not {override!r}")
        return override
    return declared.kind if declared is not None else "finite"


def check_infinite(constraints: list[Constraint], modules: list[P.Module]) -> None:
    """Under infinite semantics no constraint may use `last` or `last(φ)` (an infinite trace
    has no last instant): raise an `InputError` at the first use."""
    for c in constraints:
        for n in walk_postorder(c.formula):
            if n.op not in ("last0", "lastf"):
                continue
            word = "last" if n.op == "last0" else "last(φ)"
            span = n.span or c.span
            spans = [span] if span is not None else []
            via = _import_of(span, modules) if span is not None else None
            note = ""
            if via is not None and span is not None:
                spans.append(via)
                note = f" (in the library `{Path(span.source.name).stem}`, imported at " \
                       f"{via.location()})"
            raise InputError(
                f"`{word}` has no meaning under `semantics infinite`: an infinite trace has no "
                f"last instant{note}; use `semantics finite`, or say it with F/G", spans)


def _import_of(span: Span, modules: list[P.Module]) -> Span | None:
    """The `import` of the main module (loaded last) that brings in the library `span` is in,
    directly or through other imports; None when `span` is in the main module."""
    if not modules or span.source is modules[-1].source:
        return None
    by_name = {Path(m.source.name).stem: m for m in modules[:-1]}

    def reaches(module: P.Module, seen: set[str]) -> bool:
        if module.source is span.source:
            return True
        for d in module.decls:
            if isinstance(d, P.ImportDecl) and d.name in by_name and d.name not in seen:
                seen.add(d.name)
                if reaches(by_name[d.name], seen):
                    return True
        return False

    for d in modules[-1].decls:
        if isinstance(d, P.ImportDecl) and d.name in by_name and reaches(by_name[d.name],
                                                                         {d.name}):
            return d.span
    return None


def finite_trap_warnings(constraints: list[Constraint]) -> list[tuple[Span | None, str]]:
    """Under finite semantics, each `G F φ` or `F G φ` (G directly over F, or F directly over
    G): on a trace 0..K both only ask φ at the last instant, rarely what a recurrence means.
    `G(p -> F q)` is left alone: it asks for a q after every p, as meant."""
    found: list[tuple[Span | None, str]] = []
    seen: set[int] = set()
    for c in constraints:
        for n in walk_postorder(c.formula):
            if id(n) in seen or n.op not in ("F", "G"):
                continue
            seen.add(id(n))
            inner = n.args[0]
            if inner.op in ("F", "G") and inner.op != n.op:
                pair = f"{n.op} {inner.op}"
                found.append((n.span or c.span, (
                    f"`{pair} φ` under finite semantics only asks φ at the last instant K "
                    f"(a trace 0..K has no recurrence); for \"infinitely often\" or \"from some "
                    f"instant on, forever\" write `semantics infinite` (or pass --semantics "
                    f"infinite)")))
    return found
