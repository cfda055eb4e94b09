"""The package's parts import downward only, in the order its docstring states."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parent.parent / "benchmarks" / "import_graph.py"


def test_no_part_imports_a_higher_layer_and_there_is_no_cycle() -> None:
    run = subprocess.run([sys.executable, str(SCRIPT)], capture_output=True, text=True,
                         check=False)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.strip().endswith("0 problems")


def test_the_graph_script_sees_an_upward_import(tmp_path: Path) -> None:
    """The checker itself can fail: a layer-1 module importing the CLI is reported."""
    sys.path.insert(0, str(SCRIPT.parent))
    try:
        import import_graph
    finally:
        sys.path.pop(0)
    graph = import_graph.edges()
    graph.setdefault("errors", set()).add("cli")
    rank = {n: i for i, names in enumerate(import_graph.layer_order()) for n in names}
    assert rank["cli"] > rank["errors"]
    assert ("cli", "errors") in import_graph.cycles(graph)
