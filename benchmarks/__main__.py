"""`python -m benchmarks`: a thin runner over `cosmop_lang.report.bench.bench_main`.

Run from the repository root, e.g.

    python -m benchmarks --tables II,III,IV,V --backends z3,yices --runs 3 --out bench-results
    python -m benchmarks --quick            # the smallest row of each table, one run
    python -m benchmarks --tables III --auto  # with the minimal-K search (--bound auto)
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from cosmop_lang.report.bench import (
    ALL_TABLES,
    AUTO_TIMEOUT_S,
    CHILD_TIMEOUT_S,
    DEFAULT_BACKENDS,
    bench_main,
    markdown,
    render,
)


def _ints(text: str) -> list[int]:
    return [int(t) for t in text.split(",") if t.strip()]


def _floats(text: str) -> list[float]:
    return [float(t) for t in text.split(",") if t.strip()]


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m benchmarks",
        description="Reproduce the CoSMoP paper's Tables II-V on the rooms generator: per row and "
        "backend, compile / solve / end-to-end time of the whole `cosmopc solve` process and its "
        "peak memory, median and min-max over N runs, with the paper's figure beside them. "
        "Writes bench.md, bench.json and bench.png into --out.",
    )
    p.add_argument("--tables", default=",".join(ALL_TABLES),
                   help="comma list of tables among II,III,IV,V (default: all)")
    p.add_argument("--backends", default=",".join(DEFAULT_BACKENDS),
                   help="comma list of backends, as `cosmopc solve --backend` takes them "
                   "(default: z3,yices)")
    p.add_argument("--runs", "-n", type=int, default=3, help="runs per row and backend (3)")
    p.add_argument("--out", "-o", default=None, help="output folder (bench-results)")
    p.add_argument("--rooms", type=_ints, default=None,
                   help="only the rows with these numbers of rooms (comma list, e.g. 16,36)")
    p.add_argument("--sizes", type=_floats, default=None,
                   help="only the rows with these environment sides in m (comma list, e.g. 4,256)")
    p.add_argument("--auto", action="store_true",
                   help="also the minimal-K search (--bound auto) per scene and backend")
    p.add_argument("--quick", action="store_true",
                   help="only the smallest row of each table, one run")
    p.add_argument("--no-warmup", action="store_true",
                   help="skip the unmeasured warm-up solve per backend")
    p.add_argument("--no-plot", action="store_true", help="do not draw bench.png")
    p.add_argument("--no-bytecode-cache", action="store_true",
                   help="run the children in this environment as it is, instead of with a "
                   "private byte-code cache (matters where PYTHONDONTWRITEBYTECODE is set)")
    p.add_argument("--timeout", type=float, default=CHILD_TIMEOUT_S,
                   help=f"seconds before one solve is killed ({CHILD_TIMEOUT_S:g})")
    p.add_argument("--auto-timeout", type=float, default=AUTO_TIMEOUT_S,
                   help=f"seconds before one --bound auto search is killed ({AUTO_TIMEOUT_S:g})")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress on stderr")
    p.add_argument("--render", metavar="BENCH_JSON",
                   help="run nothing: re-write bench.md and bench.png from a bench.json "
                   "(into --out if given, else next to the JSON)")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    args.out_given = args.out is not None
    args.out = args.out or "bench-results"
    if args.render:
        doc = render(Path(args.render), Path(args.out) if args.out_given else None,
                     plot=not args.no_plot)
        sys.stdout.write(markdown(doc))
        return 0
    line = "python -m benchmarks " + shlex.join(sys.argv[1:] if argv is None else argv)
    return bench_main(
        tables=args.tables, backends=args.backends, runs=args.runs, out=args.out,
        auto=args.auto, quick=args.quick, warmup=not args.no_warmup, plot=not args.no_plot,
        quiet=args.quiet, timeout=args.timeout, auto_timeout=args.auto_timeout,
        bytecode_cache=not args.no_bytecode_cache, rooms=args.rooms, sizes=args.sizes,
        command_line=line.rstrip(),
    )


if __name__ == "__main__":
    sys.exit(main())
