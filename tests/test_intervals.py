"""Interval operators F[a,b] G[a,b] U[a,b] R[a,b] O[a,b] H[a,b] S[a,b] T[a,b], by brute force.

A reference semantics written here from the issue's definitions (finite traces 0..K: windows are
cut at K and at 0) judges every trace of two Boolean variables p, q with K+1 instants; the
encoding (the lowered SMT terms, evaluated on the trace), the certifier's evaluator of the core
(`certify.evaluate`) and the interpreter of the source (`certify.source_semantics`) must agree
with it at every instant. z3, cvc5 and yices must agree with it on whether φ and ¬φ have a
trace. A hypothesis test does the same for random formulas mixing interval and plain operators.
"""

from __future__ import annotations

import itertools

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cosmop_lang.certify.evaluate import Evaluator
from cosmop_lang.certify.source_eval import ConcreteAlgebra
from cosmop_lang.certify.source_program import read_program
from cosmop_lang.certify.source_semantics import Interpreter
from cosmop_lang.compiler import load_program
from cosmop_lang.errors import CosmopError
from cosmop_lang.pipeline.request import SolveRequest
from cosmop_lang.pipeline.solve import solve
from cosmop_lang.smt.terms import Term, TermBuilder
from cosmop_lang.temporal.lower import Lowering, symbol_name

Formula = tuple  # ("p",) ("not", f) ("F[]", a, b, f) ("U[]", a, b, f, g) ("U", f, g) ...
Trace = dict[str, list[bool]]

UNARY_WINDOWS = ("F[]", "G[]", "O[]", "H[]")
BINARY_WINDOWS = ("U[]", "R[]", "S[]", "T[]")


# ---- the reference semantics, from the issue text ----
def holds(f: Formula, tr: Trace, i: int, K: int) -> bool:
    op = f[0]
    if op in ("p", "q"):
        return tr[op][i]
    if op == "true":
        return True
    if op == "not":
        return not holds(f[1], tr, i, K)
    if op == "and":
        return holds(f[1], tr, i, K) and holds(f[2], tr, i, K)
    if op == "or":
        return holds(f[1], tr, i, K) or holds(f[2], tr, i, K)
    if op == "X":
        return i < K and holds(f[1], tr, i + 1, K)
    if op == "Y":
        return i > 0 and holds(f[1], tr, i - 1, K)
    if op == "U":
        return any(holds(f[2], tr, j, K) and all(holds(f[1], tr, k, K) for k in range(i, j))
                   for j in range(i, K + 1))
    if op == "S":
        return any(holds(f[2], tr, j, K) and all(holds(f[1], tr, k, K) for k in range(j + 1, i + 1))
                   for j in range(i + 1))
    a, b = f[1], f[2]
    future = [j for j in range(i + a, i + b + 1) if j <= K]  # some j in [i+a, i+b], j <= K
    past = [j for j in range(i - b, i - a + 1) if j >= 0]    # some j in [i-b, i-a], j >= 0
    if op == "F[]":
        return any(holds(f[3], tr, j, K) for j in future)
    if op == "G[]":  # !F[a,b] !φ
        return not any(not holds(f[3], tr, j, K) for j in future)
    if op == "O[]":
        return any(holds(f[3], tr, j, K) for j in past)
    if op == "H[]":
        return not any(not holds(f[3], tr, j, K) for j in past)
    phi, psi = f[3], f[4]
    if op == "U[]":  # ψ at j, φ at every k with i <= k < j
        return any(holds(psi, tr, j, K) and all(holds(phi, tr, k, K) for k in range(i, j))
                   for j in future)
    if op == "R[]":  # !(!φ U[a,b] !ψ)
        return not any(not holds(psi, tr, j, K) and all(not holds(phi, tr, k, K)
                                                        for k in range(i, j)) for j in future)
    if op == "S[]":  # ψ at j, φ at every k with j < k <= i
        return any(holds(psi, tr, j, K) and all(holds(phi, tr, k, K) for k in range(j + 1, i + 1))
                   for j in past)
    if op == "T[]":
        return not any(not holds(psi, tr, j, K) and all(not holds(phi, tr, k, K)
                                                        for k in range(j + 1, i + 1))
                       for j in past)
    raise AssertionError(op)


def text(f: Formula) -> str:
    """The formula in the language, fully parenthesised."""
    op = f[0]
    if op in ("p", "q", "true"):
        return op
    if op == "not":
        return f"!({text(f[1])})"
    if op in ("and", "or"):
        return f"({text(f[1])}) {'&' if op == 'and' else '|'} ({text(f[2])})"
    if op in ("X", "Y"):
        return f"{op}({text(f[1])})"
    if op in ("U", "S"):
        return f"({text(f[1])}) {op} ({text(f[2])})"
    if op in UNARY_WINDOWS:
        return f"{op[0]}[{f[1]},{f[2]}] ({text(f[3])})"
    return f"({text(f[3])}) {op[0]}[{f[1]},{f[2]}] ({text(f[4])})"


# ---- the three implementations, on one trace ----
def eval_term(t: Term, env: dict[str, bool], memo: dict[int, bool]) -> bool:
    """A propositional SMT term's value under an assignment of its Boolean symbols."""
    stack = [(t, False)]
    while stack:
        x, ready = stack.pop()
        if x.id in memo:
            continue
        kids = x.args if x.op in ("not", "and", "or", "iff") else ()
        if not ready and kids:
            stack.append((x, True))
            stack.extend((k, False) for k in kids)
            continue
        if x.op == "true":
            memo[x.id] = True
        elif x.op == "false":
            memo[x.id] = False
        elif x.op == "bvar":
            memo[x.id] = env[x.args[0]]
        elif x.op == "not":
            memo[x.id] = not memo[kids[0].id]
        elif x.op == "and":
            memo[x.id] = all(memo[k.id] for k in kids)
        elif x.op == "or":
            memo[x.id] = any(memo[k.id] for k in kids)
        elif x.op == "iff":
            memo[x.id] = memo[kids[0].id] == memo[kids[1].id]
        else:
            raise AssertionError(x.op)
    return memo[t.id]


DECLS = "var p: bool\nvar q: bool\n"


class Compiled:
    """One formula of p, q at one bound: its lowered rows and its two certifier readings."""

    def __init__(self, f: Formula, K: int) -> None:
        self.K = K
        program = load_program(DECLS + f"spec {text(f)}\n")
        self.core = program.constraints[0].formula
        self.rows = Lowering(program.table, None, K, TermBuilder()).at(self.core)
        self.prog = read_program(program.modules)
        self.source = self.prog.pieces[0].formula

    def encoding(self, tr: Trace) -> list[bool]:
        env = {symbol_name(v, (), k): tr[v][k] for v in ("p", "q") for k in range(self.K + 1)}
        memo: dict[int, bool] = {}
        return [eval_term(t, env, memo) for t in self.rows]

    def evaluator(self, tr: Trace) -> list[bool]:
        values = {(v, ()): tr[v] for v in ("p", "q")}
        return Evaluator(values, self.K, {}).truth(self.core)

    def interpreter(self, tr: Trace) -> list[bool]:
        values = {(v, ()): tr[v] for v in ("p", "q")}
        return list(Interpreter(self.prog, self.K, ConcreteAlgebra(values))
                    .formula(self.source).rows)


def traces(K: int):
    for bits in itertools.product((False, True), repeat=2 * (K + 1)):
        yield {"p": list(bits[: K + 1]), "q": list(bits[K + 1:])}


P, Q = ("p",), ("q",)
WINDOWS = [(0, 0), (0, 1), (1, 2), (2, 2), (0, 4), (2, 5), (4, 6)]
#: every interval operator over every window, and nestings of future in past and back
CATALOGUE: list[Formula] = (
    [(op, a, b, P) for op in UNARY_WINDOWS for a, b in WINDOWS]
    + [(op, a, b, P, Q) for op in BINARY_WINDOWS for a, b in WINDOWS]
    + [("F[]", 1, 2, ("S[]", 0, 1, P, Q)), ("G[]", 0, 2, ("O[]", 1, 3, P)),
       ("R[]", 0, 1, ("U[]", 1, 2, P, Q), P), ("H[]", 1, 2, ("F[]", 0, 1, Q)),
       ("T[]", 0, 2, ("not", P), ("G[]", 1, 1, Q)), ("U[]", 0, 3, ("Y", P), ("X", Q))]
)
BOUNDS = (0, 1, 2, 3)


def test_brute_force_every_interval_operator_on_every_trace() -> None:
    """Encoding, evaluator and source interpreter equal the reference at every instant of
    every trace of p, q with K+1 instants, K = 0..3 (62 formulas, 21,080 traces)."""
    checked = 0
    for f in CATALOGUE:
        for K in BOUNDS:
            c = Compiled(f, K)
            for tr in traces(K):
                want = [holds(f, tr, i, K) for i in range(K + 1)]
                assert c.encoding(tr) == want, (text(f), K, tr)
                assert c.evaluator(tr) == want, (text(f), K, tr)
                assert c.interpreter(tr) == want, (text(f), K, tr)
                checked += 1
    assert checked == len(CATALOGUE) * sum(4 ** (K + 1) for K in BOUNDS)


# ---- solvers ----
SOLVERS = ("z3", "cvc5", "yices")
#: one formula per interval operator (and two nestings) at the bounds where windows cut
SOLVER_CASES = [(op, 1, 2, P) for op in UNARY_WINDOWS] + [
    (op, 1, 2, P, Q) for op in BINARY_WINDOWS] + [
    ("F[]", 2, 5, ("S[]", 0, 1, P, Q)), ("G[]", 0, 2, ("O[]", 1, 3, ("not", P))),
    ("and", ("F[]", 4, 6, P), ("true",)), ("and", ("G[]", 3, 4, P), ("H[]", 1, 1, ("not", P)))]


@pytest.mark.parametrize("solver", SOLVERS)
def test_z3_cvc5_and_yices_agree_with_the_reference(solver: str) -> None:
    """φ (and ¬φ) has a trace at K exactly when some trace satisfies it at 0 by the reference;
    a sat answer comes back certified."""
    for f in SOLVER_CASES:
        for K in (0, 2, 3):
            for g in (f, ("not", f)):
                want = any(holds(g, tr, 0, K) for tr in traces(K))
                program = load_program(DECLS + f"spec {text(g)}\n")
                got = solve(program, SolveRequest(bound=K, backend=solver)).status
                assert got == ("sat" if want else "unsat"), (solver, text(g), K)


# ---- hypothesis: random formulas ----
def formulas() -> st.SearchStrategy[Formula]:
    atoms = st.sampled_from([P, Q, ("true",)])
    windows = st.tuples(st.integers(0, 3), st.integers(0, 3)).map(lambda w: (w[0], w[0] + w[1]))

    def extend(inner: st.SearchStrategy[Formula]) -> st.SearchStrategy[Formula]:
        unary = st.tuples(st.sampled_from(["not", "X", "Y"]), inner)
        binary = st.tuples(st.sampled_from(["and", "or", "U", "S"]), inner, inner)
        wunary = st.tuples(st.sampled_from(UNARY_WINDOWS), windows, inner).map(
            lambda t: (t[0], *t[1], t[2]))
        wbinary = st.tuples(st.sampled_from(BINARY_WINDOWS), windows, inner, inner).map(
            lambda t: (t[0], *t[1], t[2], t[3]))
        return unary | binary | wunary | wbinary

    return st.recursive(atoms, extend, max_leaves=5)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(f=formulas(), K=st.integers(0, 3), bits=st.lists(st.booleans(), min_size=8, max_size=8))
def test_random_formulas_agree_with_the_reference(f: Formula, K: int, bits: list[bool]) -> None:
    tr = {"p": bits[: K + 1], "q": bits[4: 4 + K + 1]}
    want = [holds(f, tr, i, K) for i in range(K + 1)]
    c = Compiled(f, K)
    assert c.encoding(tr) == want
    assert c.evaluator(tr) == want
    assert c.interpreter(tr) == want


# ---- the encoding's size ----
def test_a_window_costs_at_most_its_width_per_instant() -> None:
    """At most 2 (K+1) (min(b, K) + 1) terms per operator (docs/language.md); a window longer
    than the trace costs no more than the trace."""
    def size(spec: str, K: int) -> int:
        program = load_program(DECLS + f"spec {spec}\n")
        b = TermBuilder()
        Lowering(program.table, None, K, b).at(program.constraints[0].formula)
        return len(b)

    K = 30
    operands = size("p | q", K) - 1  # the symbols of p and q, and the constants
    for op in ("U", "R", "S", "T"):
        assert size(f"p {op}[0,10] q", K) - operands == 390
        assert size(f"p {op}[3,10] q", K) - operands <= 2 * (K + 1) * 11
    assert size("p U[0,100] q", K) == size("p U q", K)
    assert size("F[0,1000] p", 10) == size("F[0,10] p", 10)
    assert size("p U[0,1000] q", 10) == size("p U[0,10] q", 10)
    assert size("p S[0,1000] q", 10) == size("p S[0,10] q", 10)


# ---- bad input ----
def error_of(spec: str) -> CosmopError:
    with pytest.raises(CosmopError) as info:
        load_program(DECLS + "var c: int\nconst N = 2\n" + spec)
    return info.value


@pytest.mark.parametrize(("spec", "message", "column"), [
    ("spec F[3,1] p\n", ("the window [3, 1] of `F` is empty: its start 3 is after its end 1; "
     "write [1, 3]"), 8),
    ("spec p U[N+2,N] q\n", ("the window [4, 2] of `U` is empty: its start 4 is after its end 2; "
     "write [2, 4]"), 10),
    ("spec F[c,3] p\n", ("the start of a window must be a constant natural number (a literal or "
     "a named constant), but `c` is not known at compile time"), 8),
    ("spec G[0,c+1] p\n", ("the end of a window must be a constant natural number (a literal or "
     "a named constant), but `c+1` is not known at compile time"), 10),
    ("spec O[0.5,2] p\n", ("the start of a window must be a natural number (0, 1, 2, ...), not "
     "`0.5` = 1/2"), 8),
    ("spec X[1,2] p\n", "`X` takes no window [a, b]; only F, G, O, H, U, R, S and T do", 6),
    ("spec p W[1,2] q\n", "`W` takes no window [a, b]; only F, G, O, H, U, R, S and T do", 8),
    ("spec F[0,Nn] p\n", "unknown name `Nn`", 10),
])
def test_a_bad_window_is_a_located_error(spec: str, message: str, column: int) -> None:
    e = error_of(spec)
    assert e.message.startswith(message), e.message
    assert (e.line, e.column) == (5, column)


def test_a_window_bound_may_be_a_definition_parameter() -> None:
    program = load_program(DECLS + "def within(n, f) := F[0,n] f\nspec within(2, p)\n")
    assert repr(program.constraints[0].formula) == "(F[] 0 2 p)"


# ---- formatter ----
def test_the_formatter_prints_windows_in_one_layout() -> None:
    from cosmop_lang.format.files import format_checked
    from cosmop_lang.source import Source

    src = DECLS + "const N = 3\nspec F[1,N] p & (p U[ 0 , 2 ] q) & O[0,N+1](p|q) & eventually[2,3] p\n"
    assert format_checked(Source("w.cltl", src)).splitlines()[-1] == (
        "spec F[1, N] p & p U[0, 2] q & O[0, N + 1](p | q) & F[2, 3] p")



# ---- a bug in the lowering of a window is caught, never answered ----
def _until_ignoring_phi(b, word, kids, i, lo, hi):
    from cosmop_lang.temporal import windows

    return windows._chain(b, word, [b.true] * len(kids[0]), kids[1], i, lo, hi, 1, False)


def _eventually_first_instant_only(b, word, kids, i, lo, hi):
    from cosmop_lang.temporal import windows

    return windows._reach(b, word, kids[0], i, lo, lo, 1, True)


def test_a_window_lowered_wrong_is_stopped_by_certification(cli, spec_file, monkeypatch) -> None:
    from cosmop_lang.temporal import windows

    spec = spec_file(DECLS + "spec (p U[2,2] q) & !p\n")
    assert cli("solve", spec, "--bound", "2").exit_code == 1  # unsat, correctly
    monkeypatch.setitem(windows._WINDOW_RULES, "U[]", _until_ignoring_phi)
    run = cli("solve", spec, "--bound", "2")
    assert run.exit_code == 4
    assert "certification failed: the solver's model violates spec 1" in run.stderr


def test_a_window_lowered_wrong_is_stopped_by_the_unsat_check(cli, spec_file, monkeypatch
                                                              ) -> None:
    from cosmop_lang.temporal import windows

    spec = spec_file(DECLS + "spec F[1,2] p & !X p\n")
    assert cli("solve", spec, "--bound", "2").exit_code == 0  # sat, correctly
    monkeypatch.setitem(windows._WINDOW_RULES, "F[]", _eventually_first_instant_only)
    run = cli("solve", spec, "--bound", "2", "--verify", "all")
    assert run.exit_code == 4
    assert "unsat check failed: yices answered unsat within bound 2" in run.stderr


def test_a_wrong_counterexample_of_verify_is_stopped_by_certification(cli, spec_file, monkeypatch
                                                                     ) -> None:
    from cosmop_lang.temporal import windows

    spec = spec_file(DECLS + "init !p & X !p & X X p\nproperty reach := F[1,2] p\n")
    assert cli("verify", spec, "--bound", "2").exit_code == 0  # holds, correctly
    monkeypatch.setitem(windows._WINDOW_RULES, "F[]", _eventually_first_instant_only)
    run = cli("verify", spec, "--bound", "2")
    assert run.exit_code == 4
    assert "certification failed" in run.stderr
