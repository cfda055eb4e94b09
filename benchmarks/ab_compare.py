"""A/B comparison of two checkouts of cosmop-lang, interleaved, by the CPU time of whole runs.

    python benchmarks/ab_compare.py BEFORE_DIR AFTER_DIR [--runs 5] [--rooms 9,25,49,81]

Each case is one `python -m cosmop_lang.cli ...` process with PYTHONPATH set to a checkout
(byte code cached per checkout, so no run recompiles the package); the runs of A and B
alternate, so a drift of the machine's speed hits both alike. Prints, per case, the median
user+system CPU seconds of each side (the process and its solver children) and B/A.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path


def cases(work: Path, rooms: list[int], cleanup: Path) -> list[tuple[str, list[str]]]:
    out = [("trivial", ["solve", str(work / "trivial.cltl")]),
           ("cleanup K=24", ["solve", str(cleanup / "task.cltl"), "--scene",
                             str(cleanup / "scene.toml")])]
    for n in rooms:
        side = int(round(n ** 0.5))
        folder = work / f"rooms{n}"
        out.append((f"rooms {n} K={6 * side - 4}",
                    ["solve", str(folder / "task.cltl"), "--scene", str(folder / "scene.toml")]))
        if n <= 49:
            out.append((f"rooms {n} auto",
                        ["solve", str(folder / "task.cltl"), "--scene",
                         str(folder / "scene.toml"), "--bound", "auto"]))
    return out


def cpu_of(checkout: Path, args: list[str], cache: Path) -> float:
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = str(cache)
    env["PYTHONPATH"] = str(checkout)
    proc = subprocess.Popen([sys.executable, "-m", "cosmop_lang.cli", *args], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode not in (0, 1):
        raise SystemExit(f"{checkout}: {' '.join(args)} exited {proc.returncode}: "
                         f"{proc.stderr.read().decode()[:400]}")
    return usage.ru_utime + usage.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--rooms", default="9,25,49,81")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        (work / "trivial.cltl").write_text("var p: bool\nbound 3\nspec F p\n")
        env = dict(os.environ, PYTHONPATH=str(a.after))
        for n in map(int, a.rooms.split(",")):
            subprocess.run([sys.executable, "-m", "cosmop_lang.cli", "example", "rooms",
                            "--rooms", str(n), "--size", "32", "-o", str(work / f"rooms{n}")],
                           env=env, check=True, stdout=subprocess.DEVNULL)
        subprocess.run([sys.executable, "-m", "cosmop_lang.cli", "example", "cleanup", "-o",
                        str(work / "cleanup")], env=env, check=True, stdout=subprocess.DEVNULL)
        caches = {side: work / f"cache-{side}" for side in ("A", "B")}
        print(f"load average: {os.getloadavg()}")
        print(f"{'case':<22} {'A cpu s':>9} {'B cpu s':>9} {'B/A':>6}")
        for name, args in cases(work, list(map(int, a.rooms.split(","))), work / "cleanup"):
            for side, checkout in (("A", a.before), ("B", a.after)):  # warm-up: byte code
                cpu_of(checkout, args, caches[side])
            times: dict[str, list[float]] = {"A": [], "B": []}
            for _ in range(a.runs):
                for side, checkout in (("A", a.before), ("B", a.after)):
                    times[side].append(cpu_of(checkout, args, caches[side]))
            ma, mb = statistics.median(times["A"]), statistics.median(times["B"])
            print(f"{name:<22} {ma:>9.3f} {mb:>9.3f} {mb / ma:>6.2f}", flush=True)
        print(f"load average: {os.getloadavg()}")


if __name__ == "__main__":
    main()
