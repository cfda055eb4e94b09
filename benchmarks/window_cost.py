"""What a time window costs in the encoding: terms, SMT-LIB text and compile time by width.

For each bound K and window width w it compiles `G(p -> F[0,w] q)`, `G(p U[0,w] q)` and
`G(H[0,w] p)` and prints the number of distinct terms the lowering built, the size of the
SMT-LIB text and the best compile time over a few runs (wall: the machine is shared); and, for
comparison, `F[0,w] q` written by hand with nested `X` (`q | X q | X X q ...`, the way such
windows were written before). The cost is linear in K times min(w, K) (docs/language.md §11).

    python benchmarks/window_cost.py [--bounds 10,30,100] [--widths 1,10,30,100] [--runs 3]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from cosmop_lang.compiler import compile_problem, load_program

DECLS = "var p: bool\nvar q: bool\n"


def by_hand(w: int) -> str:
    """`F[0,w] q` with nested X: q | X q | X X q | ... (w + 1 disjuncts)."""
    return " | ".join("X " * i + "q" for i in range(w + 1))


SPECS = {
    "G(p -> F[0,w] q)": lambda w: f"G(p -> F[0,{w}] q)",
    "G(p U[0,w] q)": lambda w: f"G(p U[0,{w}] q)",
    "G(H[0,w] p)": lambda w: f"G(H[0,{w}] p)",
    "G(p -> q | X q ...)": lambda w: f"G(p -> ({by_hand(w)}))",
}


def measure(spec: str, K: int, runs: int) -> tuple[int, int, float]:
    program = load_program(DECLS + f"spec {spec}\n")
    best = float("inf")
    for _ in range(runs):
        start = time.perf_counter()
        compiled = compile_problem(program, K)
        text = compiled.problem.script()
        best = min(best, time.perf_counter() - start)
    return len(compiled.lowering.b), len(text), best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bounds", default="10,30,100")
    parser.add_argument("--widths", default="1,10,30,100")
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    bounds = [int(x) for x in args.bounds.split(",")]
    widths = [int(x) for x in args.widths.split(",")]
    print(f"{'spec':22} {'K':>4} {'w':>4} {'terms':>7} {'bytes':>9} {'compile s':>10}")
    for name, make in SPECS.items():
        for K in bounds:
            for w in widths:
                terms, size, seconds = measure(make(w), K, args.runs)
                print(f"{name:22} {K:4} {w:4} {terms:7} {size:9} {seconds:10.4f}")


if __name__ == "__main__":
    main()
