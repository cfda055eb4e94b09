"""The cost of checking an unsat answer (issue 12), as a ratio to the plain solve.

For Clean Up and the rooms family, at the hardest unsat bound (Clean Up K=23, rooms 4s-4 for an
s x s grid), this times: the solve as `cosmopc solve` runs it (yices, with the step
invariants); the re-solve of the compiler's encoding without the invariants (yices); the plain
encoding of the certifier's side (`certify.source_smt`), built and solved by z3 and by yices.
It prints a Markdown table and the size measure of the default rule (`encoding_size`).

    nice -n 10 python benchmarks/unsat_check_cost.py [--timeout 150] [--rooms 4,9,16,...]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from cosmop_lang.backends.registry import get_backend
from cosmop_lang.certify.source_program import read_program
from cosmop_lang.certify.source_smt import encode_program
from cosmop_lang.certify.unsat_check import encoding_size
from cosmop_lang.compiler import compile_problem, load_program, solve
from cosmop_lang.examples import write_rooms
from cosmop_lang.scene.load import load_scene
from cosmop_lang.scene.rooms import rooms_grid
from cosmop_lang.source import Source

ROOT = Path(__file__).resolve().parent.parent


def timed(fn):
    t = time.perf_counter()
    value = fn()
    return value, time.perf_counter() - t


def measure(label: str, spec: Path, scene: Path, K: int, timeout: float) -> str:
    sc = load_scene(scene)
    program = load_program(Source.from_file(spec), sc)
    outcome, solve_s = timed(lambda: solve(program, K, "yices"))
    assert outcome.status == "unsat", (label, outcome.status)
    compiled = compile_problem(program, K, invariants=False)
    (no_inv, _), no_inv_s = timed(lambda: get_backend("yices").solve(compiled.problem, timeout))
    prog = read_program(program.modules, program.scene, {})
    enc, enc_s = timed(lambda: encode_program(prog, K))
    cells = []
    for name in ("z3", "yices"):
        def run(name=name):
            with get_backend(name).open(enc.logic) as session:
                session.add(enc.declarations, enc.body)
                return session.check((), timeout).status
        status, s = timed(run)
        cells.append(f"{s:.2f} ({status})")
    z3_s = float(cells[0].split()[0])
    ratio = (no_inv_s + enc_s + z3_s) / solve_s
    return (f"| {label} | {K} | {encoding_size(prog, K):,} | {solve_s:.2f} | "
            f"{no_inv_s:.2f} ({no_inv.status}) | {enc_s:.2f} | {len(enc.body) / 1e6:.1f} | "
            f"{cells[0]} | {cells[1]} | {ratio:.0f} |")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--timeout", type=float, default=150.0)
    ap.add_argument("--rooms", default="4,9,16,25,36,49,64,81")
    ap.add_argument("--out", default="/tmp/unsat-check-rooms")
    args = ap.parse_args()
    print("| problem | K | size | solve s (yices, invariants) | without invariants s (yices) "
          "| plain encoding built s | plain MB | plain z3 s | plain yices s | ratio |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    ex = ROOT / "examples" / "cleanup"
    print(measure("Clean Up", ex / "task.cltl", ex / "scene.toml", 23, args.timeout), flush=True)
    for n in (int(x) for x in args.rooms.split(",")):
        out = Path(args.out) / f"rooms{n}"
        write_rooms(n, 32, out)
        side = rooms_grid(n)
        print(measure(f"rooms {n}", out / "task.cltl", out / "scene.toml", 4 * side - 4,
                      args.timeout), flush=True)


if __name__ == "__main__":
    main()
