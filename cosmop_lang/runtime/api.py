"""The runtime's entry points: `run_plan` executes a plan in simulation, `load_plan` reads one.

plan = load_plan("plan.json", scene)
result = run_plan(scene, plan.steps, humans=3, seed=7)
print(result.summary()); open("run.json", "w").write(result.to_json())
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import InputError
from ..scene.model import Scene
from .dwa import DWAConfig
from .log import RunResult
from .monitor import Monitor
from .people import CROWDS, SPEED_RANGE, PersonSpec, generate_people
from .plan import Plan, PlanStep, initial_state, load_plan, parse_plan, validate_steps
from .robot import RobotLimits, angle_between, resolve_limits
from .supervisor import Replanner, Supervisor, SupervisorConfig
from .world import ObjectState, World

__all__ = [
    "Plan",
    "PlanStep",
    "load_plan",
    "nominal_duration",
    "parse_plan",
    "retry_replanner",
    "run_plan",
]

#: a run may take this many times its plan's nominal duration (`nominal_duration`) ...
TIME_FACTOR = 20.0
#: ... but at least this long, s
MIN_TIME = 120.0


def nominal_duration(
    steps: Sequence[PlanStep], pose: tuple[float, float, float], limits: RobotLimits
) -> float:
    """How long the plan takes with nobody in the way: each leg at v_max, each change of
    heading at omega_max, each Pick Up and Leave one cycle (s)."""
    total, (x, y, heading) = 0.0, pose
    for s in steps:
        total += math.hypot(s.pose[0] - x, s.pose[1] - y) / limits.v_max
        total += angle_between(heading, s.pose[2]) / limits.omega_max
        total += limits.cycle if s.primitive in ("PickUp", "Leave") else 0.0
        x, y, heading = s.pose
    return total


def run_plan(
    scene: Scene,
    plan_steps: Sequence[PlanStep | Mapping[str, Any]],
    *,
    humans: int = 0,
    seed: int = 0,
    limits: Mapping[str, object] | None = None,
    replan: Replanner | None = None,
    max_time: float | None = None,
    people: Sequence[PersonSpec] = (),
    crowd: str = "reactive",
    speed_range: tuple[float, float] = SPEED_RANGE,
    plan_latency: float = 0.0,
    initial: Plan | None = None,
    config: SupervisorConfig | None = None,
    dwa: DWAConfig | None = None,
) -> RunResult:
    """Execute `plan_steps` in `scene` with the scene's people, `people`, and `humans` more
    generated from `seed`; deterministic: the same arguments give the same `RunResult`.

    `limits` overrides the robot limits (after the scene's `robot.limits`); `replan` is called
    when a step cannot complete (None: the run stops there); `initial` (a loaded `Plan`) gives
    the start state, else the scene's. `crowd` is how the generated people behave: "reactive"
    (social force) or "careless" (today's straight, random and crossing walkers, who ignore the
    robot), with speeds uniform in `speed_range`. `max_time` (s) ends the run, by default
    `TIME_FACTOR` times the plan's `nominal_duration` (at least `MIN_TIME`); `plan_latency` (s)
    is how long the world moves on, the robot braking, while each replan is being made. Raises
    `InputError` for bad limits or crowds, `PlanError` for steps that do not fit the scene.
    """
    if crowd not in CROWDS:
        raise InputError(f"unknown crowd {crowd!r}", hint="crowds: " + ", ".join(CROWDS))
    if not (math.isfinite(plan_latency) and plan_latency >= 0):
        raise InputError(f"the planning latency must be >= 0 s, not {plan_latency}")
    config = config or SupervisorConfig()
    lim = resolve_limits(scene.robot.limits, limits)
    if initial is not None:
        pose, objects = initial.initial_pose, dict(initial.initial_objects)
    else:
        pose, objects = initial_state(scene)
    steps = validate_steps(plan_steps, scene, pose, objects)
    if max_time is None:
        max_time = max(MIN_TIME, TIME_FACTOR * nominal_duration(steps, pose, lim))
    walkers = [PersonSpec.from_moving(m) for m in scene.moving] + list(people)
    walkers += list(
        generate_people(scene, humans, seed, behaviours=CROWDS[crowd], speed_range=speed_range)
    )
    rng = np.random.Generator(np.random.PCG64([seed, 1]))
    world = World(
        scene,
        lim,
        walkers,
        rng,
        door_margin=config.door_margin,
        pose=pose,
        objects={k: ObjectState(o.x, o.y, o.carried) for k, o in objects.items()},
    )
    monitor = Monitor(lim, float(scene.agent.l))
    supervisor = Supervisor(
        world,
        monitor,
        steps,
        config=config,
        dwa=dwa or DWAConfig(),
        replan=replan,
        max_time=max_time,
        plan_latency=plan_latency,
    )
    result = supervisor.run()
    result.seed = seed
    return result


def retry_replanner(
    current_state: Mapping[str, Any], scene_update: Mapping[str, Any]
) -> list[dict[str, Any]]:
    """A stand-in replanner: try the remaining steps again from where the robot is.

    A failed Push, PickUp or Leave must start from its planned pose, so a Go To back there
    (`current_state["start_pose"]`) goes first; steps are renumbered to stay consecutive.
    """
    remaining = [dict(s) for s in current_state["remaining"]]
    if remaining and remaining[0]["primitive"] != "GoTo":
        back = {
            "step": remaining[0]["step"],
            "primitive": "GoTo",
            "args": [],
            "pose": list(current_state["start_pose"]),
            "objects": {k: dict(v) for k, v in current_state["objects"].items()},
        }
        remaining.insert(0, back)
    first = remaining[0]["step"] if remaining else 1
    for k, s in enumerate(remaining):
        s["step"] = first + k
    return remaining
