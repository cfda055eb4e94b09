"""Traces: the value of every declared variable at every instant 0..K, read from a model.

`Trace.from_model` reads the solver's values through a lookup the encoding provides (which owns
the symbol names);
`to_json` follows the documented JSON shape (booleans, integers, reals as numbers or exact
fraction strings, enums as member names, indexed variables as objects keyed by index).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from ..checks.symbols import SymbolTable
from ..ir.types import BOOL, INT, REAL

Key = tuple[str, tuple[str, ...]]


@dataclass
class Trace:
    bound: int
    #: (variable, index) -> values at instants 0..K (bool, int, Fraction, or enum member name)
    values: dict[Key, list[Any]]
    table: SymbolTable
    #: on a lasso (infinite semantics): the state the last one is followed by; else None
    loop: int | None = None

    @classmethod
    def from_model(cls, table: SymbolTable, bound: int,
                   lookup: Callable[[str, tuple[str, ...], int], Any]) -> Trace:
        """The trace whose value of `var[index]` at instant k is `lookup(var, index, k)`."""
        values: dict[Key, list[Any]] = {}
        for info in table.vars.values():
            enum = info.type.enum_name
            members = table.enums[enum].members if enum is not None else None
            for index in info.instances():
                row = []
                for k in range(bound + 1):
                    v = lookup(info.name, index, k)
                    if info.type == INT:
                        v = int(v)
                    elif info.type == REAL:
                        v = Fraction(v)
                    elif info.type == BOOL:
                        v = bool(v)
                    elif members is not None:
                        v = members[int(v)] if 0 <= int(v) < len(members) else int(v)
                    row.append(v)
                values[(info.name, index)] = row
        return cls(bound, values, table)

    def columns(self) -> list[tuple[str, Key]]:
        """Each variable instance with its label in tables and the API: `p`, `bx[b1]`."""
        out = []
        for info in self.table.vars.values():
            for index in info.instances():
                label = info.name if not index else f"{info.name}[{','.join(index)}]"
                out.append((label, (info.name, index)))
        return out

    def rows(self) -> list[dict[str, Any]]:
        """One dict per instant 0..K, keyed by the column labels (reals as `Fraction`s)."""
        columns = self.columns()
        return [{label: self.values[key][k] for label, key in columns}
                for k in range(self.bound + 1)]

    def numeric_values(self) -> dict[Key, list[Any]]:
        """Values with enum members as their indices (what the evaluator reads)."""
        out: dict[Key, list[Any]] = {}
        for key, row in self.values.items():
            info = self.table.vars[key[0]]
            if info.type.enum_name is not None:
                members = self.table.enums[info.type.enum_name].members
                out[key] = [members.index(v) if isinstance(v, str) else v for v in row]
            else:
                out[key] = row
        return out

    def state(self, k: int) -> dict[str, Any]:
        """The JSON object of instant k."""
        state: dict[str, Any] = {}
        for info in self.table.vars.values():
            if not info.index_sets:
                state[info.name] = json_value(self.values[(info.name, ())][k])
            else:
                obj: dict[str, Any] = {}
                for index in info.instances():
                    target = obj
                    for part in index[:-1]:
                        target = target.setdefault(part, {})
                    target[index[-1]] = json_value(self.values[(info.name, index)][k])
                state[info.name] = obj
        return state

    def to_json(self) -> list[dict[str, Any]]:
        return [self.state(k) for k in range(self.bound + 1)]


def json_value(v: Any) -> Any:
    """bool/int as themselves, reals as a JSON number when exact, else the fraction string."""
    if isinstance(v, Fraction):
        if v.denominator == 1:
            return int(v.numerator)
        d = v.denominator
        while d % 2 == 0:
            d //= 2
        while d % 5 == 0:
            d //= 5
        if d == 1:  # a finite decimal: an exact JSON number (see `dumps`)
            if Fraction(repr(float(v))) == v:
                return float(v)
            return ExactDecimal(_decimal_text(v))
        return f"{v.numerator}/{v.denominator}"
    return v


class ExactDecimal(str):
    """A finite decimal a float cannot hold; `dumps` writes it as a bare JSON number."""


_MARK = "\u0000exact:"


def _decimal_text(v: Fraction) -> str:
    from decimal import Decimal, localcontext

    with localcontext() as ctx:
        ctx.prec = 10_000
        text = format(Decimal(v.numerator) / Decimal(v.denominator), "f")
    return text


def dumps(data: Any, **kwargs: Any) -> str:
    """json.dumps, with `ExactDecimal` values written as numbers, digit for digit."""
    import json
    import re

    def mark(o: Any) -> Any:
        if isinstance(o, ExactDecimal):
            return _MARK + str(o)
        if isinstance(o, dict):
            return {k: mark(v) for k, v in o.items()}
        if isinstance(o, list):
            return [mark(v) for v in o]
        return o

    text = json.dumps(mark(data), **kwargs)
    return re.sub(r'"\\u0000exact:(-?[0-9.]+)"', r"\1", text)


def text_value(v: Any) -> str:
    """A value as shown in the text table."""
    if isinstance(v, bool):
        return "T" if v else "."
    if isinstance(v, Fraction):
        return str(json_value(v))
    return str(v)
