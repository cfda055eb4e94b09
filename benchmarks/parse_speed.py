"""Parse throughput of the front end (text -> declarations), on BLACK-style random formulas.

Prints, for a 40 kB random LTL formula with past operators (the shape of BLACK's `random`
family: a big nested conjunction/disjunction of temporal operators over many propositions) and
for a 1 MB spec of many such statements, the best time of `parse_module` over a few runs (wall
and CPU: the machine is shared) and the throughput in kB/s. The targets of issue 19 are
300 kB/s, 0.13 s and 3.5 s. `--profile` adds what each stage costs (CPU, the 40 kB formula):
the lexer alone, Lark's LALR loop with callbacks that build nothing, and the whole parse.

    python benchmarks/parse_speed.py [--runs N] [--seed S] [--profile]
"""

from __future__ import annotations

import argparse
import random
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from cosmop_lang.source import Source
from cosmop_lang.syntax.build import parse_module

UNARY = ("!", "X", "wX", "Y", "Z", "F", "G", "O", "H")
BINARY = ("U", "S", "R", "T", "W", "M", "->", "<->")


def random_formula(rng: random.Random, size: int, props: int) -> str:
    """A random formula of about `size` characters over `props` propositions p0, p1, ..."""
    # built bottom-up as a list of subformulas joined pairwise, so the text has no recursion
    parts = [f"p{rng.randrange(props)}" for _ in range(max(2, size // 9))]
    while len(parts) > 1:
        nxt = []
        for i in range(0, len(parts) - 1, 2):
            a, b = parts[i], parts[i + 1]
            r = rng.random()
            if r < 0.3:
                nxt.append(f"{rng.choice(UNARY)}({a}) & {b}")
            elif r < 0.55:
                nxt.append(f"({a} {rng.choice(BINARY)} {b})")
            elif r < 0.8:
                nxt.append(f"({a} | {rng.choice(UNARY)} {b})")
            else:
                nxt.append(f"({a} & {b})")
        if len(parts) % 2:
            nxt.append(parts[-1])
        parts = nxt
    return parts[0]


def declarations(props: int) -> str:
    return "".join(f"var p{i}: bool\n" for i in range(props))


def best_time(text: str, runs: int) -> tuple[float, float]:
    """The best (wall, CPU) seconds of parsing `text`."""
    best = (float("inf"), float("inf"))
    for _ in range(runs):
        source = Source("bench.cltl", text)
        wall, cpu = time.perf_counter(), time.process_time()
        parse_module(source)
        best = min(best, (time.perf_counter() - wall, time.process_time() - cpu))
    return best


def best_cpu(work: object, runs: int) -> float:
    best = float("inf")
    for _ in range(runs):
        start = time.process_time()
        work()  # type: ignore[operator]
        best = min(best, time.process_time() - start)
    return best


def profile(text: str, runs: int) -> None:
    """CPU of each stage of parsing `text`."""
    import gc

    from lark import Lark, Transformer, Tree
    from lark.lexer import LexerState
    from lark.utils import TextSlice

    from cosmop_lang.syntax.lexer import GrammarLexer
    from cosmop_lang.syntax.parser import OPTIONS, grammar_text

    class Nothing(Transformer):
        def __default__(self, data: str, children: list, meta: object) -> object:
            return Tree(data, children) if data.startswith("_") else None

    null = Lark(grammar_text(), transformer=Nothing(), **OPTIONS)
    lexer = GrammarLexer(null.lexer_conf)
    gc.disable()
    try:
        lex = best_cpu(lambda: list(lexer.lex(LexerState(TextSlice.cast_from(text)), None)), runs)
        lalr = best_cpu(lambda: null.parse(text), runs)
        whole = best_cpu(lambda: parse_module(Source("bench.cltl", text)), runs)
    finally:
        gc.enable()
    tokens = len(list(lexer.lex(LexerState(TextSlice.cast_from(text)), None)))
    print(f"profile (cpu, {tokens} tokens): lexer {lex:.3f} s, LALR loop {lalr - lex:.3f} s, "
          f"AST building {whole - lalr:.3f} s, whole parse {whole:.3f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--profile", action="store_true")
    args = parser.parse_args()
    rng = random.Random(args.seed)
    parse_module(Source("warm.cltl", "var p: bool\nspec p"))  # load the parser once
    formula = random_formula(rng, 40_000, 1000)
    small = "spec " + formula + "\n"
    big_parts, size = [declarations(1000)], 0
    while size < 1_000_000:
        line = "spec " + random_formula(rng, 2_000, 1000) + "\n"
        big_parts.append(line)
        size += len(line)
    big = "".join(big_parts)
    for label, text, target in (("40 kB formula", small, 0.13), ("1 MB spec", big, 3.5)):
        wall, cpu = best_time(text, args.runs)
        print(f"{label:14} {len(text) / 1000:7.1f} kB  wall {wall:6.3f} s  cpu {cpu:6.3f} s  "
              f"{len(text) / 1000 / cpu:4.0f} kB/s of cpu  (target <= {target} s)")
    if args.profile:
        profile(small, args.runs)


if __name__ == "__main__":
    main()
