"""The certifier's own reading of a program: its names, read from the parsed modules.

The independent side of certification (`source_eval`, `source_smt`) starts here, from the AST
the parser built (`ir.program`), the scene and the `--const` overrides; it shares nothing with
`check/` or `passes/`. The program was checked by the compiler before, so this reading assumes
it is well formed and raises a `CertificationError` when it is not what it expects.

What it gathers: variables and their instances, constants, declared and scene sets with their
elements (and scene records), enums, definitions, the primitives with one `action` member per
instance `P[e1, e2]`, the `spec`/`init` lines (instant 0) and the primitive instances and
`frame`s (every step 0..K-1), in the order the files give them.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from ..errors import CertificationError
from ..ir import program as P
from ..ir.nodes import Node
from ..scene.model import Scene
from ..source import Span

#: the implicit variable that chooses a primitive instance at every step, and its enum
ACTION = "action"
ACTION_ENUM = "Action"
#: the scene's sets, by field name
SCENE_SETS = ("obstacles", "doors", "objects")


@dataclass(frozen=True)
class Elem:
    """A set element (with its scene record, for the scene's obstacles, doors and objects)."""

    name: str
    record: Any = None


@dataclass(frozen=True)
class Rec:
    """A scene structure reached by field access: the scene, its workspace, a point, ..."""

    value: Any
    path: str


@dataclass(frozen=True)
class Var:
    """A declared variable: its type ('bool', 'int', 'real' or an enum's name) and instances."""

    name: str
    type: str
    instances: tuple[tuple[str, ...], ...]


@dataclass(frozen=True)
class Instance:
    """One primitive instance `P[e1, ...]`: its member name, primitive and bound elements."""

    member: str
    primitive: P.PrimitiveDecl
    elements: tuple[Elem, ...]


@dataclass(frozen=True)
class Piece:
    """A constraint of the program as written: where it must hold and what it says."""

    label: str
    span: Span | None
    formula: Node
    #: 'initial' (instant 0) or 'steps' (0..K-1)
    instants: str
    #: a primitive instance: `action == member` guards the formula, with these bindings
    instance: Instance | None = None


@dataclass
class SourceProgram:
    """Every name of a program and its constraints, read from the parsed modules."""

    modules: list[P.Module]
    scene: Scene | None
    overrides: dict[str, Fraction]
    vars: dict[str, Var] = field(default_factory=dict)
    consts: dict[str, P.ConstDecl] = field(default_factory=dict)
    sets: dict[str, tuple[Elem, ...]] = field(default_factory=dict)
    elements: dict[str, Elem] = field(default_factory=dict)
    #: enum name -> members in order (the members are encoded 0..n-1 in that order)
    enums: dict[str, tuple[str, ...]] = field(default_factory=dict)
    members: dict[str, str] = field(default_factory=dict)
    defs: dict[str, P.DefDecl] = field(default_factory=dict)
    primitives: dict[str, P.PrimitiveDecl] = field(default_factory=dict)
    instances: dict[str, Instance] = field(default_factory=dict)
    scenes: dict[str, Scene | None] = field(default_factory=dict)
    pieces: list[Piece] = field(default_factory=list)

    def set_elements(self, ref: P.SetRef) -> tuple[Elem, ...]:
        """The elements a `SetRef` ranges over, in order."""
        if ref.literal is not None:
            return tuple(self.elements[e] for e in ref.literal)
        name = ".".join(ref.path)
        if name not in self.sets:
            raise CertificationError(f"certification: unknown set `{name}`", ref.span)
        return self.sets[name]


def read_program(modules: list[P.Module], scene: Scene | None = None,
                 overrides: dict[str, Any] | None = None) -> SourceProgram:
    """The names and constraints of `modules` (a file and its imports, as loaded)."""
    prog = SourceProgram(modules, scene, {k: Fraction(v) for k, v in (overrides or {}).items()})
    decls = [d for m in modules for d in m.decls]
    for d in decls:  # sets, enums and the scene first: variables are indexed by them
        if isinstance(d, P.SetDecl):
            elems = tuple(Elem(e) for e in d.elements)
            prog.sets[d.name] = elems
            prog.elements.update((e.name, e) for e in elems)
        elif isinstance(d, P.EnumDecl):
            prog.enums[d.name] = d.members
            prog.members.update((m, d.name) for m in d.members)
        elif isinstance(d, P.SceneDecl) and d.name not in prog.scenes:
            prog.scenes[d.name] = scene
            if scene is not None:
                for field_name in SCENE_SETS:
                    elems = tuple(Elem(item.name, item) for item in getattr(scene, field_name))
                    prog.sets[f"{d.name}.{field_name}"] = elems
                    prog.elements.update((e.name, e) for e in elems)
    for d in decls:
        if isinstance(d, P.VarDecl):
            combos = itertools.product(*(tuple(e.name for e in prog.set_elements(r))
                                         for r in d.index_sets))
            prog.vars[d.name] = Var(d.name, d.type_name, tuple(combos))
        elif isinstance(d, P.ConstDecl):
            prog.consts[d.name] = d
        elif isinstance(d, P.DefDecl):
            prog.defs[d.name] = d
        elif isinstance(d, P.PrimitiveDecl):
            prog.primitives[d.name] = d
            domains = [prog.set_elements(b.set) for b in d.bindings]
            for combo in itertools.product(*domains):
                member = d.name if not combo else f"{d.name}[{', '.join(e.name for e in combo)}]"
                prog.instances[member] = Instance(member, d, tuple(combo))
    if prog.instances:
        prog.enums[ACTION_ENUM] = tuple(prog.instances)
        prog.members.update((m, ACTION_ENUM) for m in prog.instances)
        prog.vars[ACTION] = Var(ACTION, ACTION_ENUM, ((),))
    # the order of the pieces: init lines, spec lines, primitive instances, frames
    inits = [d for d in decls if isinstance(d, P.InitDecl)]
    specs = [d for d in decls if isinstance(d, P.SpecDecl)]
    frames = [d for d in decls if isinstance(d, P.FrameDecl)]
    prog.pieces += [Piece("init", d.span, d.formula, "initial") for d in inits]
    prog.pieces += [Piece(f"spec {i}", d.span, d.formula, "initial")
                    for i, d in enumerate(specs, 1)]
    prog.pieces += [Piece(f"primitive {inst.member}", inst.primitive.span, inst.primitive.body,
                          "steps", inst) for inst in prog.instances.values()]
    prog.pieces += [Piece("frame", d.span, d.formula, "steps") for d in frames]
    return prog
