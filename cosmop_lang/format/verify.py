"""The meaning of a module with its spans aside, so the formatter can check its own output."""

from __future__ import annotations

from dataclasses import fields, is_dataclass
from typing import Any

from ..ir import program as P
from ..ir.nodes import Node
from ..source import Source, Span


def module_key(module: P.Module) -> tuple[Any, ...]:
    """A comparable value of every declaration and formula of `module`, spans left out."""
    return tuple(_key(decl) for decl in module.decls)


def _key(value: Any) -> Any:
    if isinstance(value, Node):
        return _node_key(value)
    if isinstance(value, (Span, Source)):
        return None
    if is_dataclass(value) and not isinstance(value, type):
        return (type(value).__name__,
                *(_key(getattr(value, f.name)) for f in fields(value)
                  if not f.name.endswith("span") and not f.name.endswith("spans")))
    if isinstance(value, tuple):
        return tuple(_key(v) for v in value)
    return value


def _node_key(root: Node) -> Any:
    """(op, attr, children) with spans left out; iterative, so depth is no limit."""
    done: dict[int, Any] = {}
    stack: list[tuple[Node, bool]] = [(root, False)]
    while stack:
        node, ready = stack.pop()
        if ready:
            done[id(node)] = (node.op, _key(node.attr), tuple(done[id(a)] for a in node.args))
            continue
        if id(node) in done:
            continue
        stack.append((node, True))
        stack.extend((a, False) for a in node.args)
    return done[id(root)]
