"""The text table of a plan, as `cosmopc solve` prints it: one row per step, with headers and
units, the spec's own variables beside the pose, and a run of steps that change nothing (waits)
shown as one row.

Headings are shown in [0, 360): the library's GoTo and Push leave the heading after them free,
so where the next step does not fix it the solver may pick any value, -1 as well as 359.
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path
from typing import Any

from ..passes.primitives import ACTION_VAR
from .trace import Trace, text_value

#: the pose, shown in its own columns with units
_POSE_VARS = ("x", "y", "heading")

LEGEND = ("x, y in mm; heading in degrees (0 = +x, counter-clockwise), shown in [0, 360);\n"
          "after a GoTo or a Push the heading is free unless the next step needs one")


def own_variables(trace: Trace) -> list[tuple[str, tuple[str, tuple[str, ...]]]]:
    """(column label, trace key) of each variable the spec declares itself (not the bundled
    library's, not the implicit `action`, not the pose), one per index."""
    from ..resources import data_dir

    stdlib = data_dir("stdlib").resolve()
    columns = []
    for info in trace.table.vars.values():
        if info.name == ACTION_VAR or info.name in _POSE_VARS:
            continue
        if Path(info.span.source.name).resolve().parent == stdlib:
            continue
        for index in info.instances():
            label = info.name if not index else f"{info.name}[{','.join(index)}]"
            columns.append((label, (info.name, index)))
    return columns


def heading_text(value: Any) -> str:
    """A heading in degrees, in [0, 360): whole numbers as such, others to 0.01."""
    try:
        angle = Fraction(value) % 360
    except (TypeError, ValueError):
        return str(value)
    if angle.denominator == 1:
        return str(angle.numerator)
    return f"{float(angle):.2f}"


def _label(step: dict[str, Any]) -> str:
    return step["primitive"] + (f"[{', '.join(step['args'])}]" if step["args"] else "")


def plan_table(plan: list[dict[str, Any]], trace: Trace | None = None) -> str:
    """The plan as a table (see the module docstring); `trace` gives the spec's own variables
    (step k shows their values at instant k, after its action)."""
    extra = own_variables(trace) if trace is not None else []
    has_pose = any(s["pose"] is not None for s in plan)
    pose_columns = ["x (mm)", "y (mm)", "heading (deg)"] if has_pose else []
    header = ["step", "primitive", *pose_columns, *(c for c, _ in extra)]
    rows: list[list[str]] = []
    for s in plan:
        pose = s["pose"]
        where = ([str(pose[0]), str(pose[1]), heading_text(pose[2])] if pose is not None
                 else ["", "", ""])
        # (a lasso's last step, K+1, ends in the loop's state)
        at = s["step"] if trace is None or s["step"] <= trace.bound else trace.loop
        values = [text_value(trace.values[key][at]) for _, key in extra] if trace else []
        rows.append([str(s["step"]), _label(s), *(where if has_pose else []), *values])
    rows = _collapse_waits(rows, plan)
    table = [header, *rows]
    widths = [max(len(r[i]) for r in table) for i in range(len(header))]
    left = {1}  # the primitive column reads left-aligned; numbers right-aligned
    lines = ["  ".join(c.ljust(w) if i in left else c.rjust(w)
                       for i, (c, w) in enumerate(zip(r, widths))).rstrip() for r in table]
    return "\n".join(lines + ([LEGEND] if has_pose else []))


def _collapse_waits(rows: list[list[str]], plan: list[dict[str, Any]]) -> list[list[str]]:
    """Consecutive rows that show the same step (primitive, pose, variables) and the same
    object states changed nothing: one row `a-b`, the label saying how many steps."""
    out: list[list[str]] = []
    i = 0
    while i < len(rows):
        j = i + 1
        while (j < len(rows) and rows[j][1:] == rows[i][1:]
               and plan[j].get("objects") == plan[i].get("objects")):
            j += 1
        row = list(rows[i])
        if j - i > 1:
            row[0] = f"{rows[i][0]}-{rows[j - 1][0]}"
            row[1] = f"{row[1]} ({j - i} steps)"
        out.append(row)
        i = j
    return out
