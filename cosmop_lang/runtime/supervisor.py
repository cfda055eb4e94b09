"""The motion-primitives supervisor: runs a plan's steps in order, and replans when one fails.

Each step gets its controller (DWA for Go To, the push controller, the gripper events), a
timeout, and an end check against its waypoint (within `pos_tol` mm and `heading_tol` deg). A
step fails when it times out, when a person stands on its waypoint for `block_time` seconds
(slower than `standing_speed` then; someone still moving is waited for, up to `block_patience`), or
when its event cannot happen; then the `replan(current_state, scene_update)` callback is asked
for new steps (the robot pose, the objects' states, the obstacles in the way) and the run goes
on with them. Every cycle is checked by the monitor and logged.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import PlanError
from .approach import ChainedController, Controller, goto_controller
from .dwa import DWAConfig, GoToController, standstill_margin
from .feasibility import flush_legs
from .geometry import rects_array, square_discs_distance, square_rects_distance
from .gripper import approach_offset, leave, pick_up
from .line import LineController
from .log import CycleRecord, ReplanRecord, RunResult, StepRecord
from .monitor import Monitor
from .plan import PlanStep, validate_steps
from .push import push_end
from .robot import Command, angle_between, brake_command
from .safety import stopping_envelope
from .world import ObjectState, World

#: below these speeds (mm/s, rad/s) within tolerance of its waypoint the robot is settling
SETTLED_V = 5.0
SETTLED_W = math.radians(1.0)
#: a person who moves less than this while on a waypoint is standing on it (mm)
STANDING_DRIFT = 300.0
#: a Push whose start heading is off by more than this turns on the spot first, deg
PUSH_TURN_FIRST = 10.0
#: a pushed door closes once the robot is this far beyond its stopping envelope from it, mm
DOOR_CLOSE_MARGIN = 200.0



@dataclass(frozen=True)
class NoPlan:
    """A replanner's answer that no plan exists from here, and why ("no plan avoids the person
    at (x, y)"): the run stops at once with that reason (None only says it gave up)."""

    reason: str


#: `replan(current_state, scene_update)` -> new steps (dicts as in a plan file, or `PlanStep`s),
#: `NoPlan(reason)`, or None to give up
Replanner = Callable[
    [dict[str, Any], dict[str, Any]], "Sequence[dict[str, Any] | PlanStep] | NoPlan | None"
]


@dataclass(frozen=True)
class SupervisorConfig:
    """Tolerances, timeouts and runtime geometry of the supervisor."""

    pos_tol: float = 50.0  #: a step must end this close to its waypoint, mm
    heading_tol: float = 5.0  #: and this close to the heading it needs, deg
    door_margin: float = 200.0  #: a door's opening is the robot's side plus this, mm
    substeps: int = 2  #: physics (and monitor) sub-steps per control cycle
    timeout_base: float = 60.0  #: every motion step may take this long, s ...
    timeout_factor: float = 8.0  #: ... plus this many times its length at v_max
    place_tol: float = 25.0  #: Leave puts an object on its planned spot if this far aside, mm
    event_timeout: float = 20.0  #: a PickUp/Leave may wait this long (for a person to move), s
    block_time: float = 5.0  #: a person on the waypoint this long blocks the step, s ...
    standing_speed: float = 100.0  #: ... if slower than this then (mm/s), else the robot waits
    block_patience: float = 15.0  #: ... for a person shuffling on it this long at most, s
    settle_time: float = 2.0  #: stopped within tolerance this long counts as arrived, s
    max_replans: int = 10
    blocking_radius: float = 1000.0  #: people this close to the robot are reported as blocking


class Supervisor:
    """Executes steps on a `World`, watched by a `Monitor`; `run()` returns the `RunResult`."""

    def __init__(
        self,
        world: World,
        monitor: Monitor,
        steps: Sequence[PlanStep],
        *,
        config: SupervisorConfig | None = None,
        dwa: DWAConfig | None = None,
        replan: Replanner | None = None,
        max_time: float = 900.0,
        plan_latency: float = 0.0,
    ) -> None:
        self.world, self.monitor = world, monitor
        self.cfg = config or SupervisorConfig()
        self.dwa = dwa or DWAConfig()
        self.queue = list(steps)
        #: every plan executed: the initial one, then each replan's, from when it began
        self.plans: list[dict[str, Any]] = [
            {"time": 0.0, "steps": [s.to_dict() for s in self.queue]}
        ]
        self.replan_fn = replan
        self.max_time = max_time
        self.plan_latency = plan_latency
        self.log: list[CycleRecord] = []
        self.records: list[StepRecord] = []
        self.replans: list[ReplanRecord] = []
        self.step_number = 0
        self._pushing = False
        # where each person was when they last moved STANDING_DRIFT away, and since when
        self._anchor = world.crowd.pos.copy()
        self._anchor_t = np.zeros(len(world.crowd.names))

    # -- the plan ---------------------------------------------------------------------------
    def run(self) -> RunResult:
        i, done, message = 0, 0, "all steps done"
        start_pose = self.world.robot.pose_deg()  # the planned pose the current step starts at
        while i < len(self.queue):
            if self.world.t >= self.max_time:
                message = f"out of time ({self.max_time:g} s)"
                break
            step = self.queue[i]
            nxt = self.queue[i + 1] if i + 1 < len(self.queue) else None
            self.step_number = step.step
            record = self._execute(step, nxt)
            if record.status != "done" and step.primitive == "GoTo":
                record = self._explain(record, step, start_pose)
            self.records.append(record)
            if record.status == "done":
                done, i, start_pose = done + 1, i + 1, step.pose
                continue
            if self.world.t >= self.max_time:
                message = f"out of time ({self.max_time:g} s) in step {step.step} ({step.primitive})"
                break
            new, why = self._replan(record, self.queue[i:], start_pose)
            if new is None:
                message = f"step {step.step} ({step.primitive}) {record.status}: {record.reason}"
                message += f"; {why}" if why else ""
                break
            self.queue, i, start_pose = new, 0, self.world.robot.pose_deg()
            self.plans.append({"time": self.world.t, "steps": [s.to_dict() for s in new]})
        w = self.world
        return RunResult(
            completed=i == len(self.queue) and w.t < self.max_time + 1e-9,
            steps_done=done,
            steps_total=done + len(self.queue) - i,
            sim_time=w.t,
            min_distance=self.monitor.min_distance,
            min_person_distance=self.monitor.min_person_distance,
            min_distance_moving=self.monitor.min_moving_distance,
            violations=list(self.monitor.violations),
            contacts=list(self.monitor.contacts),
            clamps=list(w.clamps),
            replans=self.replans,
            plans=self.plans,
            steps=self.records,
            log=self.log,
            people=[dict(vars(p)) for p in w.crowd.specs],
            V=w.crowd.max_speed,
            message=message if i < len(self.queue) else "all steps done",
        )

    def _explain(
        self, record: StepRecord, step: PlanStep, start: tuple[float, float, float]
    ) -> StepRecord:
        """Say so when a failed Go To leg runs flush along an object (see `feasibility`)."""
        objects = {k: ObjectState(o.x, o.y, o.carried) for k, o in self.world.objects.items()}
        flush = flush_legs(self.world.scene, [step], start, objects)
        if not flush:
            return record
        hint = (
            f"; the leg runs flush along {flush[0].obstacle} for {flush[0].length:.0f} mm, and "
            "passive safety allows no motion while touching: plan it with some clearance"
        )
        return dataclasses.replace(record, reason=record.reason + hint)

    def _replan(
        self, record: StepRecord, remaining: list[PlanStep], start_pose: tuple[float, float, float]
    ) -> tuple[list[PlanStep] | None, str]:
        """Ask the replanner for new steps: (steps, "") or (None, why not)."""
        if self.replan_fn is None:
            return None, ""
        if len(self.replans) >= self.cfg.max_replans:
            return None, f"no replans left ({self.cfg.max_replans} made)"
        w = self.world
        state = {
            "time": w.t,
            "pose": list(w.robot.pose_deg()),
            "objects": {
                k: {"x": o.x, "y": o.y, "carried": o.carried} for k, o in w.objects.items()
            },
            "step": record.step,
            "start_pose": list(start_pose),
            "remaining": [s.to_dict() for s in remaining],
        }
        blocking = self._blocking(remaining[0])
        update = {
            "reason": f"{record.status}: {record.reason}",
            "failed_step": remaining[0].to_dict(),
            "blocking": blocking,
        }
        asked_at, asked_pose = w.t, w.robot.pose_deg()
        raw = self.replan_fn(state, update)
        self._wait_for_plan()
        new: list[PlanStep] | None = None
        why = "the replanner found no plan" if raw is None else ""
        if isinstance(raw, NoPlan):
            why, raw = raw.reason, None
        if raw is not None:
            first = (
                raw[0].step
                if raw and isinstance(raw[0], PlanStep)
                else (raw[0].get("step", 1) if raw and isinstance(raw[0], dict) else 1)
            )
            objects = {k: ObjectState(o.x, o.y, o.carried) for k, o in w.objects.items()}
            try:
                new = list(
                    validate_steps(
                        raw,
                        w.scene,
                        w.robot.pose_deg(),
                        objects,
                        tolerance=self.cfg.pos_tol,
                        check_first_leg=False,
                        first_step=first
                        if isinstance(first, int) and not isinstance(first, bool)
                        else 1,
                    )
                )
            except PlanError as e:
                why = f"the replanner's steps do not fit: {e.message}"
        self.replans.append(
            ReplanRecord(
                asked_at,
                record.step,
                update["reason"],
                asked_pose,
                tuple(blocking),
                None if new is None else len(new),
                why,
            )
        )
        return new, why

    def _wait_for_plan(self) -> None:
        """The world moves on while the plan is made: `plan_latency` seconds of cycles in which
        the robot brakes (a fixed time, so that identical seeds still give identical logs)."""
        for _ in range(round(self.plan_latency / self.world.limits.cycle)):
            self._cycle(brake_command(self.world.robot, self.world.limits))

    def _blocking(self, step: PlanStep) -> list[dict[str, Any]]:
        """People on the step's waypoint (`on_waypoint`: within half the robot's side of its
        footprint there) or near the robot, with their speed now (mm/s), for the replanner."""
        w, c = self.world, self.world.crowd
        if not len(c.names):
            return []
        r = w.robot
        near_robot = square_discs_distance(r.x, r.y, r.theta, w.half, c.pos, c.radius)
        near_goal = square_discs_distance(
            step.pose[0], step.pose[1], math.radians(step.pose[2]), w.half, c.pos, c.radius
        )
        speeds = np.hypot(*c.velocities().T) if len(c.names) else np.zeros(0)
        # how far beyond a person's disc the Go To controller keeps its footprint
        keep = standstill_margin(c.max_speed, w.limits.cycle) + self.dwa.contact_margin
        out = []
        for j, name in enumerate(c.names):
            on_waypoint = bool(near_goal[j] <= w.half)
            if near_robot[j] <= self.cfg.blocking_radius or on_waypoint:
                out.append(
                    {
                        "name": name,
                        "x": float(c.pos[j, 0]),
                        "y": float(c.pos[j, 1]),
                        "radius": float(c.radius[j]),
                        "keep": float(keep),
                        "speed": float(speeds[j]),
                        "on_waypoint": on_waypoint,
                        # how long they have stayed within STANDING_DRIFT of one spot, s
                        "still_for": float(w.t - self._anchor_t[j]),
                    }
                )
        return out

    # -- one step ------------------------------------------------------------------------------
    def _execute(self, step: PlanStep, nxt: PlanStep | None) -> StepRecord:
        if step.primitive == "GoTo":
            return self._goto(step, nxt)
        if step.primitive == "Push":
            return self._push(step)
        if step.primitive == "Stay":  # the idle step of stdlib/cosmop_stay.cltl: one stopped cycle
            start_t = self.world.t
            self._cycle(brake_command(self.world.robot, self.world.limits))
            return self._record(step, start_t, "done", "", None)
        return self._grip(step)

    def _goto(self, step: PlanStep, nxt: PlanStep | None) -> StepRecord:
        w, lim = self.world, self.world.limits
        gx, gy = step.pose[0], step.pose[1]
        heading: float | None = None
        if nxt is not None and nxt.primitive in ("PickUp", "Leave"):
            heading = 0.0
            # the object's spot at that moment: where it lies, or where the plan puts it down
            name = nxt.args[0]
            spot = (step if nxt.primitive == "PickUp" else nxt).objects[name]
            plan_gap = spot.x - gx - w.half - w.object_sides[name] / 2
            gx -= approach_offset(plan_gap, lim.grip_gap)
        elif nxt is not None and nxt.primitive == "Push":
            heading = step.pose[2]
        ctrl = goto_controller(w, (gx, gy), heading, self.monitor.rho, self.dwa)
        length = math.hypot(gx - w.robot.x, gy - w.robot.y)
        timeout = self.cfg.timeout_base + self.cfg.timeout_factor * length / lim.v_max
        target = (gx, gy, heading)
        return self._drive(step, ctrl, target, timeout)

    def _push(self, step: PlanStep) -> StepRecord:
        w, lim = self.world, self.world.limits
        door = next(d for d in w.scene.doors if d.name == step.args[0])
        end = push_end(door, (w.robot.x, w.robot.y), self.cfg.pos_tol)
        start_t = w.t
        if end is None:
            return self._record(
                step, start_t, "failed", f"the robot is not at a pose of {door.name}", None
            )
        p1 = (float(door.q1[0]), float(door.q1[1]))
        start = p1 if end != p1 else (float(door.q2[0]), float(door.q2[1]))
        line = LineController(start, end, lim, w.half, self.monitor.rho)
        heading = math.degrees(line.psi)
        ctrl: Controller = line
        if angle_between(math.degrees(w.robot.theta), heading) > PUSH_TURN_FIRST:
            # a Push right after a Push back through the same door (plans may do that) starts
            # facing the wrong way: turn on the spot first, as a Go To ends, rather than loop
            turn = GoToController((w.robot.x, w.robot.y), line.psi, lim, w.half,
                                  self.monitor.rho, self.dwa)
            ctrl = ChainedController([turn, line])
        length = math.hypot(end[0] - w.robot.x, end[1] - w.robot.y)
        timeout = self.cfg.timeout_base + self.cfg.timeout_factor * length / lim.v_max
        w.open_door, self._pushing = door.name, True
        try:
            return self._drive(step, ctrl, (end[0], end[1], heading), timeout)
        finally:
            self._pushing = False
            self._close_door_behind()

    def _drive(
        self,
        step: PlanStep,
        ctrl: Controller,
        target: tuple[float, float, float | None],
        timeout: float,
    ) -> StepRecord:
        """Cycle the controller until it arrives, the step times out, or the goal is blocked."""
        w, cfg = self.world, self.cfg
        start_t = w.t
        occupants: dict[int, tuple[float, float, float]] = {}
        settled_since: float | None = None
        goal_theta = math.radians(target[2]) if target[2] is not None else None
        while True:
            if ctrl.arrived:
                return self._finish(step, start_t, target)
            if w.t - start_t >= timeout or w.t >= self.max_time:
                return self._record(
                    step, start_t, "timeout", f"not there after {w.t - start_t:.0f} s", target
                )
            standing = self._standing_on(target[0], target[1], goal_theta, occupants)
            if standing is not None:
                return self._record(
                    step, start_t, "blocked", f"{standing} stands on the waypoint", target
                )
            r = w.robot
            if abs(r.v) <= SETTLED_V and abs(r.omega) <= SETTLED_W and self._within(target):
                # creeping within tolerance: an object right at the waypoint may keep the
                # controller from ever getting closer; after a while that is close enough
                settled_since = w.t if settled_since is None else settled_since
                if w.t - settled_since >= cfg.settle_time:
                    while not w.robot.stopped:
                        self._cycle(brake_command(w.robot, w.limits))
                    return self._finish(step, start_t, target)
            else:
                settled_since = None
            self._cycle(ctrl.command(w.robot, w.perceive()))

    def _grip(self, step: PlanStep) -> StepRecord:
        w, cfg = self.world, self.cfg
        start_t = w.t
        name = step.args[0]
        while True:
            if step.primitive == "PickUp":
                why = pick_up(w, name, cfg.pos_tol, cfg.heading_tol)
                transient = False
            else:
                planned = step.objects[name]
                why = leave(w, name, (planned.x, planned.y), cfg.place_tol)
                transient = why is not None and why.startswith("a person")
            # the event takes one (stopped) cycle, then the next step starts
            self._cycle(brake_command(w.robot, w.limits))
            if why is None:
                return self._record(step, start_t, "done", "", None)
            if not transient:
                return self._record(step, start_t, "failed", why, None)
            if w.t - start_t >= cfg.event_timeout or w.t >= self.max_time:
                return self._record(step, start_t, "timeout", why, None)

    # -- helpers ---------------------------------------------------------------------------------
    def _cycle(self, cmd: Command) -> None:
        w = self.world
        r = w.robot
        cmd = w.clamp(cmd)
        self.log.append(
            CycleRecord(
                t=w.t,
                step=self.step_number,
                pose=r.pose_deg(),
                v=r.v,
                omega=math.degrees(r.omega),
                people=tuple((float(p[0]), float(p[1])) for p in w.crowd.pos),
                objects=tuple((k, o.x, o.y, o.carried) for k, o in w.objects.items()),
                braking=cmd.braking,
                command=(cmd.v, math.degrees(cmd.omega)),
            )
        )
        self.monitor.check_command(w, cmd)
        w.step(cmd, self.cfg.substeps, self.monitor.observe)
        if len(w.crowd.names):
            moved = np.hypot(*(w.crowd.pos - self._anchor).T) > STANDING_DRIFT
            self._anchor[moved] = w.crowd.pos[moved]
            self._anchor_t[moved] = w.t
        if w.open_door is not None and not self._pushing:
            self._close_door_behind()

    def _close_door_behind(self) -> None:
        """Close the pushed door once the robot is well clear of it: beyond its stopping
        envelope and a margin, so that the door's panels never appear inside that envelope."""
        w = self.world
        r = w.robot
        closed = rects_array([rect for _, rect in w.walls[None]])
        need = DOOR_CLOSE_MARGIN + stopping_envelope(r.v, r.omega, 0.0, w.limits, self.monitor.rho)
        if not len(closed) or square_rects_distance(r.x, r.y, r.theta, w.half, closed).min() > need:
            w.open_door = None

    def _standing_on(
        self,
        x: float,
        y: float,
        theta: float | None,
        occupants: dict[int, tuple[float, float, float]],
    ) -> str | None:
        """The name of a person who has stood on the waypoint's footprint for `block_time`
        (moving less than `STANDING_DRIFT`) and is slower than `standing_speed` now, or for
        `block_patience` at any speed, else None; `occupants` tracks since when and where."""
        w, c = self.world, self.world.crowd
        if not len(c.names):
            return None
        th = w.robot.theta if theta is None else theta
        on = square_discs_distance(x, y, th, w.half, c.pos, c.radius) <= 0
        speeds = np.hypot(*c.velocities().T)
        for j in range(len(c.names)):
            px, py = float(c.pos[j, 0]), float(c.pos[j, 1])
            if not on[j]:
                occupants.pop(j, None)
                continue
            t0, x0, y0 = occupants.setdefault(j, (w.t, px, py))
            if math.hypot(px - x0, py - y0) > STANDING_DRIFT:
                occupants[j] = (w.t, px, py)  # walking through, not standing: start again
            elif w.t - t0 >= self.cfg.block_patience or (
                w.t - t0 >= self.cfg.block_time and speeds[j] < self.cfg.standing_speed
            ):
                # someone still moving may be on their way off (reactive people give way):
                # replanning would only give the same plan back; wait, up to block_patience
                return c.names[j]
        return None

    def _errors(self, target: tuple[float, float, float | None]) -> tuple[float, float]:
        r = self.world.robot
        err_mm = math.hypot(r.x - target[0], r.y - target[1])
        err_deg = 0.0
        if target[2] is not None:
            err_deg = angle_between(math.degrees(r.theta), target[2])
        return err_mm, err_deg

    def _within(self, target: tuple[float, float, float | None]) -> bool:
        err_mm, err_deg = self._errors(target)
        return err_mm <= self.cfg.pos_tol and err_deg <= self.cfg.heading_tol

    def _finish(
        self, step: PlanStep, start_t: float, target: tuple[float, float, float | None]
    ) -> StepRecord:
        if self._within(target):
            return self._record(step, start_t, "done", "", target)
        err_mm, err_deg = self._errors(target)
        return self._record(
            step,
            start_t,
            "failed",
            f"ended {err_mm:.0f} mm / {err_deg:.1f} deg off its waypoint",
            target,
        )

    def _record(
        self,
        step: PlanStep,
        start_t: float,
        status: str,
        reason: str,
        target: tuple[float, float, float | None] | None,
    ) -> StepRecord:
        err_mm, err_deg = self._errors(target) if target is not None else (0.0, 0.0)
        return StepRecord(
            step=step.step,
            primitive=step.primitive,
            args=step.args,
            start=start_t,
            end=self.world.t,
            status=status,
            reason=reason,
            pose=self.world.robot.pose_deg(),
            target=None
            if target is None
            else (target[0], target[1], math.nan if target[2] is None else target[2]),
            error_mm=err_mm,
            error_deg=err_deg,
        )
