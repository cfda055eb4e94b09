"""Lowered SMT terms: a small hash-consed DAG of Boolean and linear-arithmetic terms.

The temporal lowering builds these instead of pysmt nodes (pysmt costs ~25 us a node; these are
plain tuples and small objects). Linear forms are normalised on construction: integer
coefficients with gcd 1, constants folded, so `x + x <= 4` and `2*x <= 4` are the same atom.
`to_smtlib` prints a DAG as SMT-LIB2, naming shared subterms with `define-fun`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from fractions import Fraction

Number = int | Fraction


class Term:
    """An interned SMT term. `op` is one of: true false bvar not and or iff cmp avar aite."""

    __slots__ = ("args", "id", "op", "sort")

    def __init__(self, op: str, args: tuple, tid: int, sort: str) -> None:
        self.op = op
        self.args = args
        self.id = tid
        self.sort = sort  # 'Bool' | 'Int' | 'Real'

    def __repr__(self) -> str:
        return f"<{self.op}#{self.id}>"


#: a linear form: (constant, ((atom, coefficient), ...)) with atoms sorted by id
Lin = tuple[Number, tuple[tuple[Term, Number], ...]]


def _norm(x: Number) -> Number:
    if isinstance(x, Fraction) and x.denominator == 1:
        return int(x.numerator)
    return x


class TermBuilder:
    """Creates and interns terms; one builder per compiled problem."""

    def __init__(self) -> None:
        self._table: dict[tuple, Term] = {}
        self._next = 0
        #: `define-fun` commands with parameters (per-step templates), emitted before all else
        self.preamble: list[str] = []
        self.true = self._make("true", (), "Bool", ("true",))
        self.false = self._make("false", (), "Bool", ("false",))

    def _make(self, op: str, args: tuple, sort: str, key: tuple) -> Term:
        term = self._table.get(key)
        if term is None:
            term = Term(op, args, self._next, sort)
            self._next += 1
            self._table[key] = term
        return term

    def __len__(self) -> int:
        return len(self._table)

    # ---- Boolean ----
    def const(self, value: bool) -> Term:
        return self.true if value else self.false

    def bvar(self, name: str) -> Term:
        return self._make("bvar", (name,), "Bool", ("bvar", name))

    def not_(self, a: Term) -> Term:
        if a is self.true:
            return self.false
        if a is self.false:
            return self.true
        if a.op == "not":
            return a.args[0]
        return self._make("not", (a,), "Bool", ("not", a.id))

    def and_(self, parts: Iterable[Term]) -> Term:
        return self._nary("and", parts, self.true, self.false)

    def or_(self, parts: Iterable[Term]) -> Term:
        return self._nary("or", parts, self.false, self.true)

    def _nary(self, op: str, parts: Iterable[Term], unit: Term, zero: Term) -> Term:
        out: list[Term] = []
        seen: set[int] = set()
        for p in parts:
            if p is unit:
                continue
            if p is zero:
                return zero
            if p.id not in seen:
                seen.add(p.id)
                out.append(p)
        if not out:
            return unit
        if len(out) == 1:
            return out[0]
        return self._make(op, tuple(out), "Bool", (op,) + tuple(p.id for p in out))

    def and2(self, a: Term, b: Term) -> Term:
        if a is self.false or b is self.false:
            return self.false
        if a is self.true:
            return b
        if b is self.true or a is b:
            return a
        return self._make("and", (a, b), "Bool", ("and", a.id, b.id))

    def or2(self, a: Term, b: Term) -> Term:
        if a is self.true or b is self.true:
            return self.true
        if a is self.false:
            return b
        if b is self.false or a is b:
            return a
        return self._make("or", (a, b), "Bool", ("or", a.id, b.id))

    def implies(self, a: Term, b: Term) -> Term:
        return self.or2(self.not_(a), b)

    def iff(self, a: Term, b: Term) -> Term:
        if a is b:
            return self.true
        if a is self.true:
            return b
        if b is self.true:
            return a
        if a is self.false:
            return self.not_(b)
        if b is self.false:
            return self.not_(a)
        if a.id > b.id:
            a, b = b, a
        return self._make("iff", (a, b), "Bool", ("iff", a.id, b.id))

    def call(self, name: str, args: tuple[str, ...]) -> Term:
        """A Boolean macro applied to symbols: `(name a b ...)` (see temporal.templates)."""
        return self._make("call", (name, args), "Bool", ("call", name, args))

    # ---- arithmetic ----
    def avar(self, name: str, sort: str) -> Term:
        return self._make("avar", (name,), sort, ("avar", name))

    def aite(self, cond: Term, a: Lin, b: Lin) -> Lin:
        """The linear form `ite(cond, a, b)` (an ite atom, or a branch when cond is constant)."""
        if cond is self.true:
            return a
        if cond is self.false:
            return b
        if a == b:
            return a
        sort = "Real" if lin_is_real(a) or lin_is_real(b) else "Int"
        key = ("aite", cond.id, _lin_key(a), _lin_key(b))
        return (0, ((self._make("aite", (cond, a, b), sort, key), 1),))

    def cmp(self, rel: str, lin: Lin) -> Term:
        """`lin REL 0` for REL in <=, <, =, !=, >=, >."""
        if rel == ">=":
            return self.cmp("<=", lin_scale(lin, -1))
        if rel == ">":
            return self.cmp("<", lin_scale(lin, -1))
        if rel == "!=":
            return self.not_(self.cmp("=", lin))
        const, atoms = lin
        if not atoms:
            return self.const({"<=": const <= 0, "<": const < 0, "=": const == 0}[rel])
        if (len(atoms) == 1 and rel == "<=" and type(const) is int
                and atoms[0][0].sort == "Int" and atoms[0][1] in (1, -1)):
            # a bound on one integer symbol: already normal (what the general case computes)
            a, c = atoms[0]
            c = int(c)
            key = ("cmp", "<=", const, ((a.id, c),))
            return self._make("cmp", ("<=", const, ((a, c),), False), "Bool", key)
        # integer coefficients with gcd 1 (exact: scaling by a positive constant)
        denoms = [c.denominator for _, c in atoms if isinstance(c, Fraction)]
        if isinstance(const, Fraction):
            denoms.append(const.denominator)
        scale = math.lcm(*denoms) if denoms else 1
        coefs = [int(c * scale) for _, c in atoms]
        k = const * scale
        g = math.gcd(*coefs)
        is_int = all(a.sort == "Int" for a, _ in atoms)
        if is_int and rel != "=":
            # over the integers: sum c x <= -k  <=>  sum (c/g) x <= floor(-k/g); `<` is `<= -1`
            bound = Fraction(-k)
            if rel == "<":
                bound = Fraction(math.ceil(bound) - 1)
            coefs = [c // g for c in coefs]
            k = -math.floor(bound / g)
            rel = "<="
        elif is_int and rel == "=":
            if Fraction(k) % g != 0:
                return self.false
            coefs = [c // g for c in coefs]
            k = _norm(Fraction(k) / g)
        else:
            gg = math.gcd(g, int(k))
            if gg > 1:
                coefs = [c // gg for c in coefs]
                k = _norm(Fraction(k) / gg)
        if rel == "=" and coefs[0] < 0:
            coefs = [-c for c in coefs]
            k = -k
        k = _norm(Fraction(k))
        norm_atoms = tuple((a, c) for (a, _), c in zip(atoms, coefs) if c != 0)
        key = ("cmp", rel, k, tuple((a.id, c) for a, c in norm_atoms))
        return self._make("cmp", (rel, k, norm_atoms, not is_int), "Bool", key)


# ---- linear forms ----
def lin_const(c: Number) -> Lin:
    return (_norm(Fraction(c)) if isinstance(c, Fraction) else c, ())


def lin_atom(t: Term) -> Lin:
    return (0, ((t, 1),))


def lin_add(a: Lin, b: Lin, sign: int = 1) -> Lin:
    if not b[1]:
        return (_norm(a[0] + sign * b[0]), a[1])
    acc: dict[int, list] = {}
    for t, c in a[1]:
        acc[t.id] = [t, c]
    for t, c in b[1]:
        slot = acc.get(t.id)
        if slot is None:
            acc[t.id] = [t, sign * c]
        else:
            slot[1] += sign * c
    atoms = tuple((t, _norm(c)) for _, (t, c) in sorted(acc.items()) if c != 0)
    return (_norm(a[0] + sign * b[0]), atoms)


def lin_scale(a: Lin, k: Number) -> Lin:
    if k == 0:
        return (0, ())
    return (_norm(a[0] * k), tuple((t, _norm(c * k)) for t, c in a[1]))


def lin_is_real(a: Lin) -> bool:
    const, atoms = a
    if isinstance(const, Fraction):
        return True
    return any(t.sort == "Real" or isinstance(c, Fraction) for t, c in atoms)


def _lin_key(a: Lin) -> tuple:
    return (a[0], tuple((t.id, c) for t, c in a[1]))


# ---- SMT-LIB2 printing ----
def num_text(x: Number, real: bool) -> str:
    """A number as an SMT-LIB constant (`(- 3)`, `2.5` as `(/ 5.0 2.0)`; `.0` when real)."""
    return _num_text(x, real)


def _num_text(x: Number, real: bool) -> str:
    if type(x) is int:  # the common case, without building a Fraction
        body = f"{abs(x)}.0" if real else str(abs(x))
        return f"(- {body})" if x < 0 else body
    x = Fraction(x)
    neg = x < 0
    x = abs(x)
    if x.denominator == 1:
        body = f"{x.numerator}.0" if real else str(x.numerator)
    else:
        body = f"(/ {x.numerator}.0 {x.denominator}.0)"
    return f"(- {body})" if neg else body


class SmtPrinter:
    """Prints terms as SMT-LIB2; subterms used more than once become `define-fun` macros."""

    def __init__(self, prefix: str = "_t", rename: dict[str, str] | None = None,
                 inline_all: bool = False) -> None:
        self.prefix = prefix
        #: symbol -> text (the parameters of a template)
        self.rename = rename or {}
        #: never name shared subterms (inside a template, where macros cannot see parameters)
        self.inline_all = inline_all
        self.defs: list[str] = []
        self._text: dict[int, str] = {}
        self._named: dict[int, str] = {}
        self._uses: dict[int, int] = {}
        self._counted: set[int] = set()

    def count(self, roots: Iterable[Term]) -> None:
        """Count the parents of every subterm (call once for all roots before printing)."""
        uses = self._uses
        stack = list(roots)
        for r in stack:
            uses[r.id] = uses.get(r.id, 0) + 1
        while stack:
            t = stack.pop()
            if t.id in self._counted:
                continue
            self._counted.add(t.id)
            for child in _children(t):
                uses[child.id] = uses.get(child.id, 0) + 1
                if child.id not in self._counted:
                    stack.append(child)

    def text(self, root: Term) -> str:
        """The text of `root`, emitting `define-fun`s for shared subterms into `self.defs`."""
        stack: list[tuple[Term, bool]] = [(root, False)]
        while stack:
            t, ready = stack.pop()
            if t.id in self._text:
                continue
            kids = _children(t)
            if not ready:
                stack.append((t, True))
                stack.extend((c, False) for c in kids if c.id not in self._text)
                continue
            body = self._render(t)
            # shared subterms get a name, and so do long ones: inlining a long chain (G p at a
            # large K) into each parent would copy it again at every level
            if (not self.inline_all and (self._uses.get(t.id, 0) > 1 or len(body) > 400)
                    and t.op not in ("bvar", "avar", "true", "false")):
                name = f"{self.prefix}{t.id}"
                self.defs.append(f"(define-fun {name} () {t.sort} {body})\n")
                body = name
            self._text[t.id] = body
        return self._text[root.id]

    def _render(self, t: Term) -> str:
        op = t.op
        tx = self._text
        if op in ("true", "false"):
            return op
        if op in ("bvar", "avar"):
            return self.rename.get(t.args[0], t.args[0])
        if op == "call":
            return f"({t.args[0]} {' '.join(t.args[1])})"
        if op == "not":
            return f"(not {tx[t.args[0].id]})"
        if op in ("and", "or"):
            return f"({op} {' '.join(tx[a.id] for a in t.args)})"
        if op == "iff":
            return f"(= {tx[t.args[0].id]} {tx[t.args[1].id]})"
        if op == "cmp":
            rel, k, atoms, real = t.args
            lhs = self._sum(atoms, real)
            return f"({rel} {lhs} {_num_text(-k, real)})"
        if op == "aite":
            cond, a, b = t.args
            real = t.sort == "Real"
            return f"(ite {tx[cond.id]} {self._lin(a, real)} {self._lin(b, real)})"
        raise ValueError(f"cannot print term {op}")  # pragma: no cover

    def _atom(self, t: Term, real: bool) -> str:
        s = self._text[t.id]
        return f"(to_real {s})" if real and t.sort == "Int" else s

    def _sum(self, atoms: tuple[tuple[Term, Number], ...], real: bool) -> str:
        parts = []
        for t, c in atoms:
            a = self._atom(t, real)
            if c == 1:
                parts.append(a)
            elif c == -1:
                parts.append(f"(- {a})")
            else:
                parts.append(f"(* {_num_text(c, real)} {a})")
        if len(parts) == 1:
            return parts[0]
        return f"(+ {' '.join(parts)})"

    def _lin(self, lin: Lin, real: bool) -> str:
        const, atoms = lin
        if not atoms:
            return _num_text(const, real)
        s = self._sum(atoms, real)
        if const == 0:
            return s
        return f"(+ {s} {_num_text(const, real)})"


def _children(t: Term) -> list[Term]:
    op = t.op
    if op in ("not", "and", "or", "iff"):
        return list(t.args)
    if op == "cmp":
        return [a for a, _ in t.args[2]]
    if op == "aite":
        cond, a, b = t.args
        return [cond] + [x for x, _ in a[1]] + [x for x, _ in b[1]]
    return []
