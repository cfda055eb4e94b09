"""`cosmopc` against BLACK on BLACK's own benchmark formulas, whole processes, side by side.

Issue 19, target 4. Both tools get the same question, "is there a finite model with at most
K+1 states?":

    black solve --finite -k K [-s -d Int|Real] FILE.pltl|FILE.ltlfmt
    cosmopc solve FILE.cltl --bound auto --min-bound 0 --max-bound K

BLACK's plain output is read (`SAT`, `UNSAT`, or `UNKNOWN (stopped at k = K)` when there is no
model within the bound; its JSON output says UNSAT there). `SAT` must meet cosmopc's exit 0;
`UNSAT` and `UNKNOWN` must meet exit 1 (no trace within K).

The 400 cases are built from a snapshot of github.com/black-sat/black (`benchmarks/formulas`):
200 propositional formulas from 13 families (files under 50 kB; evenly spaced over each family's
sorted file list), 100 LIA formulas (the LIA part of `ltlfmt-integers.index`) and 100 LRA
formulas (`ltlfmt-reals.index`), each family's cases cycling through the bounds 5, 10, 20.
A formula cosmop-lang cannot state (see `black_syntax.py`) is skipped: a propositional pick
gives way to the next file; the LIA and LRA lists keep only what translates before the picks
are spread (all 149 `LRA/scalable_2` files divide by a variable, so LRA is `scalable_1`).

    sh benchmarks/build_black.sh /path/to/black-src           # BLACK, from source
    nice -n 10 python benchmarks/black_compare.py --black /path/to/black-src/build/black \\
        --formulas /path/to/black-src/benchmarks/formulas --out benchmarks/results/black \\
        [--sample N] [--budget SECONDS] [--timeout 60] [--cosmopc PATH] [--cosmopc-arg=ARG]

Results go to OUT/results.jsonl (one line per case; a re-run resumes, skipping the cases
already there) and OUT/summary.md (the table printed at the end). `--sample N` runs a
stratified subset: each family keeps its share of N cases, evenly spaced. `--budget` stops
starting new cases after that many seconds; the summary says how many ran.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import asdict, dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from black_syntax import Unsupported, translate

BOUNDS = (5, 10, 20)
SIZE_CAP = 50_000

# (family, folders under benchmarks/formulas, folders left out)
PROP_FAMILIES: tuple[tuple[str, tuple[str, ...], tuple[str, ...]], ...] = (
    ("acacia", ("future_only/acacia",), ()),
    ("alaska", ("future_only/alaska",), ()),
    ("anzu", ("future_only/anzu",), ()),
    ("forobots", ("future_only/forobots",), ()),
    ("rozier/counter", ("future_only/rozier/counter",), ()),
    ("rozier/pattern", ("future_only/rozier/pattern",), ()),
    ("rozier/formulas", ("future_only/rozier/formulas",), ()),
    ("schuppan", ("future_only/schuppan",), ()),
    ("trp", ("future_only/trp",), ()),
    ("past/crscounter", ("past/crscounter",), ()),
    ("past/random", ("past/random",), ()),
    ("finite/random", ("finite_models/random",), ()),
    ("finite/LiEtAl2020", ("finite_models/LiEtAl2020",), ()),
)


@dataclass(frozen=True)
class Case:
    id: str          # e.g. "past/random#07"
    family: str
    sort: str        # "bool" (propositional), "int" (LIA), "real" (LRA)
    path: str        # relative to the formulas folder
    bound: int


def spread(items: list, n: int) -> list:
    """`n` items evenly spaced over `items` (all of them when there are fewer)."""
    if n >= len(items):
        return list(items)
    return [items[(i * len(items)) // n] for i in range(n)]


def _translatable(root: Path, rel: str, sort: str) -> str | None:
    path = root / rel
    try:
        return translate(path.read_text(encoding="utf-8"), "int" if sort == "bool" else sort)
    except (Unsupported, UnicodeDecodeError, OSError):
        return None


def select_cases(root: Path, n_prop: int = 200, n_lia: int = 100,
                 n_lra: int = 100) -> list[tuple[Case, str]]:
    """The cases and their `.cltl` texts, in a fixed order (family by family)."""
    groups: list[tuple[str, str, list[str], int]] = []
    per, extra = divmod(n_prop, len(PROP_FAMILIES))
    for i, (family, folders, _) in enumerate(PROP_FAMILIES):
        files = sorted(
            str(p.relative_to(root)) for folder in folders
            for p in (root / folder).rglob("*.pltl")
            if p.is_file() and p.stat().st_size < SIZE_CAP)
        groups.append((family, "bool", files, per + (1 if i < extra else 0)))
    lia = [line.strip() for line in (root / "ltlfmt-integers.index").read_text().splitlines()
           if line.strip().startswith("ltlf-modulo-theory/LIA/")]
    lra = [line.strip() for line in (root / "ltlfmt-reals.index").read_text().splitlines()
           if line.strip().startswith("ltlf-modulo-theory/LRA/")]
    # the theory files are small: keep those cosmop-lang can state (the LRA index's
    # scalable_2 divides by a variable), then spread the picks over them
    lia = [rel for rel in lia if _translatable(root, rel, "int") is not None]
    lra = [rel for rel in lra if _translatable(root, rel, "real") is not None]
    groups.append(("LIA", "int", lia, n_lia))
    groups.append(("LRA", "real", lra, n_lra))

    out: list[tuple[Case, str]] = []
    for family, sort, files, want in groups:
        chosen: list[tuple[str, str]] = []
        taken: set[str] = set()
        # evenly spaced picks; a file that does not translate gives way to the next one
        for start in spread(list(range(len(files))), want):
            for j in range(start, start + len(files)):
                rel = files[j % len(files)]
                if rel in taken:
                    continue
                text = _translatable(root, rel, sort)
                taken.add(rel)
                if text is not None:
                    chosen.append((rel, text))
                    break
            if len(chosen) >= want:
                break
        for k, (rel, text) in enumerate(chosen):
            case = Case(f"{family}#{k:02d}", family, sort, rel, BOUNDS[k % len(BOUNDS)])
            out.append((case, text))
    return out


def stratified(cases: list[tuple[Case, str]], n: int) -> list[tuple[Case, str]]:
    """About `n` cases, each family keeping its share, evenly spaced within it."""
    if n >= len(cases):
        return cases
    by_family: dict[str, list[tuple[Case, str]]] = {}
    for item in cases:
        by_family.setdefault(item[0].family, []).append(item)
    out = []
    for items in by_family.values():
        out.extend(spread(items, max(1, round(len(items) * n / len(cases)))))
    return out


@dataclass
class Run:
    answer: str      # "sat", "none" (no model within K), "timeout", "error"
    wall: float
    cpu: float       # user + system seconds of the child
    maxrss_mb: float
    detail: str      # first line of the output, or the error


def run_process(argv: list[str], timeout: float) -> tuple[int, str, str, float, float, float]:
    """Run argv to the end or kill its process group at `timeout`: (rc, stdout, stderr, wall,
    cpu, maxrss MB); rc is None-like -9 on a kill."""
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(argv, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                start_new_session=True)
        killed = threading.Event()

        def kill() -> None:
            killed.set()
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass

        timer = threading.Timer(timeout, kill)
        timer.start()
        try:
            _, status, usage = os.wait4(proc.pid, 0)
        finally:
            timer.cancel()
        wall = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        rc = -9 if killed.is_set() else proc.returncode
        return (rc, out.read().decode("utf-8", "replace"), err.read().decode("utf-8", "replace"),
                wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024)


def run_black(black: str, formula: Path, case: Case, timeout: float) -> Run:
    argv = [black, "solve", "--finite", "-k", str(case.bound)]
    if case.sort != "bool":
        argv += ["-s", "-d", "Int" if case.sort == "int" else "Real"]
    rc, out, err, wall, cpu, rss = run_process(argv + [str(formula)], timeout)
    first = out.strip().splitlines()[0] if out.strip() else ""
    if rc == -9:
        return Run("timeout", wall, cpu, rss, "killed")
    if first == "SAT":
        answer = "sat"
    elif first == "UNSAT" or first.startswith("UNKNOWN (stopped at k ="):
        answer = "none"
    else:
        answer = "error"
        first = (first or err.strip()[:200]) + f" (exit {rc})"
    return Run(answer, wall, cpu, rss, first)


def run_cosmopc(cosmopc: str, spec: Path, case: Case, timeout: float,
                extra: tuple[str, ...] = ()) -> Run:
    argv = [cosmopc, "solve", str(spec), "--bound", "auto", "--min-bound", "0",
            "--max-bound", str(case.bound), *extra]
    rc, out, err, wall, cpu, rss = run_process(argv, timeout)
    lines = [ln for ln in out.splitlines() if ln and not ln.startswith("bound search:")]
    first = lines[0] if lines else err.strip()[:200]
    answer = {0: "sat", 1: "none", -9: "timeout"}.get(rc, "error")
    if answer == "error":
        first = f"{first} (exit {rc})"
    return Run(answer, wall, cpu, rss, first)


def run_all(cases: list[tuple[Case, str]], black: str, cosmopc: str, root: Path, out: Path,
            timeout: float, budget: float | None, extra: tuple[str, ...] = ()) -> list[dict]:
    out.mkdir(parents=True, exist_ok=True)
    specs = out / "cltl"
    specs.mkdir(exist_ok=True)
    results_path = out / "results.jsonl"
    done: dict[str, dict] = {}
    if results_path.exists():
        for line in results_path.read_text().splitlines():
            row = json.loads(line)
            done[row["id"]] = row
    t_start = time.monotonic()
    rows = []
    with results_path.open("a") as log:
        for i, (case, text) in enumerate(cases):
            if case.id in done and done[case.id]["bound"] == case.bound \
                    and done[case.id]["path"] == case.path:
                rows.append(done[case.id])
                continue
            if budget is not None and time.monotonic() - t_start > budget:
                print(f"budget of {budget:.0f} s spent: stopping before case {i + 1}/{len(cases)}",
                      file=sys.stderr)
                break
            spec = specs / (case.id.replace("/", "_").replace("#", "_") + ".cltl")
            spec.write_text(text, encoding="utf-8")
            formula = root / case.path
            # side by side: alternate which tool goes first
            if i % 2 == 0:
                b = run_black(black, formula, case, timeout)
                c = run_cosmopc(cosmopc, spec, case, timeout, extra)
            else:
                c = run_cosmopc(cosmopc, spec, case, timeout, extra)
                b = run_black(black, formula, case, timeout)
            row = {**asdict(case), "black": asdict(b), "cosmopc": asdict(c),
                   "formula_bytes": formula.stat().st_size, "cltl_bytes": len(text.encode()),
                   "load": os.getloadavg()[0]}
            log.write(json.dumps(row) + "\n")
            log.flush()
            rows.append(row)
            agree = "" if agrees(row) in (True, None) else "  DISAGREE"
            print(f"{i + 1:3d}/{len(cases)} {case.id:22s} K={case.bound:2d} "
                  f"black {b.answer:7s} {b.wall:6.2f}s  cosmopc {c.answer:7s} {c.wall:6.2f}s"
                  f"{agree}", file=sys.stderr, flush=True)
    return rows


def agrees(row: dict) -> bool | None:
    """True/False when both answered, None when either timed out or failed."""
    a, b = row["black"]["answer"], row["cosmopc"]["answer"]
    if a in ("sat", "none") and b in ("sat", "none"):
        return a == b
    return None


def gmean(xs: list[float]) -> float:
    return math.exp(sum(math.log(x) for x in xs) / len(xs)) if xs else float("nan")


def summary(rows: list[dict], selected: int, timeout: float) -> str:
    both = [r for r in rows if agrees(r) is not None]
    ratio = {r["id"]: r["cosmopc"]["wall"] / r["black"]["wall"] for r in both}
    slow = [r for r in both if r["black"]["wall"] >= 0.5]
    mid = [r for r in both if r["black"]["wall"] >= 0.2]
    worst = max(mid, key=lambda r: ratio[r["id"]], default=None)
    disagree = [r["id"] for r in both if agrees(r) is False]
    solved = {tool: sum(1 for r in rows if r[tool]["answer"] in ("sat", "none")
                        and r[tool]["wall"] <= timeout) for tool in ("black", "cosmopc")}
    faster = sum(1 for r in both if ratio[r["id"]] < 1)
    lines = [
        f"cases run: {len(rows)} of {selected} selected; both answered: {len(both)}; "
        f"answers disagree: {len(disagree)}" + (f" ({', '.join(disagree)})" if disagree else ""),
        "",
        "| measure | value | target |",
        "|---|---:|---:|",
        (f"| geometric-mean time ratio cosmopc/BLACK, all cases ({len(both)}) | "
         f"{gmean(list(ratio.values())):.2f} | <= 1.5 |"),
        (f"| median ratio, all cases | "
         f"{statistics.median(ratio.values()) if ratio else float('nan'):.2f} | |"),
        f"| cases where cosmopc is faster | {faster} of {len(both)} | |",
        (f"| geometric-mean ratio where BLACK needs >= 0.5 s ({len(slow)}) | "
         f"{gmean([ratio[r['id']] for r in slow]):.2f} | <= 0.5 |"),
        f"| worst ratio where BLACK needs >= 0.2 s ({len(mid)}) | "
        + (f"{ratio[worst['id']]:.2f} ({worst['id']}, BLACK {worst['black']['wall']:.2f} s, "
           f"cosmopc {worst['cosmopc']['wall']:.2f} s)" if worst else "n/a") + " | <= 3 |",
        f"| solved within {timeout:.0f} s: cosmopc | {solved['cosmopc']} of {len(rows)} | all |",
        f"| solved within {timeout:.0f} s: BLACK | {solved['black']} of {len(rows)} | |",
        "",
        ("| family | cases | gm ratio | median BLACK s | median cosmopc s | cosmopc faster | "
         "sat / none |"),
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    fams: dict[str, list[dict]] = {}
    for r in rows:
        fams.setdefault(r["family"], []).append(r)
    for fam, rs in fams.items():
        ok = [r for r in rs if agrees(r) is not None]
        rat = [ratio[r["id"]] for r in ok]
        sat = sum(1 for r in ok if r["cosmopc"]["answer"] == "sat")
        lines.append(
            f"| {fam} | {len(rs)} | {gmean(rat):.2f} | "
            f"{statistics.median(r['black']['wall'] for r in rs):.3f} | "
            f"{statistics.median(r['cosmopc']['wall'] for r in rs):.3f} | "
            f"{sum(1 for x in rat if x < 1)} | {sat} / {len(ok) - sat} |")
    unanswered = [r for r in rows if agrees(r) is None]
    if unanswered:
        lines += ["", "Not answered by both:"]
        lines += [f"- {r['id']} ({r['path']}, K={r['bound']}): BLACK {r['black']['answer']} "
                  f"{r['black']['wall']:.1f} s ({r['black']['detail'][:80]}); cosmopc "
                  f"{r['cosmopc']['answer']} {r['cosmopc']['wall']:.1f} s "
                  f"({r['cosmopc']['detail'][:80]})" for r in unanswered]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--black", required=True, help="the BLACK binary")
    p.add_argument("--formulas", required=True, type=Path,
                   help="BLACK's benchmarks/formulas folder")
    p.add_argument("--cosmopc", default=str(Path(sys.executable).parent / "cosmopc"),
                   help="the cosmopc command [the one next to this Python]")
    p.add_argument("--out", type=Path, default=Path("benchmarks/results/black"))
    p.add_argument("--timeout", type=float, default=60.0, help="seconds per process [60]")
    p.add_argument("--sample", type=int, default=None,
                   help="run a stratified subset of about this many cases")
    p.add_argument("--budget", type=float, default=None,
                   help="stop starting new cases after this many seconds")
    p.add_argument("--cosmopc-arg", action="append", default=[], metavar="ARG",
                   help="one more argument for every `cosmopc solve` (repeatable), e.g. "
                   "--cosmopc-arg=--verify=sat to see what the unsat checks cost")
    p.add_argument("--list", action="store_true", help="print the cases and stop")
    args = p.parse_args(argv)

    cases = select_cases(args.formulas)
    if args.sample is not None:
        cases = stratified(cases, args.sample)
    if args.list:
        for case, text in cases:
            print(f"{case.id}\tK={case.bound}\t{case.path}\t{len(text)} B")
        print(f"{len(cases)} cases", file=sys.stderr)
        return 0
    load0 = os.getloadavg()
    t0 = time.monotonic()
    rows = run_all(cases, args.black, args.cosmopc, args.formulas, args.out, args.timeout,
                   args.budget, tuple(args.cosmopc_arg))
    text = summary(rows, len(cases), args.timeout)
    text += (f"\nload average {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f} at the start, "
             f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} at the end; "
             f"{time.monotonic() - t0:.0f} s of wall time for this invocation\n")
    (args.out / "summary.md").write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
