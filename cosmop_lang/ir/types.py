"""The types of the IR: bool, int, real, and the enum of a named set of members.

A `Type` is a small frozen value; `BOOL`, `INT` and `REAL` are the module's constants and
`enum_type(name)` makes the type of the enum `name`. `describe()` is the wording error
messages use ("a formula (bool)", "a value of enum `Mode`").
"""

from __future__ import annotations

from typing import Any

_KINDS = ("bool", "int", "real", "enum")
#: the SMT sort of each kind (an enum is the index of its member)
_SORTS = {"bool": "Bool", "int": "Int", "real": "Real", "enum": "Int"}
_DESCRIPTIONS = {"bool": "a formula (bool)", "int": "an int term", "real": "a real term"}


class Type:
    """One IR type: `kind` is bool, int, real or enum; `enum_name` names the enum's set."""

    __slots__ = ("_hash", "enum_name", "kind")

    kind: str
    enum_name: str | None
    _hash: int

    def __init__(self, kind: str, enum_name: str | None = None) -> None:
        if kind not in _KINDS or (kind == "enum") != (enum_name is not None):
            raise ValueError(f"not an IR type: {kind!r}, {enum_name!r}")
        object.__setattr__(self, "kind", kind)
        object.__setattr__(self, "enum_name", enum_name)
        object.__setattr__(self, "_hash", hash((kind, enum_name)))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("IR types are immutable")

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Type):
            return self.kind == other.kind and self.enum_name == other.enum_name
        if isinstance(other, str):
            # types were strings ("int", "enum:NAME"); a comparison with one is a leftover bug
            raise TypeError(f"a Type compared with the string {other!r}")
        return NotImplemented

    def __hash__(self) -> int:
        return self._hash

    def __reduce__(self) -> tuple[Any, ...]:
        return (Type, (self.kind, self.enum_name))

    def __repr__(self) -> str:
        return f"enum:{self.enum_name}" if self.kind == "enum" else self.kind

    @property
    def is_numeric(self) -> bool:
        """int or real: what arithmetic takes."""
        return self.kind == "int" or self.kind == "real"

    @property
    def is_enum(self) -> bool:
        return self.kind == "enum"

    @property
    def sort(self) -> str:
        """The SMT sort of a variable of this type: Bool, Int or Real (an enum is an Int)."""
        return _SORTS[self.kind]

    def describe(self) -> str:
        """The type as error messages name it."""
        if self.kind == "enum":
            return f"a value of enum `{self.enum_name}`"
        return _DESCRIPTIONS[self.kind]


BOOL = Type("bool")
INT = Type("int")
REAL = Type("real")
#: the types a `var` declaration may name directly (`var c: int`)
BASE_TYPES: dict[str, Type] = {"bool": BOOL, "int": INT, "real": REAL}


def enum_type(name: str) -> Type:
    """The type of the members of enum `name`."""
    return Type("enum", name)


def join_numeric(a: Type, b: Type) -> Type:
    """The type of arithmetic on an `a` and a `b`: mixed int and real gives real."""
    return INT if a == INT and b == INT else REAL
