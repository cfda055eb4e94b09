"""A reference semantics of the propositional core on lassos, for the brute-force tests.

Written from the definitions on infinite words, with quantifiers: a lasso of bound K with loop
l is the word s0..sK (sl..sK)^ω, word position w reads state `state_of(w)`. Past operators
quantify over [0, w]; future ones over [w, ∞), cut at max(w, T) + L where every subformula is
periodic (T = l + (past operators + 1)·L, L = K - l + 1: a subformula of past depth d repeats
with period L from l + d·L on, so no witness lies first beyond the cut). Shares nothing with
the encoding or the certifiers.

Formulas are tuples: ("p",), ("c1",) (c == 1), ("nc",) (next(c) == c), ("pc",) (prev(c) ==
1), ("wc",) (wprev(c) == 0), ("npc",) (next(prev(c)) == c), ("true",), (op, a) for ! X wX Y Z
F G O H, (op, a, b) for & | -> U W R M S T; an interval operator's op carries its window,
"F[1,2]" or "S[0,3]", each read from its definition (a past window clipped at 0).
"""

from __future__ import annotations

import itertools
import random
from functools import cache
from typing import Any

UNARY = ("!", "X", "wX", "Y", "Z", "F", "G", "O", "H")
BINARY = ("&", "|", "->", "U", "W", "R", "M", "S", "T")
ATOMS = ("p", "c1", "nc", "pc", "wc", "npc")
_ATOM_TEXT = {"p": "p", "c1": "c == 1", "nc": "next(c) == c", "pc": "prev(c) == 1",
              "wc": "wprev(c) == 0", "npc": "next(prev(c)) == c", "true": "true"}
PAST = {"Y", "Z", "O", "H", "S", "T"}
WINDOW_UNARY = ("F", "G", "O", "H")
WINDOW_BINARY = ("U", "R", "S", "T")


def window(op: str) -> tuple[str, int, int] | None:
    """("F", a, b) of "F[a,b]"; None for other operators."""
    if "[" not in op:
        return None
    name, rest = op.split("[")
    a, b = rest.rstrip("]").split(",")
    return name, int(a), int(b)


def random_window(rng: random.Random, binary: bool) -> str:
    a = rng.randrange(3)
    return f"{rng.choice(WINDOW_BINARY if binary else WINDOW_UNARY)}[{a},{a + rng.randrange(3)}]"


def random_formula(rng: random.Random, depth: int) -> tuple:
    if depth == 0 or rng.random() < 0.2:
        return (rng.choice(ATOMS),)
    windows = rng.random() < 0.25
    if rng.random() < 0.5:
        op = random_window(rng, False) if windows else rng.choice(UNARY)
        return (op, random_formula(rng, depth - 1))
    op = random_window(rng, True) if windows else rng.choice(BINARY)
    return (op, random_formula(rng, depth - 1), random_formula(rng, depth - 1))


def random_past_recurrence(rng: random.Random, depth: int) -> tuple:
    """`F G φ`, `G F φ` or `G(p -> F φ)` over a φ of past operators: where too few turns of
    the loop show."""
    def past(d: int) -> tuple:
        if d == 0 or rng.random() < 0.15:
            return (rng.choice(("p", "c1", "pc", "wc")),)
        op = rng.choice(("Y", "Z", "O", "H", "S", "T", "!", "&", "O[]", "H[]", "S[]", "T[]"))
        if op.endswith("[]"):  # a past window, up to 3 back: longer than short loops
            a = rng.randrange(3)
            op = f"{op[0]}[{a},{a + rng.randrange(2)}]"
        if op[0] in ("S", "T", "&"):
            return (op, past(d - 1), past(d - 1))
        return (op, past(d - 1))

    phi = past(depth)
    shape = rng.randrange(3)
    if shape == 0:
        return ("F", ("G", phi))
    if shape == 1:
        return ("G", ("F", phi))
    return ("&", ("G", ("F", ("p",))), ("G", ("F", ("!", phi))))


def text(f: tuple) -> str:
    """The formula in the language's syntax, fully parenthesised."""
    if len(f) == 1:
        return f"({_ATOM_TEXT[f[0]]})"
    if len(f) == 2:
        return f"({f[0]} {text(f[1])})"
    return f"({text(f[1])} {f[0]} {text(f[2])})"


def past_count(f: tuple) -> int:
    w = window(f[0])
    own = 1 if f[0] in PAST or f[0] in ("pc", "wc", "npc") else 0
    if w is not None and w[0] in PAST:
        own = w[2]
    return own + sum(past_count(a) for a in f[1:])


def lassos(K: int) -> Any:
    """Every lasso with K+1 states over p (bool) and c (0 or 1): (states, loop)."""
    for states in itertools.product([(p, c) for p in (False, True) for c in (0, 1)],
                                    repeat=K + 1):
        for loop in range(K + 1):
            yield states, loop


def holds(f: tuple, states: tuple, loop: int) -> bool:
    """Whether the lasso (states, loop) satisfies f at position 0."""
    K = len(states) - 1
    L = K - loop + 1
    T = loop + (past_count(f) + 1) * L

    def state(w: int) -> tuple:
        return states[w] if w <= K else states[loop + (w - loop) % L]

    def term(kind: str, w: int) -> Any:
        """c at w through the shifts of the atom `kind` (outer shift first): a value, or
        'strong'/'weak' when a shift leaves the word (only `prev` at 0 can)."""
        if kind == "nc":
            return state(w + 1)[1]
        if kind in ("pc", "wc"):
            return state(w - 1)[1] if w > 0 else ("strong" if kind == "pc" else "weak")
        if kind == "npc":  # next(prev(c)): next from w is w+1, then prev is w
            return state(w)[1]
        raise AssertionError(kind)

    @cache
    def at(g: tuple, w: int) -> bool:
        op = g[0]
        if op == "true":
            return True
        if op == "p":
            return state(w)[0]
        if op == "c1":
            return state(w)[1] == 1
        if op in ("nc", "npc"):
            return term(op, w) == state(w)[1]
        if op == "pc":
            v = term(op, w)
            return v != "strong" and v == 1
        if op == "wc":
            v = term(op, w)
            return v == "weak" or v == 0
        a = g[1]
        cut = max(w, T) + L
        win = window(op)
        if win is not None:
            return in_window(win, g, w)
        if op == "!":
            return not at(a, w)
        if op in ("X", "wX"):
            return at(a, w + 1)
        if op == "Y":
            return w > 0 and at(a, w - 1)
        if op == "Z":
            return w == 0 or at(a, w - 1)
        if op == "F":
            return any(at(a, j) for j in range(w, cut))
        if op == "G":
            return all(at(a, j) for j in range(w, cut))
        if op == "O":
            return any(at(a, j) for j in range(w + 1))
        if op == "H":
            return all(at(a, j) for j in range(w + 1))
        b = g[2]
        if op == "&":
            return at(a, w) and at(b, w)
        if op == "|":
            return at(a, w) or at(b, w)
        if op == "->":
            return (not at(a, w)) or at(b, w)
        if op == "U":
            return until(a, b, w, cut)
        if op == "W":
            return until(a, b, w, cut) or all(at(a, j) for j in range(w, cut))
        if op == "R":  # ψ holds up to and including the first φ, or forever
            return all(at(b, j) or any(at(a, i) for i in range(w, j)) for j in range(w, cut))
        if op == "M":
            return any(at(a, j) and at(b, j) and all(at(b, i) for i in range(w, j))
                       for j in range(w, cut))
        if op == "S":
            return any(at(b, j) and all(at(a, i) for i in range(j + 1, w + 1))
                       for j in range(w + 1))
        if op == "T":  # ψ since the last φ (inclusive), or from 0
            return all(at(b, j) or any(at(a, i) for i in range(j + 1, w + 1))
                       for j in range(w + 1))
        raise AssertionError(op)

    def in_window(win: tuple[str, int, int], g: tuple, w: int) -> bool:
        name, lo, hi = win
        dual = name in ("G", "R", "H", "T")
        ops = [(lambda j, x=x: at(x, j) != dual) for x in g[1:]]  # the operands, negated if dual
        if name in ("F", "G", "U", "R"):
            js = range(w + lo, w + hi + 1)
        else:
            js = range(max(w - hi, 0), w - lo + 1)
        if name in ("F", "G", "O", "H"):
            found = any(ops[0](j) for j in js)
        elif name in ("U", "R"):  # ψ at j, φ at every k with w <= k < j
            found = any(ops[1](j) and all(ops[0](k) for k in range(w, j)) for j in js)
        else:  # S T: ψ at j, φ at every k with j < k <= w
            found = any(ops[1](j) and all(ops[0](k) for k in range(j + 1, w + 1)) for j in js)
        return found != dual

    def until(a: tuple, b: tuple, w: int, cut: int) -> bool:
        return any(at(b, j) and all(at(a, i) for i in range(w, j)) for j in range(w, cut))

    return at(f, 0)
