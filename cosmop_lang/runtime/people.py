"""People: discs that walk around the workspace, with one of five behaviours.

* `social` (the default of `run_plan` and `cosmopc run`): reactive, the social-force model of
  `social.py`: towards goals, around each other, the walls and the robot, never faster than
  their speed;
* `straight`: constant velocity, bouncing off walls, objects and the workspace edge;
* `random`: a random walk of the heading at constant speed, bouncing the same way;
* `crossing`: aims at a point ahead of the robot, walks through it and on for a while, re-aims;
* `parked`: stands still (until `park_until` seconds, then walks straight).

The other four ignore the robot ("careless": the worst case passive safety is for) and walk
through doors, which are open for them. All randomness comes from the one generator passed in.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..scene.model import MovingObstacle, Scene
from ..wording import counted
from .geometry import Rects, points_rects_distance, segment_rect_overlap, square_discs_distance
from .social import SocialForce

BEHAVIOURS = ("straight", "random", "crossing", "parked", "social")
#: behaviours `generate_people` hands out, in turn, to careless people
GENERATED_BEHAVIOURS = ("straight", "random", "crossing")
#: to reactive people
REACTIVE_BEHAVIOURS = ("social",)
#: the crowds `run_plan(crowd=...)` and `cosmopc run --people` know
CROWDS = {"reactive": REACTIVE_BEHAVIOURS, "careless": GENERATED_BEHAVIOURS}
SPEED_RANGE = (300.0, 1000.0)
DEFAULT_RADIUS = 250.0
#: generated people start at least this far from the robot's start (mm)
START_CLEARANCE = 1500.0
#: a crossing person walks on this long (s, uniform) past its aim point before re-aiming
CROSS_ON = (3.0, 8.0)
#: a bounce turns the reflected heading by up to this much (rad, uniform)
BOUNCE_SCATTER = math.radians(20.0)
#: heading noise of the random walk, rad per sqrt(s)
RANDOM_WALK_SIGMA = 1.2


@dataclass(frozen=True)
class PersonSpec:
    """One person: start (x, y) in mm, speed mm/s, radius mm, behaviour, heading in degrees."""

    name: str
    x: float
    y: float
    speed: float = 500.0
    radius: float = DEFAULT_RADIUS
    behaviour: str = "straight"
    heading: float = 0.0
    park_until: float = math.inf  #: a parked person walks off (straight) at this time, s

    def __post_init__(self) -> None:
        if self.behaviour not in BEHAVIOURS:
            raise InputError(
                f"person {self.name!r}: unknown behaviour {self.behaviour!r}",
                hint="behaviours: " + ", ".join(BEHAVIOURS),
            )
        for field_name in ("x", "y", "speed", "radius", "heading"):
            value = getattr(self, field_name)
            if not math.isfinite(value):
                raise InputError(f"person {self.name!r}: {field_name} must be finite, not {value}")
        if self.speed < 0 or self.radius <= 0:
            raise InputError(
                f"person {self.name!r}: speed must be >= 0 and radius > 0, "
                f"not {self.speed} and {self.radius}"
            )

    @classmethod
    def from_moving(cls, m: MovingObstacle) -> PersonSpec:
        """A scene's moving obstacle as a person."""
        return cls(
            m.name,
            float(m.at[0]),
            float(m.at[1]),
            float(m.speed),
            float(m.radius),
            m.behaviour,
            float(m.heading),
            float(m.park_until),
        )


def generate_people(
    scene: Scene,
    n: int,
    seed: int,
    *,
    static: Rects | None = None,
    behaviours: Sequence[str] = GENERATED_BEHAVIOURS,
    speed_range: tuple[float, float] = SPEED_RANGE,
) -> tuple[PersonSpec, ...]:
    """`n` people in free space, away from the robot's start; deterministic in `seed`.

    Behaviours go round `behaviours`; speeds are uniform in `speed_range`.
    `static` are the rectangles to keep clear of (default: the scene's obstacles and objects).
    """
    if n < 0:
        raise InputError(f"the number of people must be >= 0, not {n}")
    rng = np.random.Generator(np.random.PCG64(seed))
    if static is None:
        static = _scene_rects(scene)
    ws = scene.workspace
    half = float(ws.l) / 2
    lo_x, hi_x = float(ws.x) - half, float(ws.x) + half
    lo_y, hi_y = float(ws.y) - half, float(ws.y) + half
    start = np.array([float(scene.robot.at[0]), float(scene.robot.at[1])])
    taken = [tuple(float(v) for v in m.at) for m in scene.moving]
    people: list[PersonSpec] = []
    r = DEFAULT_RADIUS
    for i in range(n):
        for _ in range(10_000):
            p = rng.uniform([lo_x + r + 50, lo_y + r + 50], [hi_x - r - 50, hi_y - r - 50])
            if np.hypot(*(p - start)) < START_CLEARANCE:
                continue
            if len(static) and points_rects_distance(p[None, :], static).min() < r + 50:
                continue
            if any(math.hypot(p[0] - q[0], p[1] - q[1]) < 2 * r + 100 for q in taken):
                continue
            break
        else:
            raise InputError(f"cannot place {counted(n, 'person', 'people')} in the free space "
                             f"of {scene.name}")
        taken.append((float(p[0]), float(p[1])))
        people.append(
            PersonSpec(
                name=f"person{i + 1}",
                x=float(p[0]),
                y=float(p[1]),
                speed=float(rng.uniform(*speed_range)),
                radius=r,
                behaviour=behaviours[i % len(behaviours)],
                heading=float(rng.uniform(0.0, 360.0)),
            )
        )
    return tuple(people)


def _scene_rects(scene: Scene) -> Rects:
    rows = [(float(o.xmin), float(o.ymin), float(o.xmax), float(o.ymax)) for o in scene.obstacles]
    rows += [
        (
            float(b.at[0] - b.l / 2),
            float(b.at[1] - b.l / 2),
            float(b.at[0] + b.l / 2),
            float(b.at[1] + b.l / 2),
        )
        for b in scene.objects
    ]
    return np.asarray(rows, dtype=float).reshape(-1, 4)


class Crowd:
    """The people's state (positions, velocities) and its update, vectorized over people."""

    def __init__(
        self,
        specs: Sequence[PersonSpec],
        box: tuple[float, float, float, float],
        rng: np.random.Generator,
        doors: Sequence[tuple[tuple[float, float], tuple[float, float]]] = (),
    ) -> None:
        self.specs = tuple(specs)
        self.names = [p.name for p in self.specs]
        self.box = box
        self.rng = rng
        self.pos = np.array([[p.x, p.y] for p in self.specs], dtype=float).reshape(-1, 2)
        self.radius = np.array([p.radius for p in self.specs], dtype=float)
        self.speed = np.array([p.speed for p in self.specs], dtype=float)
        self.heading = np.radians([p.heading for p in self.specs]).astype(float)
        self.behaviour = [p.behaviour for p in self.specs]
        self.timer = np.zeros(len(self.specs))  # crossing: time left before re-aiming
        self.moving = np.array([b != "parked" for b in self.behaviour], dtype=bool)
        self.is_social = np.array([b == "social" for b in self.behaviour], dtype=bool)
        self.vel = np.zeros((len(self.specs), 2))  # the social people's velocities, mm/s
        members = np.nonzero(self.is_social)[0]
        self.social = (
            SocialForce(members, self.radius[members], box, rng, doors) if len(members) else None
        )

    @property
    def max_speed(self) -> float:
        """V: the top speed of any person (0 without people)."""
        return float(self.speed.max()) if len(self.speed) else 0.0

    def velocities(self) -> np.ndarray:
        """(P, 2) current velocities, mm/s."""
        v = np.where(self.moving, self.speed, 0.0)
        out = np.column_stack((v * np.cos(self.heading), v * np.sin(self.heading)))
        out[self.is_social] = self.vel[self.is_social]
        return out

    def step(
        self,
        dt: float,
        t: float,
        robot_xy: tuple[float, float],
        robot_theta: float,
        static: Rects,
        robot_half: float = 0.0,
    ) -> None:
        """Advance everyone by dt seconds (t is the time at the start of the step)."""
        if not len(self.specs):
            return
        self._steer(dt, t, robot_xy, robot_theta, static)
        if self.social is not None:
            idx = self.social.members
            acc = self.social.accelerations(
                self.pos[idx], self.vel[idx], self.speed[idx], self.pos, self.radius, static,
                (robot_xy[0], robot_xy[1], robot_theta, robot_half), t,
            )
            v = self.vel[idx] + acc * dt
            norm = np.hypot(v[:, 0], v[:, 1])
            cap = self.speed[idx]
            v *= np.where(norm > cap, cap / np.maximum(norm, 1e-12), 1.0)[:, None]
            self.vel[idx] = v
        new = self.pos + self.velocities() * dt
        self._bounce(new, static, (robot_xy[0], robot_xy[1], robot_theta, robot_half))

    def _steer(
        self, dt: float, t: float, robot_xy: tuple[float, float], robot_theta: float, static: Rects
    ) -> None:
        for i, behaviour in enumerate(self.behaviour):
            if behaviour == "random":
                self.heading[i] += self.rng.normal(0.0, RANDOM_WALK_SIGMA * math.sqrt(dt))
            elif behaviour == "crossing":
                self.timer[i] -= dt
                if self.timer[i] <= 0.0:
                    ahead = self.rng.uniform(600.0, 1500.0)
                    aim = (
                        robot_xy[0] + ahead * math.cos(robot_theta),
                        robot_xy[1] + ahead * math.sin(robot_theta),
                    )
                    here = (float(self.pos[i, 0]), float(self.pos[i, 1]))
                    if _in_sight(here, aim, static):
                        dx, dy = aim[0] - here[0], aim[1] - here[1]
                        self.heading[i] = math.atan2(dy, dx)
                        reach = math.hypot(dx, dy) / max(self.speed[i], 1.0)
                    else:  # a wall in between: wander off somewhere else for a while
                        self.heading[i] = self.rng.uniform(-math.pi, math.pi)
                        reach = 0.0
                    self.timer[i] = reach + self.rng.uniform(*CROSS_ON)
            elif behaviour == "parked" and t >= self.specs[i].park_until:
                self.moving[i] = True

    def _bounce(
        self, new: np.ndarray, static: Rects, robot: tuple[float, float, float, float]
    ) -> None:
        """Move to `new`, except where a disc would hit something: there a careless person
        reflects the heading, a social one stops (and picks a new goal); a social person does
        not step deeper into the robot either."""
        xmin, ymin, xmax, ymax = self.box
        r = self.radius
        hits = (
            (new[:, 0] - r < xmin)
            | (new[:, 0] + r > xmax)
            | (new[:, 1] - r < ymin)
            | (new[:, 1] + r > ymax)
        )
        if len(static):
            nx, ny = new[:, 0:1], new[:, 1:2]
            dx = nx - np.minimum(np.maximum(nx, static[:, 0]), static[:, 2])
            dy = ny - np.minimum(np.maximum(ny, static[:, 1]), static[:, 3])
            touch = dx * dx + dy * dy < (r * r)[:, None]
            hits |= touch.any(axis=1)
        if self.social is not None and robot[3] > 0:
            x, y, th, half = robot
            before = square_discs_distance(x, y, th, half, self.pos, r)
            after = square_discs_distance(x, y, th, half, new, r)
            hits |= self.is_social & (after < 0) & (after < before)
        if self.social is not None:
            # where the others stand now, and where they step to (both may step in)
            hits |= self.is_social & (self._into_others(new, self.pos)
                                      | self._into_others(new, new))
        if not hits.any():
            self.pos = new
            return
        pos = new.copy()
        for i in np.nonzero(hits & self.is_social)[0]:
            # slide along what is in the way (one axis of the move), else stop and re-aim
            pos[i] = self.pos[i]
            for keep in (0, 1):
                slid = self.pos[i].copy()
                slid[keep] = new[i, keep]
                if self._free(i, slid, static, robot, pos):
                    pos[i] = slid
                    self.vel[i, 1 - keep] = 0.0
                    break
            else:
                self.vel[i] = 0.0
                assert self.social is not None
                self.social.give_up(int(np.searchsorted(self.social.members, i)))
        for i in np.nonzero(hits & self.moving & ~self.is_social)[0]:
            pos[i] = self.pos[i]
            self.heading[i] = self._reflect(i, float(new[i, 0]), float(new[i, 1]), static)
        self.pos = pos

    def _into_others(self, new: np.ndarray, others: np.ndarray) -> np.ndarray:
        """(P,) whether each person at `new` would overlap someone at `others` more than now."""
        rr = self.radius[:, None] + self.radius[None, :]
        gap_now = np.hypot(*(self.pos[:, None, :] - others[None, :, :]).transpose(2, 0, 1)) - rr
        gap_new = np.hypot(*(new[:, None, :] - others[None, :, :]).transpose(2, 0, 1)) - rr
        np.fill_diagonal(gap_now, np.inf)
        np.fill_diagonal(gap_new, np.inf)
        return np.any((gap_new < 0) & (gap_new < gap_now), axis=1)

    def _free(
        self,
        i: int,
        p: np.ndarray,
        static: Rects,
        robot: tuple[float, float, float, float],
        others: np.ndarray,
    ) -> bool:
        """Whether person i may stand at p: inside the workspace, clear of every rectangle, and
        no deeper into the robot or anybody (where they are now, or at `others`) than now."""
        r = float(self.radius[i])
        xmin, ymin, xmax, ymax = self.box
        if p[0] - r < xmin or p[0] + r > xmax or p[1] - r < ymin or p[1] + r > ymax:
            return False
        if len(static):
            dx = p[0] - np.clip(p[0], static[:, 0], static[:, 2])
            dy = p[1] - np.clip(p[1], static[:, 1], static[:, 3])
            if np.any(dx * dx + dy * dy < r * r):
                return False
        x, y, th, half = robot
        if half > 0:
            rad = self.radius[i : i + 1]
            after = square_discs_distance(x, y, th, half, p[None, :], rad)[0]
            before = square_discs_distance(x, y, th, half, self.pos[i : i + 1], rad)[0]
            if after < 0 and after < before:
                return False
        gap_now = np.hypot(*(self.pos - self.pos[i]).T) - self.radius - r
        gap_now[i] = math.inf
        for where in (self.pos, others):
            gap = np.hypot(*(where - p).T) - self.radius - r
            gap[i] = math.inf
            if np.any((gap < 0) & (gap < gap_now)):
                return False
        return True

    def _reflect(self, i: int, nx: float, ny: float, static: Rects) -> float:
        """The heading of person i after bouncing off whatever it would touch at (nx, ny)."""
        xmin, ymin, xmax, ymax = self.box
        r = float(self.radius[i])
        vx, vy = math.cos(self.heading[i]), math.sin(self.heading[i])
        if (nx - r < xmin and vx < 0) or (nx + r > xmax and vx > 0):
            vx = -vx
        if (ny - r < ymin and vy < 0) or (ny + r > ymax and vy > 0):
            vy = -vy
        for x0, y0, x1, y1 in static.tolist():
            dx = nx - min(max(nx, x0), x1)
            dy = ny - min(max(ny, y0), y1)
            d = math.hypot(dx, dy)
            if d >= r:
                continue
            if d > 1e-9:
                ux, uy = dx / d, dy / d
            else:  # centre inside a rectangle: push back along the motion
                ux, uy = -vx, -vy
            vn = vx * ux + vy * uy
            if vn < 0:
                vx, vy = vx - 2 * vn * ux, vy - 2 * vn * uy
        heading = math.atan2(vy, vx)
        # a little scatter, so that nobody ping-pongs for ever between two parallel walls
        scattered = heading + self.rng.uniform(-BOUNCE_SCATTER, BOUNCE_SCATTER)
        if _clear_way(nx, ny, r, scattered, self.box, static):
            return scattered
        return heading


def _in_sight(p: tuple[float, float], q: tuple[float, float], static: Rects) -> bool:
    """Whether the segment p -> q misses every rectangle."""
    return all(segment_rect_overlap(p, q, tuple(r)) is None for r in static.tolist())


def _clear_way(
    x: float,
    y: float,
    r: float,
    heading: float,
    box: tuple[float, float, float, float],
    static: Rects,
) -> bool:
    """Whether a disc at (x, y) heading this way moves away from everything it touches."""
    vx, vy = math.cos(heading), math.sin(heading)
    xmin, ymin, xmax, ymax = box
    if (x - r < xmin and vx < 0) or (x + r > xmax and vx > 0):
        return False
    if (y - r < ymin and vy < 0) or (y + r > ymax and vy > 0):
        return False
    for x0, y0, x1, y1 in static.tolist():
        dx = x - min(max(x, x0), x1)
        dy = y - min(max(y, y0), y1)
        if math.hypot(dx, dy) < r and vx * dx + vy * dy < 0:
            return False
    return True
