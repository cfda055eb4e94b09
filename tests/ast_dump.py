"""A text dump of a parsed module, spans included, for the front end's golden test.

Every declaration is one line: its class and fields; expression nodes are s-expressions with the
character range `@START-END` of every node (atoms too), so a change of shape or of a single span
shows in a diff. A text that does not parse dumps its error: class, spans, message and hint.
The walk is iterative, so deep formulas dump too.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from fractions import Fraction
from typing import Any

from cosmop_lang.errors import CosmopError
from cosmop_lang.ir.nodes import Node
from cosmop_lang.source import Source, Span


def dump_value(value: Any) -> str:
    """Any AST value as text: nodes, spans, dataclasses, tuples, atoms."""
    out: list[str] = []
    stack: list[Any] = [value]
    while stack:
        item = stack.pop()
        if isinstance(item, _Text):
            out.append(item.text)
        elif isinstance(item, Span):
            out.append(f"@{item.start}-{item.end}")
        elif isinstance(item, Node):
            out.append(f"({item.op} ")
            stack.append(_Text(")"))
            for child in reversed(item.args):
                stack.append(child)
                stack.append(_Text(" "))
            stack.append(item.span)
            stack.append(_Text(" "))
            stack.append(item.attr)
        elif dataclasses.is_dataclass(item) and not isinstance(item, type):
            out.append(f"{type(item).__name__}(")
            stack.append(_Text(")"))
            fields = dataclasses.fields(item)
            for i, f in enumerate(reversed(fields)):
                stack.append(getattr(item, f.name))
                stack.append(_Text(f"{' ' if i < len(fields) - 1 else ''}{f.name}="))
        elif isinstance(item, (tuple, list)):
            out.append("[")
            stack.append(_Text("]"))
            for i, child in enumerate(reversed(item)):
                stack.append(child)
                if i < len(item) - 1:
                    stack.append(_Text(" "))
        elif isinstance(item, Fraction):
            out.append(str(item))
        else:
            out.append(repr(item))
    return "".join(out)


class _Text:
    __slots__ = ("text",)

    def __init__(self, text: str) -> None:
        self.text = text


def dump_error(error: CosmopError) -> str:
    spans = " ".join(f"@{s.start}-{s.end}" for s in error.spans)
    return f"error {type(error).__name__} {spans} {error.message!r} hint={error.hint!r}"


def dump_text(name: str, text: str, parse: Any) -> str:
    """The dump of `parse(Source(name, text))`: one line per declaration, or the error."""
    try:
        module = parse(Source(name, text))
    except CosmopError as e:
        return dump_error(e)
    return "\n".join(dump_value(d) for d in module.decls)


def dump_corpus(cases: Iterable[tuple[str, str]], parse: Any) -> str:
    """`== NAME ==` and the dump of each (name, text)."""
    return "".join(f"== {name} ==\n{dump_text(name, text, parse)}\n" for name, text in cases)
