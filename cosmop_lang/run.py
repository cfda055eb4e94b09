"""`cosmopc run`: solve (or load) a plan, execute it in the runtime, replan with the compiler.

The receding horizon of the paper (§V, last paragraph): when a step cannot complete, the
supervisor hands over what it sees; `CompilerReplanner` writes that into the scene (the robot's
pose and the objects' states as the start, each blocking person as a square obstacle) and
solves the same specification again from there with the same compiler.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from .errors import CosmopError
from .ir.constraints import Program
from .passes.load import load_program, resolve_bound
from .pipeline.request import SolveRequest
from .pipeline.solve import solve
from .runtime.supervisor import NoPlan
from .scene.model import Obstacle, Robot, Scene
from .source import Source
from .wording import counted

#: the library constants the runtime plans with when the user gives none. The paper's 0 lets
#: plans touch walls and objects, where passive safety lets the robot not move at all. 100 mm
#: lets a 400 mm robot turn on the spot at every Go To waypoint, in a corner too: its corners
#: sweep 200(sqrt 2 - 1) = 83 mm beyond its sides, and the DWA stops a few mm off a waypoint
#: and keeps 5 mm (`DWAConfig.stall_margin`). With 40 mm, plans put waypoints in corners and
#: against walls where the robot can neither turn nor drive away.
RUN_CONSTS = {"clearance": Fraction(100)}


#: people slower than this (mm/s) are standing, and the replanner takes them for obstacles
STANDING_SPEED = 100.0
#: a person standing this long (s) within 300 mm of one spot is parked: if no plan avoids them,
#: there is none (the supervisor's `still_for`)
PARKED_TIME = 15.0
#: how far the replanner may move the start state off the robot's measured pose, so that the
#: library's Go To can leave it (mm; the supervisor accepts a step's start within 50 mm)
START_SNAP = 50


@dataclass(frozen=True)
class Start:
    """Where a replan starts: the pose given to the compiler, and whether the robot must first
    drive back there (a Go To the compiler did not plan, along the leg it came by)."""

    pose: tuple[Fraction, Fraction, Fraction]
    how: str  #: "measured", "snapped" (within START_SNAP) or "back" (to the step's start)


class CompilerReplanner:
    """Solves the spec again from the runtime's current state (see the module docstring).

    A walking person is no wall: taken for one where they are, they may close the only way out
    of a room (a person by a door makes every plan unsat), and they walk on anyway. So only the
    blocking people who stand still (slower than `STANDING_SPEED`) become square obstacles,
    and if that leaves no plan, the scene is solved without them (the robot waits for them, or
    the next replan sees them again); people on the robot itself are never obstacles (no Go To
    could leave). The start is the measured pose when the library's Go To can leave it, else
    the nearest pose within `START_SNAP` mm that it can, else the failed step's start, driven
    back to first. `log` records every attempt.
    """

    def __init__(self, spec: Source, scene: Scene, consts: dict[str, Fraction], bound: int,
                 backend: str | None, timeout: float | None) -> None:
        self.spec = spec
        self.scene = scene
        self.consts = consts
        self.bound = bound
        self.backend = backend
        self.timeout = timeout
        self.log: list[dict[str, Any]] = []
        #: the `--semantics` the run was given (None: the spec's own)
        self.semantics: str | None = None
        #: the turns of the loop a lasso's run makes (`--loops`), and the first plan's loop:
        #: (its prefix's steps, its loop's steps), None for a plan without one
        self.loops = 2
        self.lasso: tuple[int, int] | None = None
        self._clearance: Fraction | None = None
        self._tried: set[tuple[Any, ...]] = set()  # the plans tried so far (`plan_signature`)

    # -- the scene as the robot sees it -------------------------------------------------------
    def scene_now(self, state: dict[str, Any], update: dict[str, Any],
                  start: Start | None = None) -> Scene:
        """The scene with the objects' states now, the blocking people as square obstacles and
        the robot at `start` (by default its measured pose, rounded to the millimetre)."""
        pose = (start or self.measured(state)).pose
        robot = Robot(pose, dict(self.scene.robot.limits))
        objects = []
        for obj in self.scene.objects:
            now = state["objects"].get(obj.name, {})
            at = (Fraction(round(now.get("x", obj.at[0]))), Fraction(round(now.get("y", obj.at[1]))))
            objects.append(dataclasses.replace(obj, at=at, carried=bool(now.get("carried", False))))
        blocks = [person_obstacle(f"person_{i}", p)
                  for i, p in enumerate(update.get("blocking", []))]
        return dataclasses.replace(self.scene, robot=robot, objects=tuple(objects),
                                   obstacles=self.scene.obstacles + tuple(blocks))

    @staticmethod
    def measured(state: dict[str, Any]) -> Start:
        x, y, heading = state["pose"]
        return Start((Fraction(round(x)), Fraction(round(y)), Fraction(round(heading) % 360)),
                     "measured")

    def start_for(self, scene: Scene, state: dict[str, Any], margin: Fraction) -> Start | None:
        """The start state for `scene` (see the class docstring), or None."""
        here = self.measured(state)
        x, y, heading = here.pose
        if goto_can_leave(scene, x, y, margin):
            return here
        xs, ys = {x}, {y}  # the nearest free point lies on edges of the boxes Go To avoids
        for xmin, xmax, ymin, ymax in goto_boxes(scene, margin):
            xs.update((math.floor(xmin), math.ceil(xmax)))
            ys.update((math.floor(ymin), math.ceil(ymax)))
        near = sorted((float((cx - x) ** 2 + (cy - y) ** 2), cx, cy) for cx in xs for cy in ys
                      if abs(cx - x) <= START_SNAP and abs(cy - y) <= START_SNAP)
        for d2, cx, cy in near:
            if d2 <= START_SNAP**2 and goto_can_leave(scene, cx, cy, margin):
                return Start((Fraction(cx), Fraction(cy), heading), "snapped")
        sx, sy, sh = state.get("start_pose", state["pose"])
        back = (Fraction(round(sx)), Fraction(round(sy)), Fraction(sh).limit_denominator(1000) % 360)
        if goto_can_leave(scene, back[0], back[1], margin):
            return Start(back, "back")
        return None

    # -- replanning ----------------------------------------------------------------------------
    def __call__(self, state: dict[str, Any], update: dict[str, Any]
                 ) -> list[dict[str, Any]] | NoPlan | None:
        """New steps from the robot's state; `NoPlan` when a step was blocked and the `parked`
        people leave no plan, or when, with parked people about, the solver comes back with a
        plan already tried (it would fail the same way)."""
        low = max(0, len(state.get("remaining", [])) - 2)
        high = max(low, self.bound) + 8
        try:
            margin = self.clearance()
        except CosmopError as e:
            self.log.append({"status": "error", "message": e.message})
            return None
        self._tried.add(plan_signature(state.get("remaining", [])))
        for tier, people in self.obstacle_tiers(state, update, margin):
            entry: dict[str, Any] = {"obstacles": tier, "people": [p.get("name") for p in people]}
            self.log.append(entry)
            try:
                scene = self.scene_now(state, dict(update, blocking=people))
                start = self.start_for(scene, state, margin)
                if start is None:
                    entry["status"] = "no start"
                    continue
                entry["start"] = start.how
                scene = self.scene_now(state, dict(update, blocking=people), start)
                program = load_program(self.spec, scene, self.consts, semantics=self.semantics)
                outcome = solve(program, SolveRequest(search=(low, high), backend=self.backend,
                                                      timeout=self.timeout))
            except CosmopError as e:
                entry.update(status="error", message=e.message)
                return None
            entry.update(status=outcome.status, bound=outcome.bound)
            if outcome.status == "unknown":
                return None  # a timeout: trying smaller problems would only take longer
            if outcome.plan is None and blocked(update) and parked(people):
                return NoPlan(no_plan_avoids(parked(people), update))
            if outcome.plan is not None:
                steps = [dict(s) for s in outcome.plan]
                if outcome.loop is not None:  # a lasso from here: the turns left, at least one
                    from .runtime.plan import unrolled_steps

                    entry["loop"] = outcome.loop
                    steps = unrolled_steps(steps, outcome.loop,
                                           self.turns_left(state.get("step", 1)))
                if start.how == "back":
                    steps.insert(0, {"primitive": "GoTo", "args": [],
                                     "pose": [float(v) for v in start.pose],
                                     "objects": {k: dict(v) for k, v in state["objects"].items()}})
                first = state.get("step", 1)
                for k, s in enumerate(steps):
                    s["step"] = first + k
                signature = plan_signature(steps)
                stuck = parked(update.get("blocking", []))
                if signature in self._tried and stuck:
                    entry["status"] = "already tried"
                    return NoPlan(no_plan_avoids(stuck, update))
                self._tried.add(signature)
                return steps
        return None

    def turns_left(self, step: int) -> int:
        """How many turns of a replanned lasso's loop the run still owes at `step`: the
        `--loops` asked less those the first plan's loop completed (`lasso`), at least 1."""
        if self.lasso is None:
            return self.loops
        prefix, length = self.lasso
        done = max(0, step - 1 - prefix) // max(1, length)
        return max(1, self.loops - done)

    def clearance(self) -> Fraction:
        """The library's `clearance` this run plans with (0 for a spec without one)."""
        if self._clearance is None:
            program = load_program(self.spec, self.scene, self.consts, semantics=self.semantics)
            self._clearance = library_constant(program, "clearance", Fraction(0))
        return self._clearance

    def obstacle_tiers(self, state: dict[str, Any], update: dict[str, Any], margin: Fraction
                       ) -> list[tuple[str, list[dict[str, Any]]]]:
        """(name, people taken as obstacles) in the order they are tried, without repeats."""
        import numpy as np

        from .runtime.geometry import square_discs_distance

        x, y, heading = state["pose"]
        half = float(self.scene.agent.l) / 2

        def on_robot(p: dict[str, Any]) -> bool:  # the exact footprint: touching or overlapping
            d = square_discs_distance(x, y, math.radians(heading), half,
                                      np.array([[p["x"], p["y"]]]), np.array([p["radius"]]))
            return bool(d[0] <= 0)

        standing = [p for p in update.get("blocking", [])
                    if p.get("speed", 0.0) < STANDING_SPEED and not on_robot(p)]
        return [("standing people", standing), ("none", [])] if standing else [("none", [])]


def run_marks(result: Any) -> dict[str, list[tuple[float, float, float]]]:
    """Where the robot was at each contact, violation and replan of a `RunResult` (for the
    run's picture)."""
    import bisect

    times = [c.t for c in result.log]

    def at(t: float) -> tuple[float, float, float]:
        return result.log[max(0, bisect.bisect_right(times, t) - 1)].pose

    if not times:
        return {}
    return {"contact": [at(c.start) for c in result.contacts],
            "violation": [at(v.time) for v in result.violations],
            "replan": [tuple(r.pose) for r in result.replans]}


def plan_signature(steps: list[dict[str, Any]]) -> tuple[Any, ...]:
    """What makes two plans the same plan: their primitives, arguments and poses (to the mm)."""
    def pose(s: dict[str, Any]) -> tuple[int, ...]:
        return tuple(round(float(Fraction(v) if isinstance(v, str) else v)) for v in s["pose"])

    return tuple((s.get("primitive"), tuple(s.get("args", ())), pose(s)) for s in steps
                 if "pose" in s)


def parked(people: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The people who stand still for good, as far as the robot can tell: slower than
    `STANDING_SPEED` now and within 300 mm of one spot for `PARKED_TIME` (a person who only
    lingers, or is jostled in a crowd, walks on: the robot may wait and try again)."""
    return [p for p in people if p.get("speed", 0.0) < STANDING_SPEED
            and p.get("still_for", math.inf) >= PARKED_TIME]


def blocked(update: dict[str, Any]) -> bool:
    """Whether the step failed because a person stood on its waypoint (not a timeout, where the
    people the robot waited for may just have been slow at that moment)."""
    return str(update.get("reason", "")).startswith("blocked")


def no_plan_avoids(people: list[dict[str, Any]], update: dict[str, Any]) -> str:
    """"no plan avoids the person at (x, y)": the blocking person nearest the failed step's
    waypoint (standing people first), or a plain sentence when nobody blocks."""
    if not people:
        return "the replanner found only a plan already tried"
    goal = update.get("failed_step", {}).get("pose", [0.0, 0.0])
    standing = [p for p in people if p.get("speed", 0.0) < STANDING_SPEED] or people
    p = min(standing, key=lambda p: math.hypot(p["x"] - goal[0], p["y"] - goal[1]))
    return f"no plan avoids the person at ({p['x']:.0f}, {p['y']:.0f})"


def person_obstacle(name: str, person: dict[str, Any]) -> Obstacle:
    """A person (x, y, radius, as the supervisor reports them) as the square around their disc
    grown by `keep`, the distance the Go To controller keeps from people (beyond the plan's
    clearance, which a waypoint may use up: the robot would stall short of it)."""
    px, py = person["x"], person["y"]
    r = person["radius"] + person.get("keep", 0.0)
    return Obstacle(name, (Fraction(math.floor(px - r)), Fraction(math.floor(py - r))),
                    (Fraction(math.ceil(px + r)), Fraction(math.ceil(py + r))))


def too_little_clearance(plan_path: Path, consts: dict[str, Fraction],
                         declared: dict[str, Fraction | None]) -> str | None:
    """Why a plan file must be solved again for this run (None: it need not): it was solved
    with a smaller `clearance` than the run plans with."""
    from .model.planfile import read_plan_document

    needed = consts.get("clearance")
    if needed is None:
        return None
    recorded = read_plan_document(plan_path).get("consts", {})
    have = Fraction(str(recorded["clearance"])) if "clearance" in recorded else \
        declared.get("clearance")
    if have is None or have >= needed:
        return None
    return (f"note: {plan_path} was solved with clearance {have} mm, and passive safety lets "
            f"a robot touching a wall or an object not move at all: solving it again with "
            f"--const clearance={needed} (give --const clearance=N to choose)")


def library_constant(program: Program, name: str, default: Fraction) -> Fraction:
    """The value of a declared numeric constant (after --const overrides), else `default`."""
    value = program.constants.get(name)
    return default if value is None else value


def goto_boxes(scene: Scene, margin: Fraction) -> list[tuple[Fraction, Fraction, Fraction, Fraction]]:
    """The open boxes (xmin, xmax, ymin, ymax) the robot's centre must stay out of for the
    library's Go To (cosmop.cltl): every obstacle grown by half the robot's side plus `margin`
    (the `clearance`), every object not carried by half the sum of the sides plus `margin`."""
    half = scene.agent.l / 2
    boxes = [(o.xmin - half - margin, o.xmax + half + margin,
              o.ymin - half - margin, o.ymax + half + margin) for o in scene.obstacles]
    for b in scene.objects:
        if not b.carried:
            m = (b.l + scene.agent.l) / 2 + margin
            boxes.append((b.at[0] - m, b.at[0] + m, b.at[1] - m, b.at[1] + m))
    return boxes


def goto_can_leave(scene: Scene, x: Fraction | int, y: Fraction | int, margin: Fraction) -> bool:
    """Whether the library's Go To may start at (x, y): its box, the point itself, is outside
    every one of `goto_boxes` (on an edge is allowed: the library's margins are `<=`)."""
    return all(x <= x0 or x >= x1 or y <= y0 or y >= y1
               for x0, x1, y0, y1 in goto_boxes(scene, margin))


def standing_distance_line(overall: float, moving: float) -> str | None:
    """What the summary says of the least distance over the whole run, stops included, when it
    is below the least distance while moving (the summary's own figure): people may walk into
    a robot that stands still, which passive safety allows."""
    if not math.isfinite(overall) or overall >= moving:
        return None
    if overall < 0:
        return (f"people walked into the robot while it stood still (by up to {-overall:.1f} "
                "mm), which passive safety allows: it asks only that the robot not move into "
                "anyone")
    return (f"people came within {overall:.1f} mm of the robot while it stood still, which "
            "passive safety allows")


def run_command(spec: Source, scene: Scene, *, plan_path: Path | None, consts: dict[str, Fraction],
                bound: int | None, backend: str | None, timeout: float | None, humans: int,
                seed: int, limits: dict[str, str], log_path: Path | None,
                plot_path: Path | None, animate_path: Path | None, replan: bool = True,
                declared: dict[str, Fraction | None] | None = None,
                search: tuple[int, int] | None = None, max_terms: int | None = None,
                crowd: str = "reactive",
                max_time: float | None = None, plan_latency: float = 0.0, loops: int = 2,
                semantics: str | None = None) -> tuple[int, str, dict[str, Any]]:
    """The whole `run`: returns (exit code, summary text, the summary as a JSON document).

    `declared` holds the constants as the user's spec and `--const`s set them (before the
    run's own `RUN_CONSTS`): a plan file solved with less clearance than the run plans with is
    solved again, at its bound, with the run's (and the summary says so). With `search`
    (`--bound auto`), the plan is solved at the smallest bound in that range with one.
    `crowd`, `max_time` and `plan_latency` go to `run_plan`. A lasso's plan (infinite
    semantics) runs its prefix, then its loop `loops` times, and is complete after that."""
    from . import exitcodes
    from .runtime import load_plan, run_plan
    from .runtime.logfile import check_log_path, write_log

    if log_path is not None:
        check_log_path(log_path)  # before solving and running: both may take minutes
    from .errors import UsageError
    from .runtime.people import CROWDS

    if max_time is not None and not (math.isfinite(max_time) and max_time > 0):
        raise UsageError(f"--max-time must be a positive number of seconds, not {max_time:g}")
    if not (math.isfinite(plan_latency) and plan_latency >= 0):
        raise UsageError(f"--plan-latency must be >= 0 seconds, not {plan_latency:g}")
    if crowd not in CROWDS:
        raise UsageError(f"--people must be one of {', '.join(CROWDS)}, not {crowd!r}")
    if loops < 1:
        raise UsageError(f"--loops must be 1 or more, not {loops}")
    program: Program = load_program(spec, scene, consts, semantics=semantics)
    initial = None
    notes: list[str] = []
    if plan_path is not None:
        plan = load_plan(plan_path, scene)
        short = too_little_clearance(plan_path, consts, declared or {})
        if short is None:
            steps: list[Any] = list(plan.steps)
            initial = plan
            K = plan.bound if plan.loop is not None else len(steps)
            loop = plan.loop
        else:
            notes.append(short)
            bound = plan.bound
            plan_path = None
    if plan_path is None:
        extra: dict[str, Any] = {} if max_terms is None else {"max_terms": max_terms}
        if search is not None and bound is None:
            outcome = solve(program, SolveRequest(search=search, backend=backend,
                                                  timeout=timeout, **extra))
            K = outcome.bound if outcome.bound is not None else search[1]
        else:
            K = resolve_bound(program, bound)
            outcome = solve(program, SolveRequest(bound=K, backend=backend, timeout=timeout,
                                                  **extra))
        if outcome.plan is None:
            if outcome.status == "sat":
                return exitcodes.INPUT_ERROR, "the spec has no primitives: no plan to run", \
                    {"status": "no plan", "exit_code": exitcodes.INPUT_ERROR, "notes": notes}
            within = (f"bound {K}" if search is None or bound is not None
                      else f"any bound in {search[0]}..{search[1]}")
            return outcome.exit_code, f"{outcome.status}: no plan within {within}; nothing to run", \
                {"status": outcome.status, "exit_code": outcome.exit_code, "bound": K,
                 "notes": notes}
        steps = list(outcome.plan)
        loop = outcome.loop
    if loop is not None:
        from .runtime.plan import unrolled_steps

        prefix = f"steps 1..{loop} once, then " if loop > 0 else ""
        notes.append(f"a lasso: {prefix}the loop (steps {loop + 1}..{len(steps)}) {loops} times")
        lasso = (loop, len(steps) - loop)
        steps = unrolled_steps(steps, loop, loops)
    else:
        lasso = None
    replanner = CompilerReplanner(spec, scene, consts, K, backend, timeout) if replan else None
    if replanner is not None:
        replanner.semantics, replanner.loops, replanner.lasso = semantics, loops, lasso
    result = run_plan(scene, steps, humans=humans, seed=seed, limits=limits, replan=replanner,
                      initial=initial, crowd=crowd, max_time=max_time, plan_latency=plan_latency)
    if log_path is not None:
        write_log(log_path, scene, result)
    if plot_path is not None:
        from .report.plot import plot_run

        tracks: dict[str, list[tuple[float, float]]] = {}
        names = [p.get("name", f"h{i}") for i, p in enumerate(result.people)]
        for cycle in result.log:
            for i, pos in enumerate(cycle.people):
                tracks.setdefault(names[i] if i < len(names) else f"h{i}", []).append(pos)
        plot_run(scene, [c.pose for c in result.log], tracks, plot_path, run_marks(result))
    if animate_path is not None:
        from .runtime import animate_run

        animate_run(scene, result, animate_path)
    lines = notes + [result.summary()]
    lines.append(f"least distance to any obstacle while the robot moved: "
                 f"{result.min_distance_moving:.1f} mm")
    if result.contacts:
        lines.append(f"people walked into the stopped robot {counted(len(result.contacts), 'time')} "
                     f"({result.contact_time:.1f} s in all): allowed by passive safety")
    else:
        standing = standing_distance_line(result.min_distance, result.min_distance_moving)
        if standing:
            lines.append(standing)
    for v in result.violations[:10]:
        lines.append(f"safety violation: {v}")
    if result.message:
        lines.append(result.message)
    for what, path in (("the run's picture", plot_path), ("the animation", animate_path),
                       ("the cycle-by-cycle log", log_path)):
        if path is not None:
            lines.append(f"wrote {what}: {path}")
    code = exitcodes.SUCCESS if result.completed and result.safe else exitcodes.RUN_FAILED
    document = {"status": "completed" if result.completed else "not completed",
                "exit_code": code, "steps_done": result.steps_done,
                "steps_total": result.steps_total, **result.counts(),
                "message": result.message, "notes": notes,
                "wrote": {what: str(path) for what, path in (("plot", plot_path),
                          ("animation", animate_path), ("log", log_path)) if path is not None}}
    return code, "\n".join(lines), document
