"""The cost of infinite semantics on the rooms benchmark: whole-process wall time of
`cosmopc solve` on the rooms task as written (`spec last(goal)`, finite semantics) and with
`semantics infinite` and `spec F G goal`, at the same bound, one run each, as a ratio. Both run with `--format json`: the text output's
note on a shorter trace inside the one found (`pipeline.shorter`) is tried on finite traces
only, and would add its evaluations to one side.

    nice -n 10 python benchmarks/lasso_cost.py --rooms 81 --size 32 [--bound K] [--backend B]

The bound defaults to the task's (Table V: K = 6n - 4). Each run is bounded by --timeout.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def timed(cmd: list[str], timeout: float) -> tuple[float, int, str]:
    start = time.perf_counter()
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False)
        code = done.returncode
        try:
            data = json.loads(done.stdout)
            out = (f"{data['status']} at {data['bound']}, loop {data.get('loop')}, timings "
                   f"{ {k: round(v, 2) for k, v in data.get('timings', {}).items()} }")
        except (ValueError, KeyError):
            out = done.stderr.strip()[:200]
    except subprocess.TimeoutExpired:
        code, out = -1, "timeout"
    return time.perf_counter() - start, code, out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rooms", type=int, default=81)
    ap.add_argument("--size", default="32")
    ap.add_argument("--bound", type=int, default=None)
    ap.add_argument("--backend", default=None)
    ap.add_argument("--timeout", type=float, default=600)
    args = ap.parse_args()
    cosmopc = [sys.executable, "-m", "cosmop_lang.cli"]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "r"
        subprocess.run(cosmopc + ["example", "rooms", "--rooms", str(args.rooms), "--size",
                                  args.size, "-o", str(out)], check=True, capture_output=True)
        task = (out / "task.cltl").read_text()
        goal = re.search(r"^spec last\((.*)\)$", task, re.MULTILINE)
        assert goal is not None, "the rooms task has no `spec last(...)` line"
        lasso = task.replace(goal.group(0), f"semantics infinite\nspec F G({goal.group(1)})")
        (out / "task_inf.cltl").write_text(lasso)
        extra = (["--bound", str(args.bound)] if args.bound is not None else []) + \
                (["--backend", args.backend] if args.backend else [])
        print(f"load average before: {os.getloadavg()}")
        rows = []
        for name, file in (("finite, last(goal)", "task.cltl"), ("infinite, F G goal",
                                                                  "task_inf.cltl")):
            seconds, code, first = timed(cosmopc + ["solve", str(out / file), "--scene",
                                                    str(out / "scene.toml"), "--format",
                                                    "json", *extra],
                                         args.timeout)
            rows.append(seconds)
            print(f"{name:22s} {seconds:8.2f} s  exit {code}  {first}")
        print(f"ratio infinite / finite: {rows[1] / rows[0]:.2f}")
        print(f"load average after: {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
