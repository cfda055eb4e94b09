"""Legs a passively safe robot cannot drive: Go To moves that run flush along a loose object.

The global layer lets a Go To leg touch an object (its constraints are `<=`): the robot's square,
swept along the straight leg, may slide along an object's side at zero distance. At zero
distance passive safety admits no motion at all (every arc needs some clearance), so such a
leg cannot be driven; touching at one end of the leg only (driving up to an object to grip it,
or away after setting it down) is fine. `flush_legs` finds the first kind.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ..scene.model import Scene
from .geometry import segment_rect_overlap
from .plan import PlanStep
from .world import ObjectState

#: a leg sliding along an object for longer than this (mm) at zero clearance is flush
FLUSH_LENGTH = 1.0
#: clearances below this count as zero (mm): the grown square is grown this much more
FLUSH_GAP = 0.5


@dataclass(frozen=True)
class FlushLeg:
    """Go To step `step` slides `length` mm along `obstacle` with no clearance."""

    step: int
    obstacle: str
    length: float


def flush_legs(
    scene: Scene,
    steps: Sequence[PlanStep],
    pose: tuple[float, float, float],
    objects: dict[str, ObjectState],
) -> list[FlushLeg]:
    """The Go To legs of `steps` (starting from `pose`, `objects`) that run flush along a loose
    object: the robot's centre path lies on the object's square grown by the robot's half side
    for more than `FLUSH_LENGTH`."""
    half = float(scene.agent.l) / 2
    sides = {b.name: float(b.l) for b in scene.objects}
    out = []
    start, state = pose, objects
    for step in steps:
        if step.primitive == "GoTo":
            p, q = (start[0], start[1]), (step.pose[0], step.pose[1])
            length = ((q[0] - p[0]) ** 2 + (q[1] - p[1]) ** 2) ** 0.5
            for name, o in state.items():
                if o.carried:
                    continue
                r = sides[name] / 2 + half + FLUSH_GAP
                span = segment_rect_overlap(p, q, (o.x - r, o.y - r, o.x + r, o.y + r))
                if span is not None and (span[1] - span[0]) * length > FLUSH_LENGTH:
                    out.append(FlushLeg(step.step, name, (span[1] - span[0]) * length))
        start, state = step.pose, dict(step.objects)
    return out
