"""`cosmopc`: a thin typer CLI over the library: option parsing, one call into the library,
rendering.

Results go to stdout, diagnostics to stderr. Every command body runs inside `guarded`
(`cli_guard`: errors rendered, exit codes, signals, limits); the shared options and the spec
loading are in `cli_options`.
"""

from __future__ import annotations

import signal
import sys

from . import exitcodes
from .start_signals import catch_start_up_signals

# importing the guard, typer and the commands is most of cosmopc's start-up: a Ctrl-C then must
# be as clean as later (the handlers are put back at the end of this module; `main` sets them
# again)
_IMPORT_HANDLERS = catch_start_up_signals()

import json
from collections.abc import Callable
from enum import Enum
from pathlib import Path

import typer

from .cli_guard import err as _err
from .cli_guard import run_guarded
from .cli_options import (  # the shared options and helpers of every command
    BackendOpt,
    BoundOpt,
    ConstOpt,
    Format,
    FormatOpt,
    MaxBoundOpt,
    MaxMemoryOpt,
    MaxTermsOpt,
    MinBoundOpt,
    SceneOpt,
    SemanticsOpt,
    SpecArg,
    TimeoutOpt,
    _keep_inputs,
    _load,
    _parse_bound,
    _request,
)
from .errors import UsageError

app = typer.Typer(
    add_completion=False,
    pretty_exceptions_enable=False,
    no_args_is_help=True,
    # plain help and usage errors: rendering them with rich imports rich.markdown and
    # markdown_it, ~0.1 s that would double `cosmopc --help`
    rich_markup_mode=None,
    help="cosmopc: compile CLTLB(D) task specifications to bounded SMT problems and plans.\n\n"
    "Exit codes: 0 sat/success, 1 the answer is no (solve: unsat, no trace or plan within the "
    "bound; verify: a property is violated), 2 usage or input "
    "error, 3 unknown/timeout/resource limit, 4 internal error or certification failure, "
    "5 `run` did not complete or recorded a safety violation.",
    context_settings={"help_option_names": ["-h", "--help"]},
)


def guarded(fn: Callable[[], int], json_errors: bool = False, *, timeout: float | None = None,
            max_memory: int | None = None) -> None:
    """Run a command body (`cli_guard.run_guarded`) and exit with its code."""
    raise typer.Exit(run_guarded(fn, json_errors, timeout=timeout, max_memory=max_memory))


def _version(value: bool) -> None:
    if value:
        from . import __version__

        print(f"cosmopc {__version__}")
        raise typer.Exit(exitcodes.SUCCESS)


@app.callback()
def _main_options(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="print the version and exit"),
) -> None:
    """cosmopc: compile CLTLB(D) task specifications to bounded SMT problems and plans."""


@app.command()
def check(spec: Path = SpecArg, scene: Path | None = SceneOpt,
          const: list[str] | None = ConstOpt, timeout: float | None = TimeoutOpt,
          max_memory: int | None = MaxMemoryOpt, semantics: str | None = SemanticsOpt) -> None:
    """Parse and type-check a specification (exit 0 if it is fine, 2 if not)."""

    def body() -> int:
        program = _load(spec, scene, const, semantics).program
        n, v = len(program.constraints), len(program.table.vars)
        m = len(program.properties)
        props = f", {m} propert{'ies' if m != 1 else 'y'}" if m else ""
        print(f"{spec}: ok ({v} variable{'s' * (v != 1)}, {n} constraint{'s' * (n != 1)}{props})")
        return exitcodes.SUCCESS

    guarded(body, timeout=timeout, max_memory=max_memory)


@app.command()
def compile(
    spec: Path = SpecArg,
    bound: str | None = typer.Option(None, "--bound", "-k",
                                     help="bound K (instants 0..K) [the spec's bound]"),
    output: Path | None = typer.Option(None, "--output", "-o", help="write SMT-LIB2 here"),
    scene: Path | None = SceneOpt,
    const: list[str] | None = ConstOpt,
    max_terms: int | None = MaxTermsOpt,
    timeout: float | None = TimeoutOpt,
    max_memory: int | None = MaxMemoryOpt,
    semantics: str | None = SemanticsOpt,
) -> None:
    """Compile to SMT-LIB2 (set-logic, declarations, assertions, check-sat, get-model)."""

    def body() -> int:
        from .api import compile as compile_spec
        from .pipeline.encoding import MAX_TERMS

        k = _parse_bound(bound)
        if k == "auto":
            raise UsageError("compile needs a number for --bound, not `auto`: a search compiles "
                             "one problem per bound it tries (find K with `solve --bound auto`, "
                             "then compile that K)")
        loaded = _load(spec, scene, const, semantics)
        _keep_inputs(loaded.program, [scene], [output])
        text = compile_spec(loaded, bound=k,
                            max_terms=MAX_TERMS if max_terms is None else max_terms)
        if output is None:
            sys.stdout.write(text)
        else:
            from .outputs import write_text_atomic

            write_text_atomic(output, text)
        return exitcodes.SUCCESS

    guarded(body, timeout=timeout, max_memory=max_memory)


@app.command()
def solve(
    spec: Path = SpecArg,
    bound: str | None = BoundOpt,
    backend: str | None = BackendOpt,
    timeout: float | None = TimeoutOpt,
    fmt: Format = FormatOpt,
    scene: Path | None = SceneOpt,
    min_bound: int | None = MinBoundOpt,
    max_bound: int | None = MaxBoundOpt,
    plan_out: Path | None = typer.Option(None, "--plan-out", help="save the plan as JSON"),
    explain: bool = typer.Option(False, "--explain", help="on unsat, show conflicting pieces"),
    plan_plot: Path | None = typer.Option(None, "--plan-plot", "--plot",
                                          help="draw the plan (.png or .svg)"),
    const: list[str] | None = ConstOpt,
    max_terms: int | None = MaxTermsOpt,
    verify: str = typer.Option(
        "auto", "--verify", help="check answers: auto (sat; unsat when small), none, sat, all"),
    verify_timeout: float = typer.Option(60.0, "--verify-timeout",
                                         help="seconds per check of an unsat answer"),
    max_memory: int | None = MaxMemoryOpt,
    semantics: str | None = SemanticsOpt,
) -> None:
    """Solve within bound K and print the certified trace (and plan, with primitives).
    Exit 0 sat, 1 unsat, 3 unknown or timeout."""

    def body() -> int:

        request = _request(bound, min_bound, max_bound, backend, timeout, max_terms, explain,
                           verify, verify_timeout)
        from . import api  # noqa: F401 - imported first: `parse_s` times the loading only
        from .pipeline import solve as _solve  # noqa: F401
        from .scene import load  # noqa: F401

        loaded = _load(spec, scene, const, semantics)
        program = loaded.program
        _keep_inputs(program, [scene], [plan_out, plan_plot])
        if (plan_out is not None or plan_plot is not None) and not program.table.primitives:
            flag = "--plan-out" if plan_out is not None else "--plan-plot"
            raise UsageError(f"{flag} needs a plan, and {spec} has no primitives")
        if plan_plot is not None and program.scene is None:
            raise UsageError(f"--plan-plot needs a scene, and {spec} declares none")
        if program.properties:
            n = len(program.properties)
            _err(f"note: solve ignores the {n} property statement{'s' * (n != 1)} of {spec}; "
                 "check them with `cosmopc verify`")
        result = _solve_loaded(loaded, request)
        _print_result(result, fmt)
        if result.explanation is not None:
            _err(_explanation_for_cli(result))
        if (fmt is Format.text and request.search is None and result.status == "sat"
                and result.states is not None):  # (for a reader: a JSON reader pays nothing)
            _note_shorter(program, result)
        if result.plan is not None and plan_out is not None:
            from .model.planfile import plan_document, write_plan

            write_plan(plan_out, plan_document(program, result.states, result.plan))
        if result.plan is not None and plan_plot is not None:
            from .report.plot import plot_plan

            plot_plan(program.scene, result.plan, plan_plot, loop=result.loop)
        return result.exit_code

    guarded(body, json_errors=fmt is Format.json, timeout=timeout, max_memory=max_memory)


def _note_shorter(program, result) -> None:
    """Say so when the trace found at a fixed bound holds a shorter one (`pipeline.shorter`)."""
    from .pipeline.shorter import shorter_bound

    k = shorter_bound(program, result.states)
    if k is None:
        return
    what = "plan" if result.plan is not None else "trace"
    size = f"of {k} steps" if result.plan is not None else f"within bound {k}"
    _err(f"note: a {what} {size} meets the spec too (this one with its detours back to an "
         f"earlier state cut out)\nhint: --bound auto finds the smallest bound")


@app.command()
def verify(
    spec: Path = SpecArg,
    scene: Path | None = SceneOpt,
    bound: str | None = typer.Option(
        None, "--bound", "-k", help="bound K (instants 0..K), or `auto` with --max-bound K: "
        "every bound 0..K [the spec's bound]"),
    max_bound: int | None = typer.Option(None, "--max-bound",
                                         help="with --bound auto: the last K checked"),
    backend: str | None = BackendOpt,
    timeout: float | None = TimeoutOpt,
    fmt: Format = FormatOpt,
    const: list[str] | None = ConstOpt,
    max_terms: int | None = MaxTermsOpt,
    verify_mode: str = typer.Option(
        "auto", "--verify", help="check a property that holds (an unsat answer) again on the "
        "independent path: auto (when small), all, none, sat (none)"),
    verify_timeout: float = typer.Option(60.0, "--verify-timeout",
                                         help="seconds per check of an unsat answer"),
    max_memory: int | None = MaxMemoryOpt,
    semantics: str | None = SemanticsOpt,
) -> None:
    """Check each `property NAME := φ` on every trace of the model (specs, init, primitives):
    it holds at bound K when no trace with exactly K+1 instants violates it; with --bound auto
    --max-bound K at every bound 0..K, a violation reported at the smallest bound. A violation
    prints a counterexample certified to satisfy the model and violate φ.
    Exit 0 every property holds, 1 some property is violated, 2 usage or input error,
    3 unknown or timeout, 4 internal error or certification failure."""

    def body() -> int:
        from .api import verify_request

        k = _parse_bound(bound)
        if k == "auto" and max_bound is None:
            raise UsageError("verify --bound auto needs --max-bound K: it checks every bound "
                             "0..K")
        if k != "auto" and max_bound is not None:
            raise UsageError("--max-bound applies to --bound auto only")
        request = _request(None if k == "auto" else bound, None, None, backend, timeout,
                           max_terms, False, verify_mode, verify_timeout)
        loaded = _load(spec, scene, const, semantics)
        result = _verify_loaded(loaded, verify_request(request, max_bound if k == "auto"
                                                       else None))
        warning = _vacuity_warning(result, str(spec))
        if warning is not None:
            _err(warning)
        if fmt is Format.json:
            from .model.trace import dumps

            print(dumps(result.to_json(), indent=1))
        else:
            from .report.verify_output import verify_text

            print(verify_text(result))
        return result.exit_code

    guarded(body, json_errors=fmt is Format.json, timeout=timeout, max_memory=max_memory)


def _verify_loaded(loaded, request):
    from .pipeline.properties import verify_properties

    return verify_properties(loaded.program, request)


def _vacuity_warning(result, file: str) -> str | None:
    from .report.verify_output import vacuity_warning

    return vacuity_warning(result, file)


def _solve_loaded(loaded, request):
    """`pipeline.solve` of a loaded program, with its loading time as `parse_s`."""
    from .pipeline.solve import solve as solve_request

    result = solve_request(loaded.program, request)
    result.timings = {"parse_s": loaded.load_s, **result.timings}
    return result


def _print_result(result, fmt: Format) -> None:
    if fmt is Format.json:
        from .model.trace import dumps

        print(dumps(result.to_json(), indent=1))
    else:
        from .report.solve_output import result_text

        print(result_text(result))


def _explanation_for_cli(result) -> str:
    from .report.solve_output import explanation_text

    text = explanation_text(result.explanation)
    if result.explanation.sat_at is not None:
        text += f"\n  hint: --bound {result.explanation.sat_at}, or --bound auto"
    return text


@app.command()
def backends(fmt: Format = FormatOpt) -> None:
    """List the solver backends: installed, working, version, logics; the default marked."""

    def body() -> int:
        from .backends.listing import backend_table, listing_text

        rows = backend_table()
        if fmt is Format.json:
            print(json.dumps(rows, indent=2))
        else:
            print(listing_text(rows))
        return exitcodes.SUCCESS

    guarded(body, json_errors=fmt is Format.json)


@app.command()
def plot(
    spec: Path = SpecArg,
    scene: Path = typer.Option(..., "--scene", help="scene file (TOML or JSON)"),
    plan: Path | None = typer.Option(None, "--plan", help="a plan saved by solve --plan-out"),
    output: Path = typer.Option(..., "--output", "-o", help="picture to write (.png or .svg)"),
    bound: str | None = BoundOpt,
    backend: str | None = BackendOpt,
    timeout: float | None = TimeoutOpt,
    min_bound: int | None = MinBoundOpt,
    max_bound: int | None = MaxBoundOpt,
    const: list[str] | None = ConstOpt,
    max_terms: int | None = MaxTermsOpt,
    max_memory: int | None = MaxMemoryOpt,
    semantics: str | None = SemanticsOpt,
) -> None:
    """Draw the scene and a plan (from --plan, or solved now). Exit 0 drawn, 1 unsat, 3
    unknown."""

    def body() -> int:
        from .report.plot import plot_plan

        request = _request(bound, min_bound, max_bound, backend, timeout, max_terms)
        loaded = _load(spec, scene, const, semantics)
        program = loaded.program
        _keep_inputs(program, [scene, plan], [output])
        scene_obj = program.scene
        if scene_obj is None:
            from .scene.load import load_scene

            scene_obj = load_scene(scene)
        if plan is not None:
            from .model.plan import check_plan_steps
            from .model.planfile import read_plan_document

            document = read_plan_document(plan)
            steps = check_plan_steps(document["plan"], path=str(plan))
            loop = document.get("loop")
        else:
            if not program.table.primitives:
                raise UsageError(f"plot draws plans, and {spec} has no primitives")
            result = _solve_loaded(loaded, request)
            if result.plan is None:
                print(f"{result.status}: no plan to draw within bound {result.bound}")
                return result.exit_code
            steps, loop = result.plan, result.loop
        plot_plan(scene_obj, steps, output, loop=loop)
        print(output)
        return exitcodes.SUCCESS

    guarded(body, timeout=timeout, max_memory=max_memory)


@app.command()
def bench(
    tables: str = typer.Option("II,III,IV,V", "--tables", help="paper tables to run"),
    backends: str = typer.Option("z3,yices", "--backends",
                                 help="backends to time, comma-separated, named as for --backend"),
    runs: int = typer.Option(3, "--runs", "-n", min=1, help="runs per row and backend"),
    out: Path = typer.Option(Path("bench-results"), "--out", "-o", help="output folder"),
    auto: bool = typer.Option(False, "--auto", help="also time --bound auto per row"),
    quick: bool = typer.Option(False, "--quick", help="the smallest row of each table, 1 run"),
) -> None:
    """Reproduce the paper's benchmark tables (II-V) on the rooms generator. Exit 0 every row
    sat, 3 a run timed out, 4 a run failed."""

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
    log: Path | None = typer.Option(
        None, "--log", help="write the cycle-by-cycle log: .json, or .mcap (for Foxglove)"
    ),
    plot: Path | None = typer.Option(None, "--plot", help="draw the run (.png or .svg)"),
    animate: Path | None = typer.Option(None, "--animate", help="write a GIF of the run"),
    limit: list[str] | None = typer.Option(None, "--limit", help="robot limit NAME=VALUE"),
    bound: str | None = BoundOpt,
    min_bound: int | None = MinBoundOpt,
    max_bound: int | None = MaxBoundOpt,
    backend: str | None = BackendOpt,
    timeout: float | None = typer.Option(None, "--timeout", help="seconds per solver call"),
    const: list[str] | None = ConstOpt,
    max_terms: int | None = MaxTermsOpt,
    max_memory: int | None = MaxMemoryOpt,
    no_replan: bool = typer.Option(False, "--no-replan", help="stop at the first failed step"),
    people: str = typer.Option(
        "reactive", "--people", help="reactive (social force) or careless (ignore the robot)"
    ),
    max_time: float | None = typer.Option(
        None, "--max-time", help="end the run after this many seconds [default: 20 x the "
        "plan's nominal duration, at least 120]"
    ),
    plan_latency: float = typer.Option(
        0.0, "--plan-latency", help="seconds the world moves on while each replan is made"
    ),
    fmt: Format = FormatOpt,
    loops: int = typer.Option(2, "--loops", help="a lasso's plan (infinite semantics): run "
                              "its loop this many times after the prefix"),
    semantics: str | None = SemanticsOpt,
) -> None:
    """Solve (or load) a plan and execute it with the local controllers among people.
    Exit 0 completed safely, 1 no plan, 2 bad input, 3 unknown, 5 incomplete or unsafe."""

    def body() -> int:

        from .run import RUN_CONSTS, run_command
        from .runtime import parse_limit_args
        from .scene.load import load_scene

        request = _request(bound, min_bound, max_bound, backend, timeout, max_terms)
        k = None if request.search is not None else request.bound
        scene_obj = load_scene(scene)
        loaded = _load(spec, scene, const, semantics)  # checks the spec and the overrides
        program = loaded.program
        _keep_inputs(program, [scene, plan], [log, plot, animate])
        consts = dict(program.overrides)
        for name, value in RUN_CONSTS.items():
            if name in program.table.consts and name not in consts:
                consts[name] = value
        code, summary, document = run_command(
            loaded.source, scene_obj, plan_path=plan, consts=consts, bound=k,  # type: ignore[arg-type]
            backend=backend, timeout=timeout, humans=humans, seed=seed,
            limits=parse_limit_args(limit or []), log_path=log, plot_path=plot,
            animate_path=animate, replan=not no_replan, declared=dict(program.constants),
            search=request.search, max_terms=request.max_terms, crowd=people, max_time=max_time,
            plan_latency=plan_latency, loops=loops, semantics=semantics)
        if fmt is Format.json:
            from .model.trace import dumps

            print(dumps(document, indent=1))
        else:
            print(summary)
        return code

    guarded(body, json_errors=fmt is Format.json, max_memory=max_memory)


class ExampleName(str, Enum):
    cleanup = "cleanup"
    patrol = "patrol"
    rooms = "rooms"


@app.command()
def example(
    name: ExampleName = typer.Argument(..., help="cleanup (the paper's Example 1-2), patrol (a lasso) or rooms",
                                       metavar="NAME"),
    output: Path = typer.Option(..., "--output", "-o", help="folder to write into"),
    rooms: int = typer.Option(9, "--rooms", help="rooms: number of rooms (a square n*n)"),
    size: float = typer.Option(32.0, "--size", help="rooms: side of the square in metres"),
    bound: int | None = typer.Option(None, "--bound", help="rooms: the task's bound (6n-4)"),
    force: bool = typer.Option(False, "--force",
                               help="overwrite files there that differ (an edited task.cltl)"),
) -> None:
    """Write a bundled example (task.cltl, scene.toml and a cosmop.toml naming it) into a folder.

    A file already there with other content is not overwritten without --force."""

    def body() -> int:
        from .examples import write_cleanup, write_patrol, write_rooms

        if name is ExampleName.cleanup:
            paths = write_cleanup(output, force=force)
        elif name is ExampleName.patrol:
            paths = write_patrol(output, force=force)
        else:
            paths = write_rooms(rooms, size, output, bound, force=force)
        for p in paths:
            print(p)
        return exitcodes.SUCCESS

    guarded(body)


@app.command()
def fmt(
    files: list[Path] = typer.Argument(..., help="the .cltl files to format", show_default=False,
                                       metavar="FILE..."),
    check_only: bool = typer.Option(False, "--check",
                                    help="change nothing; exit 1 if a file would change"),
    diff: bool = typer.Option(False, "--diff", help="print a unified diff; change nothing"),
) -> None:
    """Format .cltl files in the canonical layout (in place, verified, atomic)."""

    def body() -> int:
        from .format.files import format_paths

        return format_paths(files, check=check_only, diff=diff, out=print, err=_err)

    guarded(body)


@app.command()
def lsp(
    tcp: str | None = typer.Option(None, "--tcp", metavar="HOST:PORT",
                                   help="listen on TCP instead of stdio (for debugging)"),
) -> None:
    """Run the language server (diagnostics, hover, completion, formatting, ...) on stdio."""
    try:
        from .lsp.server import serve
    except ImportError as e:
        _err(f"error: the language server needs pygls: pip install 'cosmop-lang[lsp]' ({e})")
        raise typer.Exit(exitcodes.INPUT_ERROR) from None
    if tcp is not None and not tcp.rpartition(":")[2].isdigit():
        _err(f"error: --tcp takes HOST:PORT, not {tcp!r}")
        raise typer.Exit(exitcodes.INPUT_ERROR)
    serve(tcp)


OutOpt = typer.Option(None, "--out", "-o",
                      help="results file, JSON Lines [<config stem>.results.jsonl]")
ResumeOpt = typer.Option(False, "--resume", help="continue the results file: skip its tasks")
WorkersOpt = typer.Option(None, "--workers", "-w", min=0,
                          help="worker processes of the local cluster [one per core]; "
                               "0: run in this process, without Dask")
SchedulerOpt = typer.Option(None, "--scheduler",
                            help="join an existing Dask cluster: tcp://HOST:PORT")


@app.command()
def campaign(
    config: Path = typer.Argument(..., help="campaign config (TOML)", metavar="CONFIG.toml"),
    seeds: str | None = typer.Option(None, "--seeds", help="seeds: 1-200, 1,5,9 or 1-10,20"),
    humans: str | None = typer.Option(None, "--humans", help="people counts: 3,6,12"),
    out: Path | None = OutOpt,
    resume: bool = ResumeOpt,
    workers: int | None = WorkersOpt,
    scheduler: str | None = SchedulerOpt,
) -> None:
    """Run a grid of seeded executions among people (scenes x tasks x people x behaviours x
    limits x seeds) on Dask; records in a JSON Lines file, a summary beside it.

    Exit codes: 0 every run finished, completed and safe; 5 some run incomplete or unsafe
    (the summary names them); 3 interrupted or some task timed out; 2 bad config or flags, an
    existing results file without --resume, workers of another cosmop-lang version, or Dask
    not installed; 4 an internal error or a disagreement between runs.
    """

    def body() -> int:
        from .campaign.commands import campaign_main

        return campaign_main(config, seeds=seeds, humans=humans, out=out, resume=resume,
                             workers=workers, scheduler=scheduler)

    guarded(body)


@app.command()
def sweep(
    config: Path = typer.Argument(..., help="sweep config (TOML)", metavar="CONFIG.toml"),
    backends: str | None = typer.Option(None, "--backends", help="backends, comma-separated"),
    out: Path | None = OutOpt,
    resume: bool = ResumeOpt,
    workers: int | None = WorkersOpt,
    scheduler: str | None = SchedulerOpt,
) -> None:
    """Run a grid of solves (scene families x bounds x backends x repeats) on Dask; records
    in a JSON Lines file, a summary (answer, K, time per backend) beside it.

    Exit codes: 0 every task answered (sat or unsat); 1 never; 3 interrupted or some solve
    timed out; 2 bad config or flags, an existing results file without --resume, workers of
    another cosmop-lang version, or Dask not installed; 4 an internal error or backends that
    disagree.
    """

    def body() -> int:
        from .campaign.commands import sweep_main

        return sweep_main(config, backends=backends, out=out, resume=resume, workers=workers,
                          scheduler=scheduler)

    guarded(body)


if __name__ != "__main__":  # imported, not run: give the importer its handlers back
    for _sig, _handler in _IMPORT_HANDLERS.items():
        signal.signal(_sig, _handler)


def main() -> None:
    """Console-script entry point: every way out, Ctrl-C at any moment included, is an exit code
    of the table and never a traceback."""
    catch_start_up_signals()
    try:
        app()
    except KeyboardInterrupt:  # one that got past `guarded` and the start-up handlers
        from . import procs

        procs.kill_all()
        _err("cosmopc: interrupted")
        sys.exit(exitcodes.UNKNOWN)


if __name__ == "__main__":  # pragma: no cover
    main()
