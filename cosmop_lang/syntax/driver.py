"""The LALR loop over the grammar's plain tables (`syntax.tables`): lexing and parsing in one pass,
each reduction calling the `AstBuilder` method Lark would call, with the same children.

It does what Lark's LALR parser does with our options (`keep_all_tokens`, `maybe_placeholders`,
the embedded transformer), in a third of the time: the `?rule` reductions that only pass their
child on change the state and nothing else, and no call goes through Lark's wrappers. It knows
no error messages: at the first token it cannot take it raises `NotParsed`, and the caller has
Lark parse the text again, which finds the same error and says it as always.
"""

from __future__ import annotations

import re
from typing import Any

from .tables import CALL, EXPAND1, INLINE, UNIT, ParseTables


class NotParsed(Exception):
    """The text is not in the grammar (or not lexed): Lark tells why."""


class Tok(str):
    """A token: its text, its terminal's name (`type`) and its offsets in the text."""

    __slots__ = ("end_pos", "start_pos", "type", "value")
    type: str
    value: str
    start_pos: int
    end_pos: int


class _Inline(list):  # type: ignore[type-arg]
    """The children of an inlined `_rule`, spliced into the parent's."""

    __slots__ = ()


class Driver:
    """Parses texts with one set of tables and one builder (not thread-safe: one at a time)."""

    def __init__(self, tables: ParseTables, builder: object) -> None:
        self.pattern = re.compile(tables.pattern, tables.pattern_flags)
        self.words: dict[str, str] = tables.words
        self.retyped = frozenset(tables.retyped)
        self.ignore = frozenset(tables.ignore)
        self.actions: tuple[dict[str, int], ...] = tables.actions
        self.start_state: int = tables.start_state
        self.end_state: int = tables.end_state
        self.rules: tuple[Any, ...] = tuple(
            (size, origin, kind, getattr(builder, name) if name else None, include, append_none)
            for size, origin, kind, name, include, append_none in tables.rules)
        #: (state below, state on top, token kind) -> the state on top after the `?rule`
        #: reductions that follow (they depend on nothing else): most of the reductions
        self._units: dict[tuple[int, int, str], int] = {}

    def _after_units(self, below: int, action: int, kind: str) -> int:
        """The state on top after reducing `?rule: child` rules over `below` while the token
        `kind` asks for them, starting with the reduction `action`."""
        actions, rules = self.actions, self.rules
        while True:
            top = actions[below][rules[~action][1]]
            action = actions[top].get(kind)  # type: ignore[assignment]
            if action is None or action >= 0 or rules[~action][2] != UNIT:
                return top

    def parse(self, text: str, pos: int = 0, end: int | None = None) -> Any:
        """The builder's value of the text (or of text[pos:end]); `NotParsed` if it is not one."""
        end = len(text) if end is None else end
        actions, rules = self.actions, self.rules
        match = self.pattern.match
        ignore, retyped, words = self.ignore, self.retyped, self.words
        new = str.__new__
        states = [self.start_state]
        values: list[Any] = []
        push_state, push_value = states.append, values.append
        units = self._units
        kind = ""
        while True:
            if pos < end:
                found = match(text, pos, end)
                if found is None:
                    raise NotParsed
                kind = found.lastgroup  # type: ignore[assignment]  # (every group is named)
                stop = found.end()
                if kind in ignore:
                    pos = stop
                    continue
                value = found.group()
                if kind in retyped:
                    kind = words.get(value, kind)
                tok = new(Tok, value)
                tok.type, tok.value, tok.start_pos, tok.end_pos = kind, value, pos, stop
                pos = stop
            else:
                kind = "$END"
            while True:
                action = actions[states[-1]].get(kind)
                if action is None:
                    raise NotParsed
                if action >= 0:
                    if kind == "$END":
                        raise NotParsed
                    push_state(action)
                    push_value(tok)
                    break
                size, origin, how, method, include, append_none = rules[~action]
                if how == UNIT:  # `?rule: child`: the value stays, the state changes
                    below = states[-2]
                    key = (below, states[-1], kind)
                    top = units.get(key)
                    if top is None:  # the chain of such reductions, once per key
                        top = units[key] = self._after_units(below, action, kind)
                    states[-1] = top
                else:
                    if size:
                        children = values[-size:]
                        del values[-size:]
                        del states[-size:]
                    else:
                        children = []
                    if include is not None:
                        children = _filtered(children, include, append_none)
                    if how == CALL:
                        result = method(children)
                    elif how == EXPAND1:
                        result = children[0] if len(children) == 1 else method(children)
                    else:  # INLINE
                        result = _Inline(children)
                    push_value(result)
                    push_state(actions[states[-1]][origin])
                if kind == "$END" and states[-1] == self.end_state:
                    return values[-1]


def _filtered(children: list[Any], include: tuple[tuple[int, bool, int], ...],
              append_none: int) -> list[Any]:
    """Lark's `ChildFilterLALR`: placeholders (None) for absent `[x]`, `_rule`s spliced in."""
    out: list[Any] = []
    for i, expand, nones in include:
        if nones:
            out += [None] * nones
        if expand:
            out += children[i]
        else:
            out.append(children[i])
    if append_none:
        out += [None] * append_none
    return out


__all__ = ["CALL", "EXPAND1", "INLINE", "UNIT", "Driver", "NotParsed", "Tok"]
