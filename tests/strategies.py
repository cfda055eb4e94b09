"""Hypothesis strategies for random, well-typed `.cltl` spec texts of the language core.

`core_specs()` draws a signature (bool, int and real variables, enums, sets, indexed variables,
definitions with parameters) and spec lines that nest every operator of the core in both its
symbol and word forms: `! & | -> <-> X wX Y Z F G O H U W R M S T last last(φ)`, quantifiers
over small sets, chained relations, and linear terms built from `+ - * / min max abs ite` and
the shifts `next prev wnext wprev`. `bool_specs()` keeps to Boolean variables (for brute force).
`traces()` draws a concrete trace for a signature and `pinned_text` fixes a spec to it, in the
language itself. Every generated text is meant to type-check: a rejection is a finding.
"""

from __future__ import annotations

import os
import random
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from hypothesis import settings
from hypothesis import strategies as st


def examples(n: int) -> settings:
    """Settings for a property: `n` examples in the default run, times COSMOP_PROPERTY_SCALE."""
    return settings(max_examples=n * int(os.environ.get("COSMOP_PROPERTY_SCALE", "1")),
                    deadline=None)


Draw = Callable[[st.SearchStrategy[Any]], Any]

UNARY_FORMULA_OPS = ("!", "not", "X", "wX", "Y", "Z", "F", "G", "O", "H",
                     "eventually", "always", "once", "historically")
BINARY_FORMULA_OPS = ("&", "and", "|", "or", "->", "implies", "<->", "iff",
                      "U", "until", "W", "R", "release", "M", "S", "since", "T")
RELATIONS = ("==", "!=", "<", "<=", ">", ">=")
SHIFTS = ("next", "prev", "wnext", "wprev")
#: constants stay small, so models stay small and solving stays fast
SMALL_INTS = (0, 1, 2, 3)
SMALL_DECIMALS = ("0.5", "1.5", "2.25")
#: non-zero constant divisors and multipliers, as text
DIVISORS = ("2", "3", "4", "0.5")
FACTORS = ("0", "1", "2", "3", "0.5", "(0 - 1)", "(1 + 1)", "next(2)", "wprev(3)")


@dataclass(frozen=True)
class DefSig:
    """A definition: its name, parameter kinds ('formula', 'term', or 'elem:SET'), result kind."""

    name: str
    params: tuple[str, ...]
    result: str  # 'formula' | 'term'
    body: str


@dataclass(frozen=True)
class Signature:
    """The declarations of a generated spec."""

    bools: tuple[str, ...] = ()
    ints: tuple[str, ...] = ()
    reals: tuple[str, ...] = ()
    #: (enum name, members)
    enums: tuple[tuple[str, tuple[str, ...]], ...] = ()
    #: (variable, enum name)
    enum_vars: tuple[tuple[str, str], ...] = ()
    #: (set name, elements)
    sets: tuple[tuple[str, tuple[str, ...]], ...] = ()
    #: (variable, set name, 'bool' | 'int' | 'real')
    indexed: tuple[tuple[str, str, str], ...] = ()
    defs: tuple[DefSig, ...] = ()

    def set_elements(self, name: str) -> tuple[str, ...]:
        return dict(self.sets)[name]

    def members(self, enum: str) -> tuple[str, ...]:
        return dict(self.enums)[enum]

    def declarations(self) -> str:
        lines = [f"var {v}: bool" for v in self.bools]
        lines += [f"var {v}: int" for v in self.ints]
        lines += [f"var {v}: real" for v in self.reals]
        lines += [f"enum {e} {{ {', '.join(ms)} }}" for e, ms in self.enums]
        lines += [f"var {v}: {e}" for v, e in self.enum_vars]
        lines += [f"set {s} = {{{', '.join(es)}}}" for s, es in self.sets]
        lines += [f"var {v}[{s}]: {t}" for v, s, t in self.indexed]
        for d in self.defs:
            params = f"({', '.join(_param_names(d))})" if d.params else ""
            lines.append(f"def {d.name}{params} := {d.body}")
        return "\n".join(lines) + "\n"

    def instances(self) -> list[tuple[str, tuple[str, ...], str]]:
        """Every variable instance (name, index, type), where type is bool/int/real/enum:E."""
        out = [(v, (), "bool") for v in self.bools]
        out += [(v, (), "int") for v in self.ints]
        out += [(v, (), "real") for v in self.reals]
        out += [(v, (), f"enum:{e}") for v, e in self.enum_vars]
        for v, s, t in self.indexed:
            out += [(v, (e,), t) for e in self.set_elements(s)]
        return out


def _param_names(d: DefSig) -> list[str]:
    return [f"{d.name}_a{i}" for i in range(len(d.params))]


@dataclass(frozen=True)
class Spec:
    """A generated program: its signature and its spec formulas (texts)."""

    signature: Signature
    formulas: tuple[str, ...]

    @property
    def text(self) -> str:
        """The whole `.cltl` text, without a `bound` line."""
        return self.signature.declarations() + "".join(f"spec {f}\n" for f in self.formulas)

    def with_bound(self, k: int) -> str:
        return self.text + f"bound {k}\n"


@dataclass
class _Gen:
    """Draws formula and term texts over one signature; `env` maps names in scope to kinds."""

    rng: random.Random
    sig: Signature
    arithmetic: bool = True
    defs: tuple[DefSig, ...] = ()
    counter: list[int] = field(default_factory=lambda: [0])

    def pick(self, options: tuple[Any, ...] | list[Any]) -> Any:
        return self.rng.choice(list(options))

    def chance(self, p: float) -> bool:
        return self.rng.random() < p

    def integer(self, lo: int, hi: int) -> int:
        return self.rng.randint(lo, hi)

    def fresh(self, stem: str) -> str:
        self.counter[0] += 1
        return f"{stem}{self.counter[0]}"

    # ---- formulas ----
    def formula(self, depth: int, env: dict[str, str]) -> str:
        if depth <= 0 or self.chance(0.2):
            return self.formula_leaf(depth, env)
        kinds = ["unary"] * 3 + ["binary"] * 4 + ["last"]
        if self.sig.sets:
            kinds.append("quantifier")
        if self.arithmetic and self._numeric_leaves(env):
            kinds.append("chain")
        kind = self.pick(kinds)
        if kind == "unary":
            op = self.pick(UNARY_FORMULA_OPS)
            return f"({op} {self.formula(depth - 1, env)})"
        if kind == "binary":
            op = self.pick(BINARY_FORMULA_OPS)
            return f"({self.formula(depth - 1, env)} {op} {self.formula(depth - 1, env)})"
        if kind == "last":
            return f"last({self.formula(depth - 1, env)})"
        if kind == "quantifier":
            return self.quantifier(depth, env)
        return self.chain(depth, env)

    def formula_leaf(self, depth: int, env: dict[str, str]) -> str:
        options: list[Callable[[], str]] = []
        bools = list(self.sig.bools) + [n for n, k in env.items() if k == "formula"]
        if bools:
            options += [lambda: self.pick(bools)] * 3
        options.append(lambda: self.pick(("true", "false", "last")))
        indexed = [(v, s) for v, s, t in self.sig.indexed if t == "bool"]
        if indexed:
            options.append(lambda: self.indexed_ref(self.pick(indexed), env))
        if self.arithmetic and self._numeric_leaves(env):
            options += [lambda: self.comparison(max(depth - 1, 0), env)] * 2
        if self.arithmetic and self.sig.enum_vars:
            options.append(lambda: self.enum_atom(env))
        elems = [(n, k[5:]) for n, k in env.items() if k.startswith("elem:")]
        if elems:
            options.append(lambda: self.elem_atom(self.pick(elems), env))
        defs = [d for d in self.defs if d.result == "formula"]
        if defs and depth > 0:
            options.append(lambda: self.call(self.pick(defs), depth - 1, env))
        return self.pick(options)()

    def indexed_ref(self, var_set: tuple[str, str], env: dict[str, str]) -> str:
        var, set_name = var_set
        return f"{var}[{self.element(set_name, env)}]"

    def element(self, set_name: str, env: dict[str, str]) -> str:
        """A set element: a literal member of the set or a bound variable ranging over it."""
        bound = [n for n, k in env.items() if k == f"elem:{set_name}"]
        literal = list(self.sig.set_elements(set_name))
        return self.pick(bound + literal) if bound or literal else self.pick(bound)

    def elem_atom(self, elem: tuple[str, str], env: dict[str, str]) -> str:
        name, set_name = elem
        other = self.element(set_name, env)
        return f"({name} {self.pick(('==', '!='))} {other})"

    def quantifier(self, depth: int, env: dict[str, str]) -> str:
        quant = self.pick(("forall", "exists"))
        bindings = []
        inner = dict(env)
        for _ in range(1 + int(self.chance(0.25))):
            set_name, elems = self.pick(self.sig.sets)
            var = self.fresh("j")
            if elems and self.chance(0.25):
                chosen = [e for e in elems if self.chance(0.6)]
                bindings.append(f"{var} in {{{', '.join(chosen)}}}")
            else:
                bindings.append(f"{var} in {set_name}")
            inner[var] = f"elem:{set_name}"
        # the body extends as far right as possible: the parentheses end it
        return f"({quant} {', '.join(bindings)}: {self.formula(depth - 1, inner)})"

    def call(self, d: DefSig, depth: int, env: dict[str, str]) -> str:
        if not d.params:
            return d.name
        args = [self.argument(kind, depth, env) for kind in d.params]
        return f"{d.name}({', '.join(args)})"

    def argument(self, kind: str, depth: int, env: dict[str, str]) -> str:
        if kind == "formula":
            return self.formula(depth, env)
        if kind == "term":
            return self.term(depth, env)
        return self.element(kind[5:], env)

    # ---- arithmetic atoms ----
    def _numeric_leaves(self, env: dict[str, str]) -> bool:
        return bool(self.sig.ints or self.sig.reals or any(k == "term" for k in env.values())
                    or any(t != "bool" for _, _, t in self.sig.indexed))

    def comparison(self, depth: int, env: dict[str, str]) -> str:
        rel = self.pick(RELATIONS)
        return f"({self.term(depth, env)} {rel} {self.term(depth, env)})"

    def chain(self, depth: int, env: dict[str, str]) -> str:
        ops = ("<", "<=") if self.chance(0.5) else (">", ">=")
        n = self.integer(2, 3)
        parts = [self.term(depth - 1, env)]
        for _ in range(n):
            parts += [self.pick(ops), self.term(depth - 1, env)]
        return "(" + " ".join(parts) + ")"

    def enum_atom(self, env: dict[str, str]) -> str:
        var, enum = self.pick(self.sig.enum_vars)
        left = self.enum_term(var, enum)
        same = [v for v, e in self.sig.enum_vars if e == enum]
        if self.chance(0.5):
            right = self.pick(self.sig.members(enum))
        else:
            right = self.enum_term(self.pick(same), enum)
        if self.chance(0.3):
            left, right = right, left
        return f"({left} {self.pick(('==', '!='))} {right})"

    def enum_term(self, var: str, enum: str) -> str:
        text = var
        for _ in range(self.integer(0, 2)):
            text = f"{self.pick(SHIFTS)}({text})"
        return text

    # ---- numeric terms ----
    def term(self, depth: int, env: dict[str, str]) -> str:
        if depth <= 0 or self.chance(0.3):
            return self.term_leaf(env)
        kind = self.integer(0, 11)
        t = lambda: self.term(depth - 1, env)
        if kind == 0:
            return f"({t()} + {t()})"
        if kind == 1:
            return f"({t()} - {t()})"
        if kind == 2:
            return f"({self.pick(FACTORS)} * {t()})"
        if kind == 3:
            return f"({t()} * {self.pick(FACTORS)})"
        if kind == 4:
            return f"({t()} / {self.pick(DIVISORS)})"
        if kind == 5:
            return f"(- {t()})"
        if kind == 6:
            return f"{self.pick(('min', 'max'))}({t()}, {t()})"
        if kind == 7:
            return f"abs({t()})"
        if kind == 8:
            return f"ite({self.formula(depth - 1, env)}, {t()}, {t()})"
        if kind <= 10:
            return f"{self.pick(SHIFTS)}({t()})"
        defs = [d for d in self.defs if d.result == "term"]
        if defs:
            return self.call(self.pick(defs), depth - 1, env)
        return self.term_leaf(env)

    def term_leaf(self, env: dict[str, str]) -> str:
        options: list[Callable[[], str]] = []
        names = list(self.sig.ints) + list(self.sig.reals) + [n for n, k in env.items()
                                                              if k == "term"]
        if names:
            options += [lambda: self.pick(names)] * 4
        indexed = [(v, s) for v, s, t in self.sig.indexed if t != "bool"]
        if indexed:
            options += [lambda: self.indexed_ref(self.pick(indexed), env)] * 2
        options.append(lambda: str(self.pick(SMALL_INTS)))
        options.append(lambda: self.pick(SMALL_DECIMALS))
        return self.pick(options)()


# ---- signatures and specs from a seeded generator ----
def random_signature(rng: random.Random, *, arithmetic: bool = True,
                     max_bools: int = 3) -> Signature:
    """Declarations: some bools, and with `arithmetic` ints, reals, enums and indexed vars."""
    n_bools = rng.randint(0 if arithmetic else 1, max_bools)
    bools = tuple(["p", "q", "s"][:n_bools])
    if not arithmetic:
        sets: tuple[tuple[str, tuple[str, ...]], ...] = ()
        indexed: tuple[tuple[str, str, str], ...] = ()
        if n_bools <= 1 and rng.random() < 0.5:
            sets = (("Objects", ("b1", "b2")),)
            indexed = (("held", "Objects", "bool"),)
        return Signature(bools=bools, sets=sets, indexed=indexed)
    ints = tuple(["c", "d"][: rng.randint(0, 2)])
    reals = tuple(["r"][: rng.randint(0, 1)])
    enums: tuple[tuple[str, tuple[str, ...]], ...] = ()
    enum_vars: tuple[tuple[str, str], ...] = ()
    if rng.random() < 0.5:
        enums = (("Mode", ("Idle", "Move", "Grab")),)
        enum_vars = (("m", "Mode"),)
        if rng.random() < 0.5:
            enums += (("Light", ("Red", "Green")),)
            enum_vars += (("l", "Light"),)
    sets = ()
    indexed = ()
    if rng.random() < 0.5:
        sets = (("Objects", ("b1", "b2")), ("Empty", ()))
        indexed = (("carried", "Objects", "bool"),)
        if rng.random() < 0.5:
            indexed += (("pos", "Objects", rng.choice(["int", "real"])),)
    if not (bools or ints or reals or indexed):
        ints = ("c",)
    return Signature(bools, ints, reals, enums, enum_vars, sets, indexed)


def random_defs(rng: random.Random, sig: Signature, *, arithmetic: bool = True,
                max_defs: int = 2) -> Signature:
    """The signature plus up to `max_defs` definitions (each may call the ones before it)."""
    defs: list[DefSig] = []
    numeric = arithmetic and bool(sig.ints or sig.reals)
    for i in range(rng.randint(0, max_defs)):
        kinds = ["formula"] + (["term"] if numeric else [])
        kinds += [f"elem:{s}" for s, es in sig.sets if es]
        params = tuple(rng.choice(kinds) for _ in range(rng.randint(0, 2)))
        result = "term" if numeric and rng.random() < 0.4 else "formula"
        d0 = DefSig(f"d{i}", params, result, "")
        env = dict(zip(_param_names(d0), params))
        gen = _Gen(rng, sig, arithmetic, tuple(defs))
        body = gen.term(2, env) if result == "term" else gen.formula(2, env)
        defs.append(DefSig(d0.name, params, result, body))
    return Signature(sig.bools, sig.ints, sig.reals, sig.enums, sig.enum_vars, sig.sets,
                     sig.indexed, tuple(defs))


def random_core_spec(seed: int, depth: int, *, max_specs: int = 2) -> Spec:
    """The spec of the whole core (all types, all operators, defs) that `seed` gives."""
    rng = random.Random(seed)
    sig = random_defs(rng, random_signature(rng), arithmetic=True)
    gen = _Gen(rng, sig, True, sig.defs)
    formulas = tuple(gen.formula(depth, {}) for _ in range(rng.randint(1, max_specs)))
    return Spec(sig, formulas)


def random_bool_spec(seed: int, depth: int, *, max_vars: int = 3) -> Spec:
    """The Boolean-only spec (at most `max_vars` variable instances) that `seed` gives."""
    rng = random.Random(seed)
    sig = random_defs(rng, random_signature(rng, arithmetic=False, max_bools=max_vars),
                      arithmetic=False)
    gen = _Gen(rng, sig, False, sig.defs)
    return Spec(sig, (gen.formula(depth, {}),))


# The structure comes from a seeded `random.Random`, which spreads formula shapes evenly (raw
# Hypothesis draws favour tiny formulas); Hypothesis draws the seed and the depth, so a failure
# is reproducible and shrinks towards a shallower formula.
SEEDS = st.integers(0, 2**32 - 1)


def core_specs(max_depth: int = 4, max_specs: int = 2) -> st.SearchStrategy[Spec]:
    """Random, well-typed specs of the whole core."""
    return st.builds(lambda seed, depth: random_core_spec(seed, depth, max_specs=max_specs),
                     SEEDS, st.integers(2, max_depth))


def bool_specs(max_depth: int = 5, max_vars: int = 3) -> st.SearchStrategy[Spec]:
    """Random specs over at most `max_vars` Boolean variable instances."""
    return st.builds(lambda seed, depth: random_bool_spec(seed, depth, max_vars=max_vars),
                     SEEDS, st.integers(2, max_depth))


# ---- concrete traces ----
def _value_strategy(vtype: str, sig: Signature) -> st.SearchStrategy[Any]:
    if vtype == "bool":
        return st.booleans()
    if vtype == "int":
        return st.integers(-3, 3)
    if vtype == "real":
        return st.sampled_from([Fraction(0), Fraction(1, 2), Fraction(-1, 3), Fraction(2),
                                Fraction(7, 4), Fraction(-3)])
    return st.integers(0, len(sig.members(vtype[5:])) - 1)


@st.composite
def traces(draw: Draw, sig: Signature, bound: int) -> dict[tuple[str, tuple[str, ...]], list[Any]]:
    """Values for every variable instance at instants 0..bound (enums as member indices)."""
    out = {}
    for name, index, vtype in sig.instances():
        out[(name, index)] = draw(st.lists(_value_strategy(vtype, sig), min_size=bound + 1,
                                           max_size=bound + 1))
    return out


def value_text(v: Any) -> str:
    """A number as `.cltl` text (negative and fractional values in parentheses)."""
    f = Fraction(v)
    text = str(abs(f.numerator)) if f.denominator == 1 else f"{abs(f.numerator)} / {f.denominator}"
    return f"(0 - {text})" if f < 0 else f"({text})"


def pinned_text(spec: Spec, values: dict[tuple[str, tuple[str, ...]], list[Any]]) -> str:
    """`spec` plus one spec line per instant fixing every variable to `values` (`X^k (...)`)."""
    sig = spec.signature
    types = {(n, i): t for n, i, t in sig.instances()}
    lines = []
    bound = len(next(iter(values.values()))) - 1
    for k in range(bound + 1):
        parts = []
        for (name, index), row in values.items():
            ref = f"{name}[{index[0]}]" if index else name
            vtype = types[(name, index)]
            v = row[k]
            if vtype == "bool":
                parts.append(ref if v else f"!{ref}")
            elif vtype.startswith("enum:"):
                parts.append(f"{ref} == {sig.members(vtype[5:])[v]}")
            else:
                parts.append(f"{ref} == {value_text(v)}")
        lines.append("spec " + "X " * k + "(" + " & ".join(parts) + ")\n")
    return spec.text + "".join(lines)


def spaced(text: str, seed: int) -> str:
    """The same text with random extra whitespace and comments between tokens of `( )`."""
    rng = random.Random(seed)
    out = []
    for ch in text:
        out.append(ch)
        if ch in "()" and rng.random() < 0.1:
            out.append(rng.choice(["\n", "  ", "\t", " /* note */ ", " // note\n"]))
    return "".join(out)


# ---- pieces for identity properties ----
@dataclass(frozen=True)
class Pieces:
    """A signature and random subformulas / atoms over it (texts)."""

    signature: Signature
    formulas: tuple[str, ...]
    atoms: tuple[tuple[str, str, str], ...]  # (left term, relation, right term)


def random_pieces(seed: int, depth: int, *, arithmetic: bool) -> Pieces:
    """Two formulas and one atom (when `arithmetic`) drawn from `seed`."""
    rng = random.Random(seed)
    if arithmetic:
        sig = random_defs(rng, random_signature(rng), arithmetic=True)
    else:
        sig = random_defs(rng, random_signature(rng, arithmetic=False), arithmetic=False)
    gen = _Gen(rng, sig, arithmetic, sig.defs)
    formulas = (gen.formula(depth, {}), gen.formula(depth, {}))
    atoms: tuple[tuple[str, str, str], ...] = ()
    if arithmetic and gen._numeric_leaves({}):
        atoms = ((gen.term(depth, {}), gen.pick(RELATIONS), gen.term(depth, {})),)
    return Pieces(sig, formulas, atoms)


def pieces(max_depth: int = 3, *, arithmetic: bool = False) -> st.SearchStrategy[Pieces]:
    return st.builds(lambda seed, depth: random_pieces(seed, depth, arithmetic=arithmetic),
                     SEEDS, st.integers(1, max_depth))


# ---- broken texts ----
#: tokens and characters that random edits insert into a valid spec
MUTATION_VOCABULARY = (
    "(", ")", "[", "]", "{", "}", ",", ":", ":=", "=", "==", "!=", "<", "<=", ">", ">=", "+", "-",
    "*", "/", "!", "&", "|", "->", "<->", "X", "wX", "Y", "Z", "F", "G", "O", "H", "U", "W", "R",
    "M", "S", "T", "last", "next", "prev", "wnext", "wprev", "min", "max", "abs", "ite", "forall",
    "exists", "in", "var", "const", "set", "enum", "def", "spec", "bound", "bool", "int", "real",
    "true", "false", "p", "q", "c", "d", "r", "m", "Idle", "Objects", "b1", "carried", "0", "1",
    "0.5", "100000000", "/*", "*/", "//", "\n", ".", "\u00e9", "\t", "import", "scene",
    "primitive", "frame", "init", "d0", "j1", "action",
)


def random_mutation(seed: int) -> str:
    """A valid core spec (with a bound line) after one to three random edits."""
    rng = random.Random(seed)
    text = random_core_spec(seed, 3).with_bound(rng.randint(0, 3))
    for _ in range(rng.randint(1, 3)):
        i = rng.randrange(len(text) + 1)
        edit = rng.random()
        if edit < 0.4:
            text = text[:i] + " " + rng.choice(MUTATION_VOCABULARY) + " " + text[i:]
        elif edit < 0.7:
            text = text[:i] + text[min(len(text), i + rng.randint(1, 6)):]
        else:
            j = min(len(text), i + rng.randint(1, 4))
            text = text[:i] + rng.choice(MUTATION_VOCABULARY) + text[j:]
    return text


def mutated_specs() -> st.SearchStrategy[str]:
    """Spec texts broken by random edits (most are invalid, some still valid)."""
    return st.builds(random_mutation, SEEDS)


# ---- asymmetric quantifier specs (issue 12) ----
QUANTIFIER_DEFS = (
    # two element parameters that are not interchangeable, and formulas as parameters
    "def held(x, y) := f[x] & !f[y]",
    "def soon(x) := F f[x]",
    "def first(x, phi) := phi & (x == a)",
)


@dataclass
class _QuantGen:
    """Boolean formulas whose quantifiers meet elements that differ: `f[a]` beside `f[j]`,
    `j == b`, a definition with two element parameters, literal subsets, nested quantifiers,
    quantifiers under temporal operators and temporal operators under quantifiers."""

    rng: random.Random
    elements: tuple[str, ...]
    has_p: bool
    counter: list[int] = field(default_factory=lambda: [0])

    def pick(self, options: Any) -> Any:
        return self.rng.choice(list(options))

    def element(self, env: list[str]) -> str:
        return self.pick(env + list(self.elements)) if env and self.rng.random() < 0.7 \
            else self.pick(self.elements)

    def leaf(self, env: list[str]) -> str:
        options = ["f"] * 4 + ["held", "soon"] + (["eq"] * 2 if env else []) + ["const"]
        options += ["p"] * 2 if self.has_p else []
        kind = self.pick(options)
        if kind == "f":
            return f"f[{self.element(env)}]"
        if kind == "p":
            return "p"
        if kind == "held":
            return f"held({self.element(env)}, {self.element(env)})"
        if kind == "soon":
            return f"soon({self.element(env)})"
        if kind == "eq":
            return f"({self.pick(env)} {self.pick(('==', '!='))} {self.element(env)})"
        return self.pick(("true", "false"))

    def formula(self, depth: int, env: list[str]) -> str:
        if depth <= 0 or self.rng.random() < 0.15:
            return self.leaf(env)
        kind = self.pick(["quant"] * 4 + ["unary"] * 3 + ["binary"] * 3 + ["first"])
        if kind == "quant":
            quant = self.pick(("forall", "exists"))
            bindings, inner = [], list(env)
            for _ in range(1 + int(self.rng.random() < 0.3)):
                self.counter[0] += 1
                var = f"j{self.counter[0]}"
                if self.rng.random() < 0.3:
                    chosen = [e for e in self.elements if self.rng.random() < 0.6]
                    bindings.append(f"{var} in {{{', '.join(chosen)}}}")
                else:
                    bindings.append(f"{var} in Items")
                inner.append(var)
            return f"({quant} {', '.join(bindings)}: {self.formula(depth - 1, inner)})"
        if kind == "unary":
            op = self.pick(("!", "X", "wX", "Y", "Z", "F", "G", "O", "H"))
            return f"({op} {self.formula(depth - 1, env)})"
        if kind == "first":
            return f"first({self.element(env)}, {self.formula(depth - 1, env)})"
        op = self.pick(("&", "|", "->", "<->", "U", "S", "R", "W", "M", "T"))
        return f"({self.formula(depth - 1, env)} {op} {self.formula(depth - 1, env)})"


def random_quantifier_spec(seed: int, depth: int) -> str:
    """A Boolean spec of at most three variable instances with asymmetric quantifiers."""
    rng = random.Random(seed)
    has_p = rng.random() < 0.4
    elements = ("a", "b") if has_p else ("a", "b", "c")
    lines = [f"set Items = {{{', '.join(elements)}}}", "var f[Items]: bool"]
    lines += ["var p: bool"] if has_p else []
    body = _QuantGen(rng, elements, has_p).formula(depth, [])
    return "\n".join(lines + list(QUANTIFIER_DEFS)) + f"\nspec {body}\n"


def quantifier_specs(max_depth: int = 4) -> st.SearchStrategy[str]:
    """Random Boolean specs whose quantifiers meet elements that differ (see `_QuantGen`)."""
    return st.builds(random_quantifier_spec, SEEDS, st.integers(1, max_depth))
