"""The simulated robot: a unicycle whose footprint is the scene's agent square, and its limits.

Limits start from the defaults below, are overridden by `scene.robot.limits`, then by
`--limit NAME=VALUE` pairs; every value is checked (finite, positive where zero makes no sense)
and a bad one raises an `InputError` naming the limit and where it came from.
Units: mm, degrees and seconds at the interface; radians inside the simulation.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, fields, replace
from fractions import Fraction

from ..errors import InputError, UsageError

#: other spellings accepted for limit names (the paper's symbols)
LIMIT_ALIASES = {"A": "accel", "b": "brake", "eps": "cycle", "omega": "omega_max"}

#: limits that must be strictly positive; the others only non-negative
_POSITIVE = {"v_max", "omega_max", "accel", "brake", "alpha", "cycle"}


@dataclass(frozen=True)
class RobotLimits:
    """Kinematic limits of the robot and its controllers' cycle time."""

    v_max: float = 800.0  #: top forward speed, mm/s
    v_back: float = 200.0  #: top reverse speed, mm/s (0 forbids reversing)
    omega_max: float = 90.0  #: top turn rate, deg/s
    accel: float = 500.0  #: A, top linear acceleration, mm/s^2
    brake: float = 1000.0  #: b, braking deceleration, mm/s^2
    alpha: float = 180.0  #: top angular acceleration and deceleration, deg/s^2
    cycle: float = 0.1  #: eps, control cycle, s
    grip_gap: float = 20.0  #: least gap between the robot's front face and an object it grips, mm
    grip_reach: float = 200.0  #: farthest gap at which the gripper reaches an object, mm

    @property
    def omega_max_rad(self) -> float:
        return math.radians(self.omega_max)

    @property
    def alpha_rad(self) -> float:
        return math.radians(self.alpha)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    @classmethod
    def from_sources(cls, *sources: tuple[str, Mapping[str, object] | None]) -> RobotLimits:
        """Defaults overridden by each `(origin, mapping)` in turn, e.g. the scene, then `--limit`."""
        limits = cls()
        for origin, mapping in sources:
            if not mapping:
                continue
            updates = {}
            for raw_name, raw_value in mapping.items():
                name = LIMIT_ALIASES.get(raw_name, raw_name)
                if name not in cls.names():
                    raise InputError(
                        f"unknown robot limit {raw_name!r} in {origin}",
                        hint="known limits: " + ", ".join(cls.names()),
                    )
                updates[name] = _limit_value(name, raw_value, origin)
            limits = replace(limits, **updates)
        return limits


def _limit_value(name: str, value: object, origin: str) -> float:
    """One limit as a float, or an `InputError` saying what is wrong with it."""
    if isinstance(value, bool) or not isinstance(value, (int, float, Fraction, str)):
        raise InputError(f"robot limit {name} in {origin} must be a number, not {value!r}")
    try:
        x = float(value)
    except ValueError:
        raise InputError(
            f"robot limit {name} in {origin} must be a number, not {value!r}"
        ) from None
    if not math.isfinite(x):
        raise InputError(f"robot limit {name} in {origin} must be finite, not {value!r}")
    if name in _POSITIVE and x <= 0:
        raise InputError(f"robot limit {name} in {origin} must be positive, not {value!r}")
    if x < 0:
        raise InputError(f"robot limit {name} in {origin} must not be negative, not {value!r}")
    return x


def parse_limit_args(items: Iterable[str]) -> dict[str, str]:
    """`["v_max=600", "brake=800"]` (from `--limit NAME=VALUE`) as a mapping for `from_sources`."""
    out: dict[str, str] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise UsageError(f"--limit expects NAME=VALUE, not {item!r}")
        out[name.strip()] = value.strip()
    return out


def resolve_limits(
    scene_limits: Mapping[str, object] | None, overrides: Mapping[str, object] | None
) -> RobotLimits:
    """The limits a run uses: defaults, then the scene's `robot.limits`, then the overrides."""
    return RobotLimits.from_sources(
        ("the scene's robot.limits", scene_limits), ("--limit", overrides)
    )


@dataclass
class RobotState:
    """Pose (x, y in mm, theta in rad) and velocities (v in mm/s, omega in rad/s)."""

    x: float
    y: float
    theta: float
    v: float = 0.0
    omega: float = 0.0

    def pose_deg(self) -> tuple[float, float, float]:
        """(x, y, heading in degrees within [0, 360))."""
        return (self.x, self.y, math.degrees(self.theta) % 360.0)

    @property
    def stopped(self) -> bool:
        return self.v == 0.0 and self.omega == 0.0


@dataclass(frozen=True)
class Command:
    """What a controller asks for at the end of this cycle: speeds (mm/s, rad/s)."""

    v: float
    omega: float
    braking: bool = False  #: no admissible arc: the controller brakes at full deceleration


def brake_command(state: RobotState, limits: RobotLimits) -> Command:
    """Full braking of both speeds for one cycle (the passive-safety fallback)."""
    dv = limits.brake * limits.cycle
    dw = limits.alpha_rad * limits.cycle
    v = math.copysign(max(abs(state.v) - dv, 0.0), state.v)
    w = math.copysign(max(abs(state.omega) - dw, 0.0), state.omega)
    return Command(v, w, braking=True)


def wrap_angle(a: float) -> float:
    """An angle in radians, wrapped into [-pi, pi)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def angle_between(a: float, b: float) -> float:
    """|a - b| in degrees, the short way round: in [0, 180]."""
    return abs((a - b + 180.0) % 360.0 - 180.0)


def turn_window(state: RobotState, limits: RobotLimits) -> tuple[float, float]:
    """The turn rates (rad/s) reachable within one cycle from the current one."""
    dw = limits.alpha_rad * limits.cycle
    top = limits.omega_max_rad
    return max(-top, state.omega - dw), min(top, state.omega + dw)


def advance_pose(
    x: float, y: float, theta: float, v: float, omega: float, dt: float
) -> tuple[float, float, float]:
    """The pose after driving the arc (v, omega) for dt seconds (exact unicycle integration)."""
    if abs(omega) < 1e-9:
        return (x + v * dt * math.cos(theta), y + v * dt * math.sin(theta), theta)
    th1 = theta + omega * dt
    r = v / omega
    return (
        x + r * (math.sin(th1) - math.sin(theta)),
        y - r * (math.cos(th1) - math.cos(theta)),
        th1,
    )
