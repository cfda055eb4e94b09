"""`cosmopc lsp` over a real stdio connection: a `cosmop_lang.cli lsp` subprocess and a JSON-RPC
client (tests/lsp_client.py). Diagnostics with their exact UTF-16 ranges, hover, definition,
references, completion, rename, formatting, quick fixes, the solve command, and a server that
survives malformed messages and files that are not UTF-8.
"""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("pygls", reason="the language server needs pygls (the [lsp] extra)")

from conftest import ROOT
from lsp_client import LspClient, pos

from cosmop_lang.resources import data_dir

CLEANUP = ROOT / "examples" / "cleanup"

MAIN = """\
import lib
var count: int
var seen[Things]: bool
const L = 2 * 3
bound 3
def inside(lo, hi) := lo <= count <= hi
spec G inside(0, L) & helper U F(count > 1)
spec forall t in Things: F seen[t]
"""
LIB = """\
set Things = {t1, t2}
def helper := count >= 0
"""


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("ws")
    (root / "main.cltl").write_text(MAIN, encoding="utf-8")
    (root / "lib.cltl").write_text(LIB, encoding="utf-8")
    cleanup = root / "cleanup"
    cleanup.mkdir()
    for name in ("task.cltl", "scene.toml"):
        (cleanup / name).write_bytes((CLEANUP / name).read_bytes())
    (cleanup / "cosmop.toml").write_text('scene = "scene.toml"\n[const]\nclearance = 100\n',
                                         encoding="utf-8")
    return root


@pytest.fixture(scope="module")
def client(workspace: Path) -> Any:
    c = LspClient(cwd=workspace)
    c.initialize(workspace)
    yield c
    c.close()


def rng(text: str, needle: str, nth: int = 0) -> dict[str, Any]:
    return {"start": pos(text, needle, nth), "end": pos(text, needle, nth, len(needle))}


def at(uri: str, text: str, needle: str, nth: int = 0, delta: int = 0) -> dict[str, Any]:
    return {"textDocument": {"uri": uri}, "position": pos(text, needle, nth, delta)}


def test_initialize_announces_the_features(workspace: Path) -> None:
    c = LspClient(cwd=workspace)
    try:
        caps = c.initialize(workspace)["capabilities"]
    finally:
        assert c.close() == 0
    for feature in ("hoverProvider", "definitionProvider", "referencesProvider",
                    "completionProvider", "documentSymbolProvider", "renameProvider",
                    "documentFormattingProvider", "codeActionProvider"):
        assert caps.get(feature), feature
    assert caps["executeCommandProvider"]["commands"] == ["cosmop.solve"]


def test_errors_get_diagnostics_with_utf16_ranges_and_a_change_clears_them(
        client: LspClient, workspace: Path) -> None:
    path = workspace / "errors.cltl"
    text = ("var count: int\nvar p: bool\nbound 2\n"
            "spec /* é𝄞 */ G(cont >= 0)\n"
            "spec p == true\n")
    path.write_text(text, encoding="utf-8")
    uri = client.open(path)
    diags = client.diagnostics(uri)
    assert [(d["range"], d["severity"], d["message"]) for d in diags] == [
        (rng(text, "cont"), 1, "unknown name `cont`; did you mean `count`?"),
        ({"start": pos(text, "p =="), "end": pos(text, "p ==", 0, 1)}, 1,
         ("`p` is a formula (bool) and cannot be compared with `==` "
          "(hint: compare booleans with `<->` (and `!(a <-> b)` for difference))")),
    ]
    # 𝄞 is two UTF-16 code units: `cont` starts at character 17, not 16
    assert diags[0]["range"]["start"] == {"line": 3, "character": 17}
    client.change(uri, text.replace("cont", "count").replace("p == true", "p"), 2)
    assert client.diagnostics(uri) == []


def test_a_client_that_prefers_utf8_positions_gets_them(workspace: Path) -> None:
    c = LspClient(cwd=workspace)
    try:
        caps = c.initialize(workspace, capabilities={"general": {"positionEncodings": ["utf-8"]}})
        assert caps["capabilities"]["positionEncoding"] == "utf-8"
        path = workspace / "utf8.cltl"
        text = "var count: int\nspec /* é𝄞 */ G(cont >= 0)\n"
        path.write_text(text, encoding="utf-8")
        uri = c.open(path)
        [diag] = c.diagnostics(uri)
        # `spec /* é𝄞 */ G(`: 14 ASCII bytes, 2 for é and 4 for 𝄞: `cont` starts at byte 20
        assert diag["range"] == {"start": {"line": 1, "character": 20},
                                 "end": {"line": 1, "character": 24}}
    finally:
        c.close()


def test_a_syntax_error_is_located_and_the_last_index_stays_for_completion(
        client: LspClient, workspace: Path) -> None:
    path = workspace / "syntax.cltl"
    text = "var p: bool\nspec p && p\n"
    path.write_text(text, encoding="utf-8")
    uri = client.open(path)
    [diag] = client.diagnostics(uri)
    # the parser points at the second `&` (or, with its recovery, at both): within `&&`
    assert diag["range"]["start"]["line"] == diag["range"]["end"]["line"] == 1
    assert 7 <= diag["range"]["start"]["character"] < diag["range"]["end"]["character"] <= 9
    assert "`&" in diag["message"]
    actions = client.result("textDocument/codeAction", {
        "textDocument": {"uri": uri}, "range": diag["range"], "context": {"diagnostics": [diag]}})
    fix = next(a for a in actions if a["kind"] == "quickfix")
    assert fix["title"] == "Change `&&` to `&`"
    assert fix["edit"]["changes"][uri] == [{"range": {"start": {"line": 1, "character": 7},
                                                      "end": {"line": 1, "character": 9}},
                                            "newText": "&"}]


def test_every_statement_gets_its_own_error(client: LspClient, workspace: Path) -> None:
    path = workspace / "several.cltl"
    text = "var c: int\nspec G(d > 0)\nspec c * c > 1\ninit X c\n"
    path.write_text(text, encoding="utf-8")
    uri = client.open(path)
    diags = client.diagnostics(uri)
    assert [d["range"]["start"]["line"] for d in diags] == [3, 1, 2]
    assert [d["message"].split(":")[0] for d in diags] == [
        "expected a formula (bool) as an operand of `X`, but `c` is an int term (hint",
        "unknown name `d`",
        "this term is not linear"]


def test_the_quick_fix_of_a_misspelt_name(client: LspClient, workspace: Path) -> None:
    path = workspace / "typo.cltl"
    text = "var count: int\nspec G(cont >= 0)\n"
    path.write_text(text, encoding="utf-8")
    uri = client.open(path)
    [diag] = client.diagnostics(uri)
    actions = client.result("textDocument/codeAction", {
        "textDocument": {"uri": uri}, "range": diag["range"], "context": {"diagnostics": [diag]}})
    assert [(a["title"], a["edit"]["changes"][uri][0]["newText"]) for a in actions
            if a["kind"] == "quickfix"] == [("Change to `count`", "count")]
    assert any(a.get("command", {}).get("command") == "cosmop.solve" for a in actions)


def test_p_equals_true_has_the_fix_p(client: LspClient, workspace: Path) -> None:
    path = workspace / "eqtrue.cltl"
    text = "var p: bool\nvar q: bool\nspec q & p == false\n"
    path.write_text(text, encoding="utf-8")
    uri = client.open(path)
    [diag] = client.diagnostics(uri)
    actions = client.result("textDocument/codeAction", {
        "textDocument": {"uri": uri}, "range": diag["range"], "context": {"diagnostics": [diag]}})
    fix = next(a for a in actions if a["kind"] == "quickfix")
    assert fix["title"] == "Change to `!p`"
    assert fix["edit"]["changes"][uri][0] == {"range": rng(text, "p == false"), "newText": "!p"}


def test_hover_shows_types_index_sets_definitions_constants_and_operators(
        client: LspClient, workspace: Path) -> None:
    uri = client.open(workspace / "main.cltl")
    assert client.diagnostics(uri) == []

    def hover(needle: str, nth: int = 0) -> str:
        return client.result("textDocument/hover", at(uri, MAIN, needle, nth))["contents"]["value"]

    assert hover("seen[t]") == ("```cltl\nvar seen[Things]: bool\n```\n\nbool, indexed by "
                                "`Things` = {t1, t2}\n\n*variable*, declared in `main.cltl`")
    assert hover("inside(0") == ("```cltl\ndef inside(lo, hi) := lo <= count <= hi\n```\n\n"
                                 "parameters: lo, hi\n\n*definition*, declared in `main.cltl`")
    assert hover("L)") == ("```cltl\nconst L = 2 * 3\n```\n\nvalue: `6`\n\n"
                           "*constant*, declared in `main.cltl`")
    assert hover("helper") == ("```cltl\ndef helper := count >= 0\n```\n\nparameters: none\n\n"
                               "*definition*, declared in `lib.cltl`")
    assert hover("U F") == ("`φ U ψ` (until): ψ holds at some i ≥ k, and φ at every instant "
                            "from k before i; `φ U[a,b] ψ`: with i in k+a..k+b")
    assert hover("lo <=") == "`lo`: parameter name (local)"


def test_hover_on_the_scene_and_the_library_with_config_overrides(
        client: LspClient, workspace: Path) -> None:
    path = workspace / "cleanup" / "task.cltl"
    text = path.read_text(encoding="utf-8") + (
        "spec G(x >= world.robot.at.x) & F PickUpLike\n"
        "def PickUpLike := exists b in world.objects: bx[b] == b.at.x\n")
    uri = client.open(path, text)
    assert client.diagnostics(uri) == []

    def hover(needle: str, delta: int = 0) -> str:
        return client.result("textDocument/hover", at(uri, text, needle, 0, delta))[
            "contents"]["value"]

    assert hover("world.robot.at.x", len("world.robot.at.")) == (
        "`world.robot.at.x` = `-2000` (from the scene)")
    assert hover("world.robot.at.x", len("world.robot.")) == (
        "`world.robot.at`: a scene record; fields x, y, heading")
    assert hover("world.objects", len("world.")) == "`world.objects`: a scene set of 2: b1, b2"
    assert hover("at_goal(b1", len("at_goal(")) == (
        "`b1`: an element of `world.objects` (from the scene); fields l, at, carried")
    assert hover("b.at.x", len("b.at.")) == "`b` is quantified: `b.at.x` depends on it"
    # a variable of the bundled library: its definition is in the library file
    lib = (data_dir("stdlib") / "cosmop.cltl").resolve()  # where this install keeps it
    [found] = client.result("textDocument/definition", at(uri, text, "x >= world"))
    # the library as the server finds it: the checkout's stdlib, or the installed package's
    assert found["uri"].endswith("/stdlib/cosmop.cltl")
    assert Path(found["uri"].removeprefix("file://")).read_bytes() == lib.read_bytes()
    assert found["range"]["start"] == {
        "line": lib.read_text(encoding="utf-8").splitlines().index("var x: int"), "character": 4}


def test_constants_show_their_configured_value(client: LspClient, workspace: Path) -> None:
    path = workspace / "cleanup" / "consts.cltl"
    text = "import cosmop\nscene world\nbound 2\nspec G(x >= clearance)\n"
    path.write_text(text, encoding="utf-8")
    uri = client.open(path)
    assert client.diagnostics(uri) == []
    value = client.result("textDocument/hover", at(uri, text, "clearance"))["contents"]["value"]
    assert "value: `100` (overridden by the configuration)" in value
    assert value.startswith("```cltl\nconst clearance = 0\n```")


def test_definition_and_references_across_an_import(client: LspClient, workspace: Path) -> None:
    uri = client.open(workspace / "main.cltl")
    client.diagnostics(uri)
    lib_uri = (workspace / "lib.cltl").as_uri()
    assert client.result("textDocument/definition", at(uri, MAIN, "helper")) == [
        {"uri": lib_uri, "range": rng(LIB, "helper")}]
    assert client.result("textDocument/definition", at(uri, MAIN, "Things", 1)) == [
        {"uri": lib_uri, "range": rng(LIB, "Things")}]
    assert client.result("textDocument/definition", at(uri, MAIN, "t]")) == [
        {"uri": uri, "range": {"start": pos(MAIN, "t in"), "end": pos(MAIN, "t in", 0, 1)}}]
    refs = client.result("textDocument/references", {
        **at(uri, MAIN, "count"), "context": {"includeDeclaration": True}})
    assert sorted((r["uri"], r["range"]["start"]["line"]) for r in refs) == sorted([
        (uri, 1), (uri, 5), (uri, 6), (lib_uri, 1)])
    refs = client.result("textDocument/references", {
        **at(uri, MAIN, "count"), "context": {"includeDeclaration": False}})
    assert (uri, 1) not in [(r["uri"], r["range"]["start"]["line"]) for r in refs]
    assert client.result("textDocument/definition", at(uri, MAIN, "import lib", 0, 8)) == [
        {"uri": lib_uri, "range": {"start": {"line": 0, "character": 0},
                                   "end": {"line": 0, "character": 0}}}]


def test_completion_offers_keywords_names_scene_fields_and_sets(
        client: LspClient, workspace: Path) -> None:
    path = workspace / "cleanup" / "task.cltl"
    base = path.read_text(encoding="utf-8")
    uri = client.open(path, base)
    client.diagnostics(uri)

    def labels(text: str) -> list[str]:
        client.change(uri, text, int(time.time() * 1000) % 10**9)
        client.diagnostics(uri)
        end = pos(text, text[-1], text.count(text[-1]) - 1, 1)
        items = client.result("textDocument/completion", {"textDocument": {"uri": uri},
                                                          "position": end})["items"]
        return [i["label"] for i in items]

    assert labels(base + "spec x >= world.") == [
        "workspace", "agent", "robot", "obstacles", "doors", "objects"]
    assert labels(base + "spec x >= world.robot.at.") == ["x", "y", "heading"]
    assert labels(base + "spec x >= b1.") == ["l", "at", "carried"]
    sets = labels(base + "spec forall b in ")
    assert {"world.objects", "world.doors", "world.obstacles"} <= set(sets)
    names = labels(base + "spec F ")
    assert {"x", "bx", "carried", "in_temp", "GoTo", "clearance", "b1", "d3", "U", "forall",
            "action"} <= set(names)
    assert labels(base + "spec forall b in world.objects: F carried[") == ["b", "b1", "b2"]
    assert labels(base + "spec exists j in {") == ["b1", "b2", "d1", "d2", "d3", "o1", "o2"]


def test_document_symbols_outline_the_file(client: LspClient, workspace: Path) -> None:
    uri = client.open(workspace / "main.cltl")
    client.diagnostics(uri)
    symbols = client.result("textDocument/documentSymbol", {"textDocument": {"uri": uri}})
    assert [(s["name"], s["kind"]) for s in symbols] == [
        ("lib", 2), ("count", 13), ("seen", 13), ("L", 14), ("bound", 16), ("inside", 12),
        ("spec 1", 24), ("spec 2", 24)]
    assert symbols[5]["range"] == {"start": {"line": 5, "character": 0},
                                   "end": {"line": 5, "character": 39}}


def test_rename_edits_the_file_and_its_importers(client: LspClient, workspace: Path) -> None:
    lib_uri = client.open(workspace / "lib.cltl")
    client.diagnostics(lib_uri)
    main_uri = (workspace / "main.cltl").as_uri()
    edit = client.result("textDocument/rename", {**at(lib_uri, LIB, "helper"),
                                                 "newName": "nonnegative"})
    assert edit["changes"] == {
        lib_uri: [{"range": rng(LIB, "helper"), "newText": "nonnegative"}],
        main_uri: [{"range": rng(MAIN, "helper"), "newText": "nonnegative"}]}
    bad = client.request("textDocument/rename", {**at(lib_uri, LIB, "helper"), "newName": "U"})
    assert "reserved word" in bad["error"]["message"]


def test_a_refused_request_is_an_error_response_without_a_traceback(workspace: Path) -> None:
    """Found by probing the server as benchmarks/fuzz_cli drives it: a rename to a reserved
    word, cosmop.solve without a URI and cosmop.solve of a file neither open nor on disk were
    internal errors (-32603) with a Python traceback, in the response and on the server's
    stderr. They are refusals now: RequestFailed (-32803) and the reason, nothing on stderr."""
    c = LspClient(cwd=workspace)
    try:
        c.initialize(workspace)
        lib_uri = c.open(workspace / "lib.cltl")
        c.diagnostics(lib_uri)
        renamed = c.request("textDocument/rename", {**at(lib_uri, LIB, "helper"),
                                                    "newName": "U"})
        no_uri = c.request("workspace/executeCommand", {"command": "cosmop.solve",
                                                        "arguments": []})
        gone = (workspace / "never-there.cltl").as_uri()
        missing = c.request("workspace/executeCommand", {"command": "cosmop.solve",
                                                         "arguments": [gone]})
        c.request("shutdown", None, timeout=10)
        c.notify("exit")
        c.process.wait(timeout=10)
        assert c.process.stderr is not None
        stderr = c.process.stderr.read().decode("utf-8", "replace")
    finally:
        c.close()
    assert renamed["error"] == {"code": -32803,
                                "message": "`U` is not a name (or is a reserved word)"}
    assert no_uri["error"] == {"code": -32803,
                               "message": "cosmop.solve takes a document URI (and a bound)"}
    assert missing["error"] == {"code": -32803, "message": f"{gone} is not open and cannot be "
                                "read: No such file or directory"}
    assert "Traceback" not in stderr, stderr


def test_rename_refuses_names_of_the_bundled_library(client: LspClient, workspace: Path) -> None:
    path = workspace / "cleanup" / "task.cltl"
    text = path.read_text(encoding="utf-8")
    uri = client.open(path, text)
    client.diagnostics(uri)
    bad = client.request("textDocument/rename", {**at(uri, text, "!carried", 0, 1),
                                                 "newName": "held"})
    assert "bundled library" in bad["error"]["message"]


def test_formatting_returns_the_canonical_text(client: LspClient, workspace: Path) -> None:
    path = workspace / "ugly.cltl"
    text = "var p:bool\nspec  G( p&F p )\n"
    path.write_text(text, encoding="utf-8")
    uri = client.open(path)
    client.diagnostics(uri)
    edits = client.result("textDocument/formatting", {"textDocument": {"uri": uri},
                                                      "options": {"tabSize": 4,
                                                                  "insertSpaces": True}})
    assert edits == [{"range": {"start": {"line": 0, "character": 0},
                                "end": {"line": 2, "character": 0}},
                      "newText": "var p: bool\nspec G(p & F p)\n"}]


def test_no_scene_gives_one_information_on_the_scene_line(client: LspClient,
                                                         workspace: Path) -> None:
    folder = workspace / "noscene"
    folder.mkdir(exist_ok=True)
    path = folder / "task.cltl"
    text = "import cosmop\nscene world\nbound 2\nspec F(x > 0)\n"
    path.write_text(text, encoding="utf-8")
    uri = client.open(path)
    [diag] = client.diagnostics(uri)
    assert diag["severity"] == 3
    assert diag["range"] == {"start": {"line": 1, "character": 0},
                             "end": {"line": 1, "character": 11}}
    assert diag["message"].startswith("no scene file for `world`")
    client.change(uri, "// scene: ../cleanup/scene.toml\n" + text, 2)
    assert client.diagnostics(uri) == []
    # the editor's setting finds it too
    client.change(uri, text, 3)
    assert client.diagnostics(uri)[0]["severity"] == 3
    client.notify("workspace/didChangeConfiguration", {"settings": {"cosmop": {
        "scene": str(workspace / "cleanup" / "scene.toml")}}})
    assert client.diagnostics(uri) == []
    client.notify("workspace/didChangeConfiguration", {"settings": {"cosmop": {"scene": ""}}})


def test_errors_of_an_imported_library_are_shown_on_the_import_line(
        client: LspClient, workspace: Path) -> None:
    (workspace / "broken.cltl").write_text("var q: bool\nspec q &\n", encoding="utf-8")
    (workspace / "latin.cltl").write_bytes(b"// caf\xe9\nvar r: bool\n")
    path = workspace / "uses.cltl"
    text = "var p: bool\nimport broken\nimport latin\nimport missing\nspec p\n"
    path.write_text(text, encoding="utf-8")
    uri = client.open(path)
    diags = client.diagnostics(uri)
    assert [(d["range"], d["message"]) for d in diags] == [
        (rng(text, "broken"), (f"in the imported library `broken`: {workspace / 'broken.cltl'}"
                               ":2:8: unexpected end of input; expected a formula or term (a "
                               "name, a number, `(`, or an operator such as `!` or `F`)")),
        (rng(text, "latin"), (f"in the imported library `latin`: {workspace / 'latin.cltl'}: "
                              "not valid UTF-8 (byte 0xe9 at offset 6)")),
        (rng(text, "missing"), ("cannot find library `missing` (looked for missing.cltl in the "
                                f"standard library and beside {path})")),
    ]


def test_the_solve_command_reports_status_bound_and_a_trace_file(
        client: LspClient, workspace: Path) -> None:
    path = workspace / "solve.cltl"
    text = "var c: int\nbound 3\nspec c == 0 & G(wnext(c) == c + 1)\n"
    path.write_text(text, encoding="utf-8")
    uri = client.open(path)
    client.diagnostics(uri)
    result = client.result("workspace/executeCommand", {"command": "cosmop.solve",
                                                        "arguments": [uri]})
    assert (result["status"], result["bound"]) == ("sat", 3)
    message = client.wait_for("window/showMessage")
    assert message["message"].startswith("sat within bound 3 (") and result["file"] in \
        message["message"]
    written = json.loads(Path(result["file"].removeprefix("file://")).read_text())
    assert [s["c"] for s in written["trace"]] == [0, 1, 2, 3]
    unsat = client.result("workspace/executeCommand", {"command": "cosmop.solve",
                                                       "arguments": [uri, 2]})
    assert (unsat["status"], unsat["bound"]) == ("sat", 2)


def test_malformed_messages_do_not_crash_the_server(client: LspClient, workspace: Path) -> None:
    client.send_bytes(b"{not json at all")
    client.send_bytes(b'{"jsonrpc": "2.0", "id": 9999, "method": "textDocument/hover", '
                      b'"params": {"position": "\xff\xfe"}}')
    bad = client.request("textDocument/hover", {"textDocument": 7})
    assert bad["error"]["code"] == -32602  # invalid params
    unknown = client.request("cosmop/noSuchMethod", {})
    assert unknown["error"]["code"] == -32601
    nowhere = client.request("textDocument/hover", {
        "textDocument": {"uri": (workspace / "never-opened.cltl").as_uri()},
        "position": {"line": 0, "character": 0}})
    assert "error" in nowhere or nowhere["result"] is None
    path = workspace / "alive.cltl"
    path.write_text("var p: bool\nspec p\n", encoding="utf-8")
    uri = client.open(path)
    assert client.diagnostics(uri) == []  # still serving
    assert client.process.poll() is None


def test_a_document_with_text_that_is_not_valid_unicode_is_diagnosed(
        client: LspClient, workspace: Path) -> None:
    """A lone surrogate (what a client may send for bytes that are not UTF-8)."""
    path = workspace / "surrogate.cltl"
    uri = path.as_uri()
    body = json.dumps({"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {
        "textDocument": {"uri": uri, "languageId": "cltl", "version": 1,
                         "text": "var p: bool\nspec p & \udcff\n"}}})
    assert "\\udcff" in body
    client.send_bytes(body.encode("ascii"))
    [diag] = client.diagnostics(uri)
    assert diag["message"] == "unexpected character `U+DCFF`"
    assert diag["range"]["start"] == {"line": 1, "character": 9}
    assert client.process.poll() is None


def test_shutdown_and_exit_end_the_server_with_code_0(workspace: Path) -> None:
    c = LspClient(cwd=workspace)
    c.initialize(workspace)
    assert c.request("shutdown")["result"] is None
    c.notify("exit")
    assert c.process.wait(timeout=20) == 0


def test_the_server_listens_on_tcp(workspace: Path) -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen([sys.executable, "-m", "cosmop_lang.cli", "lsp", "--tcp",
                             f"127.0.0.1:{port}"], cwd=ROOT, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                conn = socket.create_connection(("127.0.0.1", port), timeout=5)
                break
            except OSError:
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise
                time.sleep(0.1)
        with conn:
            body = json.dumps({"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": {
                "processId": None, "rootUri": None, "capabilities": {}}}).encode()
            conn.sendall(f"Content-Length: {len(body)}\r\n\r\n".encode() + body)
            data = b""
            while b"capabilities" not in data or not data.rstrip().endswith(b"}"):
                chunk = conn.recv(65536)
                if not chunk:
                    break
                data += chunk
        assert b'"id":1' in data.replace(b" ", b"") and b"hoverProvider" in data
    finally:
        proc.kill()
        proc.wait()
        if proc.stderr:
            proc.stderr.close()


def test_lsp_rejects_a_bad_tcp_address() -> None:
    result = subprocess.run([sys.executable, "-m", "cosmop_lang.cli", "lsp", "--tcp", "nowhere"],
                            cwd=ROOT, check=False, capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert result.stderr == "error: --tcp takes HOST:PORT, not 'nowhere'\n"


def test_a_property_is_in_the_outline_and_its_name_is_found(client: LspClient,
                                                            workspace: Path) -> None:
    path = workspace / "props.cltl"
    text = "var p: bool\nbound 3\nspec F p\nproperty eventually_p := F p\n"
    path.write_text(text, encoding="utf-8")
    uri = client.open(path)
    assert client.diagnostics(uri) == []
    symbols = client.result("textDocument/documentSymbol", {"textDocument": {"uri": uri}})
    assert [(s["name"], s["kind"]) for s in symbols] == [
        ("p", 13), ("bound", 16), ("spec 1", 24), ("eventually_p", 7)]
    assert symbols[3]["selectionRange"] == rng(text, "eventually_p")


def test_a_semantics_statement_is_in_the_outline(client: LspClient, workspace: Path) -> None:
    path = workspace / "lasso.cltl"
    path.write_text("var p: bool\nsemantics infinite\nspec G F p\n", encoding="utf-8")
    uri = client.open(path)
    assert client.diagnostics(uri) == []
    symbols = client.result("textDocument/documentSymbol", {"textDocument": {"uri": uri}})
    assert [(s["name"], s["kind"]) for s in symbols] == [
        ("p", 13), ("semantics", 7), ("spec 1", 24)]
