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

import typer

from .backend_names import backend_help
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

    @staticmethod
    def for_error(err: BaseException) -> int:
        if isinstance(err, CosmopError):
            return err.exit_code
        if isinstance(err, (KeyboardInterrupt, MemoryError)):
            return exitcodes.UNKNOWN
        return exitcodes.INTERNAL


def _err(text: str) -> None:
    from .streams import write_stderr

    write_stderr(text.rstrip("\n") + "\n")


def guarded(fn: Callable[[], int], json_errors: bool = False, *, timeout: float | None = None,
            max_memory: int | None = None) -> None:
    """Run a command body within the run's limits (`--timeout` from reading the input to the
    answer, `--max-memory`); render errors (with `json_errors`, also as a JSON document on
    stdout); exit with the policy's code."""
    from . import limits
    from .streams import standard_streams
    from .syntax.numbers import long_int_text

    if timeout is not None and not timeout > 0:
        _err(f"error: --timeout must be a positive number of seconds, not {timeout}")
        raise typer.Exit(exitcodes.INPUT_ERROR)
    memory = limits.default_memory_mb() if max_memory is None else max_memory
    with standard_streams(), long_int_text(), limits.run_limits(timeout, memory):
        code = _run_and_render(fn, json_errors)
    raise typer.Exit(code)


def _run_and_render(fn: Callable[[], int], json_errors: bool = False) -> int:
    """The body's exit code, or that of what it raised, rendered on stderr."""
    from .deep import run_deep
    from .streams import OutputError, flush_stdout, silence_stdout, wrote_stdout

    def on_term(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    # during the body, both signals are a KeyboardInterrupt, handled below; before and after
    # it (and while an error is shown) the handlers of `main` are in force
    previous = signal.signal(signal.SIGTERM, on_term)
    previous_int = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        try:
            code = run_deep(fn)
            flush_stdout()  # a full disk or a closed stdout is reported while it can be
            return code
        finally:
            signal.signal(signal.SIGTERM, previous)
            signal.signal(signal.SIGINT, previous_int)
    except OutputError as e:  # stdout is full or closed: exit 2, and the exit flush is quiet
        silence_stdout()
        _err(str(e))
        return e.exit_code
    except CosmopError as e:
        _err(cli_words(str(e)))
        if json_errors and not wrote_stdout():  # (one document: not after the answer)
            _print_json_error(e)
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
    except MemoryError as e:
        from .limits import memory_error

        _err(cli_words(str(memory_error(e))))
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


#: library words for the caller's settings -> the flags that set them (the CLI's own words)
_FLAG_WORDS = (
    (r"\(`bound=K`\)", "with --bound K"),
    (r"`max_terms=N`", "--max-terms N"),
    (r"`scene=FILE`", "--scene FILE"),
    (r"cannot override the constant `([^`]*)`: ", r"--const \1: "),
    (r"min_bound and max_bound apply to bound='auto' only",
     "--min-bound and --max-bound apply to --bound auto only"),
    (r"the search's first bound (\d+) is above its last (\d+)",
     r"--min-bound \1 is above --max-bound \2"),
    (r"^error: the timeout must be", "error: --timeout must be"),
    (r"its time limit of (\S+) s", r"--timeout \1 s"),
    (r"its memory limit of (\d+) MB", r"--max-memory \1 MB"),
    (r"\(its memory limit is (\d+) MB\)", r"(--max-memory \1 MB)"),
)


def cli_words(text: str) -> str:
    """A library message as the CLI says it: the flags named instead of the API's settings."""
    import re

    for pattern, flag in _FLAG_WORDS:
        text = re.sub(pattern, flag, text, flags=re.M)
    return text


def _print_json_error(e: CosmopError) -> None:
    """The error as the JSON document of a command run with `--format json`, on stdout."""
    from .streams import OutputError, silence_stdout

    data = {"status": "error", "exit_code": e.exit_code, "errors": [e.to_json()]}
    try:
        print(json.dumps(data, indent=1))
        sys.stdout.flush()
    except (BrokenPipeError, OutputError):  # (the error is on stderr already)
        silence_stdout()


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


# ---- shared options ----
class Format(str, Enum):
    text = "text"
    json = "json"


def _spec_source(spec: Path):
    """The spec file, or standard input for `-`."""
    from .source import Source

    if str(spec) == "-":
        return Source("<stdin>", sys.stdin.read())
    return Source.from_file(spec)


def _const_values(consts: list[str] | None) -> dict[str, Any]:
    from fractions import Fraction

    from .syntax.numbers import NumberTooLarge, parse_exact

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
    return values


def _load(spec: Path, scene: Path | None, consts: list[str] | None = None):
    """The loaded program (`api.Loaded`) of the command's spec, scene and `--const`s."""
    from .api import load

    source = _spec_source(spec)
    given = scene
    if scene is None and str(spec) != "-":
        # the scene-finding rule (scene.locate): a `// scene:` comment, a cosmop.toml beside it
        from .scene.locate import locate_scene

        found = locate_scene(spec, source.text)
        scene = found.path if found is not None else None
    scene_obj = None
    if scene is not None:
        from .scene.load import load_scene

        scene_obj = load_scene(scene)
    loaded = load(source, scene=scene_obj, consts=_const_values(consts))
    if given is not None and not loaded.program.table.scenes:
        _err(f"warning: --scene {scene} is ignored: {spec} declares no scene")
    return loaded


def _keep_inputs(program: Any, inputs: list[Path | None], outputs: list[Path | None]) -> None:
    """Exit 2 if an output would overwrite the spec, one of its imports, or another input."""
    from .outputs import program_files, refuse_overwriting_inputs

    refuse_overwriting_inputs([*program_files(program), *inputs], outputs)


def _parse_bound(text: str | None) -> int | None | str:
    if text is None:
        return None
    if text == "auto":
        return "auto"
    try:
        return int(text)
    except ValueError:
        raise UsageError(f"--bound takes a whole number or `auto`, not {text!r}") from None


def _check_timeout(timeout: float | None) -> None:
    if timeout is not None and not timeout > 0:
        raise UsageError(f"--timeout must be a positive number of seconds, not {timeout}")


SpecArg = typer.Argument(..., help="the .cltl specification (`-`: read it from stdin)",
                         show_default=False, metavar="SPEC")
SceneOpt = typer.Option(None, "--scene", help="scene file (TOML or JSON) the spec takes")
ConstOpt = typer.Option(None, "--const", help="override a constant: NAME=NUMBER (repeatable)")
MaxTermsOpt = typer.Option(None, "--max-terms", min=1,
                           help="fail early (exit 3) past this many SMT terms [20,000,000]")
BoundOpt = typer.Option(None, "--bound", "-k",
                        help="bound K (instants 0..K), or `auto` for the smallest with a trace")
BackendOpt = typer.Option(None, "--backend", "-b", help=backend_help())
TimeoutOpt = typer.Option(None, "--timeout", help="seconds for the whole run, from reading the "
                          "input to the answer (exit 3 past it)")
MaxMemoryOpt = typer.Option(None, "--max-memory", min=1, help="stop (exit 3) past this many MB "
                            "[half of the machine's memory]")
MinBoundOpt = typer.Option(None, "--min-bound", help="with --bound auto: first K tried [0]")
MaxBoundOpt = typer.Option(None, "--max-bound", help="with --bound auto: last K tried [100]")
FormatOpt = typer.Option(Format.text, "--format", "-f", help="text or json")


def _request(bound: str | None, min_bound: int | None, max_bound: int | None,
             backend: str | None, timeout: float | None, max_terms: int | None,
             explain: bool = False, verify: str = "sat", verify_timeout: float = 60.0):
    """The solve request of the shared solve options (checked before anything is solved)."""
    from .api import request_for
    from .pipeline.encoding import MAX_TERMS

    _check_timeout(timeout)
    k = _parse_bound(bound)
    if k == "auto" and min_bound is not None and max_bound is not None and min_bound > max_bound:
        raise UsageError(f"--min-bound {min_bound} is above --max-bound {max_bound}")
    if k != "auto" and (min_bound is not None or max_bound is not None):
        _err("warning: --min-bound and --max-bound apply to --bound auto only: ignored")
        min_bound = max_bound = None
    if verify not in ("auto", "none", "sat", "all"):
        raise UsageError(f"--verify takes auto, none, sat or all, not {verify!r}")
    if not verify_timeout > 0:
        raise UsageError("--verify-timeout must be a positive number of seconds, not "
                         f"{verify_timeout}")
    return request_for(k, min_bound=min_bound, max_bound=max_bound, backend=backend,
                       timeout=timeout, explain=explain,
                       max_terms=MAX_TERMS if max_terms is None else max_terms,
                       verify=verify, verify_timeout=verify_timeout)


@app.command()
def check(spec: Path = SpecArg, scene: Path | None = SceneOpt,
          const: list[str] | None = ConstOpt, timeout: float | None = TimeoutOpt,
          max_memory: int | None = MaxMemoryOpt) -> None:
    """Parse and type-check a specification (exit 0 if it is fine, 2 if not)."""

    def body() -> int:
        program = _load(spec, scene, const).program
        n, v = len(program.constraints), len(program.table.vars)
        print(f"{spec}: ok ({v} variable{'s' * (v != 1)}, {n} constraint{'s' * (n != 1)})")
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
        loaded = _load(spec, scene, const)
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
) -> None:
    """Solve within bound K and print the certified trace (and plan, with primitives).
    Exit 0 sat, 1 unsat, 3 unknown or timeout."""

    def body() -> int:
        from .api import solve as solve_spec

        request = _request(bound, min_bound, max_bound, backend, timeout, max_terms, explain,
                           verify, verify_timeout)
        from . import api  # noqa: F401 - imported first: `parse_s` times the loading only
        from .pipeline import solve as _solve  # noqa: F401
        from .scene import load  # noqa: F401

        loaded = _load(spec, scene, const)
        program = loaded.program
        _keep_inputs(program, [scene], [plan_out, plan_plot])
        if (plan_out is not None or plan_plot is not None) and not program.table.primitives:
            flag = "--plan-out" if plan_out is not None else "--plan-plot"
            raise UsageError(f"{flag} needs a plan, and {spec} has no primitives")
        if plan_plot is not None and program.scene is None:
            raise UsageError(f"--plan-plot needs a scene, and {spec} declares none")
        result = _solve_loaded(loaded, request)
        _print_result(result, fmt)
        if result.explanation is not None:
            _err(_explanation_for_cli(result))
        if result.plan is not None and plan_out is not None:
            from .model.planfile import plan_document, write_plan

            write_plan(plan_out, plan_document(program, result.states, result.plan))
        if result.plan is not None and plan_plot is not None:
            from .report.plot import plot_plan

            plot_plan(program.scene, result.plan, plan_plot)
        return result.exit_code

    guarded(body, json_errors=fmt is Format.json, timeout=timeout, max_memory=max_memory)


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
) -> None:
    """Draw the scene and a plan (from --plan, or solved now). Exit 0 drawn, 1 unsat, 3
    unknown."""

    def body() -> int:
        from .report.plot import plot_plan

        request = _request(bound, min_bound, max_bound, backend, timeout, max_terms)
        loaded = _load(spec, scene, const)
        program = loaded.program
        _keep_inputs(program, [scene, plan], [output])
        scene_obj = program.scene
        if scene_obj is None:
            from .scene.load import load_scene

            scene_obj = load_scene(scene)
        if plan is not None:
            from .model.plan import check_plan_steps
            from .model.planfile import read_plan_document

            steps = check_plan_steps(read_plan_document(plan)["plan"], path=str(plan))
        else:
            if not program.table.primitives:
                raise UsageError(f"plot draws plans, and {spec} has no primitives")
            result = _solve_loaded(loaded, request)
            if result.plan is None:
                print(f"{result.status}: no plan to draw within bound {result.bound}")
                return result.exit_code
            steps = result.plan
        plot_plan(scene_obj, steps, output)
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
    bound: str | None = typer.Option(None, "--bound", "-k",
                                     help="bound K (instants 0..K) [the spec's bound]"),
    backend: str | None = BackendOpt,
    timeout: float | None = typer.Option(None, "--timeout", help="seconds per solver call"),
    const: list[str] | None = ConstOpt,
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
) -> None:
    """Solve (or load) a plan and execute it with the local controllers among people.
    Exit 0 completed safely, 1 no plan, 2 bad input, 3 unknown, 5 incomplete or unsafe."""

    def body() -> int:

        from .run import RUN_CONSTS, run_command
        from .runtime import parse_limit_args
        from .scene.load import load_scene

        _check_timeout(timeout)
        k = _parse_bound(bound)
        if k == "auto":
            raise UsageError("run takes a number for --bound (or the spec's bound)")
        scene_obj = load_scene(scene)
        loaded = _load(spec, scene, const)  # checks the spec and the overrides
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
            crowd=people, max_time=max_time, plan_latency=plan_latency)
        if fmt is Format.json:
            from .model.trace import dumps

            print(dumps(document, indent=1))
        else:
            print(summary)
        return code

    guarded(body, json_errors=fmt is Format.json, max_memory=max_memory)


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
    force: bool = typer.Option(False, "--force",
                               help="overwrite files there that differ (an edited task.cltl)"),
) -> None:
    """Write a bundled example (task.cltl, scene.toml and a cosmop.toml naming it) into a folder.

    A file already there with other content is not overwritten without --force."""

    def body() -> int:
        from .examples import write_cleanup, write_rooms

        if name is ExampleName.cleanup:
            paths = write_cleanup(output, force=force)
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
