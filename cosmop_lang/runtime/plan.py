"""Plans as the runtime reads them: the `cosmop-plan/1` JSON file, its steps, and their checks.

A step k is action k, leading from state k to state k+1; its `pose` is the robot pose after it.
`validate_steps` checks the shape of every field, then that the plan fits the scene: known
door and object names, each Push starting on one of its door's poses and ending on the other,
PickUp/Leave done at heading 0 in front of the object, no waypoint's footprint inside a wall and
no Go To leg through one (`plan_scene`). Every problem is a `PlanError` naming the step and the
field (or the wall).
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from ..errors import PlanError
from ..model.planfile import PLAN_FORMAT, check_document, kind_of, read_plan_document
from ..model.trace import ExactDecimal
from ..scene.model import Scene
from .plan_scene import footprint_conflict, leg_conflict
from .robot import angle_between
from .world import ObjectState

__all__ = ["PLAN_FORMAT", "Plan", "PlanStep", "load_plan", "parse_plan", "validate_steps"]

#: name -> number of args; Stay is the idle step of stdlib/cosmop_stay.cltl
PRIMITIVES = {"GoTo": 0, "Push": 1, "PickUp": 1, "Leave": 1, "Stay": 0}
#: plan poses may be off the scene's by this much (rounding in the solver's output), mm / deg
PLAN_TOLERANCE = 1.0


@dataclass(frozen=True)
class PlanStep:
    """One step: the primitive, its arguments, the robot pose and object states after it."""

    step: int
    primitive: str
    args: tuple[str, ...]
    pose: tuple[float, float, float]
    objects: Mapping[str, ObjectState]

    def to_dict(self) -> dict[str, Any]:
        return {
            "step": self.step,
            "primitive": self.primitive,
            "args": list(self.args),
            "pose": list(self.pose),
            "objects": {
                k: {"x": o.x, "y": o.y, "carried": o.carried} for k, o in self.objects.items()
            },
        }


@dataclass(frozen=True)
class Plan:
    """A whole plan file."""

    spec: str
    scene: str
    bound: int
    initial_pose: tuple[float, float, float]
    initial_objects: Mapping[str, ObjectState]
    steps: tuple[PlanStep, ...]
    #: a lasso's plan (infinite semantics): its last step goes back to state `loop`, and steps
    #: loop+1..bound+1 repeat forever; None for a plan of a finite trace
    loop: int | None = None


def unrolled_steps(steps: Sequence[Any], loop: int | None, loops: int) -> list[Any]:
    """The steps a run executes: a lasso's prefix (steps 1..loop), then its loop (steps
    loop+1..) `loops` times, numbered on from 1; a plan without a loop as it is. Steps are
    `PlanStep`s or plan-entry dicts."""
    if loop is None:
        return list(steps)
    out: list[Any] = list(steps[:loop])
    for _ in range(loops):
        out.extend(steps[loop:])
    renumbered = []
    for i, s in enumerate(out, 1):
        if isinstance(s, dict):
            renumbered.append({**s, "step": i})
        else:
            renumbered.append(dataclasses.replace(s, step=i))
    return renumbered


def load_plan(path: str | Path, scene: Scene) -> Plan:
    """Read and check a `cosmop-plan/1` file against `scene`."""
    return parse_plan(read_plan_document(path), scene, path=str(path))


def parse_plan(data: Any, scene: Scene, *, path: str | None = None) -> Plan:
    """Check a decoded plan document (its top level by `model.planfile`) against `scene`."""
    check_document(data, path)
    initial = data["initial"]
    pose = _pose(initial["pose"], "initial: field 'pose'", path)
    objects = _objects(initial["objects"], scene, "initial: field 'objects'", path)
    steps = validate_steps(data["plan"], scene, pose, objects, path=path)
    loop = data.get("loop")
    if loop is not None and steps:
        # a lasso: the last step ends in the pose the loop starts from
        end = steps[-1].pose
        start = pose if loop == 0 else steps[loop - 1].pose
        turn = abs((end[2] - start[2] + 180) % 360 - 180)
        if (abs(end[0] - start[0]) > PLAN_TOLERANCE or abs(end[1] - start[1]) > PLAN_TOLERANCE
                or turn > PLAN_TOLERANCE):
            raise PlanError(
                f"step {steps[-1].step} ({steps[-1].primitive}): the last step of a lasso ends "
                f"at ({end[0]:g}, {end[1]:g}, {end[2]:g}), not in state {loop}'s pose ({start[0]:g}, "
                f"{start[1]:g}, {start[2]:g}) where its loop starts", path=path)
    return Plan(
        spec=data.get("spec", ""),
        scene=data.get("scene", ""),
        bound=data["bound"],
        initial_pose=pose,
        initial_objects=objects,
        steps=steps,
        loop=data.get("loop"),
    )


def validate_steps(
    raw: Sequence[Any],
    scene: Scene,
    pose: tuple[float, float, float],
    objects: Mapping[str, ObjectState],
    *,
    path: str | None = None,
    tolerance: float = PLAN_TOLERANCE,
    first_step: int = 1,
    check_first_leg: bool = True,
) -> tuple[PlanStep, ...]:
    """Check steps (decoded JSON or `PlanStep`s) against the scene, starting from `pose`.

    `tolerance` (mm and degrees) is how far a Push's start may be from its door pose, and a
    PickUp/Leave pose from its object; a replan starting from a measured pose uses a larger one
    (and `check_first_leg=False`: the robot's measured pose is no pose of the plan's, and its
    turned square is not the plan's axis-parallel one).
    """
    doors = {d.name: d for d in scene.doors}
    sides = {b.name: float(b.l) for b in scene.objects}
    agent = float(scene.agent.l)
    steps: list[PlanStep] = []
    prev_pose, prev_objects = pose, objects
    for i, item in enumerate(raw):
        number = first_step + i
        step = item if isinstance(item, PlanStep) else _step(item, scene, number, path)
        where = f"step {number} ({step.primitive})"
        if step.step != number:
            raise PlanError(f"{where}: field 'step' is {step.step}, expected {number}", path=path)
        _inside(step.pose, scene, where, path)
        _clear_of_walls(step, prev_pose, scene, where, path, i > 0 or check_first_leg)
        if step.primitive in ("Push",):
            name = step.args[0]
            if name not in doors:
                raise PlanError(
                    f"{where}: field 'args': unknown door {name!r}",
                    path=path,
                    hint="the scene's doors: " + (", ".join(doors) or "none"),
                )
            _check_push(doors[name], prev_pose, step.pose, where, path, tolerance)
        elif step.primitive in ("PickUp", "Leave"):
            name = step.args[0]
            if name not in sides:
                raise PlanError(
                    f"{where}: field 'args': unknown object {name!r}",
                    path=path,
                    hint="the scene's objects: " + (", ".join(sides) or "none"),
                )
            _check_grip(
                step, name, prev_pose, prev_objects, sides[name], agent, where, path, tolerance
            )
        elif step.primitive == "Stay":
            _check_stay(prev_pose, step.pose, where, path, tolerance)
        _check_objects(step, prev_objects, sides, agent, where, path, tolerance)
        steps.append(step)
        prev_pose, prev_objects = step.pose, step.objects
    return tuple(steps)


def _step(item: Any, scene: Scene, number: int, path: str | None) -> PlanStep:
    """One decoded step, with the shape of every field checked."""
    where = f"step {number}"
    if not isinstance(item, dict):
        raise PlanError(f"{where}: a step is an object, not {kind_of(item)}", path=path)
    for key in ("step", "primitive", "args", "pose", "objects"):
        if key not in item:
            raise PlanError(f"{where}: missing field {key!r}", path=path)
    k = item["step"]
    if isinstance(k, bool) or not isinstance(k, int):
        raise PlanError(f"{where}: field 'step' must be an integer, not {k!r}", path=path)
    prim = item["primitive"]
    if not isinstance(prim, str) or prim not in PRIMITIVES:  # (a list is not even hashable)
        raise PlanError(
            f"{where}: field 'primitive': unknown primitive {prim!r}",
            path=path,
            hint="primitives: " + ", ".join(PRIMITIVES),
        )
    where = f"step {number} ({prim})"
    args = item["args"]
    if not isinstance(args, list) or not all(isinstance(a, str) for a in args):
        raise PlanError(f"{where}: field 'args' must be a list of names, not {args!r}", path=path)
    if len(args) != PRIMITIVES[prim]:
        raise PlanError(
            f"{where}: field 'args': {prim} takes {PRIMITIVES[prim]} argument(s), not {len(args)}",
            path=path,
        )
    pose = _pose(item["pose"], f"{where}: field 'pose'", path)
    objects = _objects(item["objects"], scene, f"{where}: field 'objects'", path)
    return PlanStep(k, prim, tuple(args), pose, objects)


def _number(x: Any, where: str, path: str | None) -> float:
    """A finite number: a JSON number, or an exact fraction string "n/d" as the solver writes
    reals that are no finite decimal."""
    fraction = isinstance(x, str) and _FRACTION.fullmatch(x.strip())
    decimal = isinstance(x, ExactDecimal)  # a plan solved in this process, not read from JSON
    if not (fraction or decimal) and (isinstance(x, bool) or not isinstance(x, (int, float))):
        raise PlanError(f"{where} must be a number, not {x!r}", path=path)
    try:
        if fraction:
            n, d = (int(part) for part in x.strip().split("/"))
            value = float(Fraction(n, d)) if d != 0 else math.nan
        elif decimal:  # a finite decimal no float holds exactly (model.trace.ExactDecimal)
            value = float(Fraction(x.strip()))
        else:
            value = float(x)
    except (OverflowError, ValueError):  # past float range, or past the digit limit
        raise PlanError(f"{where} must be a finite number (this one is too large)",
                        path=path) from None
    if fraction and math.isnan(value):
        raise PlanError(f"{where} must be a number, not {x!r}", path=path)
    if not math.isfinite(value):
        raise PlanError(f"{where} must be finite, not {x!r}", path=path)
    return value


_FRACTION = re.compile(r"-?\d+/\d+")


def _pose(x: Any, where: str, path: str | None) -> tuple[float, float, float]:
    if not isinstance(x, list) or len(x) != 3:
        raise PlanError(f"{where} must be [x, y, heading], not {x!r}", path=path)
    a, b, c = (_number(v, f"{where}[{i}]", path) for i, v in enumerate(x))
    return (a, b, c)


def _objects(x: Any, scene: Scene, where: str, path: str | None) -> dict[str, ObjectState]:
    if not isinstance(x, dict):
        raise PlanError(f"{where} must be an object of object states, not {kind_of(x)}", path=path)
    known = [b.name for b in scene.objects]
    unknown = sorted(set(x) - set(known))
    if unknown:
        raise PlanError(
            f"{where}: unknown object {unknown[0]!r}",
            path=path,
            hint="the scene's objects: " + (", ".join(known) or "none"),
        )
    missing = [k for k in known if k not in x]
    if missing:
        raise PlanError(f"{where}: missing object {missing[0]!r}", path=path)
    out = {}
    for name in known:
        o = x[name]
        if not isinstance(o, dict):
            raise PlanError(f"{where}[{name!r}] must be an object, not {kind_of(o)}", path=path)
        for key in ("x", "y", "carried"):
            if key not in o:
                raise PlanError(f"{where}[{name!r}]: missing field {key!r}", path=path)
        if not isinstance(o["carried"], bool):
            raise PlanError(
                f"{where}[{name!r}]: field 'carried' must be true or false, not {o['carried']!r}",
                path=path,
            )
        out[name] = ObjectState(
            _number(o["x"], f"{where}[{name!r}].x", path),
            _number(o["y"], f"{where}[{name!r}].y", path),
            o["carried"],
        )
    return out


def _inside(pose: tuple[float, float, float], scene: Scene, where: str, path: str | None) -> None:
    ws, half = scene.workspace, float(scene.agent.l) / 2
    lo = float(ws.l) / 2 - half
    if abs(pose[0] - float(ws.x)) > lo + 1e-6 or abs(pose[1] - float(ws.y)) > lo + 1e-6:
        raise PlanError(
            f"{where}: field 'pose': the robot at ({pose[0]:g}, {pose[1]:g}) does not fit "
            "inside the workspace",
            path=path,
        )


def _check_stay(before: tuple[float, float, float], after: tuple[float, float, float],
                where: str, path: str | None, tol: float) -> None:
    """A Stay leaves the pose as it was."""
    if math.hypot(after[0] - before[0], after[1] - before[1]) > tol or \
            angle_between(after[2], before[2]) > tol:
        raise PlanError(f"{where}: field 'pose': a Stay keeps the pose "
                        f"({before[0]:g}, {before[1]:g}, {before[2]:g}), not "
                        f"({after[0]:g}, {after[1]:g}, {after[2]:g})", path=path)


def _clear_of_walls(
    step: PlanStep,
    prev: tuple[float, float, float],
    scene: Scene,
    where: str,
    path: str | None,
    check_leg: bool,
) -> None:
    half = float(scene.agent.l) / 2
    x, y = step.pose[0], step.pose[1]
    wall = footprint_conflict(x, y, half, scene)
    if wall is not None:
        raise PlanError(
            f"{where}: field 'pose': the robot at ({x:g}, {y:g}) overlaps the obstacle {wall}",
            path=path,
            hint="a waypoint's footprint may touch an obstacle, not overlap it",
        )
    if step.primitive == "GoTo" and check_leg:
        wall = leg_conflict((prev[0], prev[1]), (x, y), half, scene)
        if wall is not None:
            raise PlanError(
                f"{where}: the straight leg from ({prev[0]:g}, {prev[1]:g}) to ({x:g}, {y:g}) "
                f"passes through the obstacle {wall}",
                path=path,
                hint="a Go To leg may run along an obstacle, not through it",
            )


def _check_push(
    door: Any,
    start: tuple[float, float, float],
    end: tuple[float, float, float],
    where: str,
    path: str | None,
    tol: float,
) -> None:
    q1 = tuple(float(v) for v in door.q1)
    q2 = tuple(float(v) for v in door.q2)
    for a, b in ((q1, q2), (q2, q1)):
        if (
            math.hypot(start[0] - a[0], start[1] - a[1]) <= tol
            and angle_between(start[2], a[2]) <= tol
        ):
            if math.hypot(end[0] - b[0], end[1] - b[1]) > tol:
                raise PlanError(
                    f"{where}: field 'pose': a push of {door.name} from ({a[0]:g}, {a[1]:g}) ends "
                    f"at ({b[0]:g}, {b[1]:g}), not ({end[0]:g}, {end[1]:g})",
                    path=path,
                )
            return
    raise PlanError(
        f"{where}: field 'args': the push of {door.name} starts at "
        f"({start[0]:g}, {start[1]:g}, {start[2]:g}), which is not one of its door poses "
        f"{_fmt(q1)} or {_fmt(q2)}",
        path=path,
    )


def _check_grip(
    step: PlanStep,
    name: str,
    prev_pose: tuple[float, float, float],
    prev_objects: Mapping[str, ObjectState],
    side: float,
    agent: float,
    where: str,
    path: str | None,
    tol: float,
) -> None:
    pose = step.pose
    if math.hypot(pose[0] - prev_pose[0], pose[1] - prev_pose[1]) > tol or (
        angle_between(pose[2], prev_pose[2]) > tol
    ):
        raise PlanError(
            f"{where}: field 'pose': the robot does not move during {step.primitive}, but the pose "
            f"changes from {_fmt(prev_pose)} to {_fmt(pose)}",
            path=path,
        )
    if angle_between(pose[2], 0.0) > tol:
        raise PlanError(
            f"{where}: field 'pose': {step.primitive} needs heading 0, not {pose[2]:g}", path=path
        )
    reach = (side + agent) / 2
    if step.primitive == "PickUp":
        if any(o.carried for o in prev_objects.values()):
            raise PlanError(f"{where}: the robot already carries an object", path=path)
        o = prev_objects[name]
        # in front of it: level with it, at the global layer's reach or farther (the library's
        # grip_gap), never closer
        if o.x - reach - pose[0] < -tol or abs(o.y - pose[1]) > tol:
            raise PlanError(
                f"{where}: field 'pose': to pick up {name} at ({o.x:g}, {o.y:g}) the robot must "
                f"stand at ({o.x - reach:g}, {o.y:g}, 0) or farther back",
                path=path,
            )
    elif not prev_objects[name].carried:
        raise PlanError(f"{where}: field 'args': the robot does not carry {name}", path=path)


def _check_objects(
    step: PlanStep,
    prev: Mapping[str, ObjectState],
    sides: Mapping[str, float],
    agent: float,
    where: str,
    path: str | None,
    tol: float,
) -> None:
    """The object states after a step must be what its primitive makes of the states before:
    PickUp b carries b, Leave b puts b (b.l + a.l)/2 (or, with the library's grip_gap, more)
    ahead of the robot, nothing else changes (a carried object's coordinates are not checked:
    the global layer leaves them be)."""
    target = step.args[0] if step.primitive in ("PickUp", "Leave") else None
    for name, before in prev.items():
        after = step.objects[name]
        carried = step.primitive == "PickUp" if name == target else before.carried
        if after.carried != carried:
            state = "carried" if after.carried else "not carried"
            raise PlanError(
                f"{where}: field 'objects': {name} is {state} after {step.primitive}, "
                f"but was {'carried' if before.carried else 'not carried'} before it",
                path=path,
            )
        if after.carried:
            continue
        if name == target:  # Leave: level with the robot, (b.l + a.l)/2 ahead or farther
            x = step.pose[0] + (sides[name] + agent) / 2
            if after.x - x < -tol or abs(after.y - step.pose[1]) > tol:
                raise PlanError(
                    f"{where}: field 'objects': {name} should be set down at ({x:g}, "
                    f"{step.pose[1]:g}) or farther ahead, not ({after.x:g}, {after.y:g})",
                    path=path,
                )
        elif math.hypot(after.x - before.x, after.y - before.y) > tol:
            raise PlanError(
                f"{where}: field 'objects': {name} should be at ({before.x:g}, {before.y:g}), "
                f"not ({after.x:g}, {after.y:g})",
                path=path,
            )


def _fmt(p: Sequence[float]) -> str:
    return "(" + ", ".join(f"{v:g}" for v in p) + ")"


def initial_state(scene: Scene) -> tuple[tuple[float, float, float], dict[str, ObjectState]]:
    """The scene's own initial state: the robot's pose and every object where it starts (a
    scene made for replanning may have the robot hold one)."""
    x, y, h = (float(v) for v in scene.robot.at)
    objects = {
        b.name: ObjectState(x, y, True)
        if getattr(b, "carried", False)
        else ObjectState(float(b.at[0]), float(b.at[1]))
        for b in scene.objects
    }
    return (x, y, h), objects
