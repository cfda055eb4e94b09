"""The import graph between the parts of `cosmop_lang` (its subpackages and top-level modules).

    python benchmarks/import_graph.py [--edges] [--root PATH/cosmop_lang]

Counts module-level, function-level and TYPE_CHECKING imports alike. Prints each part's imports
with the layer order of the package docstring, every upward arrow (an import of a higher layer)
and every cycle between parts; exits 1 if there is either.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent / "cosmop_lang"


def part(module: str) -> str:
    """`cosmop_lang.temporal.lower` -> `temporal`; `cosmop_lang.cli` -> `cli`; a name of the
    package itself (`from . import __version__`) -> `__init__`."""
    pieces = module.split(".")
    if len(pieces) < 2:
        return "__init__"
    name = pieces[1]
    if (ROOT / name).is_dir() or (ROOT / f"{name}.py").is_file():
        return name
    return "__init__"


def edges() -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for f in sorted(ROOT.rglob("*.py")):
        rel = f.relative_to(ROOT.parent).with_suffix("")
        mod = ".".join(rel.parts).removesuffix(".__init__")
        pkg = mod if f.name == "__init__.py" else mod.rsplit(".", 1)[0]
        for n in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            targets: list[str] = []
            if isinstance(n, ast.Import):
                targets = [a.name for a in n.names]
            elif isinstance(n, ast.ImportFrom):
                base = n.module or ""
                if n.level:
                    up = pkg.split(".")[: len(pkg.split(".")) - n.level + 1]
                    base = ".".join(up + ([base] if base else []))
                targets = [base] if n.module else [f"{base}.{a.name}" for a in n.names]
            for t in targets:
                if t.startswith("cosmop_lang.") and part(t) != part(mod):
                    out.setdefault(part(mod), set()).add(part(t))
    return out


def layer_order() -> list[list[str]]:
    """The layers, bottom first, from the `Layers` block of the package docstring."""
    doc = ast.get_docstring(ast.parse((ROOT / "__init__.py").read_text(encoding="utf-8"))) or ""
    lines = doc.split("Layers, from the bottom", 1)[-1].splitlines()[1:]
    layers = []
    for line in lines:
        line = line.strip()
        if not line:
            if layers:
                break
            continue
        layers.append([w.strip() for w in line.split(":", 1)[-1].split(",") if w.strip()])
    return layers


def cycles(graph: dict[str, set[str]]) -> list[tuple[str, str]]:
    def reaches(a: str, b: str) -> bool:
        seen, stack = set(), [a]
        while stack:
            x = stack.pop()
            for y in graph.get(x, ()):
                if y == b:
                    return True
                if y not in seen:
                    seen.add(y)
                    stack.append(y)
        return False

    return sorted({tuple(sorted((a, b))) for a in graph for b in graph[a] if reaches(b, a)})


def main() -> int:
    global ROOT
    if "--root" in sys.argv:
        ROOT = Path(sys.argv[sys.argv.index("--root") + 1]).resolve()
    graph = edges()
    layers = layer_order()
    rank = {name: i for i, names in enumerate(layers) for name in names}
    bad = 0
    if "--edges" in sys.argv:
        for a in sorted(graph, key=lambda x: (rank.get(x, -1), x)):
            print(f"{a:>12} [{rank.get(a, '?')}] -> {', '.join(sorted(graph[a]))}")
    for a, targets in sorted(graph.items()):
        for b in sorted(targets):
            if a not in rank or b not in rank:
                print(f"unranked: {a} -> {b} (add it to the layer list)")
                bad += 1
            elif rank[b] > rank[a]:
                print(f"upward: {a} [{rank[a]}] -> {b} [{rank[b]}]")
                bad += 1
    for a, b in cycles(graph):
        print(f"cycle: {a} <-> {b}")
        bad += 1
    print(f"{sum(len(t) for t in graph.values())} arrows between {len(graph)} parts; "
          f"{bad} problems")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
