"""Type rules: int, real, bool and enums; linearity of products and divisions.

Types are `ir.types.Type` values (BOOL, INT, REAL, `enum_type(NAME)`). The expander asks these
functions for the type of every core node it builds and gets a located `TypeError_` when a rule
is broken.
"""

from __future__ import annotations

from ..errors import TypeError_
from ..ir.types import BOOL, Type
from ..source import Span


def text_of(span: Span | None) -> str:
    if span is None:
        return "this"
    text = span.source.text[span.start : span.end]
    if len(text) > 40:
        text = text[:37] + "..."
    return f"`{' '.join(text.split())}`"


def expect_bool(t: Type, span: Span | None, context: str = "") -> None:
    if t != BOOL:
        where = f" {context}" if context else ""
        raise TypeError_(
            f"expected a formula (bool){where}, but {text_of(span)} is {t.describe()}",
            span,
            hint="compare it, e.g. `c > 0`" if t.is_numeric else None,
        )


def expect_numeric(t: Type, span: Span | None, context: str = "") -> None:
    if not t.is_numeric:
        where = f" {context}" if context else ""
        hint = None
        if t == BOOL:
            hint = "booleans are formulas: combine them with & | -> <->, not arithmetic"
        raise TypeError_(
            f"expected a number (int or real){where}, but {text_of(span)} is {t.describe()}",
            span, hint=hint,
        )


def comparison(op: str, lt: Type, rt: Type, lspan: Span | None, rspan: Span | None,
               span: Span | None) -> None:
    """Check `l op r`; raise a `TypeError_` naming the offending side."""
    if lt == BOOL or rt == BOOL:
        bad = lspan if lt == BOOL else rspan
        raise TypeError_(
            f"{text_of(bad)} is a formula (bool) and cannot be compared with `{op}`",
            bad, hint="compare booleans with `<->` (and `!(a <-> b)` for difference)",
        )
    if lt.is_enum or rt.is_enum:
        if op not in ("==", "!="):
            bad = lspan if lt.is_enum else rspan
            raise TypeError_(f"enum values are compared with == and != only, not `{op}`", bad)
        if lt != rt:
            bad = rspan if lt.is_enum else lspan
            raise TypeError_(
                f"cannot compare {lt.describe()} with {rt.describe()}", bad if bad else span,
            )
        return
    expect_numeric(lt, lspan)
    expect_numeric(rt, rspan)
