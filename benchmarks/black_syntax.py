"""BLACK's formula syntax (`.pltl`, `.ltlfmt` benchmark files) translated to a `.cltl` spec.

The parser mirrors BLACK v26.05 (`src/lib/src/logic/lex.cpp`, `parser.cpp`) rule for rule, so a
file means here what it means to BLACK, including its quirks:

- binary formula operators, loosest first: `|` (20), `&` (30), `->` `<->` (40), then
  `U R V W M S T` (50); all left-associative, climbing with BLACK's own `prec + 1` rule
  (so `a & b -> c` is `a & (b -> c)`, and `a -> b -> c` is `(a -> b) -> c`);
- prefix operators (`! ~ NOT X wX Y Z F G O H`) take one primary: `G p & q` is `(G p) & q`;
- a parenthesis or a name first tries a relational atom (`t1 = t2`, `t1 < t2`, ...);
- terms: `+ -` (20) below `* /` (30), left-associative; a unary minus takes the whole term
  after it (`-x + 1` is `-(x + 1)`); `next wnext prev wprev (t)` are term shifts.

The output prints every node once with the fewest parentheses cosmop-lang's precedence needs
(docs/language.md §4), so the text stays about as long as BLACK's. Names keep their spelling
unless it is a reserved word of cosmop-lang or a raw `{...}` name, which are renamed. Every
proposition is a `bool`; every arithmetic variable has the one sort BLACK is told with
`-d Int` / `-d Real`. What cosmop-lang has no counterpart for (uninterpreted functions and
relations, `to_int`, `to_real`, `div`, quantifiers, n-ary `equal`/`distinct`) and what it
rejects (a product of two variable terms, a division by a variable term) raise `Unsupported`.

    python benchmarks/black_syntax.py FILE [--sort int|real]   # prints the .cltl text
"""

from __future__ import annotations

import argparse
import re
import sys
import threading
from collections.abc import Callable
from dataclasses import dataclass

# the words cosmop-lang reserves (grammar/cltl.lark spells them out), plus `action`
RESERVED = frozenset((
    "F", "G", "H", "M", "O", "R", "S", "T", "U", "W", "X", "Y", "Z", "abs", "always", "and",
    "bool", "bound", "const", "def", "enum", "eventually", "exists", "false", "forall", "frame",
    "historically", "iff", "implies", "import", "in", "init", "int", "ite", "last", "max", "min",
    "next", "not", "once", "or", "prev", "primitive", "real", "release", "scene", "set", "since",
    "spec", "true", "until", "var", "wX", "wnext", "wprev", "action",
))

KEYWORDS = {
    "True": ("bool", True), "False": ("bool", False),
    "next": ("shift", "next"), "wnext": ("shift", "wnext"),
    "prev": ("shift", "prev"), "wprev": ("shift", "wprev"),
    "to_int": ("unsupported", "to_int"), "to_real": ("unsupported", "to_real"),
    "div": ("unsupported", "div"), "Int": ("unsupported", "Int"), "Real": ("unsupported", "Real"),
    "exists": ("unsupported", "exists"), "forall": ("unsupported", "forall"),
    "equal": ("unsupported", "equal"), "distinct": ("unsupported", "distinct"),
    "NOT": ("unary", "!"), "X": ("unary", "X"), "wX": ("unary", "wX"), "Y": ("unary", "Y"),
    "Z": ("unary", "Z"), "F": ("unary", "F"), "G": ("unary", "G"), "O": ("unary", "O"),
    "H": ("unary", "H"),
    "AND": ("binary", "&"), "OR": ("binary", "|"), "THEN": ("binary", "->"),
    "IFF": ("binary", "<->"), "U": ("binary", "U"), "R": ("binary", "R"), "V": ("binary", "R"),
    "W": ("binary", "W"), "M": ("binary", "M"), "S": ("binary", "S"), "T": ("binary", "T"),
}

# BLACK's precedence of the binary formula and term operators
BLACK_PREC = {"|": 20, "&": 30, "->": 40, "<->": 40,
              "U": 50, "R": 50, "W": 50, "M": 50, "S": 50, "T": 50}
BLACK_TERM_PREC = {"+": 20, "-": 20, "*": 30, "/": 30}

# cosmop-lang's levels (docs/language.md §4): higher binds tighter
LEVEL = {"<->": 1, "->": 2, "|": 3, "&": 4, "U": 5, "R": 5, "W": 5, "M": 5, "S": 5, "T": 5}
PREFIX_LEVEL = 6
ATOM_LEVEL = 11
TERM_LEVEL = {"+": 8, "-": 8, "*": 9, "/": 9}
NEG_LEVEL = 10


class Unsupported(Exception):
    """The file uses something cosmop-lang has no counterpart for, or BLACK would reject it."""


@dataclass(frozen=True)
class Tok:
    kind: str   # num, name, bool, shift, unary, binary, rel, term, punct, unsupported
    value: object


def tokens(text: str) -> list[Tok]:
    """BLACK's lexer (lex.cpp `_lex`): digits, then symbols, then identifiers."""
    out: list[Tok] = []
    i, n = 0, len(text)
    while True:
        while i < n and text[i].isspace():
            i += 1
        if i >= n:
            return out
        c = text[i]
        if c.isdigit():
            j = i
            while j < n and text[j].isdigit():
                j += 1
            if j < n and text[j] == ".":
                k = j + 1
                while k < n and text[k].isdigit():
                    k += 1
                if k == j + 1:
                    raise Unsupported(f"incomplete fractional constant at {i}")
                out.append(Tok("num", text[i:k]))
                i = k
            else:
                out.append(Tok("num", text[i:j]))
                i = j
            continue
        two = text[i:i + 2]
        if c in "(),.:":
            out.append(Tok("punct", c)); i += 1
        elif c == "!":
            if two == "!=":
                out.append(Tok("rel", "!=")); i += 2
            else:
                out.append(Tok("unary", "!")); i += 1
        elif c == "~":
            out.append(Tok("unary", "!")); i += 1
        elif c == "&":
            out.append(Tok("binary", "&")); i += 2 if two == "&&" else 1
        elif c == "|":
            out.append(Tok("binary", "|")); i += 2 if two == "||" else 1
        elif c == "-":
            if two == "->":
                out.append(Tok("binary", "->")); i += 2
            else:
                out.append(Tok("term", "-")); i += 1
        elif c == "=":
            if two == "=>":
                out.append(Tok("binary", "->")); i += 2
            else:
                out.append(Tok("rel", "==")); i += 1
        elif c == ">":
            if two == ">=":
                out.append(Tok("rel", ">=")); i += 2
            else:
                out.append(Tok("rel", ">")); i += 1
        elif c == "<":
            i += 1
            if i < n and text[i] in "-=":
                i += 1
                if i < n and text[i] == ">":
                    out.append(Tok("binary", "<->")); i += 1
                else:
                    out.append(Tok("rel", "<="))
            else:
                out.append(Tok("rel", "<"))
        elif c in "+*/":
            out.append(Tok("term", c)); i += 1
        elif c == "{":
            j = i + 1
            name = []
            while j < n and text[j] != "}":
                if text[j] == "\\" and j + 1 < n and text[j + 1] in "}\\":
                    j += 1
                name.append(text[j])
                j += 1
            if j >= n:
                raise Unsupported("unterminated raw identifier")
            out.append(Tok("name", ("raw", "".join(name))))
            i = j + 1
        elif c.isalpha() or c == "_":
            j = i
            while j < n and (text[j].isalnum() or text[j] == "_") and text[j].isascii():
                j += 1
            word = text[i:j]
            kw = KEYWORDS.get(word)
            out.append(Tok(kw[0], kw[1]) if kw else Tok("name", ("plain", word)))
            i = j
        else:
            raise Unsupported(f"unrecognized input character {c!r} at {i}")


# AST: formulas and terms as tuples
#   ("bool", True) ("prop", name) ("not"|"X"|..., f) ("bin", op, a, b) ("rel", op, t1, t2)
#   ("num", text) ("var", name) ("neg", t) ("shift", op, t) ("arith", op, t1, t2)
Node = tuple


class _Fail(Exception):
    """A failed parse, as BLACK's `error(...)`; `try_parse` catches it and rewinds."""


class Parser:
    """BLACK's recursive-descent parser (parser.cpp), with its backtracking `try_parse`."""

    def __init__(self, toks: list[Tok]) -> None:
        self.toks = toks
        self.pos = 0

    def peek(self) -> Tok | None:
        return self.toks[self.pos] if self.pos < len(self.toks) else None

    def consume(self) -> Tok:
        tok = self.peek()
        if tok is None:
            raise _Fail("unexpected end of input")
        self.pos += 1
        return tok

    def expect(self, kind: str, value: object) -> None:
        tok = self.consume()
        if tok.kind != kind or tok.value != value:
            raise _Fail(f"expected {value!r}")

    def try_parse(self, fn: Callable[[], Node | None]) -> Node | None:
        pos = self.pos
        try:
            result = fn()
        except _Fail:
            result = None
        if result is None:
            self.pos = pos
        return result

    def parse(self) -> Node:
        f = self.formula()
        if self.peek() is not None:
            raise _Fail(f"trailing input at token {self.pos}")
        return f

    def formula(self) -> Node:
        return self.binary_rhs(0, self.primary())

    @staticmethod
    def _prec(tok: Tok | None) -> int | None:
        return BLACK_PREC[tok.value] if tok is not None and tok.kind == "binary" else None

    def binary_rhs(self, prec: int, lhs: Node) -> Node:
        while True:
            p = self._prec(self.peek())
            if p is None or p < prec:
                return lhs
            op = self.consume()
            rhs = self.primary()
            q = self._prec(self.peek())
            if q is not None and BLACK_PREC[op.value] < q:   # BLACK climbs with prec + 1
                rhs = self.binary_rhs(prec + 1, rhs)
            lhs = ("bin", op.value, lhs, rhs)

    def primary(self) -> Node:
        tok = self.peek()
        if tok is None:
            raise _Fail("expected formula, found end of input")
        if tok.kind == "bool":
            self.consume()
            return ("bool", tok.value)
        if tok.kind in ("num", "name", "shift") or (tok.kind == "term" and tok.value == "-"):
            return self.atom()
        if tok.kind == "unary":
            self.consume()
            return (tok.value, self.primary())
        if tok.kind == "punct" and tok.value == "(":
            return self.parens()
        if tok.kind == "unsupported":
            raise Unsupported(f"`{tok.value}` has no cosmop-lang counterpart")
        raise _Fail(f"expected formula, found {tok.value!r}")

    def relational_atom(self) -> Node | None:
        lhs = self.term()
        tok = self.peek()
        if tok is None or tok.kind != "rel":
            return None
        self.consume()
        return ("rel", tok.value, lhs, self.term())

    def atom(self) -> Node:
        a = self.try_parse(self.relational_atom)
        if a is not None:
            return a
        tok = self.peek()
        if tok is None or tok.kind != "name":
            raise _Fail("expected identifier")
        self.consume()
        nxt = self.peek()
        if nxt is not None and nxt.kind == "punct" and nxt.value == "(":
            raise Unsupported("uninterpreted relations have no cosmop-lang counterpart")
        return ("prop", tok.value)

    def parens(self) -> Node:
        a = self.try_parse(self.relational_atom)
        if a is not None:
            return a
        self.expect("punct", "(")
        f = self.formula()
        self.expect("punct", ")")
        return f

    # terms
    def term(self) -> Node:
        return self.term_rhs(0, self.term_primary())

    @staticmethod
    def _tprec(tok: Tok | None) -> int | None:
        return BLACK_TERM_PREC[tok.value] if tok is not None and tok.kind == "term" else None

    def term_rhs(self, prec: int, lhs: Node) -> Node:
        while True:
            p = self._tprec(self.peek())
            if p is None or p < prec:
                return lhs
            op = self.consume()
            rhs = self.term_primary()
            q = self._tprec(self.peek())
            if q is not None and BLACK_TERM_PREC[op.value] < q:
                rhs = self.term_rhs(prec + 1, rhs)
            lhs = ("arith", op.value, lhs, rhs)

    def term_primary(self) -> Node:
        tok = self.peek()
        if tok is None:
            raise _Fail("expected term, found end of input")
        if tok.kind == "num":
            self.consume()
            return ("num", tok.value)
        if tok.kind == "term" and tok.value == "-":
            self.consume()
            return ("neg", self.term())
        if tok.kind == "shift":
            self.consume()
            self.expect("punct", "(")
            t = self.term()
            self.expect("punct", ")")
            return ("shift", tok.value, t)
        if tok.kind == "name":
            self.consume()
            nxt = self.peek()
            if nxt is not None and nxt.kind == "punct" and nxt.value == "(":
                # a function application: only a real failure if this is not a relation,
                # which the caller's rewinding cannot tell, so it is unsupported either way
                raise Unsupported("uninterpreted functions have no cosmop-lang counterpart")
            return ("var", tok.value)
        if tok.kind == "punct" and tok.value == "(":
            self.consume()
            t = self.term()
            self.expect("punct", ")")
            return t
        if tok.kind == "unsupported":
            raise Unsupported(f"`{tok.value}` has no cosmop-lang counterpart")
        raise _Fail(f"expected term, found {tok.value!r}")


_PLAIN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


class Names:
    """BLACK names -> cosmop-lang names: unchanged where allowed, else a fresh `q_...` name."""

    def __init__(self) -> None:
        self.map: dict[tuple[str, str], str] = {}
        self.used: set[str] = set()
        self.kind: dict[str, str] = {}   # cosmop name -> "prop" | "var"

    def __call__(self, name: tuple[str, str], kind: str) -> str:
        out = self.map.get(name)
        if out is None:
            style, text = name
            if style == "plain" and _PLAIN.fullmatch(text) and text not in RESERVED \
                    and not text.startswith("q_"):
                out = text
            else:
                base = "q_" + (re.sub(r"[^A-Za-z0-9_]", "_", text) or "raw")
                out, k = base, 0
                while out in self.used:
                    k += 1
                    out = f"{base}_{k}"
            self.map[name] = out
            self.used.add(out)
            self.kind[out] = kind
        elif self.kind[out] != kind:
            raise Unsupported(f"`{name[1]}` is used both as a proposition and as a term")
        return out


def _formula_level(node: Node) -> int:
    tag = node[0]
    if tag == "bin":
        return LEVEL[node[1]]
    if tag in ("bool", "prop", "rel"):
        return ATOM_LEVEL
    return PREFIX_LEVEL


def _term_level(node: Node) -> int:
    tag = node[0]
    if tag == "arith":
        return TERM_LEVEL[node[1]]
    if tag == "neg":
        return NEG_LEVEL
    return ATOM_LEVEL


def _render(node: Node, names: Names, out: list[str]) -> None:
    """Append the cosmop-lang text of `node` to `out` (recursive; run on a big stack)."""
    tag = node[0]
    if tag == "bool":
        out.append("true" if node[1] else "false")
    elif tag == "prop":
        out.append(names(node[1], "prop"))
    elif tag == "bin":
        op, a, b = node[1], node[2], node[3]
        level = LEVEL[op]
        la, lb = _formula_level(a), _formula_level(b)
        if op in ("&", "|"):
            # associative: a child of the same operator needs no parentheses
            pa = la < level or (la == level and a[1] != op)
            pb = lb < level or (lb == level and b[1] != op)
        elif op == "<->":   # left-associative
            pa, pb = la < level, lb <= level
        else:               # right-associative: -> and the temporal binaries
            pa, pb = la <= level, lb < level
        _wrap(a, pa, names, out)
        out.append(f" {op} ")
        _wrap(b, pb, names, out)
    elif tag == "rel":
        _term(node[2], names, out)
        out.append(f" {node[1]} ")
        _term(node[3], names, out)
    else:   # prefix operator
        out.append(tag if tag == "!" else tag + " ")
        _wrap(node[1], _formula_level(node[1]) < PREFIX_LEVEL, names, out)


def _wrap(node: Node, paren: bool, names: Names, out: list[str]) -> None:
    if paren:
        out.append("(")
        _render(node, names, out)
        out.append(")")
    else:
        _render(node, names, out)


def _term(node: Node, names: Names, out: list[str]) -> None:
    tag = node[0]
    if tag == "num":
        out.append(node[1])
    elif tag == "var":
        out.append(names(node[1], "var"))
    elif tag == "shift":
        out.append(node[1] + "(")
        _term(node[2], names, out)
        out.append(")")
    elif tag == "neg":
        paren = _term_level(node[1]) < ATOM_LEVEL
        out.append("-(" if paren else "-")
        _term(node[1], names, out)
        if paren:
            out.append(")")
    else:
        op, a, b = node[1], node[2], node[3]
        if op == "*" and not (_constant(a) or _constant(b)):
            raise Unsupported("a product of two variable terms is not linear")
        if op == "/" and not _constant(b):
            raise Unsupported("a division by a variable term is not linear")
        level = TERM_LEVEL[op]
        _term_paren(a, _term_level(a) < level, names, out)
        out.append(f" {op} ")
        _term_paren(b, _term_level(b) <= level, names, out)   # left-associative


def _constant(node: Node) -> bool:
    """No variable inside (cosmop-lang's linearity rule: `next(3)` counts as constant)."""
    tag = node[0]
    if tag == "num":
        return True
    if tag == "var":
        return False
    if tag in ("neg", "shift"):
        return _constant(node[-1])
    return _constant(node[2]) and _constant(node[3])


def _term_paren(node: Node, paren: bool, names: Names, out: list[str]) -> None:
    if paren:
        out.append("(")
        _term(node, names, out)
        out.append(")")
    else:
        _term(node, names, out)


def translate(text: str, sort: str = "int") -> str:
    """The `.cltl` spec of a BLACK formula: declarations, then one `spec` line.

    `sort` is the sort of every arithmetic variable (`int` or `real`, BLACK's `-d Int` /
    `-d Real`). Raises `Unsupported` for what cosmop-lang cannot say and for text BLACK
    would reject.
    """
    if sort not in ("int", "real"):
        raise ValueError(f"sort must be int or real, not {sort!r}")
    return _on_big_stack(lambda: _translate(text, sort))


def _translate(text: str, sort: str) -> str:
    try:
        tree = Parser(tokens(text)).parse()
    except _Fail as exc:
        raise Unsupported(f"BLACK would reject this formula: {exc}") from None
    names = Names()
    body: list[str] = []
    _render(tree, names, body)
    decls = [f"var {name}: {'bool' if kind == 'prop' else sort}\n"
             for name, kind in names.kind.items()]
    return "".join(decls) + "spec " + "".join(body) + "\n"


def _on_big_stack(fn: Callable[[], str]) -> str:
    """Run `fn` in a thread with a 512 MB stack: BLACK's files nest thousands deep."""
    result: list[str | BaseException] = []

    def run() -> None:
        try:
            result.append(fn())
        except BaseException as exc:  # noqa: BLE001 - re-raised in the caller's thread
            result.append(exc)

    # the recursion limit is global: it goes back once the big-stack thread is done, so the
    # caller's normal stack never runs with it
    old_limit = sys.getrecursionlimit()
    size = threading.stack_size()
    sys.setrecursionlimit(max(old_limit, 1_000_000))
    try:
        threading.stack_size(512 * 1024 * 1024)
        try:
            worker = threading.Thread(target=run, name="black-syntax")
            worker.start()
        finally:
            threading.stack_size(size)
        worker.join()
    finally:
        sys.setrecursionlimit(old_limit)
    if isinstance(result[0], BaseException):
        raise result[0]
    return result[0]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description="Translate a BLACK formula file to a .cltl spec.")
    p.add_argument("file")
    p.add_argument("--sort", choices=("int", "real"), default="int",
                   help="sort of the arithmetic variables (BLACK's -d Int / -d Real)")
    args = p.parse_args(argv)
    with open(args.file, encoding="utf-8") as fh:
        text = fh.read()
    try:
        sys.stdout.write(translate(text, args.sort))
    except Unsupported as exc:
        print(f"{args.file}: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
