"""The lookup of imported files: where `import lib` points, and a file with its imports loaded.

A neutral module below `check/`, the compiler and the certifier: all of them load the same
files, and only the parser and this lookup are shared between the compiler and the certifier.
"""

from __future__ import annotations

from pathlib import Path

from .errors import NameError_
from .ir import program as P
from .resources import data_dir
from .source import Source, Span
from .syntax.build import parse_module


def find_import(name: str, importer: Source, span: Span) -> Path:
    """Where `import name` points: the bundled stdlib first, then beside the importing file."""
    stdlib = data_dir("stdlib") / f"{name}.cltl"
    if stdlib.is_file():
        return stdlib
    here = Path(importer.name).parent / f"{name}.cltl"
    if here.is_file():
        return here
    raise NameError_(f"cannot find library `{name}` (looked for {name}.cltl in the standard "
                     f"library and beside {importer.name})", span)


def load_modules(source: Source) -> list[P.Module]:
    """Parse a source and, depth first, the libraries it imports (each once)."""
    modules: list[P.Module] = []
    seen: set[str] = set()

    def visit(src: Source) -> None:
        module = parse_module(src)
        for decl in module.decls:
            if isinstance(decl, P.ImportDecl):
                path = find_import(decl.name, src, decl.span)
                key = str(path.resolve())
                if key in seen:
                    continue
                seen.add(key)
                visit(Source.from_file(path))
        modules.append(module)

    seen.add(str(Path(source.name).resolve()))
    visit(source)
    return modules
