"""A small LSP client for the tests: JSON-RPC over the stdio of a real `cosmopc lsp` process.

A reader thread collects every message the server sends; `request` waits for the response to
its id, `wait_for` for a notification that satisfies a predicate (both with a timeout, so a hung
server fails the test instead of hanging it).
"""

from __future__ import annotations

import json
import queue
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent

TIMEOUT = 60.0


class LspClient:
    """A running server and the messages it sent."""

    def __init__(self, *args: str, cwd: Path | None = None) -> None:
        self.process = subprocess.Popen(
            [sys.executable, "-m", "cosmop_lang.cli", "lsp", *args], cwd=cwd or ROOT,
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self._next_id = 0
        self._responses: dict[int, dict[str, Any]] = {}
        self._notifications: list[dict[str, Any]] = []
        self._changed = threading.Condition()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self.errors: queue.Queue[str] = queue.Queue()

    # ---- wire ----
    def send_bytes(self, body: bytes) -> None:
        assert self.process.stdin is not None
        self.process.stdin.write(f"Content-Length: {len(body)}\r\n\r\n".encode() + body)
        self.process.stdin.flush()

    def send(self, message: dict[str, Any]) -> None:
        self.send_bytes(json.dumps({"jsonrpc": "2.0", **message}).encode("utf-8"))

    def _read(self) -> None:
        stream = self.process.stdout
        assert stream is not None
        while True:
            length = None
            while True:
                line = stream.readline()
                if not line:
                    return
                line = line.strip()
                if not line:
                    break
                name, _, value = line.decode("ascii").partition(":")
                if name.lower() == "content-length":
                    length = int(value)
            if length is None:
                continue
            message = json.loads(stream.read(length).decode("utf-8"))
            with self._changed:
                if "id" in message and "method" not in message:
                    self._responses[message["id"]] = message
                elif "id" in message:  # a request from the server: answer it
                    self.send({"id": message["id"], "result": None})
                    self._notifications.append(message)
                else:
                    self._notifications.append(message)
                self._changed.notify_all()

    # ---- protocol ----
    def request(self, method: str, params: Any = None, timeout: float = TIMEOUT) -> dict[str, Any]:
        """Send a request; its whole response (`result` or `error`)."""
        self._next_id += 1
        rid = self._next_id
        self.send({"id": rid, "method": method, "params": params})
        with self._changed:
            if not self._changed.wait_for(lambda: rid in self._responses, timeout):
                raise TimeoutError(f"no response to {method} within {timeout} s")
            return self._responses.pop(rid)

    def result(self, method: str, params: Any = None) -> Any:
        response = self.request(method, params)
        assert "error" not in response, response
        return response["result"]

    def notify(self, method: str, params: Any = None) -> None:
        self.send({"method": method, "params": params})

    def wait_for(self, method: str, predicate: Any = lambda p: True,
                 timeout: float = TIMEOUT) -> dict[str, Any]:
        """The params of the first (not yet taken) notification `method` matching `predicate`."""
        def find() -> dict[str, Any] | None:
            for i, n in enumerate(self._notifications):
                if n.get("method") == method and predicate(n.get("params")):
                    return self._notifications.pop(i)
            return None

        with self._changed:
            found: list[dict[str, Any]] = []
            ok = self._changed.wait_for(lambda: bool(found.append(find()) or found[-1]), timeout)
            if not ok:
                raise TimeoutError(f"no {method} notification within {timeout} s")
            return found[-1]["params"]

    def diagnostics(self, uri: str) -> list[dict[str, Any]]:
        """The next diagnostics published for `uri`."""
        return self.wait_for("textDocument/publishDiagnostics",
                             lambda p: p["uri"] == uri)["diagnostics"]

    def initialize(self, root: Path, options: dict[str, Any] | None = None,
                   capabilities: dict[str, Any] | None = None) -> dict[str, Any]:
        result = self.result("initialize", {
            "processId": None, "rootUri": root.as_uri(), "capabilities": capabilities or {},
            "workspaceFolders": [{"uri": root.as_uri(), "name": root.name}],
            "initializationOptions": options or {}})
        self.notify("initialized", {})
        return result

    def open(self, path: Path, text: str | None = None, version: int = 1) -> str:
        uri = path.as_uri()
        self.notify("textDocument/didOpen", {"textDocument": {
            "uri": uri, "languageId": "cltl", "version": version,
            "text": path.read_text(encoding="utf-8") if text is None else text}})
        return uri

    def change(self, uri: str, text: str, version: int) -> None:
        self.notify("textDocument/didChange", {"textDocument": {"uri": uri, "version": version},
                                               "contentChanges": [{"text": text}]})

    def close(self) -> int:
        """shutdown + exit; the server's exit code."""
        if self.process.poll() is None:
            try:
                self.request("shutdown", None, timeout=10)
                self.notify("exit")
            except (TimeoutError, BrokenPipeError, OSError):
                pass
        try:
            return self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            return self.process.wait()
        finally:
            for stream in (self.process.stdin, self.process.stdout, self.process.stderr):
                if stream is not None:
                    stream.close()


def pos(text: str, needle: str, nth: int = 0, delta: int = 0) -> dict[str, int]:
    """The LSP position (UTF-16) of the nth occurrence of `needle` in `text`, plus `delta`."""
    at = -1
    for _ in range(nth + 1):
        at = text.index(needle, at + 1)
    at += delta
    line = text.count("\n", 0, at)
    col_text = text[text.rfind("\n", 0, at) + 1:at]
    return {"line": line, "character": len(col_text.encode("utf-16-le")) // 2}
