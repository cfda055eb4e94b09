"""The runtime's entry points: `run_plan` executes a plan in simulation, `load_plan` reads one.

plan = load_plan("plan.json", scene)
result = run_plan(scene, plan.steps, humans=3, seed=7)
print(result.summary()); open("run.json", "w").write(result.to_json())
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..scene.model import Scene
from .dwa import DWAConfig
from .log import RunResult
from .monitor import Monitor
from .people import PersonSpec, generate_people
from .plan import Plan, PlanStep, initial_state, load_plan, parse_plan, validate_steps
from .robot import resolve_limits
from .supervisor import Replanner, Supervisor, SupervisorConfig
from .world import ObjectState, World

__all__ = ["Plan", "PlanStep", "load_plan", "parse_plan", "retry_replanner", "run_plan"]


def run_plan(
    scene: Scene,
    plan_steps: Sequence[PlanStep | Mapping[str, Any]],
    *,
    humans: int = 0,
    seed: int = 0,
    limits: Mapping[str, object] | None = None,
    replan: Replanner | None = None,
    max_time: float = 900.0,
    people: Sequence[PersonSpec] = (),
    initial: Plan | None = None,
    config: SupervisorConfig | None = None,
    dwa: DWAConfig | None = None,
) -> RunResult:
    """Execute `plan_steps` in `scene` with the scene's people, `people`, and `humans` more
    generated from `seed`; deterministic: the same arguments give the same `RunResult`.

    `limits` overrides the robot limits (after the scene's `robot.limits`); `replan` is called
    when a step cannot complete (None: the run stops there); `initial` (a loaded `Plan`) gives
    the start state, else the scene's. Raises `InputError` for bad limits, `PlanError` for steps
    that do not fit the scene.
    """
    config = config or SupervisorConfig()
    lim = resolve_limits(scene.robot.limits, limits)
    if initial is not None:
        pose, objects = initial.initial_pose, dict(initial.initial_objects)
    else:
        pose, objects = initial_state(scene)
    steps = validate_steps(plan_steps, scene, pose, objects)
    crowd = [PersonSpec.from_moving(m) for m in scene.moving] + list(people)
    crowd += list(generate_people(scene, humans, seed))
    rng = np.random.Generator(np.random.PCG64([seed, 1]))
    world = World(
        scene,
        lim,
        crowd,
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
