"""Issue 19's targets 1-3, each measured figure printed against its target.

    python benchmarks/perf_targets.py [--runs N] [--cosmopc PATH] [--max-bound K]

1. start-up, whole processes: `cosmopc --help`, a trivial spec solved (`var p: bool`,
   `bound 3`, `spec F p`), the 9-room task (`cosmopc example rooms`);
2. parsing, in this process: a 40 kB BLACK-style random formula and a 1 MB spec
   (`benchmarks/parse_speed.py`'s generator);
3. `--bound auto --min-bound 0 --max-bound 20` on the 40 kB formula made unsat at every bound
   (`& G p0 & F !p0`, so all 21 bounds are tried), whole process; and the compile side alone
   (the 21 `Encoding.add_bound` calls, in this process, into a session that only counts).

Each figure is the best of N runs: wall, and CPU (user + system, of the process and its
children: the solver's too). The machine is shared: with a high load (printed first) compare the
CPU figures. Measure a regular (non-editable) install, after one warm-up run (kept parse tables
and help text): an editable one compiles every module again at each start when
PYTHONDONTWRITEBYTECODE is set.
"""

from __future__ import annotations

import argparse
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from parse_speed import declarations, random_formula  # noqa: E402
from startup import run_once

TRIVIAL = "var p: bool\nbound 3\nspec F p\n"


def best(argv: list[str], runs: int) -> tuple[float, float, int]:
    results = [run_once(argv) for _ in range(runs)]
    return min(r[0] for r in results), min(r[1] for r in results), results[-1][2]


def row(label: str, wall: float, cpu: float, target: float, note: str = "") -> None:
    verdict = "met" if wall <= target else ("met in CPU" if cpu <= target else "not met")
    print(f"  {label:34} wall {wall:7.3f} s  cpu {cpu:7.3f} s  target <= {target} s: "
          f"{verdict}{note}")


def bound_auto_formula(rng: random.Random) -> str:
    return declarations(1000) + f"spec ({random_formula(rng, 40_000, 1000)}) & G(p0) & F(!p0)\n"


def compile_side(text: str, high: int) -> float:
    """CPU seconds of the search's encoding alone: bounds 0..high into a counting session."""
    import cosmop_lang as cl
    from cosmop_lang.pipeline.encoding import Encoding

    program = cl.load(text=text).program

    class Counting:
        size = 0

        def add(self, declarations: object, commands: str) -> None:
            Counting.size += len(commands)

    start = time.process_time()
    encoding = Encoding(program)
    for K in range(high + 1):
        encoding.add_bound(Counting(), K, reach_upto=high)  # type: ignore[arg-type]
    return time.process_time() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--cosmopc", default=None, help="the cosmopc to measure")
    parser.add_argument("--max-bound", type=int, default=20)
    args = parser.parse_args()
    cosmopc = args.cosmopc or shutil.which("cosmopc", path=str(Path(sys.executable).parent))
    if cosmopc is None:
        sys.exit("no cosmopc next to this Python: pass --cosmopc PATH")
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}; cosmopc {cosmopc}")
    rng = random.Random(1)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        trivial = folder / "trivial.cltl"
        trivial.write_text(TRIVIAL, encoding="utf-8")
        rooms = folder / "rooms"
        subprocess.run([cosmopc, "example", "rooms", "-o", str(rooms)], check=True,
                       stdout=subprocess.DEVNULL)
        big = folder / "formula40k.cltl"
        big.write_text(bound_auto_formula(rng), encoding="utf-8")
        runs = [
            ("cosmopc --help", [cosmopc, "--help"], 0.08),
            ("solve trivial", [cosmopc, "solve", str(trivial)], 0.12),
            ("solve 9 rooms", [cosmopc, "solve", str(rooms / "task.cltl"), "--scene",
                               str(rooms / "scene.toml")], 0.2),
        ]
        print("1. start-up (whole process)")
        for label, argv, target in runs:
            run_once(argv)  # warm: kept tables and help, the disk
            wall, cpu, code = best(argv, args.runs)
            row(label, wall, cpu, target, f" (exit {code})")
        print("2. parsing (in process)")
        from cosmop_lang.source import Source
        from cosmop_lang.syntax.build import parse_module

        parse_module(Source("warm.cltl", "var p: bool\nspec p"))
        formula = "spec " + random_formula(rng, 40_000, 1000) + "\n"
        parts, size = [declarations(1000)], 0
        while size < 1_000_000:
            line = "spec " + random_formula(rng, 2_000, 1000) + "\n"
            parts.append(line)
            size += len(line)
        for label, text, target in (("40 kB formula", formula, 0.13),
                                    ("1 MB spec", "".join(parts), 3.5)):
            times = []
            for _ in range(args.runs):
                wall, cpu = time.perf_counter(), time.process_time()
                parse_module(Source("bench.cltl", text))
                times.append((time.perf_counter() - wall, time.process_time() - cpu))
            wall, cpu = min(t[0] for t in times), min(t[1] for t in times)
            row(f"{label} ({len(text) / 1000:.0f} kB)", wall, cpu, target,
                f", {len(text) / 1000 / cpu:.0f} kB/s of CPU (target >= 300)")
        high = args.max_bound
        print(f"3. --bound auto to {high} on the 40 kB formula (unsat at every bound)")
        argv = [cosmopc, "solve", str(big), "--bound", "auto", "--min-bound", "0",
                "--max-bound", str(high)]
        wall, cpu, code = best(argv, max(1, args.runs // 2))
        row("whole process", wall, cpu, 0.3, f" (exit {code})")
        compile_cpu = min(compile_side(big.read_text(encoding="utf-8"), high)
                          for _ in range(max(1, args.runs // 2)))
        print(f"  {'the encoding alone (21 bounds)':34} cpu {compile_cpu:7.3f} s")


if __name__ == "__main__":
    main()
