"""The runtime campaign of issue 16: the compiler's plans run among people, seeded, serially.

    nice -n 10 python benchmarks/runtime_campaign.py --seeds 200 --out campaign.jsonl
    python benchmarks/runtime_campaign.py --table campaign.jsonl

Conditions (`CONDITIONS`): Clean Up and 9 rooms with 6 reactive people, Clean Up with 12
reactive and 12 careless people, Clean Up with 6 reactive people at 3000 mm/s (faster than the
robot). Each scene is solved once as `cosmopc run` solves it (`RUN_CONSTS`), and every run
replans with the compiler (`CompilerReplanner`, the default backend). Seeds go round the
conditions (seed 0 of each, then seed 1, ...; the costly report-only ones every other round), so
a campaign cut short by `--budget` has about as many seeds of each (half for those); one JSON line per run is appended to `--out` as it ends (CPU seconds
included), and `--table` prints the markdown table of docs/runtime.md from such a file.
The process lowers its own priority (nice 10): the machine is shared.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosmop_lang.compiler import load_program, resolve_bound, solve
from cosmop_lang.examples import write_rooms
from cosmop_lang.run import RUN_CONSTS, CompilerReplanner
from cosmop_lang.runtime import run_plan
from cosmop_lang.scene.load import load_scene
from cosmop_lang.source import Source


@dataclass(frozen=True)
class Condition:
    name: str
    scene: str  #: "cleanup" or "rooms9"
    humans: int
    crowd: str  #: "reactive" or "careless"
    speed: tuple[float, float] | None = None  #: people's speed range, mm/s (None: default)
    seeds: int = 200  #: the issue's target number of seeds
    every: int = 1  #: runs in every n-th round of seeds only (the costly report-only ones)


CONDITIONS = (
    Condition("Clean Up, 6 reactive", "cleanup", 6, "reactive"),
    Condition("9 rooms, 6 reactive", "rooms9", 6, "reactive"),
    Condition("Clean Up, 12 reactive", "cleanup", 12, "reactive"),
    Condition("Clean Up, 12 careless", "cleanup", 12, "careless", every=2),
    Condition("Clean Up, 6 reactive at V = 3000 mm/s", "cleanup", 6, "reactive",
              (3000.0, 3000.0), 100, every=2),
)


def solved(folder: Path) -> dict[str, Any]:
    """The task of `folder` solved once, as `cosmopc run` solves it."""
    spec = Source.from_file(folder / "task.cltl")
    scene = load_scene(folder / "scene.toml")
    consts = dict(RUN_CONSTS)
    program = load_program(spec, scene, consts)
    bound = resolve_bound(program, None)
    outcome = solve(program, bound)
    if outcome.plan is None:
        raise SystemExit(f"{folder}: {outcome.status}")
    steps = [dict(s) for s in outcome.plan]
    return {"spec": spec, "scene": scene, "consts": consts, "bound": bound, "steps": steps}


def run_one(case: dict[str, Any], cond: Condition, seed: int) -> dict[str, Any]:
    replanner = CompilerReplanner(case["spec"], case["scene"], case["consts"], case["bound"],
                                  None, None)
    extra = {"speed_range": cond.speed} if cond.speed else {}
    start = time.process_time()
    result = run_plan(case["scene"], [dict(s) for s in case["steps"]], humans=cond.humans,
                      seed=seed, replan=replanner, crowd=cond.crowd, **extra)
    counts = result.counts()
    return {
        "condition": cond.name, "seed": seed, **counts,
        "kinds": sorted({v.kind for v in result.violations}),
        "message": result.message if not result.completed else "",
        "cpu_s": round(time.process_time() - start, 2),
    }


def campaign(seeds: int, out: Path, budget: float, only: list[str]) -> None:
    if os.nice(0) < 10:  # started without `nice -n 10`
        os.nice(10 - os.nice(0))
    with tempfile.TemporaryDirectory() as tmp:
        write_rooms(9, 32.0, Path(tmp))
        cases = {"cleanup": solved(ROOT / "examples" / "cleanup"), "rooms9": solved(Path(tmp))}
    names = {c.name for c in CONDITIONS}  # an `--only` that is a whole name picks just that one
    conditions = [c for c in CONDITIONS
                  if not only or any(o == c.name or (o not in names and o in c.name) for o in only)]
    t0 = time.monotonic()
    for round_ in range(seeds * max(c.every for c in conditions)):
        for cond in conditions:
            seed, off = divmod(round_, cond.every)
            if off or seed >= min(cond.seeds, seeds):
                continue
            if time.monotonic() - t0 > budget:
                print(f"budget of {budget:.0f} s used up in round {round_}", flush=True)
                return
            row = run_one(cases[cond.scene], cond, seed)
            with out.open("a", encoding="utf-8") as f:
                f.write(json.dumps(row, allow_nan=False, default=str) + "\n")
            print(json.dumps(row, default=str), flush=True)


def table(path: Path) -> str:
    rows: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.strip():
            row = json.loads(line)
            rows[row["condition"]].append(row)
    header = ("| condition | seeds | completed | robot-at-fault violations | other violations | "
              "runs with people's contacts | contacts (episodes) | contact time | replans | "
              "least distance moving | CPU per run mean / max |")
    out = [header, "|---|---|---|---|---|---|---|---|---|---|---|"]
    for cond in CONDITIONS:
        rs = rows.get(cond.name)
        if not rs:
            continue
        n = len(rs)
        done = sum(r["completed"] for r in rs)
        fault = sum(r["robot_at_fault"] for r in rs)
        other = sum(r["violations"] - r["robot_at_fault"] for r in rs)
        contacts = sum(r["contacts"] for r in rs)
        with_contacts = sum(r["contacts"] > 0 for r in rs)
        ctime = sum(r["contact_time"] for r in rs)
        replans = sum(r["replans"] for r in rs)
        least = min((r["min_distance_moving"] for r in rs
                     if r["min_distance_moving"] is not None), default=float("nan"))
        cpu = [r["cpu_s"] for r in rs]
        out.append(f"| {cond.name} | {n} | {done} / {n} ({100 * done / n:.1f}%) | {fault} | "
                   f"{other} | {with_contacts} | {contacts} | {ctime:.1f} s | {replans} | "
                   f"{least:.1f} mm | {sum(cpu) / n:.1f} / {max(cpu):.1f} s |")
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=200, help="seeds per condition (at most)")
    ap.add_argument("--out", type=Path, default=Path("runtime_campaign.jsonl"))
    ap.add_argument("--budget", type=float, default=float("inf"),
                    help="start no run after this many seconds (wall)")
    ap.add_argument("--only", action="append", default=[],
                    help="only the conditions whose name contains this, or the one it names "
                         "exactly (repeatable)")
    ap.add_argument("--table", type=Path, help="print the table of a results file and stop")
    args = ap.parse_args()
    if args.table:
        print(table(args.table))
        return
    campaign(args.seeds, args.out, args.budget, args.only)


if __name__ == "__main__":
    main()
