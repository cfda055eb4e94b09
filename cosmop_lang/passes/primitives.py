"""Motion primitives and frame conditions as transition constraints over steps 0..K-1.

Every `primitive P[b in SET] := body` becomes one member `P[e]` of the implicit enum `Action`
per element e, and the implicit variable `action` chooses one at every step. Instance P[e]
contributes the constraint "at each step k < K, action == P[e] implies body[b := e]", so its
body may relate state k and k+1 with `next(...)` and `X`. `frame φ` holds at every step k < K.
Each instance is its own named constraint (for `--explain`).
"""

from __future__ import annotations

import itertools

from ..checks.symbols import EnumInfo, SymbolTable, VarInfo, resolve_set
from ..ir import program as P
from ..ir.constraints import Constraint
from ..ir.types import BOOL, enum_type
from .expand import Expander

ACTION_VAR = "action"
ACTION_ENUM = "Action"


def instance_name(prim: P.PrimitiveDecl, combo: tuple[str, ...]) -> str:
    return prim.name if not combo else f"{prim.name}[{', '.join(combo)}]"


def primitive_instances(table: SymbolTable, prim: P.PrimitiveDecl) -> list[tuple[str, ...]]:
    domains = [resolve_set(table, b.set).elements for b in prim.bindings]
    return list(itertools.product(*domains))


def declare_actions(table: SymbolTable) -> None:
    """Add the enum `Action` and the variable `action` when the program has primitives."""
    if not table.primitives:
        return
    members: list[str] = []
    for prim in table.primitives:
        for combo in primitive_instances(table, prim):
            members.append(instance_name(prim, combo))
    span = table.primitives[0].span
    for name in (ACTION_VAR, ACTION_ENUM):
        table.declare(name, span, "the implicit action of the primitives")
    table.enums[ACTION_ENUM] = EnumInfo(ACTION_ENUM, tuple(members), span)
    for m in members:
        table.members[m] = ACTION_ENUM
    table.vars[ACTION_VAR] = VarInfo(ACTION_VAR, enum_type(ACTION_ENUM), span)


def expand_primitives(table: SymbolTable, expander: Expander) -> list[Constraint]:
    """One constraint per primitive instance and per frame condition."""
    out: list[Constraint] = []
    if table.primitives:
        action = expander.var_node(table.vars[ACTION_VAR], (), table.primitives[0].span)
    for prim in table.primitives:
        for combo in primitive_instances(table, prim):
            env = {}
            for b, elem in zip(prim.bindings, combo):
                env[b.name] = expander.element(elem)
            name = instance_name(prim, combo)
            body = expander.formula(prim.body, env, f"as the body of primitive `{prim.name}`")
            member = expander.mk("member", (), (ACTION_ENUM, name), prim.span, enum_type(ACTION_ENUM))
            chosen = expander.mk("cmp", (action, member), "==", prim.span, BOOL)
            guarded = expander.mk("implies", (chosen, body), None, prim.span, BOOL)
            out.append(Constraint(f"primitive {name}", prim.span,
                                  guarded, "steps"))
    for decl in table.frames:
        f = expander.formula(decl.formula, {}, "in `frame`")
        out.append(Constraint("frame", decl.span, f, "steps"))
    return out
