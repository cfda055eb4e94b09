"""An independent replay checker for CoSMoP plans (paper §IV, docs/primitives.md).

Written in the tests on purpose: it imports nothing of the compiler, its lowering or its
evaluator, only the scene's data classes (through the scene loader's model), and does all its
arithmetic in exact `Fraction`s. Given a scene, the initial state (robot pose and objects) and a
plan (the steps `cosmopc solve --format json` prints, or `--plan-out` saves), it replays the plan
step by step: step k+1 is <action k, state k+1>, and the action leads from state k (the initial
state for k = 0) to state k+1. For each step it recomputes the chosen primitive's conditions
from the scene:

- GoTo: the bounding box of the current and next robot position keeps clear of every obstacle
  by a.l/2 + clearance and of every object not carried (at its current position) by
  (b.l + a.l)/2 + clearance; the next position lies inside the workspace shrunk by
  a.l/2 + clearance; carry flags unchanged. The heading is free.
- Push[d]: the robot starts exactly at d.q1 (heading included) and ends at d.q2's x, y, or the
  reverse; carry flags unchanged. The heading afterwards is free.
- PickUp[b]: nothing carried before, only b carried after; the robot stands still (x, y,
  heading) at heading 0, level with b (y == b.y) and (b.l + a.l)/2 + grip_gap to its left.
- Leave[b]: only b carried before, nothing after; the robot stands still at heading 0; b is put
  at (x + (b.l + a.l)/2 + grip_gap, y), clear of every other object not carried by
  (b.l + l.l)/2 and of every obstacle by b.l/2.
- Always (φ_carry): an object moves only when it is left; positions are whole millimetres.

`clearance` and `grip_gap` are the library constants of those names (docs/primitives.md): both
0 is the paper; `grip_gap` follows `clearance` unless given. Margins are non-strict (touching is
allowed), as in §IV. `check_plan` returns the violations
found, each with its step number (0 for the initial state) and rule; empty means the plan is
valid.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from typing import Any

from cosmop_lang.scene.model import Scene

ZERO = Fraction(0)


class PlanFormatError(ValueError):
    """A plan or state that cannot be read at all (not a rule violation)."""


def num(value: Any) -> Fraction:
    """An exact number from what plan JSON holds: int, float, Decimal, "p/q" or decimal text."""
    if isinstance(value, bool):
        raise PlanFormatError(f"expected a number, got {value!r}")
    if isinstance(value, (int, Fraction)):
        return Fraction(value)
    if isinstance(value, float):
        return Fraction(repr(value))  # the plan writes a float only when its repr is exact
    if isinstance(value, Decimal):
        return Fraction(value)
    if isinstance(value, str):
        try:
            return Fraction(value.strip())
        except ValueError:
            pass
    raise PlanFormatError(f"expected a number, got {value!r}")


@dataclass(frozen=True)
class Obj:
    """One object's state: centre and carry flag."""

    x: Fraction
    y: Fraction
    carried: bool


@dataclass(frozen=True)
class State:
    """The robot pose and every object's state at one instant."""

    x: Fraction
    y: Fraction
    heading: Fraction
    objects: Mapping[str, Obj]

    @property
    def pose(self) -> tuple[Fraction, Fraction, Fraction]:
        return (self.x, self.y, self.heading)

    def carried(self) -> set[str]:
        return {name for name, o in self.objects.items() if o.carried}


@dataclass(frozen=True)
class Violation:
    """A broken rule: the step (1..K; 0 is the initial state), the rule and what was found."""

    step: int
    rule: str
    detail: str = ""

    def __str__(self) -> str:
        return f"step {self.step}: {self.rule}: {self.detail}"


def read_state(pose: Any, objects: Any) -> State:
    """A `State` from a plan's `pose` [x, y, heading] and `objects` {name: {x, y, carried}}."""
    if not isinstance(pose, Sequence) or isinstance(pose, str) or len(pose) != 3:
        raise PlanFormatError(f"pose must be [x, y, heading], got {pose!r}")
    if not isinstance(objects, Mapping):
        raise PlanFormatError(f"objects must be a mapping, got {objects!r}")
    objs: dict[str, Obj] = {}
    for name, o in objects.items():
        if not isinstance(o, Mapping) or set(o) != {"x", "y", "carried"}:
            raise PlanFormatError(f"object {name!r} must have exactly x, y, carried: {o!r}")
        if not isinstance(o["carried"], bool):
            raise PlanFormatError(f"object {name!r}: carried must be a boolean: {o['carried']!r}")
        objs[str(name)] = Obj(num(o["x"]), num(o["y"]), o["carried"])
    return State(num(pose[0]), num(pose[1]), num(pose[2]), objs)


def initial_from_scene(scene: Scene) -> dict[str, Any]:
    """The initial state the scene gives, in the plan file's `initial` shape."""
    return {
        "pose": list(scene.robot.at),
        "objects": {b.name: {"x": b.at[0], "y": b.at[1], "carried": _carried(b)}
                    for b in scene.objects},
    }


def _carried(obj: Any) -> bool:
    """Whether the scene starts with the object carried (a replanning scene may)."""
    return bool(getattr(obj, "carried", False))


def load_plan_document(path: str | Path) -> dict[str, Any]:
    """A `--plan-out` file, its decimals read exactly."""
    return json.loads(Path(path).read_text(encoding="utf-8"), parse_float=Decimal)


def replay_states(initial: Mapping[str, Any], plan: Sequence[Mapping[str, Any]]) -> list[State]:
    """States 0..K: the initial state, then the state each step reaches."""
    states = [read_state(initial.get("pose"), initial.get("objects"))]
    for step in plan:
        states.append(read_state(step.get("pose"), step.get("objects")))
    return states


# ---------------------------------------------------------------------------------------------
# geometry


def _box_clear(lo_x: Fraction, hi_x: Fraction, lo_y: Fraction, hi_y: Fraction,
               xmin: Fraction, xmax: Fraction, ymin: Fraction, ymax: Fraction,
               margin: Fraction) -> bool:
    """The box [lo_x, hi_x] x [lo_y, hi_y] lies wholly on one side of the rectangle
    [xmin, xmax] x [ymin, ymax] grown by `margin` (touching allowed)."""
    return (hi_x <= xmin - margin or lo_x >= xmax + margin
            or hi_y <= ymin - margin or lo_y >= ymax + margin)


class _Checker:
    def __init__(self, scene: Scene, clearance: Fraction,
                 grip_gap: Fraction | None = None) -> None:
        self.scene = scene
        self.clearance = clearance
        #: the library's default: the gap at PickUp and Leave equals the clearance
        self.grip_gap = clearance if grip_gap is None else grip_gap
        self.half = scene.agent.l / 2
        self.doors = {d.name: d for d in scene.doors}
        self.objects = {b.name: b for b in scene.objects}
        self.out: list[Violation] = []

    def bad(self, step: int, rule: str, detail: str) -> None:
        self.out.append(Violation(step, rule, detail))

    def reach(self, name: str) -> Fraction:
        return (self.objects[name].l + self.scene.agent.l) / 2

    # -- states -----------------------------------------------------------------------------

    def check_state(self, k: int, s: State) -> bool:
        """Object names as in the scene, whole-mm positions. False if unusable."""
        names, want = set(s.objects), set(self.objects)
        if names != want:
            self.bad(k, "objects.names",
                     f"objects {sorted(names)} but the scene has {sorted(want)}")
            return False
        for what, v in [("x", s.x), ("y", s.y)] + [
            (f"{n}.{f}", getattr(o, f)) for n, o in sorted(s.objects.items()) for f in "xy"
        ]:
            if v.denominator != 1:
                self.bad(k, "integer", f"{what} = {v} is not a whole number of mm")
        return True

    def check_initial(self, s: State) -> None:
        at = self.scene.robot.at
        if s.pose != tuple(at):
            self.bad(0, "initial.pose", f"robot at {_fmt(s.pose)}, the scene says {_fmt(at)}")
        for name, b in self.objects.items():
            o = s.objects[name]
            if (o.x, o.y) != tuple(b.at) or o.carried != _carried(b):
                self.bad(0, "initial.objects",
                         f"{name} at ({o.x}, {o.y}) carried={o.carried}, "
                         f"the scene says {_fmt(b.at)} carried={_carried(b)}")

    # -- shared conditions ------------------------------------------------------------------

    def carry_static(self, k: int, s: State, t: State, prim: str) -> None:
        for name in self.objects:
            if s.objects[name].carried != t.objects[name].carried:
                self.bad(k, f"{prim}.carry_static",
                         f"{name}.carried {s.objects[name].carried} -> {t.objects[name].carried}")

    def robot_static(self, k: int, s: State, t: State, prim: str) -> None:
        if s.pose != t.pose:
            self.bad(k, f"{prim}.robot_static", f"robot {_fmt(s.pose)} -> {_fmt(t.pose)}")

    def frame(self, k: int, s: State, t: State, left: str | None) -> None:
        """φ_carry: only the object being left moves."""
        for name in self.objects:
            if name == left:
                continue
            a, b = s.objects[name], t.objects[name]
            if (a.x, a.y) != (b.x, b.y):
                self.bad(k, "carry.frame",
                         f"{name} moved ({a.x}, {a.y}) -> ({b.x}, {b.y}) without a Leave[{name}]")

    # -- primitives -------------------------------------------------------------------------

    def goto(self, k: int, s: State, t: State) -> None:
        lo_x, hi_x = min(s.x, t.x), max(s.x, t.x)
        lo_y, hi_y = min(s.y, t.y), max(s.y, t.y)
        margin = self.half + self.clearance
        for o in self.scene.obstacles:
            if not _box_clear(lo_x, hi_x, lo_y, hi_y, o.xmin, o.xmax, o.ymin, o.ymax, margin):
                self.bad(k, "GoTo.obstacle",
                         f"move {_fmt((s.x, s.y))} -> {_fmt((t.x, t.y))} comes within "
                         f"{margin} of obstacle {o.name}")
        for name, b in s.objects.items():
            if b.carried:
                continue
            r = self.reach(name) + self.clearance
            if not _box_clear(lo_x, hi_x, lo_y, hi_y, b.x, b.x, b.y, b.y, r):
                self.bad(k, "GoTo.object",
                         f"move {_fmt((s.x, s.y))} -> {_fmt((t.x, t.y))} comes within {r} "
                         f"of object {name} at ({b.x}, {b.y})")
        w = self.scene.workspace
        for axis, v, c in (("x", t.x, w.x), ("y", t.y, w.y)):
            if not (c - w.l / 2 + margin <= v <= c + w.l / 2 - margin):
                self.bad(k, "GoTo.workspace",
                         f"next {axis} = {v} outside [{c - w.l / 2 + margin}, "
                         f"{c + w.l / 2 - margin}]")
        self.carry_static(k, s, t, "GoTo")

    def push(self, k: int, s: State, t: State, door: str) -> None:
        d = self.doors[door]
        forward = s.pose == tuple(d.q1) and (t.x, t.y) == tuple(d.q2[:2])
        backward = s.pose == tuple(d.q2) and (t.x, t.y) == tuple(d.q1[:2])
        if not (forward or backward):
            self.bad(k, "Push.poses",
                     f"{_fmt(s.pose)} -> {_fmt((t.x, t.y))} is neither q1 {_fmt(d.q1)} -> "
                     f"q2 {_fmt(d.q2[:2])} nor q2 {_fmt(d.q2)} -> q1 {_fmt(d.q1[:2])} of {door}")
        self.carry_static(k, s, t, "Push")

    def pickup(self, k: int, s: State, t: State, obj: str) -> None:
        if s.carried():
            self.bad(k, "PickUp.free", f"already carrying {sorted(s.carried())}")
        if t.carried() != {obj}:
            self.bad(k, "PickUp.carried", f"carrying {sorted(t.carried())} after, not [{obj!r}]")
        self.robot_static(k, s, t, "PickUp")
        b = s.objects[obj]
        if s.heading != 0:
            self.bad(k, "PickUp.heading", f"heading {s.heading}, not 0")
        stand = self.reach(obj) + self.grip_gap
        if s.y != b.y or s.x != b.x - stand:
            self.bad(k, "PickUp.pose",
                     f"robot at ({s.x}, {s.y}), must be at ({b.x - stand}, {b.y}) "
                     f"for {obj} at ({b.x}, {b.y})")

    def leave(self, k: int, s: State, t: State, obj: str) -> None:
        if s.carried() != {obj}:
            self.bad(k, "Leave.carried", f"carrying {sorted(s.carried())} before, not [{obj!r}]")
        if t.carried():
            self.bad(k, "Leave.free", f"still carrying {sorted(t.carried())} after")
        self.robot_static(k, s, t, "Leave")
        if s.heading != 0:
            self.bad(k, "Leave.heading", f"heading {s.heading}, not 0")
        b = t.objects[obj]
        want = (s.x + self.reach(obj) + self.grip_gap, s.y)
        if (b.x, b.y) != want:
            self.bad(k, "Leave.place", f"{obj} put at ({b.x}, {b.y}), must be at {_fmt(want)}")
        size = self.objects[obj].l
        for name, other in t.objects.items():
            if name == obj or s.objects[name].carried:
                continue
            m = (size + self.objects[name].l) / 2
            if not _box_clear(b.x, b.x, b.y, b.y, other.x, other.x, other.y, other.y, m):
                self.bad(k, "Leave.object",
                         f"{obj} at ({b.x}, {b.y}) overlaps {name} at ({other.x}, {other.y})")
        for o in self.scene.obstacles:
            if not _box_clear(b.x, b.x, b.y, b.y, o.xmin, o.xmax, o.ymin, o.ymax, size / 2):
                self.bad(k, "Leave.obstacle", f"{obj} at ({b.x}, {b.y}) overlaps {o.name}")

    # -- one step ---------------------------------------------------------------------------

    def step(self, k: int, s: State, t: State, prim: Any, args: Any) -> None:
        if not isinstance(args, list) or not all(isinstance(a, str) for a in args):
            self.bad(k, "primitive.args", f"args must be a list of names, got {args!r}")
            return
        left = None
        if prim == "GoTo" and not args:
            self.goto(k, s, t)
        elif prim == "Push" and len(args) == 1 and args[0] in self.doors:
            self.push(k, s, t, args[0])
        elif prim == "PickUp" and len(args) == 1 and args[0] in self.objects:
            self.pickup(k, s, t, args[0])
        elif prim == "Leave" and len(args) == 1 and args[0] in self.objects:
            left = args[0]
            self.leave(k, s, t, left)
        else:
            self.bad(k, "primitive.unknown",
                     f"{prim}{args} is not GoTo, Push[door], PickUp[object] or Leave[object] "
                     "of this scene")
        self.frame(k, s, t, left)


def check_plan(scene: Scene, initial: Mapping[str, Any] | None,
               plan: Sequence[Mapping[str, Any]], *, clearance: Any = 0,
               grip_gap: Any = None, check_initial: bool = True) -> list[Violation]:
    """Replay `plan` from `initial` (the scene's own if None) in `scene`: the rules it breaks.

    `clearance` and `grip_gap` are the library constants of those names (GoTo's extra margin;
    the gap at PickUp and Leave, equal to `clearance` when None).
    """
    checker = _Checker(scene, num(clearance), None if grip_gap is None else num(grip_gap))
    if initial is None:
        initial = initial_from_scene(scene)
    try:
        s = read_state(initial.get("pose"), initial.get("objects"))
    except PlanFormatError as e:
        return [Violation(0, "format", str(e))]
    if not checker.check_state(0, s):
        return checker.out
    if check_initial:
        checker.check_initial(s)
    for i, entry in enumerate(plan):
        k = i + 1
        if not isinstance(entry, Mapping):
            checker.bad(k, "format", f"a step must be an object, got {entry!r}")
            return checker.out
        if entry.get("step") != k:
            checker.bad(k, "format", f"step number {entry.get('step')!r}, expected {k}")
        try:
            t = read_state(entry.get("pose"), entry.get("objects"))
        except PlanFormatError as e:
            checker.bad(k, "format", str(e))
            return checker.out
        if not checker.check_state(k, t):
            return checker.out
        checker.step(k, s, t, entry.get("primitive"), entry.get("args"))
        s = t
    return checker.out


def check_plan_document(scene: Scene, document: Mapping[str, Any], *,
                        clearance: Any = 0, grip_gap: Any = None) -> list[Violation]:
    """`check_plan` on a `--plan-out` document (its `initial` and `plan`); checks the bound."""
    plan = document.get("plan")
    if not isinstance(plan, list):
        return [Violation(0, "format", "the document has no list `plan`")]
    out = check_plan(scene, document.get("initial"), plan, clearance=clearance,
                     grip_gap=grip_gap)
    if document.get("bound") != len(plan):
        out.insert(0, Violation(0, "format",
                                f"bound {document.get('bound')!r} but {len(plan)} steps"))
    return out


def _fmt(values: Sequence[Any]) -> str:
    return "(" + ", ".join(str(v) for v in values) + ")"
