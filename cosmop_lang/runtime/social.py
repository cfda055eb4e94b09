"""Reactive people: the social-force model (Helbing and Molnar 1995), vectorized over people.

Each person walks towards a goal at their own desired speed and is pushed away from the other
people, the walls and objects, the workspace edge and the robot's footprint by forces that fall
off exponentially with the gap:

    dv/dt = (v0 e - v) / tau  +  sum_j A_p w(phi) exp(-gap_j / B_p) n_j  +  sum_k A_s exp(-gap_k / B_s) n_k

(e: the unit vector to the goal; n: the unit vector away from the other body; w(phi) =
lambda + (1 - lambda)(1 + cos phi)/2 weighs what lies ahead more than what lies behind). The
speed is then capped at the person's desired speed, so nobody ever exceeds the V the robot
assumes. A step that would put a disc into a wall, an object or the workspace edge, or deeper
into the robot, is not taken: the person stops and picks a new goal. Goals are random free
points in sight, or (3 times in 10) a point in sight on a door's line 400 mm beyond one of its
poses and then the point 400 mm beyond the other, straight through the opening, into the next
room (all randomness from the generator passed in); a
reached goal, or 4 s without getting 300 mm closer, picks a new one.

People give way to the robot (courtesy, `YIELD_*`): nobody sets off through a door the robot is
at, and who has not reached its opening yet turns away; a goal whose way runs by the robot is
given up for one whose way keeps clear; with none, the person steps aside or waits. Forces alone
deadlock in doorways: the robot's push holds a person whose goal lies beyond it close enough
that passive safety keeps the robot stopped.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .geometry import Rects, segment_rect_overlap

#: relaxation time towards the desired velocity, s
TAU = 0.5
#: person-person repulsion: strength (mm/s^2) and range (mm); weight of what is behind
A_PEOPLE, B_PEOPLE, LAMBDA = 2000.0, 300.0, 0.35
#: how much of the push from someone ahead turns into a sidestep to the right
KEEP_RIGHT = 0.5
#: static repulsion (walls, objects, the workspace edge)
A_STATIC, B_STATIC = 1500.0, 100.0
#: repulsion from the robot's footprint (stronger, longer range: people keep clear of machines)
A_ROBOT, B_ROBOT = 2000.0, 200.0
#: beyond this gap a body exerts no force, mm
REACH = 2000.0
#: a goal this close is reached; a goal not approached by GOAL_PROGRESS in GOAL_PATIENCE s is
#: given up
GOAL_REACHED, GOAL_PROGRESS, GOAL_PATIENCE = 300.0, 300.0, 4.0
#: goals keep this far (beyond the radius) from walls and objects, where their push is weak, mm
GOAL_CLEARANCE = 250.0
#: every other goal is drawn along a random heading from the person, within this distance, in
#: free space this far (beyond the radius) from walls and objects, checked every RAY_STEP: a 1 m
#: corridor has goals too, mm
LOCAL_REACH, LOCAL_CLEARANCE, RAY_STEP = 1500.0, 100.0, 100.0
#: how many random points a new goal is drawn from
GOAL_TRIES = 40
#: the chance that a new goal is a door in sight (then on through it, to its other pose), and
#: how close to the door's pose counts as there (so that the way on is straight through), mm
DOOR_CHANCE, DOOR_REACHED = 0.3, 150.0
#: people go through a door from and to points this far beyond its poses (the robot's
#: waypoints), on the line through them, mm
DOOR_APPROACH = 400.0
#: courtesy to the robot (people give way to a machine): a new goal, and the way to it, keep
#: this far clear of the robot's centre beyond the person's radius and the robot's circumradius,
#: mm; a person whose way runs closer, with the robot within YIELD_NEAR, turns to another goal
YIELD_PATH, YIELD_NEAR = 150.0, 2000.0
#: a door whose passage (between its two approach points) runs this close to the robot's centre
#: is left to the robot: nobody sets off for it, and who is on the way to it turns away, mm
YIELD_DOOR = 900.0
#: with no way clear of the robot a person steps this far straight away from it, mm
STEP_ASIDE = 600.0
#: the directions tried for that, from straight away from the robot, deg
ASIDE_TURNS = (0.0, 45.0, -45.0, 90.0, -90.0)
#: courtesy looks again at a person's goal this often, s
YIELD_RECHECK = 1.0


class SocialForce:
    """The goals and forces of the social people of a crowd (indices `members`)."""

    def __init__(
        self,
        members: np.ndarray,
        radius: np.ndarray,
        box: tuple[float, float, float, float],
        rng: np.random.Generator,
        doors: Sequence[tuple[tuple[float, float], tuple[float, float]]] = (),
    ) -> None:
        self.members = members
        self.doors = [(np.array(a), np.array(b)) for a, b in doors]
        self.radius = radius
        self.box = box
        self.rng = rng
        n = len(radius)
        self.goal = np.full((n, 2), np.nan)
        self.best = np.full(n, np.inf)  # least distance to the goal so far
        self.since = np.zeros(n)  # when it last got GOAL_PROGRESS closer
        self.reach = np.full(n, GOAL_REACHED)  # how close counts as there
        self.then: list[np.ndarray | None] = [None] * n  # the goal after this one (a door's far pose)
        #: a door trip's ends and the middle of the door's poses (in its opening)
        self.door: list[tuple[np.ndarray, ...] | None] = [None] * n
        self.checked = np.full(n, -np.inf)  # when courtesy last looked at the goal
        #: going past the robot after waiting for it once: courtesy does not turn them back
        self.bold = np.zeros(n, dtype=bool)
        self.robot: tuple[float, float, float, float] | None = None  # x, y, theta, half side

    # -- goals ----------------------------------------------------------------------------
    def _new_goal(self, i: int, here: np.ndarray, t: float, static: Rects) -> None:
        r = float(self.radius[i])
        xmin, ymin, xmax, ymax = self.box
        grown = static + np.array([-r, -r, r, r]) if len(static) else static

        def in_sight(g: np.ndarray) -> bool:
            return all(segment_rect_overlap(tuple(here), tuple(g), tuple(q)) is None
                       for q in grown.tolist())

        nxt, self.then[i] = self.then[i], None
        waited, self.bold[i] = bool(self.reach[i] < 0), False  # the goal before was a wait
        if nxt is not None:  # on through the door: its poses face each other across the opening
            self._set_goal(i, here, nxt, t)
            return
        self.door[i] = None
        if self.doors and self.rng.uniform() < DOOR_CHANCE:
            # to another room: to a point on a door's line in sight, then straight through to
            # the point on the other side; both DOOR_APPROACH beyond the door's poses, which are
            # the robot's waypoints (people walk through them, they do not aim at them)
            def free(g: np.ndarray) -> bool:
                inside = xmin + r <= g[0] <= xmax - r and ymin + r <= g[1] <= ymax - r
                return inside and not (len(static) and _inside_any(g, grown, 0.0))

            ends = []
            for p, q in self.doors:
                u = (q - p) / max(float(np.hypot(*(q - p))), 1e-9)
                a, b = p - DOOR_APPROACH * u, q + DOOR_APPROACH * u
                a, b = (a if free(a) else p), (b if free(b) else q)  # no room beyond: the pose
                ends += [(a, b, (p + q) / 2), (b, a, (p + q) / 2)]
            near = [(a, b, m) for a, b, m in ends if math.hypot(*(a - here)) > GOAL_REACHED
                    and in_sight(a) and not self._robot_at_door(a, b)
                    and not self._way_blocked(i, here, a)]
            if near:
                a, b, mid = near[int(self.rng.integers(len(near)))]
                self._set_goal(i, here, a, t, DOOR_REACHED)
                self.then[i], self.door[i] = b, (a, b, mid)
                return
        # a random free point: in sight, its way clear of the robot, if any of the tries is
        fallback, rank = None, -1
        for k in range(GOAL_TRIES):
            # every other try near here, closer to walls: narrow corridors have goals too
            if k % 2:
                g = self._along_a_ray(here, r, grown)
                if g is None:
                    continue
            else:
                m = r + GOAL_CLEARANCE
                g = self.rng.uniform([xmin + m, ymin + m], [xmax - m, ymax - m])
                if len(static) and _inside_any(g, grown, GOAL_CLEARANCE):
                    continue
            if math.hypot(*(g - here)) < 2 * GOAL_REACHED:
                continue
            score = 2 * in_sight(g) + (not self._way_blocked(i, here, g))
            if score > rank:
                fallback, rank = g, score
            if rank == 3:
                break
        if waited and fallback is not None:
            # waited GOAL_PATIENCE and the robot is still in the way (it waits for them, in a
            # corner neither can leave): go on past it, as people do
            self.bold[i] = True
        elif (fallback is None or rank % 2 == 0) and self.robot is not None and self.robot[3] > 0:
            # every way runs by the robot: step aside, away from it (straight, else turned up
            # to 90 degrees either way), or wait here
            away = here - np.array(self.robot[:2])
            heading = math.atan2(away[1], away[0])
            for turn in ASIDE_TURNS:
                a = heading + math.radians(turn)
                aside = here + STEP_ASIDE * np.array([math.cos(a), math.sin(a)])
                inside = xmin + r <= aside[0] <= xmax - r and ymin + r <= aside[1] <= ymax - r
                if (inside and in_sight(aside) and not self._way_blocked(i, here, aside)
                        and not (len(static) and _inside_any(aside, grown, 0.0))):
                    self._set_goal(i, here, aside, t)
                    return
            self._set_goal(i, here, here.copy(), t, -1.0)  # until GOAL_PATIENCE is up
            return
        self._set_goal(i, here, here if fallback is None else fallback, t)

    # -- courtesy to the robot ----------------------------------------------------------------
    def _way_blocked(self, i: int, here: np.ndarray, goal: np.ndarray) -> bool:
        """Whether the straight way from `here` to `goal` runs (or ends) by the robot."""
        if self.robot is None or self.robot[3] <= 0:
            return False
        rx, ry, _, half = self.robot
        c = np.array([rx, ry])
        if math.hypot(*(c - here)) > YIELD_NEAR:
            return False
        keep = float(self.radius[i]) + half * math.sqrt(2) + YIELD_PATH
        near = _point_segment(c, here, goal)
        # closer than that, and closer than the person is now: a way away from it is no way by
        return near < keep and near < math.hypot(*(c - here)) - 1.0

    def _robot_at_door(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether the robot is in, or by, the passage of a door (a to b)."""
        if self.robot is None or self.robot[3] <= 0:
            return False
        return _point_segment(np.array(self.robot[:2]), a, b) < YIELD_DOOR

    def _yields(self, i: int, here: np.ndarray) -> bool:
        """Whether person i gives up their goal for the robot: on the way to a door the robot
        is at (not yet in its opening), or walking towards the robot."""
        if self.bold[i]:
            return False
        trip = self.door[i]
        if trip is not None and self._robot_at_door(trip[0], trip[1]):
            a, b = trip[0], trip[1]
            mid = (a + b) / 2 if len(trip) < 3 else trip[2]
            before = float((here - mid) @ (b - a)) < 0  # not through the wall yet
            if before and math.hypot(*(here - mid)) > float(self.radius[i]):
                return True  # not in the opening yet: another time; go elsewhere now
        return self._way_blocked(i, here, self.goal[i])

    def _along_a_ray(self, here: np.ndarray, r: float, grown: Rects) -> np.ndarray | None:
        """A goal in sight: a random heading, as far along it as free space goes (up to
        LOCAL_REACH, LOCAL_CLEARANCE from walls and objects), a random point of that, or None."""
        xmin, ymin, xmax, ymax = self.box
        a = self.rng.uniform(-math.pi, math.pi)
        u = np.array([math.cos(a), math.sin(a)])
        free = 0.0
        for d in np.arange(RAY_STEP, LOCAL_REACH + 1.0, RAY_STEP):
            p = here + d * u
            m = r + LOCAL_CLEARANCE
            if not (xmin + m <= p[0] <= xmax - m and ymin + m <= p[1] <= ymax - m):
                break
            if len(grown) and _inside_any(p, grown, LOCAL_CLEARANCE):
                break
            free = float(d)
        if free < 2 * GOAL_REACHED:
            return None
        return here + self.rng.uniform(2 * GOAL_REACHED, free) * u

    def _set_goal(
        self, i: int, here: np.ndarray, goal: np.ndarray, t: float, reach: float = GOAL_REACHED
    ) -> None:
        self.goal[i] = goal
        self.reach[i] = reach
        self.best[i] = math.hypot(*(goal - here))
        self.since[i] = t

    def _update_goals(self, pos: np.ndarray, t: float, static: Rects) -> None:
        for i in range(len(self.radius)):
            here = pos[i]
            if np.isnan(self.goal[i, 0]):
                self._new_goal(i, here, t, static)
                self.checked[i] = t
                continue
            if t - self.checked[i] >= YIELD_RECHECK:
                self.checked[i] = t
                if self._yields(i, here):
                    self.then[i] = None
                    self._new_goal(i, here, t, static)
                    continue
            d = math.hypot(*(self.goal[i] - here))
            if d < self.reach[i] or t - self.since[i] > GOAL_PATIENCE:
                if d >= self.reach[i]:
                    self.then[i] = None  # stuck on the way: not on through a door
                self._new_goal(i, here, t, static)
            elif d < self.best[i] - min(GOAL_PROGRESS, self.best[i] / 2):
                self.best[i], self.since[i] = d, t

    def give_up(self, i: int) -> None:
        """Person i was stopped by something: pick a new goal at the next step."""
        self.goal[i] = np.nan
        self.then[i] = None

    # -- forces ---------------------------------------------------------------------------
    def accelerations(
        self,
        pos: np.ndarray,
        vel: np.ndarray,
        speed: np.ndarray,
        others: np.ndarray,
        others_r: np.ndarray,
        static: Rects,
        robot: tuple[float, float, float, float],
        t: float,
    ) -> np.ndarray:
        """(n, 2) accelerations of the members at `pos` with velocities `vel` and desired speeds
        `speed`; `others` (m, 2) are every person (members included), `robot` (x, y, theta,
        half side)."""
        self.robot = robot
        self._update_goals(pos, t, static)
        to_goal = self.goal - pos
        dist = np.hypot(to_goal[:, 0], to_goal[:, 1])
        e = to_goal / np.maximum(dist, 1e-9)[:, None]
        # slow down on arrival instead of overshooting, except at a door's pose: on through it
        at_door = np.array([t is not None for t in self.then])
        desired = np.where(at_door, speed, np.minimum(speed, dist / TAU))[:, None] * e
        acc = (desired - vel) / TAU
        r = self.radius[:, None]
        # other people
        rel = pos[:, None, :] - others[None, :, :]  # from them to me
        cd = np.hypot(rel[..., 0], rel[..., 1])
        gap = cd - r - others_r[None, :]
        n = rel / np.maximum(cd, 1e-9)[..., None]
        cos_phi = -np.sum(n * e[:, None, :], axis=-1)  # they lie ahead of me: cos phi > 0
        weight = LAMBDA + (1 - LAMBDA) * (1 + cos_phi) / 2
        push = A_PEOPLE * weight * np.exp(-np.maximum(gap, -r) / B_PEOPLE)
        push = np.where((cd > 1e-9) & (gap < REACH), push, 0.0)
        acc += np.sum(push[..., None] * n, axis=1)
        # and keep to the right of someone ahead (a head-on pair would otherwise only brake)
        right = np.column_stack((e[:, 1], -e[:, 0]))
        ahead = np.sum(push * np.maximum(cos_phi, 0.0), axis=1)
        acc += KEEP_RIGHT * ahead[:, None] * right
        # walls and objects: away from the nearest point of each rectangle
        if len(static):
            near = np.stack(
                (
                    np.clip(pos[:, 0:1], static[:, 0], static[:, 2]),
                    np.clip(pos[:, 1:2], static[:, 1], static[:, 3]),
                ),
                axis=-1,
            )
            acc += _repel(pos[:, None, :] - near, r, A_STATIC, B_STATIC)
        xmin, ymin, xmax, ymax = self.box
        edge = np.stack(
            (
                np.column_stack((pos[:, 0] - xmin, np.zeros(len(pos)))),
                np.column_stack((pos[:, 0] - xmax, np.zeros(len(pos)))),
                np.column_stack((np.zeros(len(pos)), pos[:, 1] - ymin)),
                np.column_stack((np.zeros(len(pos)), pos[:, 1] - ymax)),
            ),
            axis=1,
        )
        acc += _repel(edge, r, A_STATIC, B_STATIC)
        # the robot's footprint: the nearest point of the turned square
        rx, ry, th, half = robot
        c, s = math.cos(th), math.sin(th)
        q = pos - np.array([rx, ry])
        local = np.column_stack((q[:, 0] * c + q[:, 1] * s, -q[:, 0] * s + q[:, 1] * c))
        clamped = np.clip(local, -half, half)
        near_local = clamped
        inside = np.all(np.abs(local) < half, axis=1)
        if inside.any():  # a centre inside the square: the nearest side
            ax = np.argmax(np.abs(local), axis=1)
            for i in np.nonzero(inside)[0]:
                near_local[i, ax[i]] = math.copysign(half, local[i, ax[i]])
        near = np.column_stack(
            (rx + near_local[:, 0] * c - near_local[:, 1] * s,
             ry + near_local[:, 0] * s + near_local[:, 1] * c)
        )
        away = pos - near
        away[inside] *= -1
        acc += _repel(away[:, None, :], r, A_ROBOT, B_ROBOT)
        return acc


def _repel(away: np.ndarray, r: np.ndarray, strength: float, reach: float) -> np.ndarray:
    """Sum over bodies of strength exp(-gap/reach) along `away` (n, k, 2), gap = |away| - r."""
    d = np.hypot(away[..., 0], away[..., 1])
    gap = d - r
    f = np.where(gap < REACH, strength * np.exp(-np.maximum(gap, -r) / reach), 0.0)
    unit = away / np.maximum(d, 1e-9)[..., None]
    return np.sum(f[..., None] * unit, axis=1)


def _point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """The distance from point p to the segment a-b."""
    ab = b - a
    den = float(ab @ ab)
    u = 0.0 if den <= 0 else min(1.0, max(0.0, float((p - a) @ ab) / den))
    return float(np.hypot(*(p - a - u * ab)))


def _inside_any(p: np.ndarray, rects: Rects, margin: float) -> bool:
    return bool(
        np.any(
            (p[0] > rects[:, 0] - margin)
            & (p[0] < rects[:, 2] + margin)
            & (p[1] > rects[:, 1] - margin)
            & (p[1] < rects[:, 3] + margin)
        )
    )
