"""Frozen dataclasses for a scene: workspace, agent, obstacles, doors, objects, robot, moving.

Lengths are millimetres, headings degrees. Numbers are exact `Fraction`s so that the compiler
evaluates scene fields exactly; the runtime converts to float where it simulates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction


@dataclass(frozen=True)
class Workspace:
    """A square with centre (x, y) and side l."""

    x: Fraction
    y: Fraction
    l: Fraction


@dataclass(frozen=True)
class Agent:
    """The robot abstracted as a square of side l."""

    l: Fraction


@dataclass(frozen=True)
class Obstacle:
    """An axis-parallel rectangle given by two diagonal vertices (a wall is a degenerate one)."""

    name: str
    p1: tuple[Fraction, Fraction]
    p2: tuple[Fraction, Fraction]

    @property
    def xmin(self) -> Fraction:
        return min(self.p1[0], self.p2[0])

    @property
    def xmax(self) -> Fraction:
        return max(self.p1[0], self.p2[0])

    @property
    def ymin(self) -> Fraction:
        return min(self.p1[1], self.p2[1])

    @property
    def ymax(self) -> Fraction:
        return max(self.p1[1], self.p2[1])


@dataclass(frozen=True)
class Door:
    """A push door: the two robot poses (x, y, heading) on either side of it."""

    name: str
    q1: tuple[Fraction, Fraction, Fraction]
    q2: tuple[Fraction, Fraction, Fraction]


@dataclass(frozen=True)
class Object:
    """A movable object: a square of side l, initially centred at `at` (and carried, when the
    runtime replans while the robot holds it)."""

    name: str
    l: Fraction
    at: tuple[Fraction, Fraction]
    carried: bool = False


@dataclass(frozen=True)
class Robot:
    """The robot's initial pose (x, y, heading) and optional runtime limits by name."""

    at: tuple[Fraction, Fraction, Fraction]
    limits: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class MovingObstacle:
    """A person for the runtime: a disc moving with a behaviour (straight, random, crossing,
    or parked: standing still until `park_until` seconds, then walking straight)."""

    name: str
    at: tuple[float, float]
    speed: float = 500.0
    radius: float = 250.0
    behaviour: str = "straight"
    heading: float = 0.0
    park_until: float = math.inf


@dataclass(frozen=True)
class Scene:
    """A whole scene; `name` is the file it came from (for messages)."""

    workspace: Workspace
    agent: Agent
    robot: Robot
    obstacles: tuple[Obstacle, ...] = ()
    doors: tuple[Door, ...] = ()
    objects: tuple[Object, ...] = ()
    moving: tuple[MovingObstacle, ...] = ()
    name: str = "<scene>"
