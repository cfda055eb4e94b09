"""Plans: the trace of a spec with primitives read as <primitive, pose> steps (paper Example 2).

Step k+1 of a plan is <action k, pose k+1>, k = 0..K-1. The pose is read from the library's
robot state `x`, `y`, `heading`; objects from `bx`, `by` and `carried` indexed by object name.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping, Sequence
from decimal import Decimal
from fractions import Fraction
from typing import Any

from ..passes.primitives import ACTION_VAR
from .trace import Trace, json_value


def _split_action(member: str) -> tuple[str, list[str]]:
    if "[" in member:
        name, rest = member.split("[", 1)
        return name, [a.strip() for a in rest.rstrip("]").split(",")]
    return member, []


def _pose(trace: Trace, k: int) -> list[Any] | None:
    keys = [("x", ()), ("y", ()), ("heading", ())]
    if not all(key in trace.values for key in keys):
        return None
    return [json_value(trace.values[key][k]) for key in keys]


def _objects(trace: Trace, k: int) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for (name, index), row in trace.values.items():
        if name in ("bx", "by", "carried") and len(index) == 1:
            field = {"bx": "x", "by": "y", "carried": "carried"}[name]
            out.setdefault(index[0], {})[field] = json_value(row[k])
    return out


def extract_plan(program: Any, trace: Trace) -> list[dict[str, Any]] | None:
    """The plan of a trace, or None when the program has no primitives. A lasso's plan has
    K+1 steps: the last goes from state K back to state `trace.loop`."""
    if (ACTION_VAR, ()) not in trace.values:
        return None
    actions = trace.values[(ACTION_VAR, ())]
    plan = []
    succ = list(range(1, trace.bound + 1)) + ([trace.loop] if trace.loop is not None else [])
    for k, after in enumerate(succ):
        name, args = _split_action(str(actions[k]))
        plan.append({
            "step": k + 1,
            "primitive": name,
            "args": args,
            "pose": _pose(trace, after),
            "objects": _objects(trace, after),
        })
    return plan


def plan_text(plan: list[dict[str, Any]], trace: Trace | None = None) -> str:
    """The plan as a text table with headers and units (`plan_table.plan_table`); with the
    trace, the spec's own variables are columns too."""
    from .plan_table import plan_table

    return plan_table(plan, trace)


def initial_state_json(trace: Trace) -> dict[str, Any]:
    """The robot pose and the objects at instant 0, as the plan file records them."""
    return {"pose": _pose(trace, 0), "objects": _objects(trace, 0)}


def check_plan_steps(plan: Sequence[Any], path: str | None = None) -> list[dict[str, Any]]:
    """Each entry of a plan checked and its numbers made floats: `{"step": int, "primitive":
    str, "pose": (x, y, heading), "objects": {name: {"x": x, "y": y, "carried": bool}}}`.

    A `PlanError` (naming `path`, the plan file, if given) for anything else: `plan[K]...` says
    where. Numbers are JSON numbers or the fraction strings `n/d` a solver's reals give, finite
    and within float range.
    """
    return [_check_step(i, entry, path) for i, entry in enumerate(plan)]


def _check_step(index: int, entry: Any, path: str | None) -> dict[str, Any]:
    from ..errors import PlanError

    where = f"plan[{index}]"
    if not isinstance(entry, Mapping):
        raise PlanError(f"{where}: expected a table with step, primitive and pose", path=path)
    pose = entry.get("pose")
    if not isinstance(pose, (list, tuple)) or len(pose) != 3:
        raise PlanError(f"{where}.pose: expected 3 numbers [x, y, heading], got {_shown(pose)}",
                        path=path)
    primitive = entry.get("primitive")
    if not isinstance(primitive, str) or not primitive:
        raise PlanError(f"{where}.primitive: expected a primitive's name, got {_shown(primitive)}",
                        path=path)
    step = entry.get("step", index + 1)
    if isinstance(step, bool) or not isinstance(step, int):
        raise PlanError(f"{where}.step: expected a whole number, got {_shown(step)}", path=path)
    objects = entry.get("objects") or {}
    if not isinstance(objects, Mapping):
        raise PlanError(f"{where}.objects: expected a table of objects, got {_shown(objects)}",
                        path=path)
    xyz = tuple(_plan_number(v, f"{where}.pose[{i}]", path) for i, v in enumerate(pose))
    states = {}
    for name, state in objects.items():
        at = f"{where}.objects.{name}"
        if not isinstance(state, Mapping):
            raise PlanError(f"{at}: expected a table with x, y and carried, got {_shown(state)}",
                            path=path)
        carried = state.get("carried", False)
        if not isinstance(carried, bool):
            raise PlanError(f"{at}.carried: expected true or false, got {_shown(carried)}",
                            path=path)
        states[name] = {"x": _plan_number(state.get("x"), f"{at}.x", path),
                        "y": _plan_number(state.get("y"), f"{at}.y", path), "carried": carried}
    return {"step": step, "primitive": primitive, "pose": xyz, "objects": states}


def _plan_number(value: Any, where: str, path: str | None) -> float:
    """A finite float from a JSON number or a number string (`n/d`, `2.5`)."""
    from ..errors import PlanError
    from ..syntax.numbers import NumberTooLarge, parse_exact

    if isinstance(value, bool) or not isinstance(value, (int, float, Fraction, Decimal, str)):
        raise PlanError(f"{where}: expected a number, got {_shown(value)}", path=path)
    try:
        number = float(parse_exact(value) if isinstance(value, str) else value)
    except (OverflowError, NumberTooLarge):
        number = math.inf
    except ValueError:
        raise PlanError(f"{where}: expected a number, got {_shown(value)}", path=path) from None
    if not math.isfinite(number):
        raise PlanError(f"{where}: expected a finite number, got {_shown(value)}", path=path)
    return number


def _shown(value: Any) -> str:
    """`repr(value)`, shortened: a plan may hold a number of 400 digits (or 5000)."""
    try:
        text = repr(value)
    except ValueError:  # an int past Python's int/str limit, or one inside
        many = f"more than {sys.get_int_max_str_digits()} digits"
        if isinstance(value, int):
            return f"an integer of {many}"
        return f"a {type(value).__name__} holding an integer of {many}"
    if isinstance(value, int) and len(text) > 60:
        return f"a {len(text.lstrip('-'))}-digit integer"
    return text if len(text) <= 60 else f"{text[:40]}...{text[-12:]} ({len(text)} characters)"
