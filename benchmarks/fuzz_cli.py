"""`python -m benchmarks.fuzz_cli`: fuzz every `cosmopc` command at scale from one loaded process.

The parent loads the CLI and everything its commands import lazily (typer, lark and the
grammar, the compiler, the runtime, matplotlib with the Agg backend, pygls and the language
server, the campaign runner) and builds the CLI's click command once, then forks *batch*
children. A child runs up to `--batch` inputs in sequence: it writes an input's files
(`benchmarks/fuzz_inputs.py`), runs its calls through the CLI's own entry point
`cosmop_lang.cli.main` in-process (stdout and stderr sent to files at the descriptor level),
or drives its document through a real `cosmopc lsp` forked from it (`benchmarks/fuzz_lsp.py`),
judges every call and reports to the parent over a pipe: "started SEED", then the report.

The parent is the watchdog: an input still running `--limit` seconds after it started is a
hang; its child's process group (its solvers and its language server too) is killed and a new
child goes on with the next seed. A child that dies mid-input has the crash attributed to that
input. A child that leaves a thread behind after an input (a stopped run that did not stop) is
replaced, and the input is named in the figures.

A call's problems (contract of tests/test_fuzz.py, for every command): an uncaught exception,
Python traceback text on stdout or stderr, exit 4 (split into certification failures and
internal errors), an exit code outside the command's table, exit 2 without a `FILE:LINE:COL:
error:` or `FILE: error:` first line naming an input (or, for configs, a file of the input's
folder), `fmt --check` finding work right after `fmt` (not idempotent); for the language server
see `fuzz_lsp`. Each failing input is regenerated into `--repro DIR/seed-N/` with `calls.json`
(the argv, the problems); `--replay N` runs one seed in this process and prints every call.

`--out FILE` writes the figures as JSON: inputs per kind, calls per command, exit-code
histograms, LSP request outcomes, tracebacks, exit 4s, hangs, crashes, seconds per command.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import random
import select
import shutil
import signal
import sys
import tempfile
import threading
import time
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

if __package__ in (None, ""):  # `python benchmarks/fuzz_cli.py`
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from fuzz_inputs import CLEANUP, MIX, Call, generators, kind_of, make_input

ROOT = Path(__file__).resolve().parent.parent
STDLIB = ROOT / "stdlib"
#: exit codes each command may end with (4 is judged on its own)
EXIT_CODES = {"check": {0, 2, 3}, "compile": {0, 2, 3}, "solve": {0, 1, 2, 3},
              "plot": {0, 1, 2, 3}, "run": {0, 1, 2, 3, 5}, "fmt": {0, 1, 2},
              "campaign": {0, 2, 3, 5}, "sweep": {0, 2, 3}, "verify": {0, 1, 2, 3}}
#: the words of a certification failure (an exit 4 that is the certifier's finding)
CERTIFICATION = ("certif", "verification failed", "does not satisfy")


# ---------------------------------------------------------------------------------------------
# one call, in the child


def run_call(argv: list[str], folder: Path) -> dict[str, Any]:
    """`cosmopc ARGV` through `cosmop_lang.cli.main`, stdout and stderr captured at the fd level."""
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


def judge(call: Call, result: dict[str, Any], folder: Path) -> str | None:
    """What is wrong with a call (None: nothing)."""
    code = result["code"]
    if not isinstance(code, int):
        return f"uncaught: {code}"
    if "Traceback (most recent call last)" in result["stderr"] + result["stdout"]:
        return "traceback"
    if code == 4:
        words = result["stderr"].lower()
        if any(w in words for w in CERTIFICATION) and "internal error" not in words:
            return "exit 4 (certification)"
        return "exit 4 (internal)"
    if code not in EXIT_CODES[call.command]:
        return f"exit {code} is not in the table of {call.command}"
    if code != 2:
        return None
    return _located(call, result["stderr"], folder)


def _located(call: Call, stderr: str, folder: Path) -> str | None:
    """The first line of an exit 2: `FILE:LINE:COL: error:` (inside FILE) or `FILE: error:`."""
    import re

    _, tf = generators()
    lines = stderr.splitlines()
    if call.folder_errors:  # (a campaign reports its progress on stderr first)
        lines = [x for x in lines if tf.LOCATED.match(x) or tf.WHOLE_FILE.match(x)
                 or x.startswith("error: --")] or lines
    first = lines[0] if lines else ""
    if re.match(r"error: --[a-z]", first):
        return None  # a bad flag value is named by its flag
    located = tf.LOCATED.match(first)
    match = located or tf.WHOLE_FILE.match(first)
    if not match:
        return f"exit 2 message: not `FILE:LINE:COL: error:` or `FILE: error:`: {first[:200]}"
    named = Path(match["file"])
    if call.folder_errors:
        ok = folder.resolve() in named.resolve().parents or named.resolve() == folder.resolve()
    else:
        ok = str(named) in call.files
    if not ok and named.resolve().parent != STDLIB.resolve():
        return f"exit 2 message: names {named}, not an input: {first[:200]}"
    if located:
        text = tf._read_text(named)
        if text is None:
            return f"exit 2 message: a located error in an unreadable file: {first[:200]}"
        lines = re.split(r"\r\n|\r|\n", text)
        line, col = int(located["line"]), int(located["col"])
        if not 1 <= line <= len(lines):
            return f"exit 2 message: line {line} outside the file: {first[:200]}"
        if not 1 <= col <= len(lines[line - 1]) + 1:
            return f"exit 2 message: column {col} outside line {line}: {first[:200]}"
    return None


# ---------------------------------------------------------------------------------------------
# one input, in the child


class Child:
    """The state of one batch child: its folder, the good plan, its language server."""

    def __init__(self, folder: Path, context: dict[str, Any]) -> None:
        self.folder = folder
        self.context = context
        self.lsp_folder = folder / "lsp"
        self.lsp_folder.mkdir(exist_ok=True)
        self.server: Any = None
        self.replace = False  # after this input, a fresh child

    def clear(self) -> None:
        for item in self.folder.iterdir():
            if item == self.lsp_folder:
                continue
            with contextlib.suppress(OSError):
                if item.is_dir() and not item.is_symlink():
                    shutil.rmtree(item)
                else:
                    item.unlink()

    def run_input(self, seed: int, kind: str | None = None, verbose: bool = False
                  ) -> dict[str, Any]:
        started = time.monotonic()
        self.clear()
        item = make_input(seed, self.folder, self.context, kind)
        calls: list[dict[str, Any]] = []
        lsp_outcomes: Counter[str] = Counter()
        previous: dict[str, Any] | None = None
        for call in item.calls:
            t0 = time.monotonic()
            if call.session is not None:
                problems = self._lsp(call, lsp_outcomes)
                entry = {"command": "lsp", "code": "problem" if problems else "ok",
                         "problems": problems, "stderr": ""}
            else:
                if call.after is not None and (previous is None
                                               or str(previous["code"]) != call.after):
                    continue  # (fmt --check only after a fmt that formatted)
                result = run_call(call.argv, self.folder)
                problem = judge(call, result, self.folder)
                if problem is None and call.after is not None and result["code"] != 0:
                    problem = f"{call.command} is not idempotent: --check after it exits " \
                              f"{result['code']}"
                entry = {"command": call.command, "code": result["code"],
                         "problems": [problem] if problem else [],
                         "stderr": result["stderr"][-600:]}
                if verbose:
                    print(f"$ cosmopc {' '.join(call.argv)}\n-> {result['code']}\n"
                          f"{result['stdout'][-800:]}{result['stderr'][-1500:]}")
                previous = result
            entry["seconds"] = round(time.monotonic() - t0, 4)
            calls.append(entry)
        leftover = _leftover_threads()
        if leftover:
            self.replace = True
        return {"seed": seed, "kind": item.kind, "calls": calls, "lsp": dict(lsp_outcomes),
                "leftover_threads": leftover,
                "seconds": round(time.monotonic() - started, 4)}

    def _lsp(self, call: Call, outcomes: Counter[str]) -> list[str]:
        from fuzz_lsp import LspServer, ServerGone, run_session

        if self.server is None or not self.server.alive:
            if self.server is not None:
                self.server.close()
            try:
                self.server = LspServer(self.lsp_folder)
            except ServerGone as e:
                self.replace = True
                return [f"lsp server did not start: {e}"]
        assert call.session is not None
        problems = run_session(self.server, call.session, outcomes)
        if not self.server.alive or problems:
            self.server.close()
            self.server = None
        return problems

    def close(self) -> None:
        if self.server is not None:
            self.server.close()


def _leftover_threads(grace: float = 2.0) -> list[str]:
    """The threads still alive `grace` seconds after an input (a solver's reader thread ends
    a moment after the solver; on a loaded machine that moment can be long)."""
    deadline = time.monotonic() + grace
    for thread in threading.enumerate():
        if thread is not threading.main_thread():
            thread.join(max(0.0, deadline - time.monotonic()))
    return [t.name for t in threading.enumerate() if t is not threading.main_thread()]


def batch_child(seeds: range, folder: Path, context: dict[str, Any], answer: int,
                repro: Path | None, kind: str | None = None, first: int = 0,
                stop_at: float | None = None) -> None:
    """The body of a batch child: its inputs one after another, each reported on `answer`;
    no input is started after `stop_at` (a `time.time()`)."""
    log = os.open(folder.parent / f"{folder.name}.log", os.O_WRONLY | os.O_CREAT | os.O_APPEND,
                  0o644)
    os.dup2(log, 1)
    os.dup2(log, 2)
    os.close(log)
    child = Child(folder, context)
    try:
        for seed in seeds:
            if stop_at is not None and time.time() > stop_at:
                break
            _send(answer, {"started": seed})
            this = _kind(kind, seed, first)
            report = child.run_input(seed, this)
            if repro is not None and any(c["problems"] for c in report["calls"]):
                save_reproducer(repro, seed, context,
                                [p for c in report["calls"] for p in c["problems"]], this)
            _send(answer, report)
            if child.replace:
                break
    finally:
        child.close()


def _kind(kind: str | None, seed: int, first: int) -> str | None:
    """The kind of input `seed`: `kind`; with kind "each", the kinds of MIX in turn."""
    if kind == "each":
        return MIX[(seed - first) % len(MIX)][0]
    return kind


def _send(fd: int, message: dict[str, Any]) -> None:
    data = (json.dumps(message) + "\n").encode()
    while data:
        data = data[os.write(fd, data):]


def save_reproducer(repro: Path, seed: int, context: dict[str, Any], problems: list[str],
                    kind: str | None = None) -> Path:
    """Regenerate input `seed` into REPRO/seed-N with calls.json (argv with paths there)."""
    where = repro / f"seed-{seed}"
    shutil.rmtree(where, ignore_errors=True)
    where.mkdir(parents=True)
    item = make_input(seed, where, context, kind)
    calls = [{"command": c.command, "argv": c.argv} if c.session is None else
             {"command": "lsp", "document": c.session.text, "operations": c.session.operations}
             for c in item.calls]
    (where / "calls.json").write_text(json.dumps(
        {"seed": seed, "kind": item.kind, "problems": problems, "calls": calls,
         "replay": f"python -m benchmarks.fuzz_cli --replay {seed} --kind {item.kind}"}, indent=1) + "\n")
    return where


# ---------------------------------------------------------------------------------------------
# the parent


class Figures:
    """Counts of one fuzz run."""

    def __init__(self) -> None:
        self.inputs: Counter[str] = Counter()
        self.calls: Counter[str] = Counter()
        self.exits: defaultdict[str, Counter[str]] = defaultdict(Counter)
        self.lsp: Counter[str] = Counter()
        self.problems: Counter[str] = Counter()
        self.seconds: Counter[str] = Counter()
        self.kind_seconds: Counter[str] = Counter()
        self.hangs: list[int] = []
        self.crashes: list[int] = []
        self.leftover_threads: list[int] = []
        self.children = 0
        self.failures: list[dict[str, Any]] = []

    def add(self, report: dict[str, Any]) -> None:
        seed = report["seed"]
        self.inputs[report["kind"]] += 1
        self.kind_seconds[report["kind"]] += report.get("seconds", 0)
        for key, n in report.get("lsp", {}).items():
            self.lsp[key] += n
        for call in report["calls"]:
            command = call["command"]
            self.calls[command] += 1
            self.exits[command][str(call["code"])] += 1
            self.seconds[command] += call.get("seconds", 0)
            for problem in call["problems"]:
                self.problems[_problem_kind(problem)] += 1
                self._failure({"seed": seed, "command": command, "problem": problem[:600],
                               "stderr": call.get("stderr", "")})
        if report.get("leftover_threads"):
            self.leftover_threads.append(seed)
            self._failure({"seed": seed, "problem": "a thread left behind: "
                           + ", ".join(report["leftover_threads"])})

    def _failure(self, entry: dict[str, Any]) -> None:
        if len(self.failures) < 200:
            self.failures.append(entry)

    def lost(self, seed: int, what: str, detail: str, kind: str | None = None) -> None:
        """A hang or a crash: the input's kind from its seed, no calls counted."""
        self.inputs[kind or kind_of(seed)] += 1
        (self.hangs if what == "hang" else self.crashes).append(seed)
        self._failure({"seed": seed, "problem": f"{what}: {detail}"})

    def bad(self) -> int:
        return sum(self.problems.values()) + len(self.hangs) + len(self.crashes)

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
                "lsp_requests": dict(sorted(self.lsp.items())),
                "tracebacks": self.problems["traceback"],
                "exit_4_internal": self.problems["exit 4 (internal)"],
                "exit_4_certification": self.problems["exit 4 (certification)"],
                "other_problems": {k: v for k, v in sorted(self.problems.items())
                                   if k not in ("traceback", "exit 4 (internal)",
                                                "exit 4 (certification)")},
                "hangs": len(self.hangs), "hang_seeds": self.hangs[:50],
                "crashes": len(self.crashes), "crash_seeds": self.crashes[:50],
                "leftover_thread_inputs": len(self.leftover_threads),
                "leftover_thread_seeds": self.leftover_threads[:50],
                "children": self.children,
                "seconds_by_command": {k: round(v, 1) for k, v in sorted(self.seconds.items())},
                "seconds_by_kind": {k: round(v, 1) for k, v in sorted(self.kind_seconds.items())},
                "failures": self.failures, **extra}


def _problem_kind(problem: str) -> str:
    for prefix in ("traceback", "exit 4 (internal)", "exit 4 (certification)", "uncaught",
                   "exit 2 message", "lsp internal error diagnostic", "lsp internal error",
                   "lsp hang", "lsp server died", "lsp formatting", "fmt is not idempotent"):
        if problem.startswith(prefix):
            return prefix
    return problem.split(":")[0][:80]


def preload() -> dict[str, Any]:
    """Import what every command needs, build the CLI's click command once, and solve the
    Clean Up plan (with the clearance `run` plans with, so `run --plan` does not solve again)."""
    os.environ.setdefault("MPLBACKEND", "Agg")
    os.environ.pop("COSMOP_DEBUG", None)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot
    import typer.main

    generators()
    import cosmop_lang.campaign.commands
    import cosmop_lang.cli
    import cosmop_lang.format.files
    import cosmop_lang.report.plot
    import cosmop_lang.run
    import cosmop_lang.runtime
    from cosmop_lang.compiler import load_program

    with contextlib.suppress(ImportError):
        import fuzz_lsp  # noqa: F401

        import cosmop_lang.lsp.server
    with contextlib.suppress(ImportError):
        import distributed  # noqa: F401
    # typer builds the click command from the app's functions on every call (~20 ms, most of
    # a `check`): the one command, built once, serves every call of every child
    built = typer.main.get_command(cosmop_lang.cli.app)
    original = typer.main.get_command
    typer.main.get_command = lambda app: built if app is cosmop_lang.cli.app else original(app)

    load_program("var p: bool\nspec F p\n")  # the grammar, parsed once for every child
    with tempfile.TemporaryDirectory() as folder:
        plan = Path(folder) / "plan.json"
        pid = os.fork()  # the solve in a child: the parent starts no thread or solver
        if pid == 0:
            code = 1
            try:
                sys.argv = ["cosmopc", "solve", str(CLEANUP / "task.cltl"), "--scene",
                            str(CLEANUP / "scene.toml"), "--const", "clearance=100",
                            "--plan-out", str(plan)]
                with open(os.devnull, "w") as quiet, contextlib.redirect_stdout(quiet):
                    cosmop_lang.cli.main()
            except SystemExit as e:
                code = e.code if isinstance(e.code, int) else 1
            finally:
                os._exit(code)
        _, status = os.waitpid(pid, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            raise SystemExit("cannot solve the Clean Up example for its plan")
        return {"plan": json.loads(plan.read_text(encoding="utf-8")),
                "commands": sorted(built.commands),  # type: ignore[attr-defined]
                "windows": _has_windows()}


def _has_windows() -> bool:
    """Whether this grammar has time windows (`F[a,b] φ`)."""
    from cosmop_lang.compiler import load_program
    from cosmop_lang.errors import CosmopError

    try:
        load_program("var p: bool\nspec F[1,2] p\n")
    except CosmopError:
        return False
    return True


def _start_child(seeds: range, folder: Path, context: dict[str, Any], repro: Path | None,
                 kind: str | None, first: int, stop_at: float | None) -> tuple[int, int]:
    read, write = os.pipe()
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:
        os.close(read)
        os.setpgid(0, 0)  # its own group: a hang is killed with its solvers and its server
        code = 0
        try:
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            batch_child(seeds, folder, context, write, repro, kind, first, stop_at)
        except BaseException:  # noqa: BLE001 - a crash of the harness, reported by the parent
            import traceback

            traceback.print_exc()
            code = 1
        finally:
            os._exit(code)
    os.close(write)
    return pid, read


def fuzz(inputs: int, seed: int = 0, limit: float = 60.0, batch: int = 500,
         max_seconds: float | None = None, repro: Path | None = None, every: int = 0,
         out: Path | None = None, kind: str | None = None) -> tuple[Figures, dict[str, Any]]:
    """Run the inputs of seeds seed..seed+inputs-1 (stop early after `max_seconds`); all of
    one `kind` if given."""
    started = time.monotonic()
    stop_at = None if max_seconds is None else time.time() + max_seconds
    context = preload()
    figures = Figures()
    end = seed + inputs
    next_seed = seed
    done = 0
    with tempfile.TemporaryDirectory(prefix="cosmop-fuzz-", dir=work_base()) as tmp:
        folder = Path(tmp) / "work"
        while next_seed < end:
            if max_seconds is not None and time.monotonic() - started > max_seconds:
                break
            folder.mkdir(exist_ok=True)
            seeds = range(next_seed, min(end, next_seed + batch))
            pid, read = _start_child(seeds, folder, context, repro, kind, seed, stop_at)
            figures.children += 1
            current: int | None = None
            since = time.monotonic()
            buffer = b""
            killed = None
            while True:
                left = since + limit - time.monotonic()
                if current is not None and left <= 0:
                    killed = "hang"
                    break
                ready, _, _ = select.select([read], [], [], max(0.01, min(left, 1.0)))
                if not ready:
                    continue
                data = os.read(read, 1 << 16)
                if not data:
                    break
                buffer += data
                while b"\n" in buffer:
                    line, _, buffer = buffer.partition(b"\n")
                    message = json.loads(line)
                    if "started" in message:
                        current, since = message["started"], time.monotonic()
                    else:
                        figures.add(message)
                        next_seed = message["seed"] + 1
                        current = None
                        done += 1
                        if every and done % every == 0:
                            _progress(figures, done, started, out)
            if killed:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(pid, signal.SIGKILL)
            os.close(read)
            _, status = os.waitpid(pid, 0)
            with contextlib.suppress(ProcessLookupError):
                os.killpg(pid, signal.SIGKILL)  # (anything of it still running)
            if current is not None:
                if killed:
                    detail = f"still running after {limit} s"
                else:
                    detail = f"the child died ({_status(status)}); its log: " + \
                        _tail(folder.parent / "work.log")
                this = _kind(kind, current, seed)
                figures.lost(current, killed or "crash", detail, this)
                if repro is not None:
                    save_reproducer(repro, current, context, [f"{killed or 'crash'}: {detail}"],
                                    this)
                next_seed = current + 1
                done += 1
            elif status != 0:
                figures.crashes.append(next_seed)
                figures._failure({"seed": next_seed, "problem": "the child ended between "
                                  f"inputs ({_status(status)}): "
                                  + _tail(folder.parent / "work.log")})
            shutil.rmtree(folder, ignore_errors=True)
    wall = time.monotonic() - started
    return figures, {"seed": seed, "requested": inputs, "completed": done,
                     "wall_s": round(wall, 1), "limit_s": limit, "batch": batch,
                     "inputs_per_s": round(done / wall, 2) if wall else None}


def work_base() -> str | None:
    """Where the inputs are written: a RAM file system if there is one. On ext4, opening a
    file with truncation and closing it costs ~5 ms (the data is flushed at close,
    `auto_da_alloc`): two per call for stdout and stderr, most of a cheap call."""
    shm = Path("/dev/shm")
    return str(shm) if shm.is_dir() and os.access(shm, os.W_OK) else None


def _status(status: int) -> str:
    if os.WIFSIGNALED(status):
        return f"signal {signal.Signals(os.WTERMSIG(status)).name}"
    return f"exit {os.waitstatus_to_exitcode(status)}"


def _tail(path: Path) -> str:
    try:
        return path.read_bytes()[-600:].decode("utf-8", "replace")
    except OSError:
        return ""


def _progress(figures: Figures, done: int, started: float, out: Path | None) -> None:
    wall = time.monotonic() - started
    sys.stderr.write(f"{done} inputs in {wall:.0f} s ({done / wall:.1f}/s), "
                     f"{sum(figures.calls.values())} calls, problems {dict(figures.problems)}, "
                     f"hangs {len(figures.hangs)}, crashes {len(figures.crashes)}\n")
    if out is not None:
        _write(out, figures.to_json(completed=done, partial=True, wall_s=round(wall, 1)))


def replay(seed: int, kind: str | None) -> int:
    """One input in this process, every call printed."""
    context = preload()
    with tempfile.TemporaryDirectory(prefix="cosmop-replay-", dir=work_base()) as tmp:
        child = Child(Path(tmp), context)
        try:
            report = child.run_input(seed, kind, verbose=True)
        finally:
            child.close()
    print(json.dumps(report, indent=1))
    return 1 if any(c["problems"] for c in report["calls"]) else 0


def render(doc: dict[str, Any]) -> str:
    """The figures of a run as the Markdown tables of docs/testing.md."""
    def n(x: int) -> str:
        return f"{x:,}"

    lines = ["| | figure |", "|---|---:|"]
    for label, value in (
            ("inputs", doc["inputs"]), ("calls", doc["calls"]),
            ("tracebacks", doc["tracebacks"]), ("exit 4, internal error", doc["exit_4_internal"]),
            ("exit 4, certification failure", doc["exit_4_certification"]),
            ("other contract violations", sum(doc["other_problems"].values())),
            (f"hangs past the {doc.get('limit_s', '?')} s limit", doc["hangs"]),
            ("children that died mid-input", doc["crashes"]),
            ("inputs that left a thread behind", doc["leftover_thread_inputs"])):
        lines.append(f"| {label} | {n(value)} |")
    lines += ["", "| command | calls | exit codes | seconds |", "|---|---:|---|---:|"]
    for command, calls in doc["calls_by_command"].items():
        exits = ", ".join(f"{k}: {n(v)}" for k, v in doc["exits_by_command"][command].items())
        lines.append(f"| {command} | {n(calls)} | {exits} | "
                     f"{doc['seconds_by_command'].get(command, 0):,.0f} |")
    lines += ["", "| kind | inputs | seconds |", "|---|---:|---:|"]
    for kind, count in doc["inputs_by_kind"].items():
        lines.append(f"| {kind} | {n(count)} | {doc['seconds_by_kind'].get(kind, 0):,.0f} |")
    lines += ["", "LSP requests: " + ", ".join(f"{k} {n(v)}"
                                            for k, v in doc["lsp_requests"].items()) + "."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.fuzz_cli", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--inputs", "-n", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0, help="first seed")
    parser.add_argument("--limit", type=float, default=60.0, help="seconds per input")
    parser.add_argument("--batch", type=int, default=500, help="inputs per forked child")
    parser.add_argument("--max-seconds", type=float, default=None,
                        help="stop after this long (the figures say how many were completed)")
    parser.add_argument("--out", type=Path, default=None, help="write the figures here (JSON)")
    parser.add_argument("--repro", type=Path, default=None,
                        help="save each failing input here (seed-N/ with calls.json)")
    parser.add_argument("--every", type=int, default=0, help="print progress every N inputs")
    parser.add_argument("--replay", type=int, default=None, metavar="SEED",
                        help="run one input here, printing every call")
    parser.add_argument("--render", type=Path, default=None, metavar="FIGURES.json",
                        help="print the figures of a run as Markdown tables, and exit")
    parser.add_argument("--kind", choices=[*(k for k, _ in MIX), "each"], default=None,
                        help="generate this kind of input from every seed (each: the kinds "
                             "in turn, for a small sample that sees them all)")
    args = parser.parse_args(argv)
    if args.render is not None:
        print(render(json.loads(args.render.read_text(encoding="utf-8"))), end="")
        return 0
    if args.replay is not None:
        return replay(args.replay, None if args.kind == "each" else args.kind)
    figures, meta = fuzz(args.inputs, args.seed, args.limit, args.batch, args.max_seconds,
                         args.repro, args.every, args.out, args.kind)
    with contextlib.suppress(OSError):
        meta["loadavg_end"] = [round(x, 2) for x in os.getloadavg()]
    meta["command"] = " ".join(["python -m benchmarks.fuzz_cli",
                                *(sys.argv[1:] if argv is None else argv)])
    doc = figures.to_json(**meta)
    if args.out is not None:
        _write(args.out, doc)
    with contextlib.suppress(BrokenPipeError):
        print(json.dumps({k: v for k, v in doc.items() if k != "failures"}, indent=1))
    return 1 if figures.bad() else 0


def _write(path: Path, doc: dict[str, Any]) -> None:
    from cosmop_lang.outputs import write_text_atomic

    write_text_atomic(path, json.dumps(doc, indent=1) + "\n")


if __name__ == "__main__":
    random.seed(0)
    sys.exit(main())
