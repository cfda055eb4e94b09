"""Collecting declarations into one `SymbolTable`: duplicates, enums, sets, imports, scenes.

Variables, constants, sets and their elements, enums and their members, definitions, primitives
and scenes share one namespace. Imports are resolved in the bundled `stdlib/` first, then next
to the importing file; each imported file keeps its own `Source`, so errors name it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import NameError_, UsageError
from ..ir import program as P
from ..ir.types import BASE_TYPES, Type, enum_type
from ..scene.model import Scene
from ..source import Span


@dataclass
class VarInfo:
    """A declared state variable; `index_sets` holds the element names of each index."""

    name: str
    type: Type
    span: Span
    index_sets: tuple[tuple[str, ...], ...] = ()
    index_set_names: tuple[str, ...] = ()

    def instances(self) -> list[tuple[str, ...]]:
        """Every index tuple of this variable (one empty tuple for a scalar)."""
        combos: list[tuple[str, ...]] = [()]
        for elems in self.index_sets:
            combos = [c + (e,) for c in combos for e in elems]
        return combos


@dataclass
class SetInfo:
    name: str
    elements: tuple[str, ...]
    span: Span
    #: scene records of the elements (obstacles, doors, objects), when the set comes from a scene
    records: dict[str, Any] = field(default_factory=dict)


@dataclass
class EnumInfo:
    name: str
    members: tuple[str, ...]
    span: Span


@dataclass
class SymbolTable:
    """Everything a program declares, by name, plus its spec lines in order."""

    vars: dict[str, VarInfo] = field(default_factory=dict)
    consts: dict[str, P.ConstDecl] = field(default_factory=dict)
    sets: dict[str, SetInfo] = field(default_factory=dict)
    #: element name -> the set that declares it
    elements: dict[str, str] = field(default_factory=dict)
    enums: dict[str, EnumInfo] = field(default_factory=dict)
    #: member name -> enum name
    members: dict[str, str] = field(default_factory=dict)
    defs: dict[str, P.DefDecl] = field(default_factory=dict)
    primitives: list[P.PrimitiveDecl] = field(default_factory=list)
    frames: list[P.FrameDecl] = field(default_factory=list)
    inits: list[P.InitDecl] = field(default_factory=list)
    specs: list[P.SpecDecl] = field(default_factory=list)
    #: `property NAME := φ` statements, in order (names of their own: they name reports)
    properties: list[P.PropertyDecl] = field(default_factory=list)
    bound: P.BoundDecl | None = None
    #: the `semantics` statements (agreeing ones may repeat across imports), the first kept
    semantics: P.SemanticsDecl | None = None
    scenes: dict[str, tuple[P.SceneDecl, Scene | None]] = field(default_factory=dict)
    #: scene name -> where the user's own file asks for it: its `scene` line, else the `import`
    #: that brings in the library declaring it (errors about a missing scene point there)
    scene_requests: dict[str, Span] = field(default_factory=dict)
    _where: dict[str, Span] = field(default_factory=dict)

    def declare(self, name: str, span: Span, what: str) -> None:
        prev = self._where.get(name)
        if prev is not None:
            raise NameError_(
                f"`{name}` is already declared (as {self._kind(name)}); {what} needs a new name",
                [span, prev],
            )
        self._where[name] = span

    def _kind(self, name: str) -> str:
        for kind, table in (
            ("a variable", self.vars), ("a constant", self.consts), ("a set", self.sets),
            ("a set element", self.elements), ("an enum", self.enums),
            ("an enum member", self.members), ("a definition", self.defs),
            ("a scene", self.scenes),
        ):
            if name in table:
                return kind
        if any(p.name == name for p in self.primitives):
            return "a primitive"
        return "something else"

    def where(self, name: str) -> Span | None:
        return self._where.get(name)

    def missing_scene(self, name: str, used: Span) -> UsageError:
        """The error for a use (at `used`) of the scene `name` when no scene file was given,
        located in the user's file, never inside an installed library."""
        span = self.scene_requests.get(name)
        spans = [span] if span is not None else [used]
        if span is not None and used.source is span.source and used.start != span.start:
            spans.append(used)
        return UsageError(f"this spec uses the scene `{name}`: pass one with --scene FILE",
                          spans)

    def all_names(self) -> list[str]:
        return list(self._where)


def collect(
    modules: list[P.Module], scenes: dict[str, Scene] | Scene | None = None
) -> SymbolTable:
    """Build the symbol table of a main module and its imports (already loaded, in order)."""
    table = SymbolTable()
    pending_vars: list[P.VarDecl] = []
    for module in modules:
        for decl in module.decls:
            _collect_decl(table, decl, pending_vars, scenes)
    if modules:
        table.scene_requests = _scene_requests(modules)
    for decl in pending_vars:
        _declare_var(table, decl)
    return table


def _scene_requests(modules: list[P.Module]) -> dict[str, Span]:
    """Where the main module (loaded last) asks for each scene: `scene NAME` if it says so,
    else the first of its imports whose library declares NAME, directly or by its imports."""
    by_name = {Path(m.source.name).stem: m for m in modules[:-1]}

    def declared(module: P.Module, seen: set[str]) -> set[str]:
        names = {d.name for d in module.decls if isinstance(d, P.SceneDecl)}
        for d in module.decls:
            if isinstance(d, P.ImportDecl) and d.name in by_name and d.name not in seen:
                seen.add(d.name)
                names |= declared(by_name[d.name], seen)
        return names

    main = modules[-1]
    requests: dict[str, Span] = {}
    for decl in main.decls:
        if isinstance(decl, P.SceneDecl):
            requests.setdefault(decl.name, decl.span)
    for decl in main.decls:
        if isinstance(decl, P.ImportDecl) and decl.name in by_name:
            for name in declared(by_name[decl.name], {decl.name}):
                requests.setdefault(name, decl.span)
    return requests


def _collect_decl(
    table: SymbolTable, decl: P.Decl, pending_vars: list[P.VarDecl], scenes: Any
) -> None:
    if isinstance(decl, P.VarDecl):
        table.declare(decl.name, decl.span, "this variable")
        pending_vars.append(decl)
        table.vars[decl.name] = VarInfo(decl.name, None, decl.span)  # type: ignore[arg-type]  # typed once all are known
    elif isinstance(decl, P.ConstDecl):
        table.declare(decl.name, decl.span, "this constant")
        table.consts[decl.name] = decl
    elif isinstance(decl, P.SetDecl):
        table.declare(decl.name, decl.span, "this set")
        seen: dict[str, Span] = {}
        for elem, espan in zip(decl.elements, decl.element_spans):
            if elem in seen:
                raise NameError_(f"`{elem}` appears twice in set `{decl.name}`", [espan, seen[elem]])
            seen[elem] = espan
            table.declare(elem, espan, "this set element")
            table.elements[elem] = decl.name
        table.sets[decl.name] = SetInfo(decl.name, decl.elements, decl.span)
    elif isinstance(decl, P.EnumDecl):
        table.declare(decl.name, decl.span, "this enum")
        for member, mspan in zip(decl.members, decl.member_spans):
            table.declare(member, mspan, "this enum member")
            table.members[member] = decl.name
        table.enums[decl.name] = EnumInfo(decl.name, decl.members, decl.span)
    elif isinstance(decl, P.DefDecl):
        table.declare(decl.name, decl.span, "this definition")
        if decl.params:
            seen_p: dict[str, Span] = {}
            for p, ps in zip(decl.params, decl.param_spans):
                if p in seen_p:
                    raise NameError_(f"parameter `{p}` appears twice", [ps, seen_p[p]])
                seen_p[p] = ps
        table.defs[decl.name] = decl
    elif isinstance(decl, P.SpecDecl):
        table.specs.append(decl)
    elif isinstance(decl, P.BoundDecl):
        if table.bound is not None:
            raise NameError_("a second `bound`; a file may give one default bound",
                             [decl.span, table.bound.span])
        table.bound = decl
    elif isinstance(decl, P.SemanticsDecl):
        if table.semantics is not None and table.semantics.kind != decl.kind:
            first = table.semantics
            raise NameError_(
                f"`semantics {decl.kind}` conflicts with `semantics {first.kind}` at "
                f"{first.span.location()}; a program is read over one kind of trace",
                [decl.span, first.span])
        if table.semantics is None:
            table.semantics = decl
    elif isinstance(decl, P.PrimitiveDecl):
        if any(p.name == decl.name for p in table.primitives):
            prev = next(p for p in table.primitives if p.name == decl.name)
            raise NameError_(f"primitive `{decl.name}` is already declared", [decl.span, prev.span])
        table.declare(decl.name, decl.span, "this primitive")
        table.primitives.append(decl)
    elif isinstance(decl, P.FrameDecl):
        table.frames.append(decl)
    elif isinstance(decl, P.InitDecl):
        table.inits.append(decl)
    elif isinstance(decl, P.SceneDecl):
        if decl.name in table.scenes:
            return  # the same scene declared by the spec and by a library it imports
        table.declare(decl.name, decl.span, "this scene")
        scene = scenes.get(decl.name) if isinstance(scenes, dict) else scenes
        table.scenes[decl.name] = (decl, scene)
        if scene is not None:
            _declare_scene_sets(table, decl, scene)
    elif isinstance(decl, P.PropertyDecl):
        prev_p = next((d for d in table.properties if d.name == decl.name), None)
        if prev_p is not None:
            raise NameError_(f"property `{decl.name}` is already declared; a property needs a "
                             "new name", [decl.span, prev_p.span])
        table.properties.append(decl)
    elif isinstance(decl, P.ImportDecl):
        pass  # resolved before collection


def _declare_scene_sets(table: SymbolTable, decl: P.SceneDecl, scene: Scene) -> None:
    for field_name, items in (
        ("obstacles", scene.obstacles), ("doors", scene.doors), ("objects", scene.objects)
    ):
        set_name = f"{decl.name}.{field_name}"
        records = {}
        for item in items:
            table.declare(item.name, decl.span, f"scene element `{item.name}`")
            table.elements[item.name] = set_name
            records[item.name] = item
        table.sets[set_name] = SetInfo(set_name, tuple(records), decl.span, records)


def _declare_var(table: SymbolTable, decl: P.VarDecl) -> None:
    if decl.type_name in BASE_TYPES:
        vtype = BASE_TYPES[decl.type_name]
    elif decl.type_name in table.enums:
        vtype = enum_type(decl.type_name)
    else:
        raise NameError_(
            f"unknown type `{decl.type_name}`; expected bool, int, real or an enum",
            decl.type_span,
        )
    sets: list[tuple[str, ...]] = []
    names: list[str] = []
    for ref in decl.index_sets:
        info = resolve_set(table, ref)
        sets.append(info.elements)
        names.append(info.name)
    table.vars[decl.name] = VarInfo(decl.name, vtype, decl.span, tuple(sets), tuple(names))


def resolve_set(table: SymbolTable, ref: P.SetRef) -> SetInfo:
    """The set a `SetRef` names (`Objects`, `world.doors`) or a literal `{a, b}`."""
    if ref.literal is not None:
        for elem, espan in zip(ref.literal, ref.literal_spans):
            if elem not in table.elements:
                raise NameError_(f"`{elem}` is not an element of any set", espan)
        return SetInfo("{" + ", ".join(ref.literal) + "}", ref.literal, ref.span)
    name = ".".join(ref.path)
    info = table.sets.get(name)
    if info is not None:
        return info
    head = ref.path[0]
    if head in table.scenes and table.scenes[head][1] is None:
        raise table.missing_scene(head, ref.span)
    if head in table.scenes:
        raise NameError_(
            f"`{name}` is not a set of the scene; the scene's sets are "
            f"{head}.obstacles, {head}.doors and {head}.objects", ref.span,
        )
    raise NameError_(f"unknown set `{name}`{_suggest(name, list(table.sets))}", ref.span)


def _suggest(name: str, candidates: list[str]) -> str:
    import difflib

    close = difflib.get_close_matches(name, candidates, n=1)
    return f"; did you mean `{close[0]}`?" if close else ""


def suggest(name: str, candidates: list[str]) -> str:
    """`; did you mean `x`?` when a candidate is close to `name`, else an empty string."""
    return _suggest(name, candidates)
