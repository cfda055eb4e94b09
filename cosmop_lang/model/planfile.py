"""The plan file (`cosmop-plan/1`): the one writer and the one reader.

`plan_document` builds the file's JSON object from a certified trace, with the constants the
plan was solved with; `write_plan` writes it atomically; `read_plan_document` reads a file back
and checks the format's top level (format, bound, initial state, steps, constants). `solve
--plan-out`, `plot --plan` and `run --plan` all go through these; the runtime then checks the
steps against the scene.
"""

from __future__ import annotations

import json
import sys
from fractions import Fraction
from pathlib import Path
from typing import Any

from ..errors import PlanError
from ..outputs import write_text_atomic
from ..source import Source
from ..wording import counted
from .plan import initial_state_json
from .trace import Trace, dumps, json_value

PLAN_FORMAT = "cosmop-plan/1"


def plan_document(program: Any, trace: Trace, plan: list[dict[str, Any]]) -> dict[str, Any]:
    """The plan file's object: spec, scene, bound, initial state, steps and constants; a
    lasso's (infinite semantics) also its `loop`: the last step goes back to state `loop`, and
    steps loop+1..bound+1 repeat forever."""
    scene = program.scene
    document = {
        "format": PLAN_FORMAT,
        "spec": program.source.name,
        "scene": scene.name if scene is not None else "",
        "bound": trace.bound,
        "consts": {name: json_value(Fraction(v)) for name, v in sorted(program.overrides.items())},
        "initial": initial_state_json(trace),
        "plan": plan,
    }
    if trace.loop is not None:
        document["loop"] = trace.loop
    return document


def write_plan(path: str | Path, document: dict[str, Any]) -> None:
    """Write a plan document to `path`, atomically."""
    write_text_atomic(path, dumps(document, indent=1) + "\n")


def read_plan_document(path: str | Path) -> dict[str, Any]:
    """A plan file's JSON object, its top level checked (a `PlanError` naming the file)."""
    name = str(path)
    text = Source.from_file(path).text  # the same file errors as for a spec
    try:
        data = json.loads(text)  # NaN/Infinity parse, and are refused field by field later
    except json.JSONDecodeError as e:
        raise PlanError(f"not valid JSON: {e.msg} (line {e.lineno}, column {e.colno})",
                        path=name) from None
    except ValueError:  # an integer past Python's digit limit for int(str)
        raise PlanError(f"holds a number too long to read (over "
                        f"{sys.get_int_max_str_digits()} digits)", path=name) from None
    except RecursionError:
        raise PlanError("not valid JSON: nested too deeply", path=name) from None
    check_document(data, name)
    return data


def check_document(data: Any, path: str | None = None) -> None:
    """The top level of a plan file: format, bound, initial state, a list of steps."""
    if not isinstance(data, dict):
        raise PlanError(f"a plan file holds a JSON object, not {kind_of(data)}", path=path)
    for key in ("format", "bound", "initial", "plan"):
        if key not in data:
            raise PlanError(f"missing key {key!r} at the top level", path=path)
    if data["format"] != PLAN_FORMAT:
        raise PlanError(f"format must be {PLAN_FORMAT!r}, not {data['format']!r}", path=path)
    for key in ("spec", "scene"):
        if key in data and not isinstance(data[key], str):
            raise PlanError(f"{key!r} must be a string, not {kind_of(data[key])}", path=path)
    bound = data["bound"]
    if isinstance(bound, bool) or not isinstance(bound, int) or bound < 0:
        raise PlanError(f"'bound' must be a non-negative integer, not {bound!r}", path=path)
    if not isinstance(data["initial"], dict):
        raise PlanError(f"'initial' must be an object, not {kind_of(data['initial'])}", path=path)
    for key in ("pose", "objects"):
        if key not in data["initial"]:
            raise PlanError(f"missing key {key!r} in 'initial'", path=path)
    if not isinstance(data["plan"], list):
        raise PlanError(f"'plan' must be a list of steps, not {kind_of(data['plan'])}", path=path)
    loop = data.get("loop")
    if loop is not None and (isinstance(loop, bool) or not isinstance(loop, int)
                             or not 0 <= loop <= bound):
        raise PlanError(f"'loop' must be an integer from 0 to the bound {bound}, not {loop!r}",
                        path=path)
    most = bound + 1 if loop is not None else bound  # a lasso's last step closes the loop
    if len(data["plan"]) > most:
        raise PlanError(f"the plan has {counted(len(data['plan']), 'step')}, more than its bound "
                        f"{bound}{' allows on a lasso' if loop is not None else ''}",
                        path=path)
    if loop is not None and len(data["plan"]) != bound + 1:
        raise PlanError(f"a lasso's plan (with 'loop') has bound + 1 = {bound + 1} steps, not "
                        f"{len(data['plan'])}", path=path)
    consts = data.get("consts", {})
    if not isinstance(consts, dict) or not all(
            isinstance(v, (int, float, str)) and not isinstance(v, bool) for v in consts.values()):
        raise PlanError("'consts' must be an object of numbers", path=path)


def kind_of(x: Any) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean",
            type(None): "null"}.get(type(x), "a number")
