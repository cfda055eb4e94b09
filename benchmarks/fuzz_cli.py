"""`python -m benchmarks.fuzz_cli`: fuzz every `cosmopc` command at scale, one fork per input.

The parent loads the CLI and everything it imports once (typer, lark and the grammar, the
compiler, matplotlib with the Agg backend), then forks a child per input. The child writes the
input's files, runs its calls through `cosmop_lang.cli.main` in-process (stdout and stderr sent
to files at the descriptor level), judges each by the contract of tests/test_fuzz.py (an exit
code of the command's table, no traceback, a `FILE:LINE:COL: error:` or `FILE: error:` first
line inside a named input on exit 2) and reports back over a pipe. A child still running
after `--limit` seconds is killed and counted as a hang.

Inputs, from one `random.Random(seed)` each (seeds SEED, SEED+1, ...):

- `valid`     a random well-typed spec of the whole core (tests/strategies.py), with a bound;
              check, compile and solve (solve at a small bound, a short --timeout)
- `mutant`    one to three edits of such a spec, or of the Clean Up task; check, compile, solve
- `soup`      token soup and random bytes; check, compile
- `scene`     a mutated Clean Up scene; check --scene, then plot --plan with the good plan
- `plan`      a mutated Clean Up plan; run --plan (sometimes with people), plot --plan
- `run`       the first 1-4 steps of the good plan, run among 0-2 people with a random seed

`--out FILE` writes the figures as JSON: inputs and calls per kind, the exit-code histogram per
command, tracebacks, exit 4s, contract violations, hangs, and the first failures with their seeds.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import random
import select
import signal
import sys
import tempfile
import time
from collections import Counter, defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
TESTS = ROOT / "tests"
CLEANUP = ROOT / "examples" / "cleanup"
#: the share of each kind of input (per 100)
MIX = (("valid", 40), ("mutant", 25), ("soup", 10), ("scene", 10), ("plan", 12), ("run", 3))
#: exit codes each command may end with
EXIT_CODES = {"check": {0, 2, 3}, "compile": {0, 2, 3}, "solve": {0, 1, 2, 3},
              "plot": {0, 1, 2, 3}, "run": {0, 1, 2, 3, 5}}
SOLVER_TIMEOUT = "5"


def _load_generators() -> Any:
    """The generators of tests/test_fuzz.py and tests/strategies.py (which need the test extras)."""
    if str(TESTS) not in sys.path:
        sys.path.insert(0, str(TESTS))
    import strategies
    import test_fuzz

    return strategies, test_fuzz


# ---------------------------------------------------------------------------------------------
# inputs


def make_input(seed: int, folder: Path, good_plan: dict[str, Any], kind: str | None = None
               ) -> tuple[str, list[list[str]]]:
    """Write the files of input `seed` into `folder`: its kind (drawn by `MIX` unless given)
    and its calls (argv lists)."""
    strategies, tf = _load_generators()
    rng = random.Random(seed)
    roll = rng.randrange(100)
    kind = kind or next(name for name, upto in _cumulative() if roll < upto)
    spec = folder / "input.cltl"
    task, scene = str(CLEANUP / "task.cltl"), str(CLEANUP / "scene.toml")
    if kind in ("valid", "mutant", "soup"):
        k = rng.randint(0, 4)
        if kind == "soup":
            data = tf.random_bytes(rng) if rng.random() < 0.3 else tf.token_soup(rng).encode(
                "utf-8", "surrogatepass")
        else:
            if kind == "mutant" and rng.random() < 0.2:
                text = (CLEANUP / "task.cltl").read_text(encoding="utf-8")
            else:
                text = strategies.random_core_spec(rng.randrange(2**32), rng.randint(2, 4)).text
            if kind == "mutant":
                text = tf.mutate_text(text, rng)
            data = text.encode("utf-8", "surrogatepass")
        spec.write_bytes(data)
        extra = ["--scene", scene] if kind == "mutant" and b"scene" in data else []
        calls = [["check", str(spec), *extra], ["compile", str(spec), "-k", str(k), *extra]]
        if kind != "soup":
            calls.append(["solve", str(spec), "-k", str(k), "--timeout", SOLVER_TIMEOUT, *extra])
        return kind, calls
    plan_path = folder / "plan.json"
    if kind == "scene":
        ext, data = tf.random_scene_file(rng)
        scene_path = folder / f"scene{ext}"
        scene_path.write_bytes(data)
        plan_path.write_text(json.dumps(good_plan))
        return kind, [["check", task, "--scene", str(scene_path)],
                      ["plot", task, "--scene", str(scene_path), "--plan", str(plan_path),
                       "-o", str(folder / "out.png")]]
    if kind == "plan":
        plan_path.write_bytes(tf.random_plan_file(rng, good_plan))
        humans = str(rng.choice((0, 0, 1, 2)))
        return kind, [["run", task, "--scene", scene, "--plan", str(plan_path), "--humans",
                       humans, "--seed", str(rng.randrange(1000)), "--log",
                       str(folder / "log.json")],
                      ["plot", task, "--scene", scene, "--plan", str(plan_path), "-o",
                       str(folder / "out.svg")]]
    # the first steps of the good plan (a whole run among people takes ~10 s)
    first = dict(good_plan, plan=good_plan["plan"][: rng.randint(1, 4)])
    plan_path.write_text(json.dumps(first))
    picture = ["--plot", str(folder / "run.png")] if rng.random() < 0.3 else []
    return kind, [["run", task, "--scene", scene, "--plan", str(plan_path), "--humans",
                   str(rng.randint(0, 2)), "--seed", str(rng.randrange(10**6)), *picture]]


def _cumulative() -> list[tuple[str, int]]:
    out, total = [], 0
    for kind, share in MIX:
        total += share
        out.append((kind, total))
    return out


# ---------------------------------------------------------------------------------------------
# one call, in the child


def run_call(argv: list[str], folder: Path) -> dict[str, Any]:
    """`cosmopc ARGV` through the CLI's `main`, stdout and stderr captured at the fd level."""
    from cosmop_lang.cli import main

    out_path, err_path = folder / "stdout", folder / "stderr"
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    with open(out_path, "wb") as out, open(err_path, "wb") as err:
        os.dup2(out.fileno(), 1)
        os.dup2(err.fileno(), 2)
    code: Any = None
    try:
        sys.argv = ["cosmopc", *argv]
        main()
        code = 0
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    except BaseException as e:  # noqa: BLE001 - what escaped main is the finding
        import traceback

        traceback.print_exc()
        code = f"raised {type(e).__name__}"
    finally:
        with contextlib.suppress(Exception):
            sys.stdout.flush()
            sys.stderr.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        os.close(saved[0])
        os.close(saved[1])
    return {"argv": argv, "code": code,
            "stdout": out_path.read_bytes().decode("utf-8", "replace"),
            "stderr": err_path.read_bytes().decode("utf-8", "replace")}


def judge(call: dict[str, Any]) -> str | None:
    """What is wrong with a call (None: nothing), by the contract of tests/test_fuzz.py."""
    _, tf = _load_generators()
    command = call["argv"][0]
    code = call["code"]
    if not isinstance(code, int):
        return f"{code}"
    if "Traceback" in call["stderr"] or "Traceback" in call["stdout"]:
        return "traceback"
    if code == 4:
        return "exit 4"
    if code not in EXIT_CODES[command]:
        return f"exit {code} is not in the table of {command}"
    if code != 2:
        return None
    files = [Path(a) for a in call["argv"][1:] if "/" in a]
    result = tf.Call(call["argv"], code, call["stdout"], call["stderr"])
    try:
        tf.assert_well_behaved(result, "check", files)  # (the located-error part of it)
    except AssertionError as e:
        return f"exit 2 message: {str(e).splitlines()[0][:300]}"
    return None


def child(seed: int, folder: Path, good_plan: dict[str, Any], answer: int,
          kind: str | None = None) -> None:
    """The body of the forked child: one input, all its calls; results written to `answer`."""
    for item in folder.iterdir():
        with contextlib.suppress(OSError):
            item.unlink()
    kind, calls = make_input(seed, folder, good_plan, kind)
    results = []
    for argv in calls:
        call = run_call(argv, folder)
        results.append({"command": argv[0], "code": call["code"], "problem": judge(call),
                        "stderr": call["stderr"][-400:]})
    os.write(answer, json.dumps({"kind": kind, "calls": results}).encode())


# ---------------------------------------------------------------------------------------------
# the parent


class Figures:
    """Counts of one fuzz run."""

    def __init__(self) -> None:
        self.inputs: Counter[str] = Counter()
        self.calls: Counter[str] = Counter()
        self.exits: defaultdict[str, Counter[str]] = defaultdict(Counter)
        self.problems: Counter[str] = Counter()
        self.hangs = 0
        self.seconds: Counter[str] = Counter()
        self.failures: list[dict[str, Any]] = []

    def add(self, seed: int, report: dict[str, Any]) -> None:
        self.inputs[report["kind"]] += 1
        for call in report["calls"]:
            self.calls[call["command"]] += 1
            self.exits[call["command"]][str(call["code"])] += 1
            problem = call["problem"]
            if problem is not None:
                self.problems[problem.split(":")[0]] += 1
                if len(self.failures) < 50:
                    self.failures.append({"seed": seed, "command": call["command"],
                                          "problem": problem, "stderr": call["stderr"]})

    def hang(self, seed: int, kind: str) -> None:
        self.hangs += 1
        self.inputs[kind] += 1
        if len(self.failures) < 50:
            self.failures.append({"seed": seed, "problem": "hang"})

    def to_json(self, **extra: Any) -> dict[str, Any]:
        all_exits: Counter[str] = Counter()
        for counts in self.exits.values():
            all_exits.update(counts)
        return {"inputs": sum(self.inputs.values()), "calls": sum(self.calls.values()),
                "inputs_by_kind": dict(sorted(self.inputs.items())),
                "calls_by_command": dict(sorted(self.calls.items())),
                "exits": dict(sorted(all_exits.items())),
                "exits_by_command": {c: dict(sorted(v.items()))
                                     for c, v in sorted(self.exits.items())},
                "tracebacks": self.problems["traceback"], "exit_4": self.problems["exit 4"],
                "other_problems": {k: v for k, v in self.problems.items()
                                   if k not in ("traceback", "exit 4")},
                "hangs": self.hangs,
                "seconds_by_kind": {k: round(v, 1) for k, v in sorted(self.seconds.items())},
                "failures": self.failures, **extra}


def preload() -> dict[str, Any]:
    """Import (and warm up) what every child needs, and solve the Clean Up plan once."""
    os.environ.setdefault("MPLBACKEND", "Agg")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot

    _load_generators()
    import cosmop_lang.cli
    from cosmop_lang.compiler import load_program
    from cosmop_lang.runtime import load_plan  # noqa: F401

    load_program("var p: bool\nspec F p\n")  # the grammar, parsed once for every child
    with tempfile.TemporaryDirectory() as folder:
        plan = Path(folder) / "plan.json"
        pid = os.fork()  # the solve in a child: the parent starts no thread or solver
        if pid == 0:
            code = 1
            try:
                sys.argv = ["cosmopc", "solve", str(CLEANUP / "task.cltl"), "--scene",
                            str(CLEANUP / "scene.toml"), "--plan-out", str(plan)]
                with open(os.devnull, "w") as quiet, contextlib.redirect_stdout(quiet):
                    cosmop_lang.cli.main()
            except SystemExit as e:
                code = e.code if isinstance(e.code, int) else 1
            finally:
                os._exit(code)
        _, status = os.waitpid(pid, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            raise SystemExit("cannot solve the Clean Up example for its plan")
        return json.loads(plan.read_text(encoding="utf-8"))


def run_one(seed: int, folder: Path, good_plan: dict[str, Any], limit: float,
            kind: str | None = None) -> dict[str, Any] | None:
    """Fork, run input `seed` in the child; its report, or None if it hung past `limit`."""
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(read)
        os.setpgid(0, 0)  # its own group: a hang is killed with its solvers
        code = 0
        try:
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            child(seed, folder, good_plan, write, kind)
        except BaseException:  # noqa: BLE001 - reported as a crash of the harness
            import traceback

            os.write(write, json.dumps({"kind": "harness",
                                        "calls": [{"command": "harness", "code": "raised",
                                                   "problem": "harness: "
                                                   + traceback.format_exc()[-300:],
                                                   "stderr": ""}]}).encode())
            code = 1
        finally:
            os._exit(code)
    os.close(write)
    chunks: list[bytes] = []
    deadline = time.monotonic() + limit
    hung = False
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            hung = True
            break
        ready, _, _ = select.select([read], [], [], min(left, 1.0))
        if ready:
            data = os.read(read, 1 << 16)
            if not data:
                break
            chunks.append(data)
    os.close(read)
    if hung:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(pid, signal.SIGKILL)
    os.waitpid(pid, 0)
    if hung:
        return None
    try:
        return json.loads(b"".join(chunks))
    except ValueError:
        return {"kind": "harness", "calls": [{"command": "harness", "code": "died",
                                              "problem": "harness: the child died without a "
                                              "report", "stderr": ""}]}


def fuzz(inputs: int, seed: int = 0, limit: float = 60.0,
         progress: Callable[[int, Figures], None] | None = None,
         max_seconds: float | None = None, every_kind: bool = False
         ) -> tuple[Figures, dict[str, Any]]:
    """Run `inputs` inputs (seeds seed..seed+inputs-1); stop early after `max_seconds`.
    `every_kind` takes the kinds of `MIX` in turn instead of drawing them (for small samples)."""
    started = time.monotonic()
    good_plan = preload()
    figures = Figures()
    done = 0
    with tempfile.TemporaryDirectory(prefix="cosmop-fuzz-") as tmp:
        folder = Path(tmp)
        for s in range(seed, seed + inputs):
            kind = MIX[(s - seed) % len(MIX)][0] if every_kind else None
            t0 = time.monotonic()
            report = run_one(s, folder, good_plan, limit, kind)
            figures.seconds[report["kind"] if report else "?"] += time.monotonic() - t0
            if report is None:
                figures.hang(s, "?")
            else:
                figures.add(s, report)
            done += 1
            if progress is not None:
                progress(done, figures)
            if max_seconds is not None and time.monotonic() - started > max_seconds:
                break
    wall = time.monotonic() - started
    return figures, {"seed": seed, "requested": inputs, "completed": done,
                     "wall_s": round(wall, 1), "limit_s": limit}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.fuzz_cli", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--inputs", "-n", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0, help="first seed")
    parser.add_argument("--limit", type=float, default=60.0, help="seconds per input")
    parser.add_argument("--max-seconds", type=float, default=None,
                        help="stop after this long (the figures say how many were completed)")
    parser.add_argument("--out", type=Path, default=None, help="write the figures here (JSON)")
    parser.add_argument("--every", type=int, default=0, help="print progress every N inputs")
    parser.add_argument("--every-kind", action="store_true",
                        help="take the kinds of input in turn (a small sample sees them all)")
    args = parser.parse_args(argv)

    def progress(done: int, figures: Figures) -> None:
        if args.every and done % args.every == 0:
            sys.stderr.write(f"{done} inputs, {sum(figures.calls.values())} calls, "
                             f"problems {dict(figures.problems)}, hangs {figures.hangs}\n")
            if args.out is not None:
                _write(args.out, figures.to_json(completed=done, partial=True))

    figures, meta = fuzz(args.inputs, args.seed, args.limit, progress, args.max_seconds,
                         args.every_kind)
    try:
        meta["loadavg_end"] = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        pass
    meta["command"] = " ".join(["python -m benchmarks.fuzz_cli", *(argv or sys.argv[1:])])
    doc = figures.to_json(**meta)
    if args.out is not None:
        _write(args.out, doc)
    print(json.dumps({k: v for k, v in doc.items() if k != "failures"}, indent=1))
    bad = doc["tracebacks"] + doc["exit_4"] + doc["hangs"] + sum(doc["other_problems"].values())
    return 1 if bad else 0


def _write(path: Path, doc: dict[str, Any]) -> None:
    from cosmop_lang.outputs import write_text_atomic

    write_text_atomic(path, json.dumps(doc, indent=1) + "\n")


if __name__ == "__main__":
    sys.exit(main())
