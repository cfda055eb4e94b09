"""Every name of a set of modules: where each is declared and where it is used.

A name occurrence resolves to a global declaration (vars, consts, sets and their elements,
enums and their members, defs, primitives, scenes share one namespace) or to a local binding
(a def's parameter, a quantifier's or a primitive's variable), following the scopes of
docs/language.md §3. Go to definition, find references, rename and hover read this.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..ir import program as P
from ..ir.nodes import Node

_BUILTINS = frozenset({"min", "max", "abs", "ite"})

#: a resolved name: ("global", name) or ("local", file, offset of the binding)
Target = tuple[str, str, int] | tuple[str, str]


@dataclass(frozen=True)
class Occurrence:
    """One appearance of a name in a file: its [start, end) and what it resolves to."""

    name: str
    file: str
    start: int
    end: int
    target: Target
    is_declaration: bool = False


@dataclass(frozen=True)
class Declaration:
    """Where a global name is declared, what kind of thing it is, and its statement."""

    name: str
    kind: str
    file: str
    start: int
    end: int
    decl: P.Decl


@dataclass
class NameIndex:
    """Occurrences by file, and the global declarations."""

    occurrences: dict[str, list[Occurrence]] = field(default_factory=dict)
    declarations: dict[str, Declaration] = field(default_factory=dict)
    #: local binding targets -> the binder's kind ('parameter', 'quantified', 'primitive index')
    locals: dict[Target, str] = field(default_factory=dict)

    def at(self, file: str, offset: int) -> Occurrence | None:
        """The occurrence under `offset` (or ending at it) in `file`."""
        best = None
        for occ in self.occurrences.get(file, ()):
            if occ.start <= offset < occ.end:
                return occ
            if occ.end == offset:
                best = occ
        return best

    def of(self, target: Target) -> list[Occurrence]:
        return [o for occs in self.occurrences.values() for o in occs if o.target == target]


def build_index(modules: list[P.Module]) -> NameIndex:
    """The name index of modules (a program's imports and main module)."""
    index = NameIndex()
    for module in modules:
        _Indexer(index, module).run()
    return index


class _Indexer:
    def __init__(self, index: NameIndex, module: P.Module) -> None:
        self.index = index
        self.module = module
        self.file = module.source.name
        self.occs = index.occurrences.setdefault(self.file, [])

    def declare(self, name: str, start: int, end: int, kind: str, decl: P.Decl) -> None:
        self.index.declarations.setdefault(name, Declaration(name, kind, self.file, start, end,
                                                             decl))
        self.occs.append(Occurrence(name, self.file, start, end, ("global", name), True))

    def use(self, name: str, start: int, target: Target | None = None) -> None:
        self.occs.append(Occurrence(name, self.file, start, start + len(name),
                                    target or ("global", name)))

    def bind(self, name: str, start: int, kind: str) -> Target:
        target: Target = ("local", self.file, start)
        self.index.locals[target] = kind
        self.occs.append(Occurrence(name, self.file, start, start + len(name), target, True))
        return target

    def set_ref(self, ref: P.SetRef, scope: dict[str, Target]) -> None:
        if ref.literal is not None:
            for elem, span in zip(ref.literal, ref.literal_spans):
                self.use(elem, span.start, scope.get(elem))
        elif ref.path:
            self.use(ref.path[0], ref.span.start, scope.get(ref.path[0]))

    def run(self) -> None:
        for decl in self.module.decls:
            self.decl(decl)

    def decl(self, decl: P.Decl) -> None:
        if isinstance(decl, P.VarDecl):
            self.declare(decl.name, decl.span.start, decl.span.end, "variable", decl)
            for ref in decl.index_sets:
                self.set_ref(ref, {})
            if decl.type_name not in ("bool", "int", "real"):
                self.use(decl.type_name, decl.type_span.start)
        elif isinstance(decl, P.ConstDecl):
            self.declare(decl.name, decl.span.start, decl.span.end, "constant", decl)
            self.formula(decl.value, {})
        elif isinstance(decl, P.SetDecl):
            self.declare(decl.name, decl.span.start, decl.span.end, "set", decl)
            for elem, span in zip(decl.elements, decl.element_spans):
                self.declare(elem, span.start, span.end, "set element", decl)
        elif isinstance(decl, P.EnumDecl):
            self.declare(decl.name, decl.span.start, decl.span.end, "enum", decl)
            for member, span in zip(decl.members, decl.member_spans):
                self.declare(member, span.start, span.end, "enum member", decl)
        elif isinstance(decl, P.DefDecl):
            self.declare(decl.name, decl.span.start, decl.span.end, "definition", decl)
            scope = {p: self.bind(p, s.start, "parameter")
                     for p, s in zip(decl.params or (), decl.param_spans)}
            self.formula(decl.body, scope)
        elif isinstance(decl, P.PrimitiveDecl):
            self.declare(decl.name, decl.span.start, decl.span.end, "primitive", decl)
            scope: dict[str, Target] = {}
            for b in decl.bindings:
                self.set_ref(b.set, {})
                scope[b.name] = self.bind(b.name, b.name_span.start, "primitive index")
            self.formula(decl.body, scope)
        elif isinstance(decl, P.SceneDecl):
            self.declare(decl.name, decl.span.start, decl.span.end, "scene", decl)
        elif isinstance(decl, P.PropertyDecl):
            self.declare(decl.name, decl.span.start, decl.span.end, "property", decl)
            self.formula(decl.formula, {})
        elif isinstance(decl, (P.SpecDecl, P.FrameDecl, P.InitDecl)):
            self.formula(decl.formula, {})
        elif isinstance(decl, P.BoundDecl):
            self.formula(decl.value, {})

    def formula(self, root: Node, scope: dict[str, Target]) -> None:
        stack: list[tuple[Node, dict[str, Target]]] = [(root, scope)]
        while stack:
            node, env = stack.pop()
            span = node.span
            if node.op == "name" and span is not None:
                self.use(node.attr, span.start, env.get(node.attr))
            elif node.op == "call" and span is not None and node.attr not in _BUILTINS:
                self.use(node.attr, span.start)
            if node.op in ("forall", "exists"):
                inner = dict(env)
                for b in node.attr:
                    self.set_ref(b.set, env)
                    inner[b.name] = self.bind(b.name, b.name_span.start, "quantified")
                env = inner
            if node.op == "field":
                stack.append((node.args[0], env))
                continue
            stack.extend((a, env) for a in node.args)
