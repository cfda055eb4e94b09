"""The language server side of `benchmarks.fuzz_cli`: a real `cosmopc lsp` over stdio, and a
small JSON-RPC client that drives one generated document through it.

`LspServer` forks the loaded fuzz process into `cosmopc lsp` (`cosmop_lang.cli.main` with the
argv `lsp`) with its stdin and stdout on pipes and its stderr in a file: the server a user's
editor starts, without the start-up cost. `run_session` opens a document, applies the
session's changes (whole texts, and ranged edits that may fall outside the text), sends its
requests (the positions and names are the session's; code actions get the last diagnostics;
cosmop.solve gets the document's URI and a small bound, or odd arguments), and ends with the
formatting check: formatting a formatted text changes nothing. An error response
RequestFailed (-32803, a declined request) or InvalidParams (-32602) is an answer.

Findings (strings, as the CLI calls' problems): an error response of the JSON-RPC internal
kind (-32603), an `internal error` diagnostic, a traceback on the server's stderr, no answer
within the deadline, the server gone, a second formatting that still edits.
"""

from __future__ import annotations

import contextlib
import json
import os
import select
import sys
import time
from pathlib import Path
from typing import Any

from fuzz_inputs import LspSession

#: seconds the server may take over one message before it counts as hung
DEADLINE = 20.0
INTERNAL_ERROR = -32603


class ServerGone(Exception):
    """The server closed its stdout (it died)."""


class LspServer:
    """A `cosmopc lsp` process forked from this one, and the client's end of its pipes."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.stderr_path = folder / "lsp-stderr.log"
        self.stderr_seen = 0
        to_server_r, to_server_w = os.pipe()
        from_server_r, from_server_w = os.pipe()
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # the server
            code = 1
            try:
                os.dup2(to_server_r, 0)
                os.dup2(from_server_w, 1)
                err = os.open(self.stderr_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
                os.dup2(err, 2)
                for fd in (to_server_r, to_server_w, from_server_r, from_server_w, err):
                    os.close(fd)
                sys.argv = ["cosmopc", "lsp"]
                from cosmop_lang.cli import main

                main()
                code = 0
            except SystemExit as e:
                code = e.code if isinstance(e.code, int) else 0
            except BaseException:  # noqa: BLE001 - a finding: it shows on the server's stderr
                import traceback

                traceback.print_exc()
            finally:
                os._exit(code)
        os.close(to_server_r)
        os.close(from_server_w)
        self.pid = pid
        self.write_fd, self.read_fd = to_server_w, from_server_r
        self.buffer = b""
        self.next_id = 0
        self.notifications: list[dict[str, Any]] = []
        self.alive = True
        self.initialize()

    # ---- wire ----
    def send(self, message: dict[str, Any]) -> None:
        body = json.dumps({"jsonrpc": "2.0", **message}).encode("utf-8", "surrogatepass")
        data = f"Content-Length: {len(body)}\r\n\r\n".encode() + body
        try:
            while data:
                data = data[os.write(self.write_fd, data):]
        except (BrokenPipeError, OSError) as e:
            self.alive = False
            raise ServerGone(f"cannot write to the server: {e}") from None

    def _message(self, deadline: float) -> dict[str, Any] | None:
        """The next message, or None at the deadline."""
        while True:
            head, sep, rest = self.buffer.partition(b"\r\n\r\n")
            if sep:
                length = None
                for line in head.split(b"\r\n"):
                    name, _, value = line.partition(b":")
                    if name.strip().lower() == b"content-length":
                        length = int(value)
                if length is not None and len(rest) >= length:
                    self.buffer = rest[length:]
                    return json.loads(rest[:length])
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            ready, _, _ = select.select([self.read_fd], [], [], left)
            if ready:
                chunk = os.read(self.read_fd, 1 << 16)
                if not chunk:
                    self.alive = False
                    raise ServerGone("the server closed its output (it died)")
                self.buffer += chunk

    def _pump(self, done: Any, deadline: float) -> Any:
        """Read messages until `done(message)` gives a value; answer the server's requests."""
        while True:
            message = self._message(deadline)
            if message is None:
                return None
            if "method" in message and "id" in message:  # a request from the server
                self.send({"id": message["id"], "result": None})
                continue
            if "method" in message:
                self.notifications.append(message)
            value = done(message)
            if value is not None:
                return value

    def request(self, method: str, params: Any) -> dict[str, Any] | None:
        """The whole response to a request, or None if none came before the deadline."""
        self.next_id += 1
        rid = self.next_id
        self.send({"id": rid, "method": method, "params": params})
        return self._pump(lambda m: m if m.get("id") == rid and "method" not in m else None,
                          time.monotonic() + DEADLINE)

    def notify(self, method: str, params: Any) -> None:
        self.send({"method": method, "params": params})

    def diagnostics(self, uri: str) -> list[dict[str, Any]] | None:
        """The next diagnostics published for `uri` (None: none before the deadline)."""
        def published(m: dict[str, Any]) -> Any:
            if m.get("method") == "textDocument/publishDiagnostics" and \
                    m.get("params", {}).get("uri") == uri:
                return m["params"]["diagnostics"]
            return None

        return self._pump(published, time.monotonic() + DEADLINE)

    def initialize(self) -> None:
        root = self.folder.as_uri()
        response = self.request("initialize", {
            "processId": None, "rootUri": root, "capabilities": {},
            "workspaceFolders": [{"uri": root, "name": self.folder.name}],
            "initializationOptions": {}})
        if response is None or "error" in response:
            raise ServerGone(f"initialize failed: {response}")
        self.notify("initialized", {})

    def new_stderr(self) -> str:
        """What the server wrote on stderr since the last call."""
        try:
            with open(self.stderr_path, "rb") as f:
                f.seek(self.stderr_seen)
                data = f.read()
        except OSError:
            return ""
        self.stderr_seen += len(data)
        return data.decode("utf-8", "replace")

    def close(self) -> None:
        """shutdown + exit, then make sure it is gone."""
        with contextlib.suppress(ServerGone, OSError, ValueError):
            if self.alive:
                self.request("shutdown", None)
                self.notify("exit", None)
        for fd in (self.write_fd, self.read_fd):
            with contextlib.suppress(OSError):
                os.close(fd)
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:
            pid, _ = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                return
            time.sleep(0.01)
        with contextlib.suppress(ProcessLookupError):
            os.kill(self.pid, 9)
        os.waitpid(self.pid, 0)


def _position(line: int, char: int) -> dict[str, int]:
    return {"line": line, "character": char}


def _offset(text: str, line: int, char: int) -> int:
    """The offset of an LSP position (UTF-16 columns), clamped to the text."""
    lines = text.split("\n")
    if line >= len(lines):
        return len(text)
    start = sum(len(x) + 1 for x in lines[:line])
    units = 0
    for i, ch in enumerate(lines[line]):
        if units >= char:
            return start + i
        units += 2 if ord(ch) > 0xFFFF else 1
    return start + len(lines[line])


def apply_edits(text: str, edits: list[dict[str, Any]]) -> str:
    """The text after the server's TextEdits (applied from the last to the first)."""
    spans = []
    for e in edits:
        r = e["range"]
        spans.append((_offset(text, r["start"]["line"], r["start"]["character"]),
                      _offset(text, r["end"]["line"], r["end"]["character"]), e["newText"]))
    for start, end, new in sorted(spans, reverse=True):
        text = text[:start] + new + text[end:]
    return text


def run_session(server: LspServer, session: LspSession, outcomes: Any) -> list[str]:
    """Drive one document through the server; its findings. `outcomes` (a Counter) gets one
    count per request: `METHOD result|null|error CODE`."""
    problems: list[str] = []
    path = server.folder / session.name
    path.write_text(session.text, encoding="utf-8", errors="surrogatepass")
    uri = path.as_uri()
    text = session.text
    version = 1

    last_diagnostics: list[dict[str, Any]] = []

    def diagnosed(after: str) -> None:
        found = server.diagnostics(uri)
        if found is None:
            problems.append(f"lsp hang: no diagnostics after {after} within {DEADLINE} s")
            return
        last_diagnostics[:] = found
        for d in found:
            if "internal error" in d.get("message", ""):
                problems.append(f"lsp internal error diagnostic: {d['message'][:300]}")

    def ask(method: str, params: dict[str, Any]) -> Any:
        response = server.request(method, params)
        name = method.rpartition("/")[2]
        if response is None:
            problems.append(f"lsp hang: no answer to {method} within {DEADLINE} s")
            outcomes[f"{name} hang"] += 1
            return None
        if "error" in response:
            code = response["error"].get("code")
            outcomes[f"{name} error {code}"] += 1
            if code == INTERNAL_ERROR:
                problems.append(f"lsp internal error: {method}: "
                                f"{str(response['error'].get('message'))[:300]}")
            return None
        outcomes[f"{name} {'null' if response.get('result') is None else 'result'}"] += 1
        return response.get("result")

    try:
        server.notify("textDocument/didOpen", {"textDocument": {
            "uri": uri, "languageId": "cltl", "version": version, "text": text}})
        diagnosed("didOpen")
        for op in session.operations:
            if op[0] == "change":
                version += 1
                text = op[1]
                server.notify("textDocument/didChange", {
                    "textDocument": {"uri": uri, "version": version},
                    "contentChanges": [{"text": text}]})
                outcomes["didChange (whole)"] += 1
                diagnosed("didChange")
            elif op[0] == "edit":
                version += 1
                l1, c1, l2, c2 = op[1]
                server.notify("textDocument/didChange", {
                    "textDocument": {"uri": uri, "version": version},
                    "contentChanges": [{"range": {"start": _position(l1, c1),
                                                  "end": _position(l2, c2)}, "text": op[2]}]})
                outcomes["didChange (range)"] += 1
                diagnosed("a ranged didChange")
                text = None  # type: ignore[assignment] - the server's text is its own now
            elif op[0] == "workspace/executeCommand":
                # the solve command: the document's URI in place of "doc", small bounds
                arguments = [uri if a == "doc" else a for a in op[1]]
                if arguments and isinstance(arguments[0], int):
                    arguments = [uri, arguments[0]]
                ask(op[0], {"command": "cosmop.solve", "arguments": arguments})
            else:
                method, (line, char), extra = op
                params: dict[str, Any] = {"textDocument": {"uri": uri}}
                if method == "textDocument/formatting":
                    params["options"] = {"tabSize": 4, "insertSpaces": True}
                elif method != "textDocument/documentSymbol":
                    params["position"] = _position(line, char)
                if method == "textDocument/references":
                    params["context"] = {"includeDeclaration": True}
                elif method == "textDocument/rename":
                    params["newName"] = extra
                elif method == "textDocument/codeAction":
                    del params["position"]
                    params["range"] = {"start": _position(line, char),
                                       "end": _position(line, char + 3)}
                    params["context"] = {"diagnostics": last_diagnostics[-3:]}
                ask(method, params)
            if problems:
                break
        if not problems:
            # the formatting check, on a text known here: formatted once, nothing is left to do
            if text is None:
                text = session.text
            version += 1
            server.notify("textDocument/didChange", {
                "textDocument": {"uri": uri, "version": version},
                "contentChanges": [{"text": text}]})
            diagnosed("didChange")
            edits = ask("textDocument/formatting",
                        {"textDocument": {"uri": uri},
                         "options": {"tabSize": 4, "insertSpaces": True}})
            if edits:
                formatted = apply_edits(text, edits)
                version += 1
                server.notify("textDocument/didChange", {
                    "textDocument": {"uri": uri, "version": version},
                    "contentChanges": [{"text": formatted}]})
                diagnosed("didChange to the formatted text")
                again = ask("textDocument/formatting",
                            {"textDocument": {"uri": uri},
                             "options": {"tabSize": 4, "insertSpaces": True}})
                if again:
                    problems.append("lsp formatting is not idempotent: the formatted text "
                                    "gets more edits")
        server.notify("textDocument/didClose", {"textDocument": {"uri": uri}})
    except ServerGone as e:
        problems.append(f"lsp server died: {e}")
    stderr = server.new_stderr()
    if "Traceback" in stderr:
        problems.append("traceback: on the server's stderr: " + stderr[-600:])
    return problems
