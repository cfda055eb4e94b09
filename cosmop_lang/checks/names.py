"""Static name checks of definition bodies, so an unused `def` with a typo is still an error.

Expansion resolves names only where a definition is used; this walk checks every body once,
with its parameters and the names bound by quantifiers inside it in scope.
"""

from __future__ import annotations

from ..errors import NameError_
from ..ir.nodes import Node
from ..syntax.foreign import foreign_word_hint
from .symbols import SymbolTable, suggest

_BUILTINS = {"min", "max", "abs", "ite"}


def check_definition_names(table: SymbolTable) -> None:
    """Every name in every `def` body is a parameter, a bound variable or declared."""
    known = set(table.all_names()) | {"action"}
    for d in table.defs.values():
        stack: list[tuple[Node, frozenset[str]]] = [(d.body, frozenset(d.params or ()))]
        while stack:
            node, scope = stack.pop()
            if node.op == "name" and node.attr not in scope and node.attr not in known:
                raise NameError_(
                    f"unknown name `{node.attr}` in definition `{d.name}`"
                    f"{suggest(node.attr, sorted(scope | known))}", node.span)
            if node.op == "call" and node.attr not in _BUILTINS and node.attr not in table.defs:
                raise NameError_(
                    f"unknown definition `{node.attr}`{suggest(node.attr, list(table.defs))}",
                    node.span, hint=foreign_word_hint(node.attr))
            if node.op in ("forall", "exists"):
                scope = scope | {b.name for b in node.attr}
            if node.op == "field":
                stack.append((node.args[0], scope))
                continue
            stack.extend((a, scope) for a in node.args)
