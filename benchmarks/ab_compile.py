"""A/B: the CPU time of `cosmopc compile` from two source trees, interleaved, and their outputs.

    python benchmarks/ab_compile.py OLD_TREE NEW_TREE [--runs 5] [--rooms 81] [--size 32]

Each tree is a checkout of the repository (`git worktree add`, or `git archive REV | tar -x`);
its `cosmop_lang` is put first on PYTHONPATH. The rooms example is made once by the new tree
(`cosmopc example rooms`). Runs alternate between the trees (the machine's speed drifts more
than the differences measured); each run's CPU time (user + sys of the child) is counted, after
one uncounted round that fills each tree's private bytecode cache. Prints every run, the
medians and their ratio, and whether the two SMT-LIB texts are byte-identical; exits 1 if not.
"""

from __future__ import annotations

import argparse
import filecmp
import os
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path


def _env(tree: Path, cache: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPATH"] = str(tree)
    env["PYTHONPYCACHEPREFIX"] = str(cache)
    return env


def _cpu_of(cmd: list[str], env: dict[str, str]) -> float:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--rooms", type=int, default=81)
    ap.add_argument("--size", type=int, default=32)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="ab_compile_") as tmp:
        work = Path(tmp)
        trees = {"old": args.old.resolve(), "new": args.new.resolve()}
        envs = {k: _env(t, work / f"pycache_{k}") for k, t in trees.items()}
        example = work / "rooms"
        subprocess.run([sys.executable, "-m", "cosmop_lang.cli", "example", "rooms", "--rooms",
                        str(args.rooms), "--size", str(args.size), "-o", str(example)],
                       env=envs["new"], check=True, stdout=subprocess.DEVNULL)
        cpu: dict[str, list[float]] = {k: [] for k in trees}
        for i in range(args.runs + 1):
            for side in trees:
                out = work / f"{side}.smt2"
                cmd = [sys.executable, "-m", "cosmop_lang.cli", "compile",
                       str(example / "task.cltl"), "--scene", str(example / "scene.toml"),
                       "-o", str(out)]
                seconds = _cpu_of(cmd, envs[side])
                if i > 0:  # the first round fills the bytecode caches
                    cpu[side].append(seconds)
        same = filecmp.cmp(work / "old.smt2", work / "new.smt2", shallow=False)
    for side, values in cpu.items():
        runs = " ".join(f"{v:.3f}" for v in values)
        print(f"{side} ({trees[side]}): {runs}  median {statistics.median(values):.3f} s CPU")
    ratio = statistics.median(cpu["new"]) / statistics.median(cpu["old"])
    print(f"new / old: {ratio:.3f}")
    print("SMT-LIB text: " + ("byte-identical" if same else "DIFFERENT"))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
