"""`--bound auto` grows one encoding instant by instant (`pipeline.incremental`): its answer is
the one the fixed encoding of each bound gives, on random specs with every temporal operator,
`last`, frames, initial states, enums and arithmetic; term-level `next` keeps the whole-bound
scan, with the same answers."""

from __future__ import annotations

import random

import pytest

import cosmop_lang as cl
from cosmop_lang.backends.registry import default_backend
from cosmop_lang.pipeline.encoding import Encoding
from cosmop_lang.pipeline.incremental import InstantScan
from cosmop_lang.pipeline.request import SolveRequest
from cosmop_lang.pipeline.solve import fixed_bound, smallest_bound

UNARY = ("!", "X", "wX", "Y", "Z", "F", "G", "O", "H")
BINARY = ("U", "S", "R", "T", "W", "M", "->", "<->", "&", "|")
ATOMS = ("p", "q", "r", "last", "c == 2", "c >= 1", "m == b", "prev(c) < c", "wprev(c) == c",
         "last(p)", "last(q | X r)", "next(c) > c", "wnext(c) == c", "wnext(c - 1) < c + 2",
         "ite(p, c, c + 1) <= 1")
HEADER = ("var p: bool\nvar q: bool\nvar r: bool\nvar c: int\nenum Mode { a, b, d }\nvar m: Mode\n"
          "init c == 0\nframe c' == c | c' == c + 1\n".replace("c'", "next(c)"))


#: a term two instants back: the step window does not reach it (instant by instant instead)
DEEP = "prev(prev(c)) + 1 == c"


def random_formula(rng: random.Random, depth: int, atoms: tuple[str, ...] = ATOMS) -> str:
    if depth == 0 or rng.random() < 0.2:
        return rng.choice(atoms)
    if rng.random() < 0.4:
        return f"{rng.choice(UNARY)}({random_formula(rng, depth - 1, atoms)})"
    return (f"({random_formula(rng, depth - 1, atoms)} {rng.choice(BINARY)} "
            f"{random_formula(rng, depth - 1, atoms)})")


def spec(seed: int, atoms: tuple[str, ...] = ATOMS) -> str:
    rng = random.Random(seed)
    lines = [HEADER] + [f"spec {random_formula(rng, 4, atoms)}\n"
                        for _ in range(rng.randint(1, 3))]
    if atoms != ATOMS:
        lines.append(f"spec F({DEEP}) | G(p)\n")
    return "".join(lines)


def scan_of(text: str) -> InstantScan:
    return InstantScan(Encoding(cl.load(text=text).program))


def answers(text: str, high: int) -> tuple[list[str], list[str]]:
    program = cl.load(text=text).program
    backend = default_backend()
    fixed = [fixed_bound(program, SolveRequest(bound=K, verify="none"), backend).status
             for K in range(high + 1)]
    search = smallest_bound(program, SolveRequest(search=(0, high), verify="none"), backend)
    return fixed, [s["status"] for s in search.search]


@pytest.mark.parametrize("seed", range(40))
def test_the_search_answers_as_each_fixed_bound(seed: int) -> None:
    text = spec(seed)
    assert scan_of(text).window is not None  # one step's text, formatted per instant
    fixed, scanned = answers(text, 5)
    assert scanned == fixed[: len(scanned)]
    assert "sat" not in fixed[: len(scanned) - 1]
    if scanned[-1] != "sat":
        assert len(scanned) == 6 and "sat" not in fixed


@pytest.mark.parametrize("seed", range(15))
def test_instant_by_instant_answers_as_each_fixed_bound(seed: int) -> None:
    text = spec(seed, (*ATOMS, DEEP))
    assert scan_of(text).window is None  # two instants back: lowered instant by instant
    fixed, scanned = answers(text, 5)
    assert scanned == fixed[: len(scanned)]
    assert "sat" not in fixed[: len(scanned) - 1]
    if scanned[-1] != "sat":
        assert len(scanned) == 6 and "sat" not in fixed


def test_a_frame_is_applied_per_step_and_a_term_shift_forward_fits_the_window() -> None:
    frame_only = "var c: int\nframe next(c) == c + 1\nspec F(c == 3)\n"
    shifted = "var c: int\ninit c == 0\nspec G(wnext(c) == c + 1) & F(c == 3)\n"
    assert scan_of(frame_only).window is not None
    assert scan_of(shifted).window is not None
    fixed, scanned = answers(shifted, 5)
    assert scanned == ["unsat", "unsat", "unsat", "sat"] == fixed[:4]


def test_two_instants_ahead_keeps_the_whole_bound_scan_with_the_same_answer() -> None:
    text = "var c: int\ninit c == 0\nspec G(wnext(wnext(c)) == c + 2) & F(c == 3)\n"
    assert InstantScan.make(Encoding(cl.load(text=text).program)) is None
    fixed, scanned = answers(text, 5)
    assert scanned == fixed[: len(scanned)] and scanned[-1] == "sat"


def test_bounds_added_out_of_order_are_refused() -> None:
    program = cl.load(text="var p: bool\nspec F p\n").program
    encoding = Encoding(program)

    class Nothing:
        def add(self, declarations: object, commands: object) -> None:
            pass

    encoding.add_bound(Nothing(), 2)  # type: ignore[arg-type]
    with pytest.raises(cl.CosmopError, match="added after bound 2"):
        encoding.add_bound(Nothing(), 1)  # type: ignore[arg-type]


def test_an_operator_it_does_not_know_keeps_the_whole_bound_scan() -> None:
    text = "var p: bool\nvar q: bool\nspec F[1, 2] p & G(p -> X q) & F(q & !p)\n"
    assert InstantScan.make(Encoding(cl.load(text=text).program)) is None
    fixed, scanned = answers(text, 5)
    assert scanned == fixed[: len(scanned)] and scanned[-1] == "sat"


@pytest.mark.parametrize("backend", ["z3", "cvc5"])
@pytest.mark.parametrize("seed", range(4))
def test_every_solver_reads_the_step_macros_and_answers_alike(backend: str, seed: int) -> None:
    program = cl.load(text=spec(seed)).program
    fixed = [fixed_bound(program, SolveRequest(bound=K, verify="none"), default_backend()).status
             for K in range(4)]
    search = smallest_bound(program, SolveRequest(search=(0, 3), verify="none"), backend)
    scanned = [s["status"] for s in search.search]
    assert scanned == fixed[: len(scanned)]
