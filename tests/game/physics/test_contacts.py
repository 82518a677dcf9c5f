"""contacts.sense, position and velocity (chipmunk's C accessors) against the pymunk-API reading it replaced,
step by step, on a scene with every kind of contact: static floor and walls, a moving
kinematic platform, dynamic crates, a sensor, and characters touching each other."""

from __future__ import annotations

import numpy as np
import pymunk

from game.physics import contacts
from game.physics.character import CharacterBody
from game.physics.world import STEP, Category, PhysicsWorld


def reference_sense(body: pymunk.Body, shape: pymunk.Shape) -> tuple[bool, int, tuple[float, float]]:
    """The pymunk-API version that CharacterBody.sense_contacts used before."""
    grounded, wall, ground_velocity = False, 0, (0.0, 0.0)

    def visit(arbiter: pymunk.Arbiter) -> None:
        nonlocal grounded, wall, ground_velocity
        first, second = arbiter.shapes
        mine = first is shape
        other = second if mine else first
        if other.sensor:
            return
        normal = arbiter.normal
        nx, ny = (normal.x, normal.y) if mine else (-normal.x, -normal.y)
        if ny < -0.6:
            grounded = True
            other_body = other.body
            assert other_body is not None
            v = other_body.velocity
            ground_velocity = (v.x, v.y) if other_body.body_type != pymunk.Body.DYNAMIC else (0.0, 0.0)
        elif abs(nx) > 0.8:
            wall = 1 if nx > 0 else -1

    body.each_arbiter(visit)
    return grounded, wall, ground_velocity


def scene() -> tuple[PhysicsWorld, list[CharacterBody], pymunk.Body]:
    world = PhysicsWorld()
    floor = [(-20.0, -2.0), (20.0, -2.0), (20.0, 0.0), (-20.0, 0.0)]
    left_wall = [(-20.0, 0.0), (-19.0, 0.0), (-19.0, 6.0), (-20.0, 6.0)]
    right_wall = [(4.0, 0.0), (5.0, 0.0), (5.0, 6.0), (4.0, 6.0)]
    world.add_static_polylines([np.array(p) for p in (floor, left_wall, right_wall)], closed=True)
    platform = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    platform.position = (-10.0, 1.0)
    platform.velocity = (0.7, 0.4)
    world.space.add(platform, pymunk.Poly.create_box(platform, (3.0, 0.2)))
    for x in (-4.0, 1.0):
        crate = pymunk.Body(20.0, pymunk.moment_for_box(20.0, (0.8, 0.8)))
        crate.position = (x, 0.4)
        world.space.add(crate, pymunk.Poly.create_box(crate, (0.8, 0.8)))
    sensor = pymunk.Poly.create_box(world.space.static_body, (2.0, 2.0))
    sensor.sensor = True
    world.space.add(sensor)
    bodies = [
        CharacterBody(world, x, y, None, Category.GUARD)
        for x, y in ((-10.0, 1.4), (-4.0, 1.0), (0.0, 0.02), (0.5, 0.02), (3.5, 0.02), (-18.5, 0.02), (8.0, 3.0))
    ]
    return world, bodies, platform


def test_sense_equals_the_pymunk_reading_on_every_step() -> None:
    world, bodies, platform = scene()
    kinds = set()
    for step in range(240):
        for i, body in enumerate(bodies):
            got = contacts.sense(body.body, body.shape)
            assert got == reference_sense(body.body, body.shape), (step, i)
            assert contacts.position(body.body) == tuple(body.body.position)
            assert contacts.velocity(body.body) == tuple(body.body.velocity)
            kinds.add((got[0], got[1], got[2] != (0.0, 0.0)))
            move = 0.0 if i == 0 else (-1.0, 1.0)[(step // 40 + i) % 2]  # the first rides the platform
            body.control(STEP, move, step % 50 == i, True)
        platform.velocity = (0.7 if step % 120 < 60 else -0.7, 0.4 if step % 80 < 40 else -0.4)
        world.step()
    assert (True, 0, True) in kinds  # riding the platform
    assert (True, 0, False) in kinds and (False, 0, False) in kinds
    assert any(wall != 0 for _, wall, _ in kinds)
