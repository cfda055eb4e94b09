"""A checked program as the later passes see it: named constraints over core formulas.

`Constraint` is one piece of the problem (a spec line, the initial state, a primitive instance,
a frame) with the instants where it must hold; `Program` is the front end's result: the symbol
table, the constraints, the constants' values and what `--explain` needs to split pieces.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from ..source import Source, Span
from .nodes import Node


@dataclass
class Constraint:
    """A named piece of the problem: a spec line, the initial state, a primitive, a frame."""

    name: str
    span: Span | None
    formula: Node
    #: instants at which `formula` must hold
    instants: str = "initial"  # 'initial' | 'steps' (0..K-1; 0..K on a lasso)


@dataclass
class Program:
    """A checked and expanded program: its symbols and its constraints as core formulas.

    `table` is the `checks.symbols.SymbolTable` of the program and its imports (a layer above
    this one: held, not imported)."""

    source: Source
    table: Any
    constraints: list[Constraint]
    default_bound: int | None = None
    #: deprecated, None: the nodes carry their types (`Node.type`); `Lowering` ignores it
    types: Any = None
    #: constants overridden by the caller (name -> value)
    overrides: dict[str, Fraction] = field(default_factory=dict)
    #: every declared constant's value after overrides (None: it stands for a formula)
    constants: dict[str, Fraction | None] = field(default_factory=dict)
    #: conjunctions made by `forall`: id -> [(label "o = o1", instance body)]
    quantified: dict[int, list[tuple[str, Node]]] = field(default_factory=dict)
    #: the parsed file and its imports as written (`ir.program.Module`s), what the certifier
    #: of the source (`certify.source_eval`) reads
    modules: list[Any] = field(default_factory=list)
    #: the `property NAME := φ` statements, expanded (name, span, formula at instant 0): what
    #: `cosmopc verify` checks; not part of the problem a solve answers
    properties: list[Constraint] = field(default_factory=list)
    #: 'finite' (traces 0..K) or 'infinite' (lassos: states 0..K and a loop back to some l)
    semantics: str = "finite"

    @property
    def infinite(self) -> bool:
        return self.semantics == "infinite"

    @property
    def scene(self) -> Any:
        """The first scene the program declares and was given (None without one)."""
        for _, scene in self.table.scenes.values():
            if scene is not None:
                return scene
        return None
