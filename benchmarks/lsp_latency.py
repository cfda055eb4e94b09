"""Diagnostics latency of `cosmopc lsp` on the rooms task: from a didChange to its diagnostics.

    python benchmarks/lsp_latency.py --rooms 81 --changes 30

Generates the task with `cosmopc example rooms` (whose cosmop.toml names the scene), starts
the server over stdio, opens the task, then sends `--changes` edits (each a new bound, which
changes the text and keeps it valid) and times each one from the moment the change is written
to the pipe until the server's publishDiagnostics for it is read. Prints the first analysis
(imports, scene and library parsed, cold) and the median and maximum of the edits.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from lsp_client import LspClient


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rooms", type=int, default=81)
    parser.add_argument("--changes", type=int, default=30)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / f"r{args.rooms}"
        subprocess.run([sys.executable, "-m", "cosmop_lang.cli", "example", "rooms", "--rooms",
                        str(args.rooms), "-o", str(folder)], check=True, capture_output=True)
        task = folder / "task.cltl"
        text = task.read_text(encoding="utf-8")
        client = LspClient(cwd=folder)
        try:
            client.initialize(folder)
            start = time.perf_counter()
            uri = client.open(task, text)
            first = client.diagnostics(uri)
            cold = time.perf_counter() - start
            assert first == [], first
            times = []
            bound_line = next(line for line in text.splitlines() if line.startswith("bound "))
            for i in range(args.changes):
                edited = text.replace(bound_line, f"bound {40 + i}")
                start = time.perf_counter()
                client.change(uri, edited, i + 2)
                diags = client.diagnostics(uri)
                times.append(time.perf_counter() - start)
                assert diags == [], diags
        finally:
            client.close()
    print(f"rooms {args.rooms}: first analysis {cold * 1000:.0f} ms; "
          f"{args.changes} changes: median {statistics.median(times) * 1000:.0f} ms, "
          f"max {max(times) * 1000:.0f} ms")


if __name__ == "__main__":
    main()
