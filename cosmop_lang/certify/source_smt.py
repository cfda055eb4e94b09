"""A plain SMT-LIB encoding of a program for bound K, built on the certifier's side.

The rows of `certify.source_semantics` over an algebra of SMT-LIB terms: every variable
instance at every instant is a symbol `$v~e@k`, every formula at every instant a term, the
temporal operators unrolled from their definitions (φ U ψ at k is the disjunction over i in
[k, K] of ψ at i and φ on [k, i)), no recurrences, templates or step invariants. Compound
Boolean terms are shared as `define-fun`s (`_c1`, `_c2`, ...), numbers are exact (`(/ 1 3)`),
`Int` terms are converted with `to_real` where they meet `Real` ones, enums are `Int`s in
0..n-1 (members in declaration order). This printer is its own: nothing is shared with `smt/`
or `temporal/`. `encode` returns the logic, the declarations and the body of commands.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from ..deep import deep
from ..ir import program as P
from ..scene.model import Scene
from .source_program import ACTION, ACTION_ENUM, SourceProgram, read_program
from .source_semantics import (
    _FOLD,
    _REL,
    Interpreter,
    since_by_definition,
    until_by_definition,
)

Key = tuple[str, tuple[str, ...]]
#: the plain encoding gives up past this many shared terms (the unrolled U and S are quadratic
#: in K): the check is then reported as skipped
MAX_SHARED = 2_000_000


class EncodingTooLarge(Exception):
    """The plain encoding would hold more than `MAX_SHARED` terms."""


@dataclass(frozen=True)
class Num:
    """A numeric SMT term and its sort ('Int' or 'Real'); a `min`/`max` keeps its operands, so
    that a comparison can split it (`max(a, b) <= c` is `a <= c & b <= c`)."""

    text: str
    sort: str
    split: tuple[str, Any, Any] | None = None


def symbol(key: Key, k: int) -> str:
    """`$v~e1~e2@k`: the instance v[e1, e2] at instant k (a plain SMT-LIB symbol)."""
    name, index = key
    return "$" + "~".join((name, *index)) + f"@{k}"


def _number(value: Any, sort: str) -> str:
    v = Fraction(value)
    if v.denominator == 1 and sort == "Int":
        text = str(abs(v.numerator))
    elif v.denominator == 1:
        text = f"{abs(v.numerator)}.0"
    else:
        text = f"(/ {abs(v.numerator)}.0 {v.denominator}.0)"
    return f"(- {text})" if v < 0 else text


def _sort_of(x: Any) -> str:
    if isinstance(x, Num):
        return x.sort
    return "Int" if Fraction(x).denominator == 1 else "Real"


def _as(x: Any, sort: str) -> str:
    """x as a term of `sort` (an Int made Real with to_real)."""
    if isinstance(x, Num):
        return f"(to_real {x.text})" if x.sort == "Int" and sort == "Real" else x.text
    return _number(x, sort)


class SymbolicAlgebra:
    """The interpreter's operations on SMT terms; Python bools and numbers are constants."""

    def __init__(self, prog: SourceProgram, state_of: Any = None) -> None:
        """`state_of` maps an instant to the state whose symbols it reads (a lasso's loop
        written out, `certify.lasso`); by default every instant is its own state."""
        self.prog = prog
        self.state_of = state_of or (lambda k: k)
        self.defines: list[str] = []
        self._shared: dict[str, str] = {}
        self.sorts_used: set[str] = set()

    def _share(self, text: str) -> str:
        name = self._shared.get(text)
        if name is None:
            if len(self._shared) >= MAX_SHARED:
                raise EncodingTooLarge(f"the plain encoding needs more than {MAX_SHARED} terms")
            name = f"_c{len(self._shared) + 1}"
            self._shared[text] = name
            self.defines.append(f"(define-fun {name} () Bool {text})\n")
        return name

    def var(self, key: Key, k: int) -> Any:
        k = self.state_of(k)
        var = self.prog.vars[key[0]]
        if var.type == "bool":
            return symbol(key, k)
        sort = "Real" if var.type == "real" else "Int"
        self.sorts_used.add(sort)
        return Num(symbol(key, k), sort)

    def _bool(self, x: Any) -> str:
        return ("true" if x else "false") if isinstance(x, bool) else x

    def and_(self, xs: list[Any]) -> Any:
        parts = []
        for x in xs:
            if x is False:
                return False
            if x is not True and x not in parts:
                parts.append(x)
        if not parts:
            return True
        if len(parts) == 1:
            return parts[0]
        return self._share(f"(and {' '.join(parts)})")

    def or_(self, xs: list[Any]) -> Any:
        parts = []
        for x in xs:
            if x is True:
                return True
            if x is not False and x not in parts:
                parts.append(x)
        if not parts:
            return False
        if len(parts) == 1:
            return parts[0]
        return self._share(f"(or {' '.join(parts)})")

    def not_(self, x: Any) -> Any:
        if isinstance(x, bool):
            return not x
        return self._share(f"(not {x})")

    def implies(self, a: Any, b: Any) -> Any:
        return self.or_([self.not_(a), b])

    def iff(self, a: Any, b: Any) -> Any:
        if isinstance(a, bool) and isinstance(b, bool):
            return a == b
        return self._share(f"(= {self._bool(a)} {self._bool(b)})")

    def rel(self, op: str, a: Any, b: Any) -> Any:
        if not isinstance(a, Num) and not isinstance(b, Num):
            return _REL[op](a, b)
        if op in ("<", "<=", ">", ">="):
            split = self._split(op, a, b)
            if split is not None:
                return split
        sort = "Real" if "Real" in (_sort_of(a), _sort_of(b)) else "Int"
        self.sorts_used.add(sort)
        x, y = _as(a, sort), _as(b, sort)
        if op == "==":
            return self._share(f"(= {x} {y})")
        if op == "!=":
            return self._share(f"(not (= {x} {y}))")
        return self._share(f"({op} {x} {y})")

    def _split(self, op: str, a: Any, b: Any) -> Any:
        """`max(x, y) <= c` as `x <= c & y <= c`, `c <= max(x, y)` as `c <= x | c <= y`, and
        likewise for min and the other directions; None when neither side is a min or max."""
        upward = op in ("<", "<=")
        for side, other, left in ((a, b, True), (b, a, False)):
            if isinstance(side, Num) and side.split is not None:
                kind, x, y = side.split
                # "side below other" needs both operands below for max, one for min
                below = upward == left
                both = (kind == "max") == below
                links = [self.rel(op, x, other) if left else self.rel(op, other, x),
                         self.rel(op, y, other) if left else self.rel(op, other, y)]
                return self.and_(links) if both else self.or_(links)
        return None

    def arith(self, op: str, args: list[Any]) -> Any:
        if not any(isinstance(a, Num) for a in args):
            return _FOLD[op](*args)
        sort = "Real" if op == "div" or "Real" in map(_sort_of, args) else "Int"
        self.sorts_used.add(sort)
        texts = [_as(a, sort) for a in args]
        if op == "neg":
            return Num(f"(- {texts[0]})", sort)
        if op == "abs":
            return Num(f"(ite (>= {texts[0]} {_number(0, sort)}) {texts[0]} (- {texts[0]}))", sort)
        if op in ("min", "max"):
            cmp = "<=" if op == "min" else ">="
            return Num(f"(ite ({cmp} {texts[0]} {texts[1]}) {texts[0]} {texts[1]})", sort,
                       (op, args[0], args[1]))
        symbol_of = {"add": "+", "sub": "-", "mul": "*", "div": "/"}[op]
        return Num(f"({symbol_of} {texts[0]} {texts[1]})", sort)

    def until(self, phi: list[Any], psi: list[Any]) -> list[Any]:
        return until_by_definition(self, phi, psi)

    def since(self, phi: list[Any], psi: list[Any]) -> list[Any]:
        return since_by_definition(self, phi, psi)

    def ite(self, c: Any, a: Any, b: Any) -> Any:
        if isinstance(c, bool):
            return a if c else b
        sort = "Real" if "Real" in (_sort_of(a), _sort_of(b)) else "Int"
        self.sorts_used.add(sort)
        return Num(f"(ite {c} {_as(a, sort)} {_as(b, sort)})", sort)


@dataclass
class PlainEncoding:
    """The encoding as the backend sessions take it."""

    logic: str
    declarations: list[tuple[str, str]]
    body: str

    def script(self) -> str:
        decls = "".join(f"(declare-fun {n} () {s})\n" for n, s in self.declarations)
        return f"(set-logic {self.logic})\n{decls}{self.body}(check-sat)\n"


@deep
def encode(modules: list[P.Module], scene: Scene | None, consts: dict[str, Any] | None,
           bound: int) -> PlainEncoding:
    """The program for bound `bound` as a plain SMT-LIB problem (see the module docstring)."""
    prog = read_program(modules, scene, consts)
    return encode_program(prog, bound)


@deep
def encode_program(prog: SourceProgram, bound: int, loop: int | None = None,
                   turns: int = 1) -> PlainEncoding:
    """The plain encoding of a program already read (`source_program.read_program`). With
    `loop`, of its lassos that go back to state `loop` (infinite semantics): the instants are
    the loop written out `turns` more times (`certify.lasso`), each reading its state's
    symbols, and the steps include the one from `bound` back to `loop`."""
    steps = bound
    if loop is None:
        alg = SymbolicAlgebra(prog)
        interp = Interpreter(prog, bound, alg)
    else:
        length = bound - loop + 1
        last = bound + turns * length
        alg = SymbolicAlgebra(prog, lambda k: k if k <= bound else loop + (k - loop) % length)
        interp = Interpreter(prog, last, alg, loop=last - length + 1)
        steps = bound + 1
    asserts: list[str] = []

    def hold(x: Any) -> None:
        if x is not True:
            asserts.append(f"(assert {alg._bool(x)})\n")

    for piece in prog.pieces:
        env: dict[str, Any] = {}
        if piece.instance is not None:
            env = {b.name: e for b, e in zip(piece.instance.primitive.bindings,
                                             piece.instance.elements)}
        rows = interp.formula(piece.formula, env).rows
        if piece.instants == "initial":
            hold(rows[0])
            continue
        for k in range(steps):
            if piece.instance is not None:
                index = prog.enums[ACTION_ENUM].index(piece.instance.member)
                chosen = alg.rel("==", alg.var((ACTION, ()), k), index)
                hold(alg.implies(chosen, rows[k]))
            else:
                hold(rows[k])
    declarations: list[tuple[str, str]] = []
    for var in prog.vars.values():
        sort = {"bool": "Bool", "int": "Int", "real": "Real"}.get(var.type, "Int")
        if sort != "Bool":
            alg.sorts_used.add(sort)
        members = prog.enums.get(var.type)
        for index in var.instances:
            for k in range(bound + 1):
                name = symbol((var.name, index), k)
                declarations.append((name, sort))
                if members is not None:
                    asserts.append(f"(assert (and (<= 0 {name}) (<= {name} {len(members) - 1})))\n")
    used = alg.sorts_used
    logic = ("QF_LIRA" if used == {"Int", "Real"} else "QF_LRA" if used == {"Real"}
             else "QF_LIA" if used == {"Int"} else "QF_UF")
    return PlainEncoding(logic, declarations, "".join(alg.defines) + "".join(asserts))
