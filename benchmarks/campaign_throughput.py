"""Campaign throughput: the same Clean Up runs serially (--workers 0) and on a LocalCluster.

    python benchmarks/campaign_throughput.py --seeds 1-200 --humans 6 --workers 2 --out DIR
    python benchmarks/campaign_throughput.py --analyse DIR/serial.jsonl DIR/cluster.jsonl

Runs `cosmopc campaign examples/campaigns/cleanup.toml` twice (serial, then on `--workers`
workers) and prints tasks per minute of each, the ratio, whether the records agree (apart from
timings and workers), and where the time of a task goes (CPU and wall time in the task, and
the rest: start-up, plan solve, scheduling). With --analyse, only the report, for results
files written before, whose elapsed times --elapsed gives.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "examples" / "campaigns" / "cleanup.toml"


def records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def comparable(r: dict) -> dict:
    return {k: v for k, v in r.items() if k not in ("timings", "worker", "retried")}


def run(out: Path, seeds: str, humans: str, workers: int) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "cosmop_lang.cli", "campaign", str(CONFIG),
                    "--seeds", seeds, "--humans", humans, "--workers", str(workers),
                    "--out", str(out)], check=False, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def analyse(serial: Path, cluster: Path, elapsed: tuple[float, float], workers: int) -> None:
    a, b = records(serial), {r["key"]: r for r in records(cluster)}
    common = [r for r in a if r["key"] in b]
    same = sum(comparable(r) == comparable(b[r["key"]]) for r in common)
    print(f"records: serial {len(a)}, cluster {len(b)}; {same} of {len(common)} common "
          "records identical apart from timings and worker")
    for name, recs, secs, n in (("serial", a, elapsed[0], 1),
                                ("cluster", list(b.values()), elapsed[1], workers)):
        wall = [r["timings"]["wall_s"] for r in recs]
        cpu = [r["timings"]["cpu_s"] for r in recs]
        rate = 60.0 * len(recs) / secs
        print(f"{name}: {len(recs)} runs in {secs:.0f} s = {rate:.2f} tasks/min; per task "
              f"wall {statistics.mean(wall):.2f} s mean ({statistics.median(wall):.2f} median), "
              f"CPU {statistics.mean(cpu):.2f} s; outside tasks {secs * n - sum(wall):.0f} "
              f"worker-seconds of {secs * n:.0f}")
    print(f"ratio: {(len(b) / elapsed[1]) / (len(a) / elapsed[0]):.2f}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--seeds", default="1-200")
    p.add_argument("--humans", default="6")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", type=Path, default=Path("campaign-throughput"))
    p.add_argument("--analyse", nargs=2, type=Path, metavar=("SERIAL", "CLUSTER"))
    p.add_argument("--elapsed", nargs=2, type=float, metavar=("SERIAL_S", "CLUSTER_S"))
    args = p.parse_args()
    if args.analyse:
        if not args.elapsed:
            p.error("--analyse needs --elapsed SERIAL_S CLUSTER_S")
        analyse(*args.analyse, tuple(args.elapsed), args.workers)
        return
    args.out.mkdir(parents=True, exist_ok=True)
    serial, cluster = args.out / "serial.jsonl", args.out / "cluster.jsonl"
    for f in (serial, cluster):
        if f.exists():
            p.error(f"{f} exists: choose another --out")
    t0 = run(serial, args.seeds, args.humans, 0)
    t1 = run(cluster, args.seeds, args.humans, args.workers)
    analyse(serial, cluster, (t0, t1), args.workers)


if __name__ == "__main__":
    main()
