"""Start-up of `cosmopc`: whole-process wall and CPU time of `--help` and of solving a trivial
spec, and the front end's share (importing Lark, loading the parse tables, parsing).

    python benchmarks/startup.py [--runs N] [--cosmopc PATH]

Measure a regular (non-editable) install: an editable one in a shell with
PYTHONDONTWRITEBYTECODE=1 compiles every module again at each start. Each figure is the best of
N runs (wall) and the CPU (user + system) of that run; the machine is shared, so compare CPU
when the load is high. Targets (issue 19): solve <= 0.12 s, --help <= 0.08 s, wall.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TRIVIAL = "var p: bool\nbound 3\nspec F p\n"

#: the front end alone, in a fresh interpreter: what each step adds
FRONT_END = """
import resource, sys, time
def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime
t0 = cpu()
import lark
t1 = cpu()
from cosmop_lang.syntax.build import parse_module
from cosmop_lang.source import Source
try:
    from cosmop_lang.syntax.build import _engine
except ImportError:  # the parser before the embedded transformer
    from cosmop_lang.syntax.parser import grammar_parser as _engine
t2 = cpu()
_engine()
t3 = cpu()
parse_module(Source("t.cltl", sys.argv[1]))
t4 = cpu()
print(t1 - t0, t2 - t1, t3 - t2, t4 - t3)
"""


def run_once(argv: list[str]) -> tuple[float, float, int]:
    """(wall, CPU of the child, exit code) of one run."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                          check=False)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.returncode


def best(argv: list[str], runs: int) -> tuple[float, float, int]:
    results = [run_once(argv) for _ in range(runs)]
    return min(results)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--cosmopc", default=None, help="the cosmopc to measure")
    args = parser.parse_args()
    cosmopc = args.cosmopc or shutil.which("cosmopc", path=str(Path(sys.executable).parent))
    if cosmopc is None:
        sys.exit("no cosmopc next to this Python: pass --cosmopc PATH")
    python = str(Path(cosmopc).with_name("python"))
    with tempfile.TemporaryDirectory() as folder:
        spec = Path(folder) / "trivial.cltl"
        spec.write_text(TRIVIAL, encoding="utf-8")
        best([cosmopc, "solve", str(spec)], 1)  # warm the parse-table cache and the disk
        rows = [
            ("cosmopc --help", [cosmopc, "--help"], 0.08),
            ("cosmopc solve trivial", [cosmopc, "solve", str(spec)], 0.12),
            ("python -c pass", [python, "-c", "pass"], None),
        ]
        for label, argv, target in rows:
            wall, cpu, code = best(argv, args.runs)
            goal = f"  (target <= {target} s)" if target else ""
            print(f"{label:24} wall {wall:6.3f} s  cpu {cpu:6.3f} s  exit {code}{goal}")
        env = dict(os.environ, PYTHONPATH="")
        steps = [subprocess.run([python, "-c", FRONT_END, TRIVIAL], capture_output=True,
                                text=True, check=True, env=env).stdout.split()
                 for _ in range(args.runs)]
        fastest = min(steps, key=lambda s: sum(map(float, s)))
        names = ("import lark", "import syntax", "load tables", "parse trivial")
        print("front end (cpu):  " + "  ".join(
            f"{n} {float(v):.4f} s" for n, v in zip(names, fastest, strict=True)))


if __name__ == "__main__":
    main()
