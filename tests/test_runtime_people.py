"""People: generation in free space, their walk, and the robot really avoiding them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosmop_lang.errors import InputError
from cosmop_lang.runtime.api import run_plan
from cosmop_lang.runtime.demo import clean_up_scene, steps_from_actions
from cosmop_lang.runtime.geometry import points_rects_distance
from cosmop_lang.runtime.people import (
    GENERATED_BEHAVIOURS,
    SPEED_RANGE,
    START_CLEARANCE,
    Crowd,
    PersonSpec,
    generate_people,
)
from cosmop_lang.runtime.robot import RobotLimits
from cosmop_lang.runtime.world import World, scene_walls

SCENE = clean_up_scene()
WALLS = np.array([r for _, r in scene_walls(SCENE)], dtype=float)


def test_generated_people_are_deterministic_and_in_free_space():
    people = generate_people(SCENE, 8, seed=5)
    assert people == generate_people(SCENE, 8, seed=5)
    assert people != generate_people(SCENE, 8, seed=6)
    assert [p.behaviour for p in people] == [GENERATED_BEHAVIOURS[i % 3] for i in range(8)]
    for p in people:
        assert SPEED_RANGE[0] <= p.speed <= SPEED_RANGE[1]
        assert math.hypot(p.x + 2000, p.y) >= START_CLEARANCE
        assert points_rects_distance(np.array([[p.x, p.y]]), WALLS).min() >= p.radius + 50
        assert abs(p.x) <= 2500 - p.radius and abs(p.y) <= 2500 - p.radius
    for a in people:
        for b in people:
            if a is not b:
                assert math.hypot(a.x - b.x, a.y - b.y) >= a.radius + b.radius


def test_too_many_people_is_an_input_error():
    with pytest.raises(InputError, match="cannot place"):
        generate_people(SCENE, 200, seed=0)


def test_a_bad_behaviour_is_an_input_error():
    with pytest.raises(InputError, match="behaviour"):
        PersonSpec("p", 0, 0, behaviour="dancing")
    with pytest.raises(InputError, match="finite"):
        PersonSpec("p", float("nan"), 0)


def test_people_stay_in_the_workspace_and_out_of_the_walls():
    """Walking for two minutes, nobody leaves the workspace or walks into a wall (doors are
    open for people: the walls have their openings cut)."""
    people = generate_people(SCENE, 6, seed=2)
    world = World(
        SCENE,
        RobotLimits(),
        people,
        np.random.Generator(np.random.PCG64(1)),
        door_margin=200.0,
        pose=(-2000.0, 0.0, 0.0),
        objects={},
    )
    static = world.people_rects()
    for k in range(2400):
        world.crowd.step(0.05, k * 0.05, (-2000.0, 0.0), 0.0, static)
        pos, r = world.crowd.pos, world.crowd.radius
        assert np.all(np.abs(pos) <= 2500 - r[:, None] + 1e-6)
        assert np.all(points_rects_distance(pos, static).min(axis=1) >= r - 1e-6)


def test_crossing_people_aim_ahead_of_the_robot():
    rng = np.random.Generator(np.random.PCG64(0))
    crowd = Crowd(
        [PersonSpec("c", 0.0, 2000.0, speed=800.0, behaviour="crossing")],
        (-2500.0, -2500.0, 2500.0, 2500.0),
        rng,
    )
    crowd.step(0.05, 0.0, (-1000.0, 0.0), 0.0, np.zeros((0, 4)))
    heading = crowd.heading[0]
    # towards a point 600..1500 mm ahead of the robot, which faces +x from (-1000, 0)
    aims = [math.atan2(0.0 - 2000.0, x - 0.0) for x in (-400.0, 500.0)]
    assert min(aims) - 1e-6 <= heading <= max(aims) + 1e-6


def test_the_robot_brakes_for_someone_walking_straight_at_it():
    """Head-on: a person walks down the robot's leg towards it at 900 mm/s."""
    steps = steps_from_actions(
        SCENE, [("GoTo", (-2000, -500, 0)), ("Push", "d1"), ("GoTo", (1600, -500, 0))]
    )
    person = PersonSpec("walker", 2000.0, -500.0, speed=900.0, behaviour="straight", heading=180.0)
    result = run_plan(SCENE, steps, people=[person])
    assert result.completed, result.message
    assert result.violations == []
    assert result.min_distance_moving > 0
    during = [c for c in result.log if c.step == 3]
    assert any(c.braking for c in during)  # it had to brake (or wait) for the walker


@pytest.mark.parametrize("seed", range(3))
def test_people_crossing_the_doorway_during_a_push(seed):
    """A person walks north-south through the robot's push path beyond d1, over and over."""
    steps = steps_from_actions(SCENE, [("GoTo", (-2000, -500, 0)), ("Push", "d1")])
    person = PersonSpec(
        "pacer", -800.0, -1400.0 - 200 * seed, speed=500.0, behaviour="straight", heading=90.0
    )
    result = run_plan(SCENE, steps, people=[person], seed=seed)
    assert result.completed, result.message
    assert result.violations == []
    assert result.min_distance_moving > 0


def reactive_world(people, seed: int = 0) -> World:
    return World(SCENE, RobotLimits(), people, np.random.Generator(np.random.PCG64(seed)),
                 door_margin=200.0, pose=(-2000.0, 0.0, 0.0), objects={})


def test_reactive_people_walk_through_doors_and_never_into_walls_or_past_their_speed():
    people = [PersonSpec(f"s{i}", x, y, speed=700.0, behaviour="social")
              for i, (x, y) in enumerate([(1000.0, -1500.0), (1000.0, 1500.0)])]
    world = reactive_world(people)
    walls = world.people_rects()
    visited: list[set] = [set(), set()]
    last = world.crowd.pos.copy()
    for _ in range(2400):  # 120 s, the robot standing still
        world.crowd.step(0.05, world.t, (-2000.0, 0.0), 0.0, walls, 200.0)
        world.t += 0.05
        pos = world.crowd.pos
        assert np.all(np.hypot(*(pos - last).T) <= 700.0 * 0.05 + 1e-9)
        assert np.all(points_rects_distance(pos, walls).min(axis=1) >= 250.0 - 1e-6)
        last = pos.copy()
        for i, (x, y) in enumerate(pos.tolist()):
            visited[i].add("left" if x < -1500 else "upper" if y > 0 else "lower")
    # each goes through a door (d1, d2 or d3) into another room at some point
    assert all(len(v) > 1 for v in visited), visited


def test_reactive_people_step_around_each_other():
    # two people walking head on along y = -1500 swerve instead of walking through each other
    a = PersonSpec("a", -1000.0, -1500.0, speed=800.0, behaviour="social")
    b = PersonSpec("b", 2000.0, -1500.0, speed=800.0, behaviour="social")
    world = reactive_world([a, b])
    world.crowd.social.goal[:] = [(2000.0, -1500.0), (-1000.0, -1500.0)]
    gap = math.inf
    for _ in range(100):
        world.crowd.step(0.05, world.t, (-2000.0, 0.0), 0.0, world.people_rects(), 200.0)
        world.t += 0.05
        gap = min(gap, math.dist(*world.crowd.pos.tolist()) - 500.0)
    assert gap > 0
