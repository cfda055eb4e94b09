"""Reactive people give way to the robot: not through a doorway it is at, not by it."""

from __future__ import annotations

import math

import numpy as np

from cosmop_lang.runtime.demo import clean_up_scene
from cosmop_lang.runtime.people import PersonSpec
from cosmop_lang.runtime.robot import RobotLimits
from cosmop_lang.runtime.social import YIELD_PATH, _point_segment
from cosmop_lang.runtime.world import World

SCENE = clean_up_scene()
#: d3's opening in o2 (y = 0) at x = -1000; its approach points 400 mm beyond its poses
D3_NORTH, D3_SOUTH = np.array([-1000.0, 900.0]), np.array([-1000.0, -900.0])


def world_with(people: list[PersonSpec], robot: tuple[float, float, float]) -> World:
    return World(SCENE, RobotLimits(), people, np.random.Generator(np.random.PCG64(3)),
                 door_margin=200.0, pose=robot, objects={})


def walk(world: World, seconds: float) -> list[np.ndarray]:
    """The crowd's positions every 0.05 s, the robot standing still where it is."""
    r = world.robot
    track = []
    for _ in range(round(seconds / 0.05)):
        world.crowd.step(0.05, world.t, (r.x, r.y), r.theta, world.people_rects(), world.half)
        world.t += 0.05
        track.append(world.crowd.pos.copy())
    return track


def on_a_trip_through_d3(world: World) -> None:
    """Send person 0 (in the north room) through d3 to the south room."""
    sf = world.crowd.social
    assert sf is not None
    sf.goal[0], sf.reach[0], sf.best[0] = D3_NORTH, 150.0, math.inf
    sf.then[0] = D3_SOUTH.copy()
    sf.door[0] = (D3_NORTH.copy(), D3_SOUTH.copy(), np.array([-1000.0, 0.0]))


def test_nobody_goes_through_a_doorway_the_robot_is_at():
    walker = PersonSpec("w", 0.0, 1500.0, speed=800.0, behaviour="social")
    # the robot far from d3 (in the west corridor): the walker goes through into the south room
    free = world_with([walker], (-2000.0, -1500.0, 90.0))
    on_a_trip_through_d3(free)
    assert min(p[0, 1] for p in walk(free, 15.0)) < -300.0
    # the robot at d3's south pose, about to push through: the walker turns away, stays north
    busy = world_with([walker], (-1000.0, -500.0, 90.0))
    on_a_trip_through_d3(busy)
    track = walk(busy, 15.0)
    assert min(p[0, 1] for p in track) > 250.0  # never in the opening (the wall is y = 0)
    trip = busy.crowd.social.door[0]  # the trip through d3 was given up (another door is fine)
    assert trip is None or not np.allclose(trip[1], D3_SOUTH)


def test_a_person_does_not_walk_at_the_robot_to_a_goal_behind_it():
    walker = PersonSpec("w", 1500.0, -1300.0, speed=800.0, behaviour="social")
    world = world_with([walker], (0.0, -1300.0, 0.0))
    sf = world.crowd.social
    sf.goal[0], sf.best[0] = np.array([-1200.0, -1300.0]), math.inf  # straight through it
    track = walk(world, 2.0)
    keep = 250.0 + 200.0 * math.sqrt(2) + YIELD_PATH
    assert _point_segment(np.array([0.0, -1300.0]), track[-1][0], sf.goal[0]) >= keep - 1.0
    # and it never came near the robot on the way
    assert min(math.hypot(*p[0]) for p in (q - np.array([0.0, -1300.0]) for q in track)) > 600.0


def test_with_nowhere_else_to_go_a_person_steps_aside_from_the_robot():
    # in the west corridor (1 m wide), the robot coming down from d1's west pose, a person just
    # south of it with a goal north of it: they step away (south), not past it
    walker = PersonSpec("w", -2000.0, -1300.0, speed=800.0, behaviour="social")
    world = world_with([walker], (-2000.0, -500.0, 270.0))
    sf = world.crowd.social
    sf.goal[0], sf.best[0] = np.array([-2000.0, 1800.0]), math.inf
    track = walk(world, 3.0)
    assert track[-1][0, 1] < -1300.0
    assert all(p[0, 1] < -1000.0 for p in track)
