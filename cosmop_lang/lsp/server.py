"""`cosmopc lsp`: the language server (pygls), over stdio or TCP.

Diagnostics on open, change and save; hover; go to definition; references; completion;
document symbols; rename (in the file and its importers in the workspace); formatting (the
formatter of `cosmop_lang.format`); quick fixes for hints that name one; and the command
`cosmop.solve`, which solves the document and writes its trace (and plan) to a JSON file.
Settings (initializationOptions, or `cosmop` in workspace/didChangeConfiguration): `scene`
(a path) and `const` (name -> number).
"""

from __future__ import annotations

import dataclasses
import json
import re
import tempfile
import threading
from pathlib import Path
from typing import Any

from lsprotocol import types as T
from pygls.exceptions import JsonRpcException
from pygls.lsp.server import LanguageServer
from pygls.protocol import LanguageServerProtocol
from pygls.uris import from_fs_path, to_fs_path

from ..errors import CosmopError
from ..ir import program as P
from .analysis import Analysis, Workspace
from .features import completions, hover
from .index import NameIndex, build_index
from .positions import LineIndex

SOLVE_COMMAND = "cosmop.solve"
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_KINDS = {"keyword": T.CompletionItemKind.Keyword, "variable": T.CompletionItemKind.Variable,
          "constant": T.CompletionItemKind.Constant, "set": T.CompletionItemKind.Struct,
          "element": T.CompletionItemKind.EnumMember, "enum": T.CompletionItemKind.Enum,
          "function": T.CompletionItemKind.Function, "module": T.CompletionItemKind.Module,
          "field": T.CompletionItemKind.Field}


class Refused(JsonRpcException):
    """A request the server declines (a bad new name, a document it cannot read): an error
    response of the LSP kind RequestFailed with the reason, and no traceback on stderr."""

    CODE = -32803


class _Protocol(LanguageServerProtocol):
    """pygls' protocol, answering a request whose params do not fit the protocol with an
    error response (pygls only logs it, and the client would wait for ever), and a `Refused`
    request with its reason only (pygls logs every error response with a traceback)."""

    def _send_handler_result(self, future: Any, *, msg_id: Any) -> None:
        error = None if future.cancelled() else future.exception()
        if isinstance(error, Refused):
            self._request_futures.pop(msg_id, None)
            self._send_response(msg_id, error=error.to_response_error())
            return
        super()._send_handler_result(future, msg_id=msg_id)

    def structure_message(self, data: dict[str, Any]) -> Any:
        try:
            return super().structure_message(data)
        except JsonRpcException as e:
            if "id" in data and "method" in data:
                self._send_response(data["id"], error=e.to_response_error())
            return _Ignored()


class _Ignored:
    """A message already answered: pygls' handler logs its unknown version and drops it."""

    jsonrpc = "ignored"


class CosmopServer(LanguageServer):
    """The server, its workspace caches and the last analysis of every open document."""

    _reporting = threading.local()

    def report_server_error(self, error: Exception, source: Any) -> None:
        """pygls's report (a `window/showMessage` to the client), but never from inside itself:
        when the client has closed the stream (a worker thread answering after `exit`), sending
        the report fails and is reported again, without end, each failure logged to stderr, and
        the server cannot finish shutting down."""
        if getattr(self._reporting, "active", False):
            return
        self._reporting.active = True
        try:
            super().report_server_error(error, source)
        finally:
            self._reporting.active = False

    def __init__(self) -> None:
        from importlib.metadata import PackageNotFoundError, version

        try:
            release = version("cosmop-lang")
        except PackageNotFoundError:
            release = "0"
        super().__init__("cosmop-lsp", release,
                         text_document_sync_kind=T.TextDocumentSyncKind.Incremental,
                         protocol_cls=_Protocol)
        self.cosmop = Workspace()
        self.analyses: dict[str, tuple[Analysis, NameIndex]] = {}
        #: the last analysis of each document that got as far as a symbol table
        self.good: dict[str, Analysis] = {}

    # ---- documents ----
    def text_of(self, uri: str) -> str:
        try:
            return self.workspace.get_text_document(uri).source
        except (OSError, UnicodeDecodeError) as e:  # neither open nor a readable file
            raise Refused(f"{uri} is not open and cannot be read: "
                          f"{getattr(e, 'strerror', None) or e}") from None

    def analyse(self, uri: str) -> tuple[Analysis, NameIndex]:
        """Analyse a document and publish its diagnostics; the last good index is kept while
        the text does not parse."""
        text = self.text_of(uri)
        path = _path(uri)
        if path is not None:
            self.cosmop.open_texts[str(path.resolve())] = text
        try:
            analysis = self.cosmop.analyse(path, text)
        except Exception as e:  # noqa: BLE001 - a bug must not take the server down
            from ..lsp.analysis import Diagnostic
            from ..source import Source

            analysis = Analysis(path, Source(str(path), text), diagnostics=[Diagnostic(
                0, 0, f"internal error: {type(e).__name__}: {e} (this is a bug in cosmop-lang; "
                "please report it with this file)")])
        if analysis.module is not None:
            index = build_index(analysis.modules)
        else:
            previous = self.analyses.get(uri)
            index = previous[1] if previous else NameIndex()
        self.analyses[uri] = (analysis, index)
        if analysis.table is not None:
            self.good[uri] = analysis
        lines = self.line_index(text)
        diagnostics = []
        for d in analysis.diagnostics:
            data = None
            if d.fix is not None:
                data = {"title": d.fix.title, "range": _range_json(lines, d.fix.start, d.fix.end),
                        "newText": d.fix.new_text}
            diagnostics.append(T.Diagnostic(
                range=_range(lines, d.start, d.end), message=d.message,
                severity=T.DiagnosticSeverity(d.severity), source="cosmopc", data=data))
        self.text_document_publish_diagnostics(
            T.PublishDiagnosticsParams(uri=uri, diagnostics=diagnostics))
        return analysis, index

    def line_index(self, text: str) -> LineIndex:
        """Offsets <-> positions in the encoding agreed with the client at initialize."""
        encoding = getattr(self.workspace, "position_encoding", None) if self._has_workspace() \
            else None
        return LineIndex(text, str(getattr(encoding, "value", encoding) or "utf-16"))

    def _has_workspace(self) -> bool:
        try:
            return self.workspace is not None
        except RuntimeError:
            return False

    def current(self, uri: str) -> tuple[Analysis, NameIndex]:
        found = self.analyses.get(uri)
        if found is None or found[0].source.text != self.text_of(uri):
            return self.analyse(uri)
        return found

    def reanalyse_importers(self, uri: str) -> None:
        """Re-check the open documents that import the one that changed."""
        path = _path(uri)
        if path is None:
            return
        key = str(path.resolve())
        for other, (analysis, _) in list(self.analyses.items()):
            if other != uri and any(str(Path(m.source.name).resolve()) == key
                                    for m in analysis.modules[:-1]):
                self.analyse(other)


server = CosmopServer()


def _path(uri: str) -> Path | None:
    fs = to_fs_path(uri) if uri.startswith("file:") else None
    return Path(fs) if fs else None


def _uri(file: str) -> str:
    return from_fs_path(str(Path(file).resolve())) or file


def _range(lines: LineIndex, start: int, end: int) -> T.Range:
    a, b = lines.position(start), lines.position(end)
    return T.Range(T.Position(a[0], a[1]), T.Position(b[0], b[1]))


def _range_json(lines: LineIndex, start: int, end: int) -> dict[str, Any]:
    a, b = lines.position(start), lines.position(end)
    return {"start": {"line": a[0], "character": a[1]}, "end": {"line": b[0], "character": b[1]}}


def _offset(ls: CosmopServer, uri: str, position: T.Position) -> int:
    return ls.line_index(ls.text_of(uri)).offset(position.line, position.character)


def _file_lines(ls: CosmopServer, file: str) -> LineIndex:
    """The line index of a file the analyses know (open text first, else its disk text)."""
    key = str(Path(file).resolve())
    text = ls.cosmop.open_texts.get(key)
    if text is None:
        try:
            text = Path(file).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError):
            text = ""
    return ls.line_index(text)


def _location(ls: CosmopServer, file: str, start: int, end: int) -> T.Location:
    return T.Location(uri=_uri(file), range=_range(_file_lines(ls, file), start, end))


# ---- settings ----
@server.feature(T.INITIALIZE)
def initialize(ls: CosmopServer, params: T.InitializeParams) -> None:
    options = params.initialization_options
    if isinstance(options, dict):
        ls.cosmop.settings.update(options.get("cosmop", options))


@server.feature(T.WORKSPACE_DID_CHANGE_CONFIGURATION)
def did_change_configuration(ls: CosmopServer, params: T.DidChangeConfigurationParams) -> None:
    settings = params.settings
    if isinstance(settings, dict):
        ls.cosmop.settings.update(settings.get("cosmop", settings))
        for uri in list(ls.analyses):
            ls.analyse(uri)


# ---- diagnostics ----
@server.feature(T.TEXT_DOCUMENT_DID_OPEN)
def did_open(ls: CosmopServer, params: T.DidOpenTextDocumentParams) -> None:
    ls.analyse(params.text_document.uri)


@server.feature(T.TEXT_DOCUMENT_DID_CHANGE)
def did_change(ls: CosmopServer, params: T.DidChangeTextDocumentParams) -> None:
    ls.analyse(params.text_document.uri)
    ls.reanalyse_importers(params.text_document.uri)


@server.feature(T.TEXT_DOCUMENT_DID_SAVE)
def did_save(ls: CosmopServer, params: T.DidSaveTextDocumentParams) -> None:
    ls.analyse(params.text_document.uri)


@server.feature(T.TEXT_DOCUMENT_DID_CLOSE)
def did_close(ls: CosmopServer, params: T.DidCloseTextDocumentParams) -> None:
    uri = params.text_document.uri
    ls.analyses.pop(uri, None)
    path = _path(uri)
    if path is not None:
        ls.cosmop.open_texts.pop(str(path.resolve()), None)
    ls.text_document_publish_diagnostics(T.PublishDiagnosticsParams(uri=uri, diagnostics=[]))


# ---- navigation ----
@server.feature(T.TEXT_DOCUMENT_HOVER)
def on_hover(ls: CosmopServer, params: T.HoverParams) -> T.Hover | None:
    uri = params.text_document.uri
    analysis, index = ls.current(uri)
    found = hover(analysis, index, _offset(ls, uri, params.position))
    if found is None:
        return None
    text, start, end = found
    return T.Hover(contents=T.MarkupContent(kind=T.MarkupKind.Markdown, value=text),
                   range=_range(ls.line_index(analysis.source.text), start, end))


@server.feature(T.TEXT_DOCUMENT_DEFINITION)
def on_definition(ls: CosmopServer, params: T.DefinitionParams) -> list[T.Location] | None:
    uri = params.text_document.uri
    analysis, index = ls.current(uri)
    offset = _offset(ls, uri, params.position)
    occ = index.at(analysis.source.name, offset)
    if occ is None:
        return _import_target(analysis, offset)
    if occ.target[0] == "local":
        binding = next((o for o in index.of(occ.target) if o.is_declaration), None)
        return [_location(ls, binding.file, binding.start, binding.end)] if binding else None
    decl = index.declarations.get(occ.name)
    if decl is None:
        return None
    if decl.kind == "scene" and analysis.scene_path is not None and occ.is_declaration:
        return [T.Location(uri=_uri(str(analysis.scene_path)), range=T.Range(
            T.Position(0, 0), T.Position(0, 0)))]
    return [_location(ls, decl.file, decl.start, decl.end)]


def _import_target(analysis: Analysis, offset: int) -> list[T.Location] | None:
    """`import lib` under the cursor: the library file."""
    from ..imports import find_import

    if analysis.module is None:
        return None
    for d in analysis.module.decls:
        if isinstance(d, P.ImportDecl) and d.span.start <= offset <= d.span.end:
            try:
                where = find_import(d.name, analysis.source, d.span)
            except CosmopError:
                return None
            return [T.Location(uri=_uri(str(where)), range=T.Range(T.Position(0, 0),
                                                                    T.Position(0, 0)))]
    return None


@server.feature(T.TEXT_DOCUMENT_REFERENCES)
def on_references(ls: CosmopServer, params: T.ReferenceParams) -> list[T.Location] | None:
    uri = params.text_document.uri
    analysis, index = ls.current(uri)
    occ = index.at(analysis.source.name, _offset(ls, uri, params.position))
    if occ is None:
        return None
    found = _all_occurrences(ls, analysis, index, occ)
    return [_location(ls, o.file, o.start, o.end) for o in found
            if params.context.include_declaration or not o.is_declaration]


def _all_occurrences(ls: CosmopServer, analysis: Analysis, index: NameIndex, occ: Any
                     ) -> list[Any]:
    """The occurrences of what `occ` names: in the program, and for a global also in the
    workspace files that import the file declaring it."""
    found = {(o.file, o.start): o for o in index.of(occ.target)}
    if occ.target[0] == "global":
        decl = index.declarations.get(occ.name)
        if decl is not None:
            for file, other in _importers(ls, Path(decl.file)):
                for o in other.of(occ.target):
                    found.setdefault((o.file, o.start), o)
    return sorted(found.values(), key=lambda o: (o.file, o.start))


def _importers(ls: CosmopServer, library: Path) -> list[tuple[str, NameIndex]]:
    """The workspace's `.cltl` files (open or on disk, up to 500) that import `library`."""
    target = str(library.resolve())
    stem = library.stem
    files: dict[str, None] = {}
    for folder in ls.workspace.folders.values():
        root = _path(folder.uri)
        if root is not None and root.is_dir():
            for i, f in enumerate(root.rglob("*.cltl")):
                if i >= 500:
                    break
                files[str(f.resolve())] = None
    if ls.workspace.root_path:
        root = Path(ls.workspace.root_path)
        for i, f in enumerate(root.rglob("*.cltl") if root.is_dir() else ()):
            if i >= 500:
                break
            files[str(f.resolve())] = None
    for key in ls.cosmop.open_texts:
        files[key] = None
    out = []
    for file in files:
        if file == target:
            continue
        module, _ = ls.cosmop.library(Path(file))
        if module is None:
            continue
        beside = (Path(file).parent / f"{stem}.cltl").resolve() == Path(target)
        if beside and any(isinstance(d, P.ImportDecl) and d.name == stem for d in module.decls):
            out.append((file, build_index([module])))
    return out


# ---- completion, symbols ----
@server.feature(T.TEXT_DOCUMENT_COMPLETION, T.CompletionOptions(trigger_characters=["."]))
def on_completion(ls: CosmopServer, params: T.CompletionParams) -> T.CompletionList:
    uri = params.text_document.uri
    analysis, index = ls.current(uri)
    good = ls.good.get(uri)
    if analysis.table is None and good is not None:
        # the text as it is now may not parse (`world.` being typed): the last table serves
        analysis = dataclasses.replace(good, source=analysis.source,
                                       module=analysis.module or good.module)
    items = [T.CompletionItem(label=c.label, kind=_KINDS.get(c.kind), detail=c.detail or None)
             for c in completions(analysis, index, _offset(ls, uri, params.position))]
    return T.CompletionList(is_incomplete=False, items=items)


_SYMBOL_KINDS = {
    P.VarDecl: T.SymbolKind.Variable, P.ConstDecl: T.SymbolKind.Constant,
    P.SetDecl: T.SymbolKind.Array, P.EnumDecl: T.SymbolKind.Enum,
    P.DefDecl: T.SymbolKind.Function, P.PrimitiveDecl: T.SymbolKind.Method,
    P.SpecDecl: T.SymbolKind.Event, P.InitDecl: T.SymbolKind.Event,
    P.FrameDecl: T.SymbolKind.Event, P.BoundDecl: T.SymbolKind.Number,
    P.SemanticsDecl: T.SymbolKind.Property,
    P.ImportDecl: T.SymbolKind.Module, P.SceneDecl: T.SymbolKind.Namespace,
    P.PropertyDecl: T.SymbolKind.Property,
}


@server.feature(T.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
def on_document_symbol(ls: CosmopServer, params: T.DocumentSymbolParams
                       ) -> list[T.DocumentSymbol]:
    from ..format.layout import statement_extents

    analysis, _ = ls.current(params.text_document.uri)
    module = analysis.module
    if module is None:
        return []
    lines = ls.line_index(analysis.source.text)
    out = []
    specs = 0
    for decl, (start, end) in zip(module.decls, statement_extents(module)):
        name = getattr(decl, "name", None)
        if isinstance(decl, P.SpecDecl):
            specs += 1
            name = f"spec {specs}"
        elif name is None:
            name = type(decl).__name__.removesuffix("Decl").lower()
        span = getattr(decl, "span", None)
        sel = (span.start, span.end) if name == getattr(decl, "name", None) and span else (
            start, end)
        out.append(T.DocumentSymbol(name=name, kind=_SYMBOL_KINDS[type(decl)],
                                    range=_range(lines, start, end),
                                    selection_range=_range(lines, *sel)))
    return out


# ---- rename ----
@server.feature(T.TEXT_DOCUMENT_PREPARE_RENAME)
def on_prepare_rename(ls: CosmopServer, params: T.PrepareRenameParams) -> T.Range | None:
    uri = params.text_document.uri
    analysis, index = ls.current(uri)
    occ = index.at(analysis.source.name, _offset(ls, uri, params.position))
    if occ is None:
        return None
    return _range(ls.line_index(analysis.source.text), occ.start, occ.end)


@server.feature(T.TEXT_DOCUMENT_RENAME)
def on_rename(ls: CosmopServer, params: T.RenameParams) -> T.WorkspaceEdit | None:
    from ..resources import data_dir
    from ..source import Source
    from ..syntax.build import parse_module

    uri = params.text_document.uri
    analysis, index = ls.current(uri)
    occ = index.at(analysis.source.name, _offset(ls, uri, params.position))
    new = params.new_name
    if occ is None:
        return None
    valid = _NAME.fullmatch(new) is not None
    if valid:
        try:  # a name is what the parser takes as one: not a reserved word
            parse_module(Source("<rename>", f"var {new}: bool"))
        except CosmopError:
            valid = False
    if not valid:
        raise Refused(f"`{new}` is not a name (or is a reserved word)")
    if occ.target[0] == "global":
        decl = index.declarations.get(occ.name)
        if decl is None:
            raise Refused(f"`{occ.name}` is not declared in a file of this workspace")
        stdlib = str(data_dir("stdlib").resolve())
        if str(Path(decl.file).resolve()).startswith(stdlib):
            raise Refused(f"`{occ.name}` is declared in the bundled library; it cannot be "
                          "renamed")
        if new in index.declarations and new != occ.name:
            raise Refused(f"`{new}` is already declared")
    changes: dict[str, list[T.TextEdit]] = {}
    for o in _all_occurrences(ls, analysis, index, occ):
        changes.setdefault(_uri(o.file), []).append(T.TextEdit(
            range=_range(_file_lines(ls, o.file), o.start, o.end), new_text=new))
    return T.WorkspaceEdit(changes=changes)


# ---- formatting, code actions ----
@server.feature(T.TEXT_DOCUMENT_FORMATTING)
def on_formatting(ls: CosmopServer, params: T.DocumentFormattingParams
                  ) -> list[T.TextEdit] | None:
    from ..format.files import format_checked
    from ..source import Source

    uri = params.text_document.uri
    text = ls.text_of(uri)
    try:
        formatted = format_checked(Source(uri, text))
    except CosmopError:
        return None  # a text that does not parse (its diagnostics say why): no edit
    if formatted == text:
        return []
    lines = ls.line_index(text)
    return [T.TextEdit(range=_range(lines, 0, len(text)), new_text=formatted)]


@server.feature(T.TEXT_DOCUMENT_CODE_ACTION)
def on_code_action(ls: CosmopServer, params: T.CodeActionParams) -> list[T.CodeAction]:
    uri = params.text_document.uri
    out = []
    for d in params.context.diagnostics:
        data = d.data
        if not isinstance(data, dict) or "newText" not in data:
            continue
        r = data["range"]
        edit = T.TextEdit(range=T.Range(T.Position(**r["start"]), T.Position(**r["end"])),
                          new_text=data["newText"])
        out.append(T.CodeAction(title=data["title"], kind=T.CodeActionKind.QuickFix,
                                diagnostics=[d], is_preferred=True,
                                edit=T.WorkspaceEdit(changes={uri: [edit]})))
    uri_analysis = ls.analyses.get(uri)
    if uri_analysis is not None and uri_analysis[0].module is not None:
        out.append(T.CodeAction(title="Solve this spec", kind=T.CodeActionKind.Source,
                                command=T.Command(title="Solve this spec", command=SOLVE_COMMAND,
                                                  arguments=[uri])))
    return out


# ---- solve ----
@server.thread()
@server.command(SOLVE_COMMAND)
def solve_command(ls: CosmopServer, *args: Any) -> dict[str, Any]:
    """Solve the document (arguments: its URI, optionally a bound; its scene and constants as
    for the diagnostics); write the trace and plan to a JSON file; tell the user the status
    and the bound, with a link to the file."""
    if not args or not isinstance(args[0], str):
        raise Refused(f"{SOLVE_COMMAND} takes a document URI (and a bound)")
    uri = args[0]
    bound = args[1] if len(args) > 1 and isinstance(args[1], int) else None
    result = _solve(ls, uri, bound)  # on a worker thread: the server keeps answering
    kind = T.MessageType.Info if result.get("status") == "sat" else T.MessageType.Warning
    ls.window_show_message(T.ShowMessageParams(type=kind, message=result["message"]))
    return result


def _solve(ls: CosmopServer, uri: str, bound: int | None) -> dict[str, Any]:
    """The library's solve (`cosmop_lang.api.solve`) of the document as it is in the editor."""
    from ..api import load, solve
    from ..model.trace import dumps
    from ..scene.locate import config_consts, locate_scene
    from ..source import Source

    text = ls.text_of(uri)
    path = _path(uri)
    source = Source(str(path) if path else uri, text)
    try:
        given = ls.cosmop.settings.get("scene")
        found = locate_scene(path, text, Path(given) if given else None)
        scene, error = ls.cosmop.scene(found.path) if found else (None, None)
        if error is not None:
            raise error
        wanted = {**config_consts(path), **(ls.cosmop.settings.get("const") or {})}
        declared = load(source, scene=scene).program.table.consts if wanted else {}
        consts = {k: v for k, v in wanted.items() if k in declared}
        result = solve(source, scene=scene, consts=consts or None, bound=bound)
    except CosmopError as e:
        return {"status": "error", "message": f"cosmopc: {e.message}"}
    folder = Path(tempfile.gettempdir()) / "cosmop-lsp"
    folder.mkdir(exist_ok=True)
    stem = path.stem if path else "untitled"
    out = folder / f"{stem}.{result.status}.json"
    out.write_text(dumps(result.to_json(), indent=1) + "\n", encoding="utf-8")
    link = _uri(str(out))
    message = {"sat": f"sat within bound {result.bound} ({result.answered_by}): {link}",
               "unsat": f"unsat: no trace within bound {result.bound}: {link}"}.get(
        result.status, f"{result.status} within bound {result.bound}: {link}")
    return {"status": result.status, "bound": result.bound, "file": link, "message": message}


def serve(tcp: str | None = None) -> None:
    """Run the server on stdio, or on TCP `HOST:PORT`."""
    if tcp is None:
        server.start_io()
        return
    host, _, port = tcp.rpartition(":")
    server.start_tcp(host or "127.0.0.1", int(port))


__all__ = ["SOLVE_COMMAND", "CosmopServer", "Refused", "json", "serve", "server"]
