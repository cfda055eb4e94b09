"""Plans: the trace of a spec with primitives read as <primitive, pose> steps (paper Example 2).

Step k+1 of a plan is <action k, pose k+1>, k = 0..K-1. The pose is read from the library's
robot state `x`, `y`, `heading`; objects from `bx`, `by` and `carried` indexed by object name.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..errors import UsageError
from ..model.trace import Trace, dumps, json_value
from ..passes.primitives import ACTION_VAR

PLAN_FORMAT = "cosmop-plan/1"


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
    """The plan of a trace, or None when the program has no primitives."""
    if (ACTION_VAR, ()) not in trace.values:
        return None
    actions = trace.values[(ACTION_VAR, ())]
    plan = []
    for k in range(trace.bound):
        name, args = _split_action(str(actions[k]))
        plan.append({
            "step": k + 1,
            "primitive": name,
            "args": args,
            "pose": _pose(trace, k + 1),
            "objects": _objects(trace, k + 1),
        })
    return plan


def plan_text(plan: list[dict[str, Any]]) -> str:
    """`1  GoTo  (-2000, -500, 0)` per step."""
    lines = []
    width = max((len(_label(s)) for s in plan), default=4)
    for s in plan:
        pose = s["pose"]
        where = "(" + ", ".join(str(v) for v in pose) + ")" if pose is not None else ""
        lines.append(f"{s['step']:>3}  {_label(s):<{width}}  {where}")
    return "\n".join(lines)


def _label(step: dict[str, Any]) -> str:
    return step["primitive"] + (f"[{', '.join(step['args'])}]" if step["args"] else "")


def plan_document(program: Any, trace: Trace, plan: list[dict[str, Any]]) -> dict[str, Any]:
    scenes = [s.name for _, s in program.table.scenes.values() if s is not None]
    return {
        "format": PLAN_FORMAT,
        "spec": program.source.name,
        "scene": scenes[0] if scenes else None,
        "bound": trace.bound,
        "initial": {"pose": _pose(trace, 0), "objects": _objects(trace, 0)},
        "plan": plan,
    }


def save_plan(program: Any, trace: Trace, plan: list[dict[str, Any]], path: Path) -> None:
    try:
        Path(path).write_text(dumps(plan_document(program, trace, plan), indent=1) + "\n",
                              encoding="utf-8")
    except OSError as e:
        raise UsageError(f"cannot write {path}: {e.strerror or e}") from None


def plot_program_plan(program: Any, trace: Trace, plan: list[dict[str, Any]], path: Path) -> None:
    scenes = [s for _, s in program.table.scenes.values() if s is not None]
    if not scenes:
        raise UsageError("--plot needs a spec with a scene")
    from ..report.plot import plot_plan

    plot_plan(scenes[0], plan, path)


def read_plan_steps(path: Path) -> list[dict[str, Any]]:
    """The steps of a plan file written by `solve --plan-out` (a PlanError if malformed)."""
    from ..errors import PlanError
    from ..source import Source

    text = Source.from_file(path).text
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise PlanError(f"not valid JSON: {e.msg} (line {e.lineno}, column {e.colno})",
                        path=str(path)) from None
    steps = data.get("plan") if isinstance(data, dict) else None
    if not isinstance(steps, list):
        raise PlanError("expected a JSON object with a list `plan`", path=str(path))
    return steps
