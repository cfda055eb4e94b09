"""Where the time of one rooms solve goes: load, lowering + printing, boxes, solver, certify.

Issue 19, target 5. Runs the stages of `cosmopc solve` (pipeline/solve.py `fixed_bound`) one by
one in this process, on the main thread, on a rooms task written by `write_rooms`, and prints
each stage's wall and CPU seconds (the solver's CPU is its child process's, from
`RUSAGE_CHILDREN`), the SMT text's size and this process's peak memory. `--profile N` adds
cProfile's N most expensive functions of the compile stages.

    python benchmarks/rooms_profile.py [--rooms 225] [--size 32] [--bound K] [--profile 25]
"""

from __future__ import annotations

import argparse
import cProfile
import io
import math
import pstats
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


class Stage:
    """Wall and CPU (self and children) seconds of a `with` block."""

    def __init__(self, name: str, rows: list, prof: cProfile.Profile | None = None) -> None:
        self.name, self.rows, self.prof = name, rows, prof

    def __enter__(self) -> Stage:  # noqa: PYI034 - a plain class, never subclassed
        self.t0 = time.perf_counter()
        self.c0 = time.process_time()
        self.k0 = _children_cpu()
        if self.prof is not None:
            self.prof.enable()
        return self

    def __exit__(self, *exc: object) -> None:
        if self.prof is not None:
            self.prof.disable()
        self.rows.append((self.name, time.perf_counter() - self.t0,
                          time.process_time() - self.c0, _children_cpu() - self.k0))


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rooms", type=int, default=225)
    p.add_argument("--size", type=float, default=32.0)
    p.add_argument("--bound", type=int, default=None, help="K [6n - 4]")
    p.add_argument("--backend", default=None, help="[the default: yices]")
    p.add_argument("--profile", type=int, default=0, metavar="N",
                   help="print cProfile's N most expensive functions of the compile stages")
    args = p.parse_args(argv)
    # run the pipeline's @deep entry points inline, on this thread, so cProfile sees them
    # (they run themselves on a big-stack thread unless they are on one already)
    import threading

    threading.current_thread().name = "cosmop-pipeline"
    threading.stack_size(512 * 1024 * 1024)
    sys.setrecursionlimit(100_000)

    from cosmop_lang import api
    from cosmop_lang.backends.registry import default_backend, get_backend
    from cosmop_lang.certify.program import certify
    from cosmop_lang.examples import write_rooms
    from cosmop_lang.pipeline.encoding import Encoding

    n = math.isqrt(args.rooms)
    K = args.bound if args.bound is not None else 6 * n - 4
    backend = args.backend or default_backend()
    prof = cProfile.Profile() if args.profile else None
    rows: list = []
    with tempfile.TemporaryDirectory() as tmp:
        task, scene = write_rooms(args.rooms, args.size, Path(tmp), K)[:2]
        with Stage("load (parse, check, expand)", rows, prof):
            loaded = api.load(task, scene=scene)
        program = loaded.program
        encoding = Encoding(program)
        with Stage("lower + print the problem", rows, prof):
            compiled = encoding.problem(K, invariants=False)
        problem = compiled.problem
        solver = get_backend(backend)
        with solver.open(problem.logic) as session:
            with Stage("send the problem to the solver", rows):
                session.add(problem.declarations, problem.body)
            with Stage("boxes (step invariants) + print", rows, prof):
                inv = encoding.invariants(compiled.lowering, K)
            with Stage("send the invariants", rows):
                session.add([], inv)
            with Stage(f"solver check ({backend})", rows):
                answer = session.check((), None)
            with Stage("read the model", rows):
                model = session.values(problem.declarations) if answer.status == "sat" else {}
        solver_cpu = _children_cpu()   # the solver process, reaped when its session closed
        if answer.status == "sat":
            with Stage("decode + certify", rows, prof):
                certify(program, encoding.decode(K, model))
    print(f"rooms {args.rooms} (n = {n}), K = {K}, {backend}: {answer.status}")
    print(f"SMT text: body {len(problem.body) / 1e6:.2f} MB, invariants {len(inv) / 1e6:.2f} MB, "
          f"{len(problem.declarations)} declarations")
    print("| stage | wall s | CPU s (this process) |")
    print("|---|---:|---:|")
    for name, wall, cpu, _ in rows:
        print(f"| {name} | {wall:.3f} | {cpu:.3f} |")
    tot = [sum(r[i] for r in rows) for i in (1, 2)]
    print(f"| total | {tot[0]:.3f} | {tot[1]:.3f} |")
    print(f"solver process CPU (user + system, reaped at the session's end): {solver_cpu:.3f} s")
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    child = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(f"peak RSS: this process {own:.0f} MB, largest child {child:.0f} MB")
    if prof is not None:
        out = io.StringIO()
        stats = pstats.Stats(prof, stream=out).sort_stats("tottime")
        stats.print_stats(args.profile)
        print(out.getvalue())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
