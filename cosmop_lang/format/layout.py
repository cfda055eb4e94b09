"""The canonical layout of a `.cltl` module: printed from its AST, with its comments.

Rules: operators in their symbol form (`&`, `|`, `->`, `F`, `U`) with spaces around binary
ones; parentheses only where the grammar needs them, plus around a relation or a term under a
prefix operator (`!(c > 0)`) and around a chain broken inside another broken chain; a statement
that does not fit in `WIDTH` columns breaks at its loosest operator, one operand per line, the
operators hanging left of the operands; a quantifier that does not fit puts its body on the
next line, indented by 4; the body of a long `def` or `primitive` starts on the line after
`:=`. Blank lines between statements are kept, at most one. Comments stay where they were: on
their own lines before a statement or an operand, or at the end of the line of what they follow.
A statement with a comment where none of these fits (inside a call's arguments, a declaration's
head) is kept as written.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

from ..ir import program as P
from ..ir.nodes import BINARY_TEMPORAL, INTERVAL_BINARY, INTERVAL_UNARY, UNARY_TEMPORAL, Node
from ..source import Source
from .comments import Comment, has_newline, scan_comments

#: the widest line the layout aims for (comments aside)
WIDTH = 100
#: the indentation of a body on its own line
INDENT = 4

_BINARY_SYMBOL = {"iff": "<->", "implies": "->", "or": "|", "and": "&", "add": "+", "sub": "-",
                  "mul": "*", "div": "/"}
_LEVEL = {"iff": 1, "implies": 2, "or": 3, "and": 4, "forall": 6, "exists": 6, "not": 6,
          "chain": 7, "add": 8, "sub": 8, "mul": 9, "div": 9, "neg": 10}
for _op in BINARY_TEMPORAL:
    _LEVEL[_op] = 5
for _op in UNARY_TEMPORAL | INTERVAL_UNARY:
    _LEVEL[_op] = 6
for _op in INTERVAL_BINARY:
    _LEVEL[_op] = 5
_ATOM = 11
_UNARY = UNARY_TEMPORAL | INTERVAL_UNARY | {"not"}
_TEMPORAL_BINARY = BINARY_TEMPORAL | INTERVAL_BINARY


def window_text(node: Node) -> str:
    """`F[0, N]` of an interval operator node (surface args: the window's bounds first)."""
    printer = Printer()
    return f"{node.op[:-2]}[{printer.flat(node.args[0])}, {printer.flat(node.args[1])}]"


def unary_operand(node: Node) -> Node:
    """The operand of a prefix operator (after the window of `F[a,b]`)."""
    return node.args[2] if node.op in INTERVAL_UNARY else node.args[0]


def _temporal_sides(node: Node) -> tuple[Node, str, Node]:
    """A binary temporal node as (left, operator text, right)."""
    if node.op in INTERVAL_BINARY:
        return node.args[2], window_text(node), node.args[3]
    return node.args[0], _BINARY_SYMBOL.get(node.op, node.op), node.args[1]


def level(node: Node) -> int:
    """The precedence level of a node's operator (1 loosest .. 11 atoms)."""
    return _LEVEL.get(node.op, _ATOM)


def chain_parts(node: Node) -> tuple[list[Node], list[str], int] | None:
    """A binary-operator node as a flat chain: operands, operator symbols between them, and the
    level each operand needs to stand without parentheses. None for other nodes."""
    op = node.op
    if op in ("and", "or"):
        return list(node.args), [_BINARY_SYMBOL[op]] * (len(node.args) - 1), _LEVEL[op] + 1
    if op == "chain":
        return list(node.args), list(node.attr), 8
    if op in ("iff", "add", "sub", "mul", "div"):  # left-associative: follow the left spine
        group = {"iff": ("iff",), "add": ("add", "sub"), "sub": ("add", "sub"),
                 "mul": ("mul", "div"), "div": ("mul", "div")}[op]
        operands: list[Node] = []
        ops: list[str] = []
        while node.op in group:
            operands.append(node.args[1])
            ops.append(_BINARY_SYMBOL[node.op])
            node = node.args[0]
        operands.append(node)
        return operands[::-1], ops[::-1], _LEVEL[op] + 1
    if op == "implies" or op in _TEMPORAL_BINARY:  # right-associative: follow the right spine
        temporal = op in _TEMPORAL_BINARY
        operands, ops = [], []
        while node.op == op or (temporal and node.op in _TEMPORAL_BINARY):
            left, symbol, node = _temporal_sides(node)
            operands.append(left)
            ops.append(symbol)
        operands.append(node)
        return operands, ops, _LEVEL[op] + 1
    return None


@dataclass
class Line:
    """One output line: code (the first line of a block without its indentation) and the
    comments at its end."""

    code: str
    comment: str | None = None

    def add_comment(self, text: str) -> None:
        self.comment = text if self.comment is None else f"{self.comment} {text}"


@dataclass
class Notes:
    """Where the comments inside one statement go."""

    leading: dict[int, list[str]] = field(default_factory=dict)
    trailing: dict[int, list[str]] = field(default_factory=dict)
    #: comments at the end of a head line (`spec`, `def f :=`, `forall x in S:`), by structure
    head: dict[int, list[str]] = field(default_factory=dict)
    #: nodes that must be printed broken (they hold comments)
    forced: set[int] = field(default_factory=set)


_STATEMENT = -1  # the key of the statement itself in `Notes.head`


class Printer:
    """Prints formulas of one statement, flat or broken, with its `Notes`."""

    def __init__(self, notes: Notes | None = None) -> None:
        self.notes = notes or Notes()
        self._flat: dict[tuple[int, bool], str] = {}

    # ---- parentheses ----
    @staticmethod
    def needs_parens(node: Node, min_level: int, tail: bool) -> bool:
        """Whether `node` needs parentheses where operands of `min_level` stand, `tail` telling
        whether a binary operator follows it (a quantifier's body would swallow it)."""
        if level(node) < min_level:
            return True
        return tail and node.op in ("forall", "exists")

    @staticmethod
    def _operand_parens(node: Node, tail: bool) -> bool:
        """Parentheses of a prefix operator's operand: needed, or a relation or term."""
        return Printer.needs_parens(node, 6, tail) or 7 <= level(node) <= 10

    # ---- flat text ----
    def flat(self, node: Node, min_level: int = 1, tail: bool = False,
             force_parens: bool = False) -> str:
        if force_parens or self.needs_parens(node, min_level, tail):
            return "(" + self._flat_core(node, False) + ")"
        return self._flat_core(node, tail)

    def _flat_core(self, node: Node, tail: bool) -> str:
        key = (id(node), tail)
        text = self._flat.get(key)
        if text is None:
            text = self._flat_text(node, tail)
            self._flat[key] = text
        return text

    def _flat_text(self, node: Node, tail: bool) -> str:
        parts = chain_parts(node)
        if parts is not None:
            operands, ops, need = parts
            last = len(operands) - 1
            out = [self.flat(operands[0], need, tail if last == 0 else True)]
            for j, (op, item) in enumerate(zip(ops, operands[1:]), 1):
                out.append(f" {op} ")
                out.append(self.flat(item, need, tail if j == last else True))
            return "".join(out)
        op = node.op
        if op in ("forall", "exists"):
            return f"{quantifier_head(node)} {self.flat(node.args[0])}"
        if op in _UNARY:
            operand = unary_operand(node)
            parens = self._operand_parens(operand, tail)
            return unary_prefix(op, parens, node) + self.flat(operand, 6, tail, parens)
        if op == "neg":
            return "-" + self.flat(node.args[0], 10, tail)
        return self._atom_text(node)

    def _atom_text(self, node: Node) -> str:
        op = node.op
        if op == "name":
            return str(node.attr)
        if op == "num":
            span = node.span
            assert span is not None
            return span.source.text[span.start:span.end]
        if op == "bool":
            return "true" if node.attr else "false"
        if op == "last0":
            return "last"
        if op == "lastf":
            return f"last({self.flat(node.args[0])})"
        if op == "shift":
            return f"{node.attr}({self.flat(node.args[0])})"
        if op == "call":
            return f"{node.attr}({', '.join(self.flat(a) for a in node.args)})"
        if op == "field":
            return f"{self.flat(node.args[0], _ATOM)}.{node.attr}"
        if op == "index":
            base, *index = node.args
            return f"{self.flat(base, _ATOM)}[{', '.join(self.flat(a) for a in index)}]"
        raise ValueError(f"the formatter has no layout for `{op}` nodes")  # pragma: no cover

    # ---- broken layout ----
    def lines(self, node: Node, col: int, indent: int, min_level: int = 1, tail: bool = False,
              reserve: int = 0, *, in_chain: bool = False, force_parens: bool = False
              ) -> list[Line]:
        """`node` laid out from column `col` (the first line's code without indentation; later
        lines carry theirs). `indent` is the column of the enclosing operand's line, `reserve`
        the width of what follows on the last line."""
        parens = force_parens or self.needs_parens(node, min_level, tail)
        if id(node) not in self.notes.forced:
            text = self.flat(node, min_level, tail, parens)
            if col + len(text) + reserve <= WIDTH:
                return [Line(text)]
        if not parens and in_chain and chain_parts(node) is not None:
            parens = True  # a broken chain inside a broken chain: parenthesised, for the eye
        if parens:
            out = self._broken(node, col + 1, indent, False, reserve + 1)
            out[0].code = "(" + out[0].code
            out[-1].code += ")"
            return out
        return self._broken(node, col, indent, tail, reserve)

    def _broken(self, node: Node, col: int, indent: int, tail: bool, reserve: int) -> list[Line]:
        parts = chain_parts(node)
        if parts is not None:
            return self._broken_chain(parts, col, tail, reserve)
        op = node.op
        notes = self.notes
        if op in ("forall", "exists"):
            body = node.args[0]
            head = Line(quantifier_head(node))
            for text in notes.head.get(id(node), ()):
                head.add_comment(text)
            out = [head]
            body_col = indent + INDENT
            out.extend(Line(" " * body_col + c) for c in notes.leading.get(id(body), ()))
            body_lines = self.lines(body, body_col, body_col, 1, False, reserve)
            body_lines[0].code = " " * body_col + body_lines[0].code
            return out + body_lines
        if op in _UNARY or op == "neg":
            operand = unary_operand(node)
            if op == "neg":
                prefix, need, parens = "-", 10, False
            else:
                parens = self._operand_parens(operand, tail)
                prefix, need = unary_prefix(op, parens, node), 6
            out = self.lines(operand, col + len(prefix), indent, need, tail, reserve,
                             force_parens=parens)
            out[0].code = prefix + out[0].code
            return out
        return [Line(self._atom_text(node))]

    def _broken_chain(self, parts: tuple[list[Node], list[str], int], col: int, tail: bool,
                      reserve: int) -> list[Line]:
        operands, ops, need = parts
        last = len(operands) - 1
        out: list[Line] = []
        for j, item in enumerate(operands):
            item_tail = tail if j == last else True
            item_reserve = reserve if j == last else 0
            block = self.lines(item, col, col, need, item_tail, item_reserve, in_chain=True)
            if j > 0:
                op = ops[j - 1]
                at = " " * max(0, col - len(op) - 1)
                out.extend(Line(at + c) for c in self.notes.leading.get(id(item), ()))
                pad = at + op + " " if col >= len(op) + 1 else op + " "
                block[0].code = pad + block[0].code
            for text in self.notes.trailing.get(id(item), ()):
                block[-1].add_comment(text)
            out.extend(block)
        return out


def unary_prefix(op: str, parens: bool, node: Node | None = None) -> str:
    """`!`, or an operator letter (with its window) and a space unless parentheses follow."""
    word = "!" if op == "not" else window_text(node) if node is not None and op in INTERVAL_UNARY \
        else op
    return word if word == "!" or parens else word + " "


def set_ref_text(ref: P.SetRef) -> str:
    if ref.literal is not None:
        return "{" + ", ".join(ref.literal) + "}"
    return ".".join(ref.path)


def binding_text(b: P.Binding) -> str:
    return f"{b.name} in {set_ref_text(b.set)}"


def quantifier_head(node: Node) -> str:
    return f"{node.op} {', '.join(binding_text(b) for b in node.attr)}:"


# ---- statements ----
def statement_head(decl: P.Decl) -> tuple[str, Node | None]:
    """The text of a statement up to its formula, and the formula (None for declarations)."""
    if isinstance(decl, P.VarDecl):
        sets = f"[{', '.join(set_ref_text(s) for s in decl.index_sets)}]" if decl.index_sets else ""
        return f"var {decl.name}{sets}: {decl.type_name}", None
    if isinstance(decl, P.ConstDecl):
        return f"const {decl.name} =", decl.value
    if isinstance(decl, P.SetDecl):
        return f"set {decl.name} = {{{', '.join(decl.elements)}}}", None
    if isinstance(decl, P.EnumDecl):
        return f"enum {decl.name} {{ {', '.join(decl.members)} }}", None
    if isinstance(decl, P.BoundDecl):
        return "bound", decl.value
    if isinstance(decl, P.SemanticsDecl):
        return f"semantics {decl.kind}", None
    if isinstance(decl, P.DefDecl):
        params = "" if decl.params is None else f"({', '.join(decl.params)})"
        return f"def {decl.name}{params} :=", decl.body
    if isinstance(decl, P.SpecDecl):
        return "spec", decl.formula
    if isinstance(decl, P.ImportDecl):
        return f"import {decl.name}", None
    if isinstance(decl, P.SceneDecl):
        return f"scene {decl.name}", None
    if isinstance(decl, P.PrimitiveDecl):
        bindings = f"[{', '.join(binding_text(b) for b in decl.bindings)}]" if decl.bindings else ""
        return f"primitive {decl.name}{bindings} :=", decl.body
    if isinstance(decl, P.FrameDecl):
        return "frame", decl.formula
    if isinstance(decl, P.InitDecl):
        return "init", decl.formula
    if isinstance(decl, P.PropertyDecl):
        return f"property {decl.name} :=", decl.formula
    raise ValueError(f"the formatter has no layout for {type(decl).__name__}")  # pragma: no cover


def statement_lines(decl: P.Decl, notes: Notes | None = None) -> list[Line]:
    """A statement laid out from column 0."""
    head, root = statement_head(decl)
    if root is None:
        return [Line(head)]
    printer = Printer(notes)
    notes = printer.notes
    head_comments = notes.head.get(_STATEMENT, [])
    leading = notes.leading.get(id(root), [])
    if not head_comments and not leading and id(root) not in notes.forced:
        text = printer.flat(root)
        if len(head) + 1 + len(text) <= WIDTH:
            return [Line(f"{head} {text}")]
    own_line = (head_comments or leading or isinstance(decl, (P.DefDecl, P.PrimitiveDecl)))
    if not own_line:
        body = printer.lines(root, len(head) + 1, 0)
        body[0].code = f"{head} {body[0].code}"
        return body
    first = Line(head)
    for text in head_comments:
        first.add_comment(text)
    out = [first, *(Line(" " * INDENT + c) for c in leading)]
    body = printer.lines(root, INDENT, INDENT)
    body[0].code = " " * INDENT + body[0].code
    return out + body


# ---- comments inside a statement ----
@dataclass
class _Gap:
    start: int
    end: int
    #: the node before the gap (None: the head of a statement or quantifier), the one after
    before: Node | None
    after: Node
    owner: int
    ancestors: tuple[int, ...]
    head_end: int


def _gaps(root: Node, head_end: int, text: str, comments: list[Comment]) -> list[_Gap]:
    """The places between the operands of the breakable structures of a statement's formula."""
    gaps = [_Gap(head_end, root.span.start if root.span else head_end, None, root, _STATEMENT,
                 (), head_end)]
    stack: list[tuple[Node, tuple[int, ...]]] = [(root, ())]
    while stack:
        node, ancestors = stack.pop()
        here = (*ancestors, id(node))
        parts = chain_parts(node)
        if parts is not None:
            operands = parts[0]
            for a, b in itertools.pairwise(operands):
                if a.span is not None and b.span is not None:
                    gaps.append(_Gap(a.span.end, b.span.start, a, b, id(node), here, a.span.end))
            stack.extend((item, here) for item in operands)
        elif node.op in ("forall", "exists"):
            body = node.args[0]
            last = node.attr[-1].set.span if node.attr else None
            if last is not None and body.span is not None:
                colon = _next_code(text, last.end, comments)
                if colon < len(text) and text[colon] == ":":
                    gaps.append(_Gap(colon + 1, body.span.start, None, body, id(node), here,
                                     colon + 1))
            stack.append((body, here))
        elif node.op in _UNARY or node.op == "neg":
            stack.append((unary_operand(node), here))
    return gaps


def _next_code(text: str, pos: int, comments: list[Comment]) -> int:
    """The offset of the first character at or after `pos` that is neither space nor comment."""
    starts = {c.start: c.end for c in comments}
    while pos < len(text):
        if text[pos] in " \t\r\n\f":
            pos += 1
        elif pos in starts:
            pos = starts[pos]
        else:
            break
    return pos


def attach_comments(root: Node, head_end: int, text: str, inside: list[Comment]
                    ) -> Notes | None:
    """Where each comment inside a statement goes; None when one fits no place."""
    notes = Notes()
    if not inside:
        return notes
    gaps = _gaps(root, head_end, text, inside)
    for c in inside:
        gap = next((g for g in gaps if g.start <= c.start and c.end <= g.end), None)
        if gap is None:
            return None
        body = c.text
        if gap.before is None:  # after a head
            if has_newline(text, gap.head_end, c.start):
                notes.leading.setdefault(id(gap.after), []).append(body)
            else:
                notes.head.setdefault(gap.owner, []).append(body)
        elif has_newline(text, gap.head_end, c.start):
            notes.leading.setdefault(id(gap.after), []).append(body)
        else:
            notes.trailing.setdefault(id(gap.before), []).append(body)
        if gap.owner != _STATEMENT:
            notes.forced.update(gap.ancestors)
    return notes


# ---- modules ----
def format_module(module: P.Module, extents: list[tuple[int, int]]) -> str:
    """The canonical text of a parsed module; `extents` are its statements' [start, end)."""
    text = module.source.text
    comments = scan_comments(text)
    out: list[Line] = []
    last_end = 0  # where the last thing written (statement or comment) ended
    ci = 0

    def place(c: Comment) -> None:
        if out and not has_newline(text, last_end, c.start):
            out[-1].add_comment(_lines_of(c.text))  # on the line of what it follows
            return
        if out and _blank(text[last_end:c.start]):
            out.append(Line(""))
        out.append(Line("", _lines_of(c.text)))

    for decl, (start, end) in zip(module.decls, extents, strict=True):
        while ci < len(comments) and comments[ci].start < start:
            place(comments[ci])
            last_end = comments[ci].end
            ci += 1
        if out and _blank(text[last_end:start]):
            out.append(Line(""))
        inside = []
        while ci < len(comments) and comments[ci].start < end:
            inside.append(comments[ci])
            ci += 1
        out.extend(_statement(decl, text, start, end, inside))
        last_end = end
    for c in comments[ci:]:
        place(c)
        last_end = c.end
    return render(out)


def _statement(decl: P.Decl, text: str, start: int, end: int, inside: list[Comment]
               ) -> list[Line]:
    _, root = statement_head(decl)
    notes: Notes | None = Notes()
    if inside:
        notes = None
        if root is not None and root.span is not None:
            head_end = _head_end(decl, text, start)
            tail = [c for c in inside if c.start >= root.span.end]
            body = [c for c in inside if c.start < root.span.end]
            if head_end is not None and all(c.start >= head_end for c in body) and all(
                    not has_newline(text, root.span.end, c.start) for c in tail):
                notes = attach_comments(root, head_end, text, body)
                if notes is not None:
                    lines = statement_lines(decl, notes)
                    for c in tail:
                        lines[-1].add_comment(_lines_of(c.text))
                    return lines
        # no place fits a comment: the statement stays as written
        return [Line(line.rstrip()) for line in _lines_of(text[start:end]).split("\n")]
    return statement_lines(decl, notes)


def _head_end(decl: P.Decl, text: str, start: int) -> int | None:
    """Where the head of a statement with a formula ends (after `spec`, `:=`, `=`)."""
    if isinstance(decl, (P.SpecDecl, P.InitDecl, P.FrameDecl, P.BoundDecl)):
        return start + len(text[start:].split(None, 1)[0]) if text[start:].strip() else None
    marker = "=" if isinstance(decl, P.ConstDecl) else ":="
    name_span = getattr(decl, "span", None)
    if name_span is None:
        return None
    at = text.find(marker, name_span.end)
    return None if at < 0 else at + len(marker)


def _blank(gap: str) -> bool:
    """Whether whitespace between two things holds an empty line."""
    return _lines_of(gap).count("\n") >= 2


def _lines_of(text: str) -> str:
    return text.replace("\r\n", "\n").replace("\r", "\n")


def render(lines: list[Line]) -> str:
    """The text of laid-out lines: trailing spaces dropped, one newline at the end."""
    rendered = []
    for line in lines:
        if line.comment is None:
            rendered.append(line.code)
        elif line.code.strip():
            rendered.append(f"{line.code}  {line.comment}")
        else:
            rendered.append(line.code + line.comment)
    text = "\n".join(rendered)
    out = "\n".join(part.rstrip() for part in text.split("\n")).strip("\n")
    return out + "\n" if out else ""


def statement_extents(module: P.Module) -> list[tuple[int, int]]:
    """The [start, end) offsets of each statement: from its keyword to its last token.

    Statements follow each other with only spaces and comments between, so one starts at the
    first code after the previous one; it ends with its formula and the `)` that close it, its
    type, its `}` or its name."""
    text = module.source.text
    comments = scan_comments(text)
    extents = []
    pos = 0
    for decl in module.decls:
        start = _next_code(text, pos, comments)
        _, root = statement_head(decl)
        if root is not None and root.span is not None:
            end = root.span.end
            while True:
                after = _next_code(text, end, comments)
                if after < len(text) and text[after] == ")":
                    end = after + 1
                else:
                    break
        elif isinstance(decl, P.VarDecl):
            end = decl.type_span.end
        elif isinstance(decl, (P.SetDecl, P.EnumDecl)):
            end = decl.span.end
            while end < len(text):
                end = _next_code(text, end, comments)
                end += 1
                if text[end - 1] == "}":
                    break
        else:
            end = decl.span.end  # import, scene: the name
        extents.append((start, end))
        pos = end
    return extents


def format_source(source: Source, module: P.Module | None = None) -> str:
    """The canonical text of a source (raises the parser's located errors); `module` is its
    parse, when the caller has it."""
    if module is None:
        from ..syntax.build import parse_module

        module = parse_module(source)
    return format_module(module, statement_extents(module))
