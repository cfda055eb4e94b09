"""`cosmopc`: a thin typer CLI over the library; `Outcome` owns the exit-code policy.

Results go to stdout, diagnostics to stderr. Every command runs inside `guarded`, the one place
where a `CosmopError` is rendered and turned into an exit code, and where anything unexpected
becomes "internal error" (exit 4) without a traceback (set COSMOP_DEBUG=1 to see one).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from typing import Any

from . import exitcodes


def _interrupted_while_starting(signum: int, frame: Any) -> None:
    """Ctrl-C or SIGTERM before a command body runs (or after it): no solver yet, exit 3."""
    sys.stderr.write("cosmopc: interrupted\n")
    raise SystemExit(exitcodes.UNKNOWN)


def _catch_start_up_signals() -> dict[int, Any]:
    """Make SIGINT/SIGTERM end cosmopc with `cosmopc: interrupted`, exit 3, instead of a
    KeyboardInterrupt traceback (or typer's silent 130); `guarded` takes over for the body.

    Only where the handlers are still Python's defaults and only in the main thread, so an
    application that imports this module keeps its own. Returns the handlers replaced.
    """
    if threading.current_thread() is not threading.main_thread():
        return {}
    defaults = {signal.SIGINT: signal.default_int_handler, signal.SIGTERM: signal.SIG_DFL}
    replaced = {}
    for sig, default in defaults.items():
        if signal.getsignal(sig) is default:
            replaced[sig] = signal.signal(sig, _interrupted_while_starting)
    return replaced


# importing typer and the commands is most of cosmopc's start-up: a Ctrl-C then must be as
# clean as later (the handlers are put back at the end of this module; `main` sets them again)
_IMPORT_HANDLERS = _catch_start_up_signals()

import json
from collections.abc import Callable
from enum import Enum
from pathlib import Path
from typing import ClassVar

import typer

from .errors import CosmopError, UsageError

app = typer.Typer(
    add_completion=False,
    pretty_exceptions_enable=False,
    no_args_is_help=True,
    # plain help and usage errors: rendering them with rich imports rich.markdown and
    # markdown_it, ~0.1 s that would double `cosmopc --help`
    rich_markup_mode=None,
    help="cosmopc: compile CLTLB(D) task specifications to bounded SMT problems and plans.\n\n"
    "Exit codes: 0 sat/success, 1 unsat (no trace or plan within the bound), 2 usage or input "
    "error, 3 unknown/timeout/resource limit, 4 internal error or certification failure, "
    "5 `run` did not complete or recorded a safety violation.",
    context_settings={"help_option_names": ["-h", "--help"]},
)


class Outcome:
    """The exit-code policy of every command (the table in `cosmop_lang.exitcodes`):

    0 sat / success; 1 unsat (no trace or plan within the bound); 2 usage or input error;
    3 unknown, timeout or resource limit; 4 internal error or certification failure;
    5 `run` did not complete or recorded a safety violation.
    """

    STATUS: ClassVar[dict[str, int]] = {"sat": exitcodes.SUCCESS, "unsat": exitcodes.UNSAT, "unknown": exitcodes.UNKNOWN}

    @staticmethod
    def for_status(status: str) -> int:
        return Outcome.STATUS.get(status, exitcodes.INTERNAL)

    @staticmethod
    def for_error(err: BaseException) -> int:
        if isinstance(err, CosmopError):
            return err.exit_code
        if isinstance(err, (KeyboardInterrupt, MemoryError)):
            return exitcodes.UNKNOWN
        return exitcodes.INTERNAL


def _err(text: str) -> None:
    sys.stderr.write(text.rstrip("\n") + "\n")
    sys.stderr.flush()


def guarded(fn: Callable[[], int]) -> None:
    """Run a command body; render errors; exit with the policy's code."""
    from .syntax.numbers import long_int_text

    with long_int_text():
        code = _run_and_render(fn)
    raise typer.Exit(code)


def _run_and_render(fn: Callable[[], int]) -> int:
    """The body's exit code, or that of what it raised, rendered on stderr."""
    from .deep import run_deep

    def on_term(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    # during the body, both signals are a KeyboardInterrupt, handled below; before and after
    # it (and while an error is shown) the handlers of `main` are in force
    previous = signal.signal(signal.SIGTERM, on_term)
    previous_int = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        try:
            return run_deep(fn)
        finally:
            signal.signal(signal.SIGTERM, previous)
            signal.signal(signal.SIGINT, previous_int)
    except CosmopError as e:
        _err(str(e))
        return Outcome.for_error(e)
    except BrokenPipeError:
        # the reader of stdout went away (`| head`): stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return exitcodes.SUCCESS
    except KeyboardInterrupt:
        from . import procs

        procs.kill_all()
        _err("cosmopc: interrupted")
        return exitcodes.UNKNOWN
    except MemoryError:
        _err("error: out of memory")
        return exitcodes.UNKNOWN
    except RecursionError:
        _err("internal error: recursion too deep; please report this input")
        return exitcodes.INTERNAL
    except Exception as e:
        if os.environ.get("COSMOP_DEBUG"):
            raise
        if isinstance(e, ValueError) and "integer string conversion" in str(e):
            # the encoding multiplies the spec's numbers: one past what Python converts
            _err(f"error: a number in the encoding has more than "
                 f"{sys.get_int_max_str_digits()} digits (resource limit)")
            return exitcodes.UNKNOWN
        _err(f"internal error: {type(e).__name__}: {e}\n(this is a bug in cosmop-lang; "
             "set COSMOP_DEBUG=1 for a traceback and report it)")
        return exitcodes.INTERNAL


# ---- shared options ----
class Format(str, Enum):
    text = "text"
    json = "json"


def _load(spec: Path, scene: Path | None, consts: list[str] | None = None):
    from fractions import Fraction

    from .compiler import load_program
    from .source import Source
    from .syntax.numbers import NumberTooLarge, parse_exact

    scene_obj = None
    if scene is not None:
        from .scene.load import load_scene

        scene_obj = load_scene(scene)
    values: dict[str, Fraction] = {}
    for item in consts or []:
        name, sep, text = item.partition("=")
        try:
            if not sep:
                raise ValueError
            values[name.strip()] = parse_exact(text)
        except NumberTooLarge as e:
            raise UsageError(f"--const {name.strip()}: {e}") from None
        except ValueError:
            raise UsageError(f"--const takes NAME=NUMBER, not {item!r}") from None
    return load_program(Source.from_file(spec), scene_obj, values)


def _parse_bound(text: str | None) -> int | None | str:
    if text is None:
        return None
    if text == "auto":
        return "auto"
    try:
        return int(text)
    except ValueError:
        raise UsageError(f"--bound takes a whole number or `auto`, not {text!r}") from None


SpecArg = typer.Argument(..., help="the .cltl specification", show_default=False,
                         metavar="SPEC")
SceneOpt = typer.Option(None, "--scene", help="scene file (TOML or JSON) the spec takes")
ConstOpt = typer.Option(None, "--const", help="override a constant: NAME=NUMBER (repeatable)")
MaxTermsOpt = typer.Option(None, "--max-terms", min=1,
                           help="fail early (exit 3) past this many SMT terms [20,000,000]")
BoundOpt = typer.Option(None, "--bound", "-k", help="bound K (instants 0..K), or `auto`")


@app.command()
def check(spec: Path = SpecArg, scene: Path | None = SceneOpt,
          const: list[str] | None = ConstOpt) -> None:
    """Parse and type-check a specification."""

    def body() -> int:
        program = _load(spec, scene, const)
        n = len(program.constraints)
        print(f"{spec}: ok ({len(program.table.vars)} variables, {n} constraints)")
        return exitcodes.SUCCESS

    guarded(body)


@app.command()
def compile(
    spec: Path = SpecArg,
    bound: str | None = BoundOpt,
    output: Path | None = typer.Option(None, "--output", "-o", help="write SMT-LIB2 here"),
    scene: Path | None = SceneOpt,
    const: list[str] | None = ConstOpt,
    max_terms: int | None = MaxTermsOpt,
) -> None:
    """Compile to SMT-LIB2 (set-logic, declarations, assertions, check-sat, get-model)."""

    def body() -> int:
        from .compiler import compile_problem

        k = _parse_bound(bound)
        if k == "auto":
            raise UsageError("compile needs a number for --bound, not `auto`")
        program = _load(spec, scene, const)
        from .compiler import MAX_TERMS

        compiled = compile_problem(program, k, max_terms=max_terms or MAX_TERMS)  # type: ignore[arg-type]
        text = compiled.problem.script()
        if output is None:
            sys.stdout.write(text)
        else:
            try:
                output.write_text(text, encoding="utf-8")
            except OSError as e:
                raise UsageError(f"cannot write {output}: {e.strerror or e}") from None
        return exitcodes.SUCCESS

    guarded(body)


@app.command()
def solve(
    spec: Path = SpecArg,
    bound: str | None = BoundOpt,
    backend: str | None = typer.Option(None, "--backend", "-b", help="solver backend"),
    timeout: float | None = typer.Option(None, "--timeout", help="seconds per solver call"),
    fmt: Format = typer.Option(Format.text, "--format", "-f", help="text or json"),
    scene: Path | None = SceneOpt,
    min_bound: int = typer.Option(0, "--min-bound", help="with --bound auto: first K tried"),
    max_bound: int = typer.Option(100, "--max-bound", help="with --bound auto: last K tried"),
    plan_out: Path | None = typer.Option(None, "--plan-out", help="save the plan as JSON"),
    explain: bool = typer.Option(False, "--explain", help="on unsat, show conflicting pieces"),
    plot: Path | None = typer.Option(None, "--plot", help="draw the plan (.png or .svg)"),
    const: list[str] | None = ConstOpt,
    max_terms: int | None = MaxTermsOpt,
) -> None:
    """Solve within bound K and print the certified trace (and plan, with primitives)."""

    def body() -> int:
        from .report.solve_output import run_solve

        if timeout is not None and not timeout > 0:
            raise UsageError(f"--timeout must be a positive number of seconds, not {timeout}")
        import time

        k = _parse_bound(bound)
        from . import compiler  # noqa: F401 - imported first: `parse_s` times the loading only
        from .scene import load  # noqa: F401

        start = time.perf_counter()
        program = _load(spec, scene, const)
        load_s = time.perf_counter() - start
        return run_solve(
            program, k, backend=backend, timeout=timeout, fmt=fmt.value, min_bound=min_bound,
            max_bound=max_bound, plan_out=plan_out, explain=explain, plot=plot,
            max_terms=max_terms, load_s=load_s,
        )

    guarded(body)


@app.command()
def backends(fmt: Format = typer.Option(Format.text, "--format", "-f")) -> None:
    """List the solver backends: installed, working, version, logics."""

    def body() -> int:
        from .backends.listing import backend_table

        rows = backend_table()
        if fmt is Format.json:
            print(json.dumps(rows, indent=2))
        else:
            for r in rows:
                state = "ok" if r.get("working") else ("installed" if r.get("installed") else "missing")
                print(f"{r['name']:<20} {state:<10} {r.get('version') or '-':<14} "
                      f"{','.join(r.get('logics', []))}")
        return exitcodes.SUCCESS

    guarded(body)


@app.command()
def plot(
    spec: Path = SpecArg,
    scene: Path = typer.Option(..., "--scene", help="scene file (TOML or JSON)"),
    plan: Path | None = typer.Option(None, "--plan", help="a plan saved by solve --plan-out"),
    output: Path = typer.Option(..., "--output", "-o", help="picture to write (.png or .svg)"),
    bound: str | None = BoundOpt,
    backend: str | None = typer.Option(None, "--backend", "-b"),
) -> None:
    """Draw the scene and a plan (from --plan, or solved now)."""

    def body() -> int:
        from .model.plan import read_plan_steps
        from .report.plot import plot_plan

        program = _load(spec, scene)
        scene_obj = next(s for _, s in program.table.scenes.values() if s is not None) \
            if program.table.scenes else None
        if scene_obj is None:
            from .scene.load import load_scene

            scene_obj = load_scene(scene)
        if plan is not None:
            steps = read_plan_steps(plan)
        else:
            from .backends.registry import default_backend
            from .compiler import solve as solve_program
            from .model.plan import extract_plan

            k = _parse_bound(bound)
            if k == "auto":
                from .search import smallest_bound

                outcome = smallest_bound(program, backend=backend or default_backend())
            else:
                outcome = solve_program(program, k, backend or default_backend())  # type: ignore[arg-type]
            if outcome.trace is None:
                print(f"{outcome.status}: no plan to draw within bound {outcome.bound}")
                return Outcome.for_status(outcome.status)
            steps = extract_plan(program, outcome.trace) or []
        plot_plan(scene_obj, steps, output)
        print(output)
        return exitcodes.SUCCESS

    guarded(body)


@app.command()
def bench(
    tables: str = typer.Option("II,III,IV,V", "--tables", help="paper tables to run"),
    backends: str = typer.Option("z3,yices", "--backends", help="backends, comma-separated"),
    runs: int = typer.Option(3, "--runs", "-n", min=1, help="runs per row and backend"),
    out: Path = typer.Option(Path("bench-results"), "--out", "-o", help="output folder"),
    auto: bool = typer.Option(False, "--auto", help="also time --bound auto per row"),
    quick: bool = typer.Option(False, "--quick", help="the smallest row of each table, 1 run"),
) -> None:
    """Reproduce the paper's benchmark tables (II-V) on the rooms generator."""

    def body() -> int:
        from .report.bench import bench_main

        return bench_main(tables, backends, 1 if quick else runs, out, auto=auto, quick=quick,
                          command_line=" ".join(sys.argv))

    guarded(body)


@app.command()
def run(
    spec: Path = SpecArg,
    scene: Path = typer.Option(..., "--scene", help="scene file (TOML or JSON)"),
    plan: Path | None = typer.Option(None, "--plan", help="run this plan instead of solving"),
    humans: int = typer.Option(0, "--humans", min=0, help="people walking around (generated)"),
    seed: int = typer.Option(0, "--seed", help="seed of the people and their moves"),
    log: Path | None = typer.Option(None, "--log", help="write the cycle-by-cycle log (JSON)"),
    plot: Path | None = typer.Option(None, "--plot", help="draw the run (.png or .svg)"),
    animate: Path | None = typer.Option(None, "--animate", help="write a GIF of the run"),
    limit: list[str] | None = typer.Option(None, "--limit", help="robot limit NAME=VALUE"),
    bound: str | None = BoundOpt,
    backend: str | None = typer.Option(None, "--backend", "-b"),
    timeout: float | None = typer.Option(None, "--timeout", help="seconds per solver call"),
    const: list[str] | None = ConstOpt,
    no_replan: bool = typer.Option(False, "--no-replan", help="stop at the first failed step"),
) -> None:
    """Solve (or load) a plan and execute it with the local controllers among people."""

    def body() -> int:

        from .run import RUN_CONSTS, run_command
        from .runtime import parse_limit_args
        from .scene.load import load_scene

        k = _parse_bound(bound)
        if k == "auto":
            raise UsageError("run takes a number for --bound (or the spec's bound)")
        scene_obj = load_scene(scene)
        program = _load(spec, scene, const)  # checks the spec and the overrides
        consts = dict(program.expander.overrides)
        for name, value in RUN_CONSTS.items():
            if name in program.table.consts and name not in consts:
                consts[name] = value
        code, summary = run_command(
            spec, scene_obj, plan_path=plan, consts=consts, bound=k,  # type: ignore[arg-type]
            backend=backend, timeout=timeout, humans=humans, seed=seed,
            limits=parse_limit_args(limit or []), log_path=log, plot_path=plot,
            animate_path=animate, replan=not no_replan)
        print(summary)
        return code

    guarded(body)


class ExampleName(str, Enum):
    cleanup = "cleanup"
    rooms = "rooms"


@app.command()
def example(
    name: ExampleName = typer.Argument(..., help="cleanup (the paper's Example 1-2) or rooms",
                                       metavar="NAME"),
    output: Path = typer.Option(..., "--output", "-o", help="folder to write into"),
    rooms: int = typer.Option(9, "--rooms", help="rooms: number of rooms (a square n*n)"),
    size: float = typer.Option(32.0, "--size", help="rooms: side of the square in metres"),
    bound: int | None = typer.Option(None, "--bound", help="rooms: the task's bound (6n-4)"),
) -> None:
    """Write a bundled example (task.cltl + scene.toml) into a folder."""

    def body() -> int:
        from .examples import write_cleanup, write_rooms

        if name is ExampleName.cleanup:
            paths = write_cleanup(output)
        else:
            paths = write_rooms(rooms, size, output, bound)
        for p in paths:
            print(p)
        return exitcodes.SUCCESS

    guarded(body)


if __name__ != "__main__":  # imported, not run: give the importer its handlers back
    for _sig, _handler in _IMPORT_HANDLERS.items():
        signal.signal(_sig, _handler)


def main() -> None:
    """Console-script entry point: every way out, Ctrl-C at any moment included, is an exit code
    of the table and never a traceback."""
    _catch_start_up_signals()
    try:
        app()
    except KeyboardInterrupt:  # one that got past `guarded` and the start-up handlers
        from . import procs

        procs.kill_all()
        _err("cosmopc: interrupted")
        sys.exit(exitcodes.UNKNOWN)


if __name__ == "__main__":  # pragma: no cover
    main()
