"""The options every `cosmopc` command shares, and what they turn into: the spec (a file, or
`-` for stdin), the scene, `--const`s, the bound and the solve request, the rendering of a
solve's answer.
"""

from __future__ import annotations

import sys
from enum import Enum
from pathlib import Path
from typing import Any

import typer

from .backend_names import backend_help
from .cli_guard import err as _err
from .errors import UsageError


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


def _load(spec: Path, scene: Path | None, consts: list[str] | None = None,
          semantics: str | None = None):
    """The loaded program (`api.Loaded`) of the command's spec, scene, `--const`s and
    `--semantics`; warns (stderr) of `G F φ` and `F G φ` under finite semantics."""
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
    loaded = load(source, scene=scene_obj, consts=_const_values(consts), semantics=semantics)
    if not loaded.program.infinite:
        from .passes.semantics import finite_trap_warnings

        program = loaded.program
        for span, message in finite_trap_warnings(program.constraints + program.properties):
            where = f"{span.location()}: " if span is not None else ""
            snippet = f"\n{span.snippet()}" if span is not None else ""
            _err(f"{where}warning: {message}{snippet}")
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
SemanticsOpt = typer.Option(None, "--semantics", help="finite (traces 0..K) or infinite "
                            "(lassos) [the spec's `semantics` line, else finite]")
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
