"""What a run leaves behind: per-cycle log, step outcomes, safety violations, replans.

`RunResult.to_json()` is deterministic (sorted keys, numbers rounded to 1e-3): two runs with the
same scene, plan, people and seed give byte-identical JSON.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any

from ..wording import counted

#: the violation kinds that mean the robot was at fault (see `monitor`)
ROBOT_FAULT_KINDS = frozenset({"unsafe-command", "envelope", "contact"})


@dataclass(frozen=True)
class Violation:
    """One episode of the robot moving inside its stopping envelope of an obstacle (`envelope`),
    touching it while moving (`contact`), or commanding an arc without the clearance it needs
    (`unsafe-command`). `distance` is the worst in the episode; speeds are at that moment."""

    kind: str
    obstacle: str
    time: float
    end: float
    distance: float
    envelope: float
    v: float  #: mm/s
    omega: float  #: deg/s


@dataclass(frozen=True)
class Contact:
    """One episode of a person touching the robot while it stood still: allowed by passive
    safety (the robot was stopped), counted apart from violations. `depth` is the least signed
    distance in the episode (negative: overlapping), `duration` the time in contact, s."""

    person: str
    start: float
    end: float
    duration: float
    depth: float


@dataclass(frozen=True)
class Clamp:
    """A command the world cut to the robot's physical limits before executing it."""

    time: float
    asked: tuple[float, float]  #: (v mm/s, omega deg/s) the controller commanded
    given: tuple[float, float]  #: what the world executed
    limit: str  #: which limits cut it, e.g. "accel", "omega_max"


@dataclass(frozen=True)
class ReplanRecord:
    """A call of the replan callback: why, what blocked, and what came back."""

    time: float
    step: int
    reason: str
    pose: tuple[float, float, float]
    blocking: tuple[dict[str, Any], ...]
    new_steps: int | None  #: number of steps returned, None when the replanner gave up
    rejected: str = ""  #: why the steps returned could not be used, if they could not


@dataclass(frozen=True)
class StepRecord:
    """How one plan step went: `done`, `timeout`, `blocked` or `failed` (with a reason)."""

    step: int
    primitive: str
    args: tuple[str, ...]
    start: float
    end: float
    status: str
    reason: str
    pose: tuple[float, float, float]  #: robot pose when the step ended
    target: tuple[float, float, float] | None  #: the pose the controller aimed for
    error_mm: float
    error_deg: float


@dataclass(frozen=True)
class CycleRecord:
    """The world at the start of one control cycle."""

    t: float
    step: int
    pose: tuple[float, float, float]  #: x, y mm, heading deg
    v: float  #: mm/s
    omega: float  #: deg/s
    people: tuple[tuple[float, float], ...]
    objects: tuple[tuple[str, float, float, bool], ...]
    braking: bool
    command: tuple[float, float] = (0.0, 0.0)  #: (v mm/s, omega deg/s) executed this cycle


@dataclass
class RunResult:
    """The outcome of `run_plan`."""

    completed: bool
    steps_done: int
    steps_total: int
    sim_time: float
    min_distance: float  #: least footprint distance to any obstacle, people included, mm
    min_person_distance: float  #: least footprint distance to a person, mm (inf: nobody)
    #: least footprint distance to anything while the robot moved (people may walk into a
    #: stopped robot: they ignore it), mm
    min_distance_moving: float
    violations: list[Violation] = field(default_factory=list)
    #: people touching the robot while it stood still (not the robot's fault)
    contacts: list[Contact] = field(default_factory=list)
    clamps: list[Clamp] = field(default_factory=list)
    replans: list[ReplanRecord] = field(default_factory=list)
    #: the plans executed: {"time": when it began, "steps": plan-file step dicts}
    plans: list[dict[str, Any]] = field(default_factory=list)
    steps: list[StepRecord] = field(default_factory=list)
    log: list[CycleRecord] = field(default_factory=list)
    people: list[dict[str, Any]] = field(default_factory=list)  #: who walked, and how
    V: float = 0.0  #: the moving-obstacle speed bound the run assumed, mm/s
    seed: int = 0
    message: str = ""  #: why the run stopped

    @property
    def safe(self) -> bool:
        return not self.violations

    @property
    def robot_at_fault(self) -> list[Violation]:
        """The violations that are the robot's doing: moving too close, touching, unsafe commands
        (the rest say an assumption broke: a person faster than V, a limit exceeded)."""
        return [v for v in self.violations if v.kind in ROBOT_FAULT_KINDS]

    @property
    def contact_time(self) -> float:
        """Total time people touched the stopped robot, s."""
        return sum(c.duration for c in self.contacts)

    def counts(self) -> dict[str, Any]:
        """The figures a campaign adds up over runs."""
        return {
            "completed": self.completed,
            "violations": len(self.violations),
            "robot_at_fault": len(self.robot_at_fault),
            "contacts": len(self.contacts),
            "contact_time": self.contact_time,
            "replans": len(self.replans),
            "clamps": len(self.clamps),
            "sim_time": self.sim_time,
            "min_distance_moving": self.min_distance_moving,
        }

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["counts"] = self.counts()
        return _rounded(d)

    def to_json(self, *, indent: int | None = None) -> str:
        return json.dumps(self.to_dict(), sort_keys=True, indent=indent, allow_nan=False)

    def summary(self) -> str:
        """One line for people: outcome, time, safety."""
        state = "completed" if self.completed else "NOT completed"
        return (
            f"{state}: {self.steps_done}/{self.steps_total} steps in {self.sim_time:.1f} s of "
            f"simulated time, {counted(len(self.violations), 'safety violation')}, "
            f"{counted(len(self.replans), 'replan')}, "
            f"least distance while moving {self.min_distance_moving:.1f} mm; "
            f"{len(self.robot_at_fault)} at the robot's fault, "
            f"{counted(len(self.contacts), 'contact')} by people with the stopped robot "
            f"({self.contact_time:.1f} s)"
        )


def _rounded(x: Any) -> Any:
    """Floats rounded to 1e-3 (inf becomes None) all the way down, tuples as lists."""
    if isinstance(x, float):
        return None if not math.isfinite(x) else round(x, 3) + 0.0
    if isinstance(x, dict):
        return {k: _rounded(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_rounded(v) for v in x]
    return x
