"""The Clean Up scene of the paper's Example 1, built in code, and a hand-made plan for it.

`steps_from_actions` turns a short list of actions into plan steps by the global layer's
semantics (Push ends on the other door pose, PickUp/Leave keep the robot still, Leave puts the
object (b.l + a.l)/2 ahead), so tests and examples need not spell out every object state.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction as F

from ..scene.model import Agent, Door, Object, Obstacle, Robot, Scene, Workspace
from .plan import PlanStep, initial_state
from .world import ObjectState

#: one action: ("GoTo", (x, y, heading)) or ("Push" | "PickUp" | "Leave", name)
Action = tuple[str, object]


def clean_up_scene() -> Scene:
    """Example 1: a 5 m square workspace, two walls, doors d1-d3, objects b1 and b2."""

    def p(x: int, y: int) -> tuple[F, F]:
        return (F(x), F(y))

    def q(x: int, y: int, h: int) -> tuple[F, F, F]:
        return (F(x), F(y), F(h))

    return Scene(
        workspace=Workspace(F(0), F(0), F(5000)),
        agent=Agent(F(400)),
        robot=Robot(q(-2000, 0, 0)),
        obstacles=(
            Obstacle("o1", p(-1500, -2500), p(-1500, 2500)),
            Obstacle("o2", p(-1500, 0), p(2500, 0)),
        ),
        doors=(
            Door("d1", q(-2000, -500, 0), q(-1000, -500, 180)),
            Door("d2", q(-2000, 1000, 0), q(-1000, 1000, 180)),
            Door("d3", q(-1000, 500, 270), q(-1000, -500, 90)),
        ),
        objects=(Object("b1", F(100), p(1900, -1000)), Object("b2", F(100), p(2000, -1000))),
        name="clean-up (Example 1)",
    )


#: through d1, fetch b1 to the temporary area, fetch b2 through d3 to the upper room
CLEAN_UP_ACTIONS: tuple[Action, ...] = (
    ("GoTo", (-2000, -500, 0)),
    ("Push", "d1"),
    ("GoTo", (1650, -1000, 0)),
    ("PickUp", "b1"),
    ("GoTo", (-900, -1750, 0)),
    ("Leave", "b1"),
    ("GoTo", (-1000, -1200, 0)),
    ("GoTo", (1750, -1000, 0)),
    ("PickUp", "b2"),
    ("GoTo", (-1000, -500, 90)),
    ("Push", "d3"),
    ("GoTo", (1500, 1000, 0)),
    ("Leave", "b2"),
)


def steps_from_actions(scene: Scene, actions: Sequence[Action]) -> list[PlanStep]:
    """Plan steps for `actions` from the scene's initial state."""
    pose, objects = initial_state(scene)
    doors = {d.name: d for d in scene.doors}
    sides = {b.name: float(b.l) for b in scene.objects}
    agent = float(scene.agent.l)
    steps = []
    for k, (prim, arg) in enumerate(actions, start=1):
        objects = {n: ObjectState(o.x, o.y, o.carried) for n, o in objects.items()}
        args: tuple[str, ...] = ()
        if prim == "GoTo":
            x, y, h = arg  # type: ignore[misc]
            pose = (float(x), float(y), float(h))
        elif prim == "Push":
            d = doors[str(arg)]
            q1, q2 = [tuple(float(v) for v in q) for q in (d.q1, d.q2)]
            end = q2 if (pose[0], pose[1]) == (q1[0], q1[1]) else q1
            pose, args = (end[0], end[1], pose[2]), (str(arg),)
        elif prim == "PickUp":
            objects[str(arg)].carried, args = True, (str(arg),)
        elif prim == "Leave":
            o = objects[str(arg)]
            o.carried, o.x, o.y = False, pose[0] + (sides[str(arg)] + agent) / 2, pose[1]
            args = (str(arg),)
        steps.append(PlanStep(k, prim, args, pose, objects))
    return steps


def clean_up_plan() -> list[PlanStep]:
    """The hand-made Clean Up plan (`CLEAN_UP_ACTIONS`) as steps."""
    return steps_from_actions(clean_up_scene(), CLEAN_UP_ACTIONS)
