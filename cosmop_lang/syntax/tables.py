"""The grammar's LALR tables as plain data, made by Lark from `grammar/cltl.lark` and kept on disk,
so that a parse that goes well needs neither `import lark` nor Lark's parser objects.

`ParseTables` holds what `syntax.driver` needs: the lexer's one regular expression (the terminals
as `GrammarLexer` orders them), Lark's action and goto tables (by state, by symbol name), and per
rule what Lark's tree builder does with the children (`ChildFilterLALR`: placeholders and
inlined `_rule`s, `?rule` single-child expansion, the callback's name). They are made once per
grammar, Lark version and format (`_key`), written atomically next to Lark's own cache file and
read back with `marshal`. Lark stays the parser generator and the reference: `build_tables` reads
everything from a Lark instance, and any input the driver does not accept is parsed by Lark again.
"""

from __future__ import annotations

import marshal
import os
import sys
from typing import Any

#: the layout of the file; raised when the tables' shape changes
_FORMAT = 1

#: what a rule's reduction does: call the rule's method, keep the single child of a `?rule`
#: (the state changes, the value stays), or make an inline list of a `_rule`'s children
CALL, UNIT, EXPAND1, INLINE = 0, 1, 2, 3


class ParseTables:
    """The plain tables of one grammar (see the module docstring)."""

    __slots__ = ("actions", "end_state", "ignore", "key", "pattern", "pattern_flags",
                 "retyped", "rules", "start_state", "words")

    def __init__(self, data: tuple[Any, ...]) -> None:
        (self.key, self.pattern, self.pattern_flags, self.words, self.retyped, self.ignore,
         self.actions, self.rules, self.start_state, self.end_state) = data

    def data(self) -> tuple[Any, ...]:
        return (self.key, self.pattern, self.pattern_flags, self.words, self.retyped,
                self.ignore, self.actions, self.rules, self.start_state, self.end_state)


def _key(grammar: str, options: str) -> str:
    """What the tables depend on, in full (the file holds it, and is used only if it matches;
    its name has a checksum of it): the grammar, the options, Lark (its install), the code that
    makes them (this module and the lexer's, as installed) and Python."""
    from importlib.machinery import PathFinder

    spec = PathFinder.find_spec("lark")
    lark_file = spec.origin if spec is not None and spec.origin else ""
    try:
        stat = os.stat(lark_file)
        lark_id = f"{lark_file}:{stat.st_size}:{stat.st_mtime_ns}"
    except OSError:
        lark_id = lark_file
    here = os.path.dirname(__file__)
    makers = [os.stat(os.path.join(here, f"{name}.py")) for name in ("lexer", "tables")]
    made_by = ":".join(f"{s.st_size}:{s.st_mtime_ns}" for s in makers)
    return f"{_FORMAT}\0{grammar}\0{options}\0{lark_id}\0{made_by}\0{sys.version_info[:2]}"


def _file_name(key: str) -> str:
    import zlib  # (hashlib loads OpenSSL: a tenth of a trivial solve's start-up)

    return f"cltl-{zlib.crc32(key.encode()):08x}.tables"


def load_tables(grammar: str, options: str, folder: Any) -> ParseTables | None:
    """The tables of `grammar` from the cache `folder`, or None if they are not there yet."""
    if folder is None:
        return None
    key = _key(grammar, options)
    try:
        with open(folder / _file_name(key), "rb") as f:
            data = marshal.load(f)
    except (OSError, ValueError, EOFError, TypeError):
        return None
    if not isinstance(data, tuple) or not data or data[0] != key:
        return None
    try:
        return ParseTables(data)
    except ValueError:  # a file of another shape
        return None


def save_tables(tables: ParseTables, folder: Any) -> None:
    """Write the tables into the cache `folder` (atomically; a failure only costs speed)."""
    if folder is None:
        return
    path = folder / _file_name(tables.key)
    temp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with open(temp, "wb") as f:
            marshal.dump(tables.data(), f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(temp, path)
    except OSError:
        try:
            os.unlink(temp)
        except OSError:
            pass


def build_tables(parser: Any, builder: object, grammar: str, options: str) -> ParseTables | None:
    """The plain tables of a Lark LALR `parser` (built with `GrammarLexer`), for the callbacks of
    `builder`; None if the grammar uses something the driver does not do as Lark does."""
    from lark.parse_tree_builder import maybe_create_child_filter
    from lark.parsers.lalr_analysis import Shift

    from .lexer import GrammarLexer

    lexer = GrammarLexer(parser.lexer_conf)
    if parser.lexer_conf.callbacks or parser.options.postlex is not None:
        return None
    if any(hasattr(builder, t.name) for t in parser.terminals):
        return None  # a terminal callback: not done by the driver
    table = parser.parser.parser.parser.parse_table
    if set(table.start_states) != {"start"} or parser.options.propagate_positions:
        return None
    rules = list(parser.rules)
    index = {id(r): i for i, r in enumerate(rules)}
    actions: list[dict[str, int]] = []
    for state in range(len(table.states)):
        row: dict[str, int] = {}
        for symbol, (action, arg) in table.states[state].items():
            row[str(symbol)] = arg if action is Shift else ~index[id(arg)]
        actions.append(row)
    plain = []
    for r in rules:
        options_ = r.options
        name = str(r.alias or options_.template_source or r.origin.name)
        chain = maybe_create_child_filter(r.expansion, options_.keep_all_tokens, False,
                                          options_.empty_indices)
        include: Any = None
        append_none = 0
        if chain is not None:
            if chain.func.__name__ == "ChildFilterLALR":
                include = tuple((i, bool(e), n) for i, e, n in chain.args[0])
                append_none = chain.args[1]
            else:  # ChildFilterLALR_NoPlaceholders
                include = tuple((i, bool(e), 0) for i, e in chain.args[0])
        expand1 = bool(options_.expand1 and not r.alias)
        has_method = callable(getattr(builder, name, None))
        if expand1 and include is None and len(r.expansion) == 1:
            kind = UNIT
        elif has_method:
            kind = EXPAND1 if expand1 else CALL
        elif r.origin.name.startswith("_"):
            kind = INLINE  # an inlined rule: its children go into the parent's
        else:
            return None  # Lark would build a Tree here: not something our builder gives
        plain.append((len(r.expansion), str(r.origin.name), kind, name if has_method else "",
                      include, append_none))
    if sorted(table.states) != list(range(len(table.states))):
        return None
    data = (_key(grammar, options), str(lexer.pattern.pattern), int(lexer.pattern.flags),
            {str(w): str(t) for w, t in lexer.words.items()},
            tuple(sorted(map(str, lexer.retyped))), tuple(sorted(map(str, lexer.ignore))),
            tuple(actions), tuple(plain), table.start_states["start"], table.end_states["start"])
    return ParseTables(data)
