"""The editor's view of one `.cltl` document: diagnostics from the library's front end, and the
symbol table and expander the other features read.

`Workspace.analyse` parses the text, loads its imports (each library parsed once, kept while
its file is unchanged) and its scene (found by `scene.locate`), and checks it statement by
statement, so that one error does not hide the next: every `spec`, `init`, `frame`, constant,
and primitive is expanded on its own. An error inside an imported library is reported on the
`import` line that brings it in, never in a file the user did not open.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

from ..checks.names import check_definition_names
from ..checks.symbols import SymbolTable, collect
from ..errors import CosmopError, NameError_, SyntaxError_, UsageError
from ..imports import find_import
from ..ir import program as P
from ..ir.nodes import Node
from ..scene.locate import config_consts, locate_scene
from ..scene.model import Scene
from ..source import Source, Span

#: severities, as the protocol numbers them
ERROR, WARNING, INFORMATION, HINT = 1, 2, 3, 4


@dataclass
class Fix:
    """A text edit that a diagnostic's hint names (a code action)."""

    title: str
    start: int
    end: int
    new_text: str


@dataclass
class Diagnostic:
    """One diagnostic of the main document, as character offsets into its text."""

    start: int
    end: int
    message: str
    severity: int = ERROR
    fix: Fix | None = None


@dataclass
class Analysis:
    """What one analysis of a document found."""

    path: Path | None
    source: Source
    module: P.Module | None = None
    #: the main module and its imports, imports first (the order of `passes.load.load_modules`)
    modules: list[P.Module] = field(default_factory=list)
    table: SymbolTable | None = None
    expander: Any = None
    scene: Scene | None = None
    scene_path: Path | None = None
    diagnostics: list[Diagnostic] = field(default_factory=list)


def parse_all(source: Source) -> tuple[P.Module | None, list[CosmopError]]:
    """The module of a source and its syntax errors (every one the parser recovers from).

    The adapter to the parser: `parse_module_all` (statement-wise recovery; the module holds
    the statements that parsed) when this install has it, else the single-error
    `parse_module`."""
    import importlib

    from ..syntax import build

    for where in ("recover", "build"):
        try:
            module = importlib.import_module(f"{__package__.rsplit('.', 1)[0]}.syntax.{where}")
        except ImportError:
            continue
        recovering: Callable[[Source], tuple[P.Module | None, list[CosmopError]]] | None = \
            getattr(module, "parse_module_all", None)
        if recovering is not None:
            return recovering(source)
    try:
        return build.parse_module(source), []
    except CosmopError as e:
        return None, [e]


class Workspace:
    """Open documents, parsed libraries and loaded scenes, shared by every analysis."""

    def __init__(self) -> None:
        #: path -> text of the documents open in the editor (they win over the disk)
        self.open_texts: dict[str, str] = {}
        self._modules: dict[str, tuple[Any, P.Module | None, list[CosmopError]]] = {}
        self._scenes: dict[str, tuple[Any, Scene | None, CosmopError | None]] = {}
        #: the editor's settings: `scene` (a path) and `const` (name -> number)
        self.settings: dict[str, Any] = {}
        #: checks of primitives: key -> (the objects the key names, kept alive; the errors)
        self._primitive_checks: dict[tuple[Any, ...], tuple[list[Any], list[CosmopError]]] = {}

    # ---- caches ----
    def library(self, path: Path) -> tuple[P.Module | None, list[CosmopError]]:
        """The parse of a library file, kept while the file (or its open text) is unchanged."""
        key = str(path.resolve())
        text = self.open_texts.get(key)
        stamp: Any = ("open", text) if text is not None else _stamp(path)
        cached = self._modules.get(key)
        if cached is not None and cached[0] == stamp:
            return cached[1], cached[2]
        try:
            source = Source(str(path), text) if text is not None else Source.from_file(path)
            module, errors = parse_all(source)
        except CosmopError as e:
            module, errors = None, [e]
        self._modules[key] = (stamp, module, errors)
        return module, errors

    def scene(self, path: Path) -> tuple[Scene | None, CosmopError | None]:
        """A scene file, loaded once while it is unchanged."""
        from ..scene.load import load_scene

        key = str(path.resolve())
        stamp = _stamp(path)
        cached = self._scenes.get(key)
        if cached is not None and cached[0] == stamp:
            return cached[1], cached[2]
        try:
            scene, error = load_scene(path), None
        except CosmopError as e:
            scene, error = None, e
        self._scenes[key] = (stamp, scene, error)
        return scene, error

    # ---- analysis ----
    def analyse(self, path: Path | None, text: str) -> Analysis:
        """Diagnose a document (its path names it and places its imports, scene, config)."""
        from ..deep import run_deep

        return run_deep(self._analyse, path, text)

    def _analyse(self, path: Path | None, text: str) -> Analysis:
        source = Source(str(path) if path is not None else "<untitled>", text)
        result = Analysis(path, source)
        report = _Reporter(result)
        module, errors = parse_all(source)
        for e in errors:
            report.error(e)
        if module is None:
            return result
        result.module = module
        modules = self._load_imports(module, report)
        result.modules = modules
        scene = self._find_scene(result, modules, report)
        if errors:
            # the statements that parsed are checked, but a use of a name that a statement
            # which did not parse declares is not reported: it is the syntax error's echo
            report.lost_names = _declared_in_text(text) - {
                n for m in modules for n in _declarations([m])}
        try:
            table = collect(modules, scene)
        except CosmopError as e:
            if not (result.scene is None and isinstance(e, UsageError) and "--scene" in e.message):
                report.error(e)  # (a missing scene is reported once, on the `scene` line)
            return result
        result.table = table
        self._check(result, table, report)
        return result

    def _load_imports(self, module: P.Module, report: _Reporter) -> list[P.Module]:
        """The main module's imports, depth first, each once, then the main module."""
        modules: list[P.Module] = []
        seen: set[str] = set()
        if module.source.name != "<untitled>":
            seen.add(str(Path(module.source.name).resolve()))

        def visit(mod: P.Module, via: P.ImportDecl | None) -> None:
            for decl in mod.decls:
                if not isinstance(decl, P.ImportDecl):
                    continue
                entry = via or decl
                try:
                    where = find_import(decl.name, mod.source, decl.span)
                except CosmopError as e:
                    report.error(e, entry)
                    continue
                key = str(where.resolve())
                if key in seen:
                    continue
                seen.add(key)
                lib, errors = self.library(where)
                for e in errors:
                    report.error(e, entry)
                if lib is not None:
                    visit(lib, entry)
                    modules.append(lib)

        visit(module, None)
        modules.append(module)
        return modules

    def _find_scene(self, result: Analysis, modules: list[P.Module], report: _Reporter
                    ) -> Scene | None:
        scene_decls = [d for m in modules for d in m.decls if isinstance(d, P.SceneDecl)]
        if not scene_decls:
            return None
        where = _scene_line(result, scene_decls)
        given = self.settings.get("scene")
        try:
            found = locate_scene(result.path, result.source.text,
                                 Path(given).expanduser() if given else None)
        except CosmopError as e:
            report.at(where, f"{e.path}: {e.message}" if e.path else e.message)
            return None
        if found is None:
            name = scene_decls[0].name
            report.at(where, f"no scene file for `{name}`: the checks that need the scene are "
                      "skipped", INFORMATION,
                      hint="add a `// scene: scene.toml` comment, a cosmop.toml beside this "
                      "file with `scene = \"scene.toml\"`, or the editor setting cosmop.scene")
            return None
        scene, error = self.scene(found.path)
        if error is not None:
            report.error(error, None, where)
            return None
        result.scene, result.scene_path = scene, found.path
        return scene

    def _check(self, result: Analysis, table: SymbolTable, report: _Reporter) -> None:
        """The checks of `passes.load.load_program`, one statement at a time."""
        from ..passes.expand import Expander
        from ..passes.load import check_bound
        from ..passes.primitives import declare_actions, instance_name, primitive_instances

        declare_actions(table)
        overrides: dict[str, Fraction] = {}
        try:
            wanted = {**config_consts(result.path), **_numbers(self.settings.get("const"))}
        except CosmopError as e:
            report.error(e)
            wanted = {}
        for name, value in wanted.items():
            if name in table.consts:
                overrides[name] = value
        expander = Expander(table, overrides)
        result.expander = expander
        no_scene = result.scene is None
        report.skip_scene = no_scene
        report.guard(lambda: check_definition_names(table))
        for name, decl in table.consts.items():
            report.guard(lambda n=name, d=decl: expander.named_constant(n, d.span))
        for decl in table.inits:
            report.guard(lambda d=decl: expander.formula(d.formula, {}, "in `init`"))
        for decl in table.specs:
            report.guard(lambda d=decl: expander.formula(d.formula, {}, "as a spec"))
        declared = _declarations(result.modules)
        for prim in table.primitives:
            def expand(p: P.PrimitiveDecl = prim) -> None:
                for combo in primitive_instances(table, p):
                    env = {b.name: expander.element(e) for b, e in zip(p.bindings, combo)}
                    instance_name(p, combo)
                    expander.formula(p.body, env, f"as the body of primitive `{p.name}`")
            # a primitive whose statement and every declaration it reaches are unchanged (a
            # library's, while the user edits the spec) was checked before: its answer holds
            key, keep = _primitive_key(prim, declared, result.scene, overrides)
            cached = self._primitive_checks.get(key)
            if cached is not None:
                for e in cached[1]:
                    report.error(e)
                continue
            errors: list[CosmopError] = []
            try:
                expand()
            except CosmopError as e:
                if not (report.skip_scene and isinstance(e, UsageError)):
                    errors.append(e)
                    report.error(e)
            if len(self._primitive_checks) > 2000:
                self._primitive_checks.clear()
            self._primitive_checks[key] = (keep, errors)
        for decl in table.frames:
            report.guard(lambda d=decl: expander.formula(d.formula, {}, "in `frame`"))
        if table.bound is not None:
            bound = table.bound
            report.guard(lambda: check_bound(expander.constant(bound.value, "the bound"),
                                             bound.value.span))


class _Reporter:
    """Turns errors into diagnostics of the main document (imports: on the import line)."""

    def __init__(self, result: Analysis) -> None:
        self.result = result
        self.main = result.source
        self.skip_scene = False
        #: names declared by statements that did not parse: their "unknown" errors are dropped
        self.lost_names: set[str] = set()
        self._seen: set[tuple[int, int, str]] = set()

    def guard(self, step: Callable[[], Any]) -> None:
        try:
            step()
        except CosmopError as e:
            if self.skip_scene and isinstance(e, UsageError) and "--scene" in e.message:
                return  # the missing scene is reported once, on the `scene` line
            unknown = _UNKNOWN.match(e.message)
            if isinstance(e, NameError_) and unknown and unknown[1] in self.lost_names:
                return
            self.error(e)

    def error(self, e: CosmopError, via: P.ImportDecl | None = None,
              where: tuple[int, int] | None = None) -> None:
        span = e.spans[0] if e.spans else None
        message = e.message + (f" (hint: {e.hint})" if e.hint else "")
        if span is not None and span.source is self.main:
            self.add(Diagnostic(span.start, max(span.end, span.start + 1), message,
                                fix=_fix_for(e, span, self.main.text)))
            return
        if span is not None and via is None:
            via = self._import_of(span.source)
        if via is not None:
            where = (via.span.start, via.span.end)
            origin = span.location() if span is not None else (e.path or "the library")
            message = f"in the imported library `{via.name}`: {origin}: {message}"
        elif span is None and e.path is not None and where is not None:
            message = f"{e.path}: {message}"
        if where is None:
            where = (0, 0)
        self.add(Diagnostic(where[0], where[1], message))

    def at(self, where: tuple[int, int], message: str, severity: int = ERROR,
           hint: str | None = None) -> None:
        self.add(Diagnostic(where[0], where[1], message + (f" (hint: {hint})" if hint else ""),
                            severity))

    def add(self, d: Diagnostic) -> None:
        key = (d.start, d.end, d.message)
        if key not in self._seen:
            self._seen.add(key)
            self.result.diagnostics.append(d)

    def _import_of(self, source: Source) -> P.ImportDecl | None:
        """The import line of the main module through which `source` was loaded."""
        module = self.result.module
        if module is None:
            return None
        imports = [d for d in module.decls if isinstance(d, P.ImportDecl)]
        name = Path(source.name).stem
        for d in imports:
            if d.name == name:
                return d
        return imports[0] if imports else None


_UNKNOWN = re.compile(r"unknown (?:name|definition|set|type) `([^`]+)`")
_DECLARED = re.compile(r"\b(?:var|const|def|primitive|set|enum|scene)\s+([A-Za-z_][A-Za-z0-9_]*)"
                       r"(?:[^{\n]*\{([^}]*)\})?")


def _declared_in_text(text: str) -> set[str]:
    """The names the statements of a text declare, read from the text (it may not parse)."""
    out = set()
    for m in _DECLARED.finditer(text):
        out.add(m[1])
        if m[2]:
            out.update(w for w in re.findall(r"[A-Za-z_][A-Za-z0-9_]*", m[2]))
    return out


def _declarations(modules: list[P.Module]) -> dict[str, Any]:
    """Every global name of the modules -> the statement that declares it."""
    out: dict[str, Any] = {}
    for module in modules:
        for d in module.decls:
            names = [getattr(d, "name", None)]
            if isinstance(d, P.SetDecl):
                names.extend(d.elements)
            elif isinstance(d, P.EnumDecl):
                names.extend(d.members)
            for name in names:
                if name is not None:
                    out.setdefault(name, d)
    return out


def _primitive_key(prim: P.PrimitiveDecl, declared: dict[str, Any], scene: Scene | None,
                   overrides: dict[str, Fraction]) -> tuple[tuple[Any, ...], list[Any]]:
    """What the check of a primitive depends on: its statement, the statements of every name
    its body reaches (through definitions and constants), the scene and the overrides. By
    identity: a statement parsed again is a new object. The objects are returned to be kept
    alive with the answer, so that no identity is reused."""
    reached: dict[str, Any] = {}
    stack: list[Node] = [prim.body]
    while stack:
        node = stack.pop()
        if node.op in ("name", "call") and isinstance(node.attr, str) and node.attr not in reached:
            decl = declared.get(node.attr)
            reached[node.attr] = decl
            if isinstance(decl, P.DefDecl):
                stack.append(decl.body)
            elif isinstance(decl, P.ConstDecl):
                stack.append(decl.value)
            elif isinstance(decl, P.VarDecl):  # its type and index sets
                stack.extend(Node("name", (), n) for n in (
                    decl.type_name, *(r.path[0] for r in decl.index_sets if r.path)))
        stack.extend(node.args)
    keep = [prim, scene, *reached.values()]
    key = (id(prim), id(scene), tuple(sorted(overrides.items())),
           tuple(sorted((n, id(d)) for n, d in reached.items())))
    return key, keep


def _scene_line(result: Analysis, scene_decls: list[P.SceneDecl]) -> tuple[int, int]:
    """Where a scene diagnostic goes: the main file's `scene` line, else the import bringing
    one, else the first line."""
    main = result.source
    for d in scene_decls:
        if d.span.source is main:
            line_start = main.text.rfind("\n", 0, d.span.start) + 1
            return line_start, d.span.end
    module = result.module
    if module is not None:
        for d in module.decls:
            if isinstance(d, P.ImportDecl):
                return d.span.start, d.span.end
    return 0, 0


_DID_YOU_MEAN = re.compile(r"did you mean `([A-Za-z_][A-Za-z0-9_.]*)`\?")


def _fix_for(e: CosmopError, span: Span, text: str) -> Fix | None:
    """The edit a hint names: `did you mean x?`, `&&` and `||`, `p == true`."""
    found = _DID_YOU_MEAN.search(e.message)
    if found and isinstance(e, NameError_):
        return Fix(f"Change to `{found[1]}`", span.start, span.end, found[1])
    if isinstance(e, SyntaxError_):
        for start in (span.start, span.start - 1):
            pair = text[max(start, 0):start + 2]
            if start >= 0 and pair in ("&&", "||"):
                return Fix(f"Change `{pair}` to `{pair[0]}`", start, start + 2, pair[0])
    if "cannot be compared with" in e.message:
        return _boolean_comparison_fix(span, text)
    return None


_BOOL_COMPARISON = re.compile(
    r"(?P<lhs>!?[A-Za-z_][A-Za-z0-9_]*(?:\[[^\]\n]*\])?)\s*(?P<op>==|!=)\s*(?P<lit>true|false)\b"
    r"|(?P<lit2>true|false)\s*(?P<op2>==|!=)\s*(?P<rhs>!?[A-Za-z_][A-Za-z0-9_]*"
    r"(?:\[[^\]\n]*\])?)")


def _boolean_comparison_fix(span: Span, text: str) -> Fix | None:
    """`p == true` -> `p`, `p == false` -> `!p` (and `!=` the other way), around `span`."""
    line_start = text.rfind("\n", 0, span.start) + 1
    line_end = text.find("\n", span.start)
    line_end = len(text) if line_end < 0 else line_end
    for m in _BOOL_COMPARISON.finditer(text, line_start, line_end):
        if not (m.start() <= span.start < m.end()):
            continue
        name = m["lhs"] or m["rhs"]
        literal = m["lit"] or m["lit2"]
        op = m["op"] or m["op2"]
        keep = (literal == "true") == (op == "==")
        new = name if keep else (name[1:] if name.startswith("!") else f"!{name}")
        return Fix(f"Change to `{new}`", m.start(), m.end(), new)
    return None


def _numbers(table: Any) -> dict[str, Fraction]:
    from ..syntax.numbers import parse_exact

    out = {}
    if isinstance(table, dict):
        for name, value in table.items():
            try:
                out[str(name)] = parse_exact(str(value))
            except ValueError:
                continue
    return out


def _stamp(path: Path) -> Any:
    try:
        st = os.stat(path)
    except OSError:
        return None
    return (st.st_mtime_ns, st.st_size)
