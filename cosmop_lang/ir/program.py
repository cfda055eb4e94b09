"""Declarations of a `.cltl` file, and the `Program` that collects them with their spans."""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

from ..source import Source, Span
from .nodes import Node


@dataclass(frozen=True)
class SetRef:
    """A reference to a finite set: `Objects`, `world.doors`, or a literal `{a, b}`."""

    path: tuple[str, ...]
    span: Span
    literal: tuple[str, ...] | None = None
    literal_spans: tuple[Span, ...] = ()


@dataclass(frozen=True)
class Binding:
    """`name in SET` in a quantifier or a primitive's index list."""

    name: str
    name_span: Span
    set: SetRef


@dataclass(frozen=True)
class VarDecl:
    name: str
    span: Span
    type_name: str
    type_span: Span
    index_sets: tuple[SetRef, ...] = ()


@dataclass(frozen=True)
class ConstDecl:
    name: str
    span: Span
    value: Node


@dataclass(frozen=True)
class SetDecl:
    name: str
    span: Span
    elements: tuple[str, ...]
    element_spans: tuple[Span, ...]


@dataclass(frozen=True)
class EnumDecl:
    name: str
    span: Span
    members: tuple[str, ...]
    member_spans: tuple[Span, ...]


@dataclass(frozen=True)
class BoundDecl:
    span: Span
    value: Node


@dataclass(frozen=True)
class SemanticsDecl:
    """`semantics finite` or `semantics infinite`: the traces a spec is read over."""

    span: Span
    kind: str  # 'finite' | 'infinite'


@dataclass(frozen=True)
class DefDecl:
    name: str
    span: Span
    params: tuple[str, ...] | None
    param_spans: tuple[Span, ...]
    body: Node


@dataclass(frozen=True)
class SpecDecl:
    span: Span
    formula: Node


@dataclass(frozen=True)
class ImportDecl:
    name: str
    span: Span


@dataclass(frozen=True)
class SceneDecl:
    name: str
    span: Span


@dataclass(frozen=True)
class PrimitiveDecl:
    """`primitive NAME[b in SET, ...] := body`: a transition constraint chosen by the action."""

    name: str
    span: Span
    bindings: tuple[Binding, ...]
    body: Node


@dataclass(frozen=True)
class FrameDecl:
    """`frame φ`: a constraint on every step k = 0..K-1 (relating state k and k+1)."""

    span: Span
    formula: Node


@dataclass(frozen=True)
class InitDecl:
    """`init φ`: a constraint on instant 0."""

    span: Span
    formula: Node


@dataclass(frozen=True)
class PropertyDecl:
    """`property NAME := φ`: a formula `cosmopc verify` checks on every trace of the model (the
    specs, `init` and the primitives); `solve` leaves it out."""

    name: str
    span: Span
    formula: Node


Decl = (
    VarDecl | ConstDecl | SetDecl | EnumDecl | BoundDecl | SemanticsDecl | DefDecl | SpecDecl
    | ImportDecl | SceneDecl | PrimitiveDecl | FrameDecl | InitDecl | PropertyDecl
)


@dataclass
class Module:
    """The declarations of one source file, in order."""

    source: Source
    decls: list[Decl] = field(default_factory=list)


__all__ = [
    "Binding",
    "BoundDecl",
    "ConstDecl",
    "Decl",
    "DefDecl",
    "EnumDecl",
    "Fraction",
    "FrameDecl",
    "ImportDecl",
    "InitDecl",
    "Module",
    "PrimitiveDecl",
    "PropertyDecl",
    "SceneDecl",
    "SemanticsDecl",
    "SetDecl",
    "SetRef",
    "SpecDecl",
    "VarDecl",
]
