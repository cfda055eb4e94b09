"""The monitor is not vacuous: it catches a controller that does not keep passive safety."""

from __future__ import annotations

import math

import numpy as np

from cosmop_lang.runtime.demo import clean_up_scene
from cosmop_lang.runtime.monitor import Monitor
from cosmop_lang.runtime.people import PersonSpec
from cosmop_lang.runtime.robot import Command, RobotLimits, brake_command
from cosmop_lang.runtime.world import World

SCENE = clean_up_scene()
LIM = RobotLimits()


def world_at(x: float, y: float, heading: float, people=()) -> World:
    return World(
        SCENE,
        LIM,
        list(people),
        np.random.Generator(np.random.PCG64(0)),
        door_margin=200.0,
        pose=(x, y, heading),
        objects={},
    )


def drive(world: World, monitor: Monitor, controller, seconds: float) -> None:
    for _ in range(round(seconds / LIM.cycle)):
        cmd = controller(world)
        monitor.check_command(world, cmd)
        world.step(cmd, 4, monitor.observe)


def full_ahead(world: World) -> Command:
    r = world.robot
    return Command(min(LIM.v_max, r.v + LIM.accel * LIM.cycle), 0.0)


def test_driving_into_a_wall_is_caught_before_and_at_contact():
    # 1 m east of the wall o1 (x = -1500), heading west, straight at it
    world, monitor = world_at(-500.0, -1500.0, 180.0), Monitor(LIM, 400.0)
    drive(world, monitor, full_ahead, 4.0)
    kinds = {v.kind for v in monitor.violations if v.obstacle == "o1"}
    assert kinds == {"unsafe-command", "envelope", "contact"}
    first = {k: min(v.time for v in monitor.violations if v.kind == k) for k in kinds}
    assert first["unsafe-command"] <= first["envelope"] < first["contact"]
    contact = next(v for v in monitor.violations if v.kind == "contact")
    assert contact.distance <= 0 and contact.v > 0


def test_braking_in_time_is_not_a_violation():
    world, monitor = world_at(-500.0, -1500.0, 180.0), Monitor(LIM, 400.0)

    def careful(w: World) -> Command:
        # 800 mm of room: cruise at 300 mm/s (needs about 75 mm), brake inside 150 mm
        gap = -1500.0 - (w.robot.x - 200.0)
        return (
            brake_command(w.robot, LIM)
            if abs(gap) < 150.0
            else Command(min(300.0, w.robot.v + LIM.accel * LIM.cycle), 0.0)
        )

    drive(world, monitor, careful, 6.0)
    assert monitor.violations == []
    assert world.robot.stopped and 0 < monitor.min_distance < 150.0


def test_a_person_walking_into_a_stopped_robot_is_not_the_robots_fault():
    person = PersonSpec("p", 1000.0, -1500.0, speed=800.0, behaviour="straight", heading=180.0)
    world, monitor = world_at(0.0, -1500.0, 0.0, [person]), Monitor(LIM, 400.0)
    drive(world, monitor, lambda w: brake_command(w.robot, LIM), 2.0)
    assert monitor.min_person_distance < 0  # walked right into it
    assert monitor.violations == []


def test_moving_towards_a_person_inside_the_envelope_is_caught():
    person = PersonSpec("p", 1200.0, -1500.0, speed=800.0, behaviour="parked")
    world, monitor = world_at(0.0, -1500.0, 0.0, [person]), Monitor(LIM, 400.0)
    drive(world, monitor, full_ahead, 2.0)
    on_person = [v for v in monitor.violations if v.obstacle == "p"]
    assert {v.kind for v in on_person} >= {"unsafe-command", "envelope"}
    # the envelope of a robot at v against a person at 800 mm/s: v^2/2b + 800 v / b
    v = next(v for v in on_person if v.kind == "envelope")
    assert v.envelope >= v.v * v.v / 2000 + 0.8 * v.v - 1e-6


def test_turning_a_corner_into_a_wall_is_caught():
    # the robot's corner sweeps 83 mm beyond its side when it turns: 50 mm from the wall is too
    # close to turn fast on the spot
    world, monitor = world_at(-1500.0 + 250.0, -1500.0, 0.0), Monitor(LIM, 400.0)
    drive(world, monitor, lambda w: Command(0.0, math.radians(90.0)), 1.0)
    assert any(v.obstacle == "o1" for v in monitor.violations)
