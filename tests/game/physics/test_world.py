"""The physics world: static level collision, ray casts, line of sight and gravity."""

from __future__ import annotations

import numpy as np
import pymunk
import pytest

from game.assets.level import Collision
from game.physics.world import GRAVITY, STEP, Category, PhysicsWorld, shape_filter

# A 10 m x 1 m slab, counter-clockwise, its top at y = 0.
SLAB = np.array([(-5.0, -1.0), (5.0, -1.0), (5.0, 0.0), (-5.0, 0.0)])


class Owner:
    """Stands in for an entity: ray hits report the shape's owner."""

    def __init__(self, name: str) -> None:
        self.name = name


def box(world: PhysicsWorld, x0: float, y0: float, x1: float, y1: float, category: int, owner: object) -> pymunk.Shape:
    """A kinematic box like a door's (or a crate's, by category) in the play plane."""
    body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    shape = pymunk.Poly(body, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
    shape.filter = shape_filter(category, Category.ALL)
    shape.owner = owner
    world.space.add(body, shape)
    return shape


def test_closed_polylines_add_every_edge_and_open_ones_one_fewer() -> None:
    world = PhysicsWorld()
    assert world.add_static_polylines([SLAB], closed=True) == 4
    assert world.add_static_polylines([SLAB], closed=False) == 3
    assert len(world.static_shapes) == 7
    seg = world.static_shapes[0]
    assert seg.body is world.space.static_body and seg.owner is None
    assert seg.filter.categories == Category.STATIC


def test_degenerate_polylines_add_nothing() -> None:
    world = PhysicsWorld()
    repeated = np.array([(0.0, 0.0), (0.0, 0.0), (1.0, 0.0), (1.0, 0.0)])
    assert world.add_static_polylines([np.zeros((1, 2)), np.zeros((0, 2))], closed=True) == 0
    assert world.add_static_polylines([repeated], closed=False) == 1  # zero-length edges dropped


def collision(polygons=(), chains=(), segments=None) -> Collision:
    segs = np.zeros((0, 2, 2), np.float32) if segments is None else np.asarray(segments, np.float32)
    return Collision(0.0, segs, tuple(polygons), tuple(chains), np.zeros((1, 1), np.uint8), (0.0, 0.0), 0.5)


def test_level_collision_uses_polygons_and_chains_not_also_segments() -> None:
    world = PhysicsWorld()
    ledge = np.array([(6.0, 2.0), (9.0, 2.0)])
    every_edge = [[(-5, -1), (5, -1)], [(5, -1), (5, 0)], [(5, 0), (-5, 0)], [(-5, 0), (-5, -1)], [(6, 2), (9, 2)]]
    assert world.add_level_collision(collision([SLAB], [ledge], every_edge)) == 5


def test_level_collision_falls_back_to_raw_segments() -> None:
    """A pack whose edges did not chain still collides, from its segment list."""
    world = PhysicsWorld()
    assert world.add_level_collision(collision(segments=[[(-5, 0), (5, 0)], [(5, 0), (5, 3)]])) == 2
    hit = world.raycast((0.0, 1.0), (0.0, -1.0), Category.ALL)
    assert hit is not None and hit.point[1] == pytest.approx(0.02, abs=1e-6)


def test_raycast_returns_the_nearest_hit_with_its_owner() -> None:
    world = PhysicsWorld()
    world.add_static_polylines([SLAB], closed=True)
    door = Owner("door")
    box(world, 1.0, 0.0, 1.4, 2.6, Category.MOVER, door)
    hit = world.raycast((-3.0, 1.0), (4.0, 1.0), Category.ALL)
    assert hit is not None and hit.owner is door
    assert hit.point[0] == pytest.approx(1.0, abs=1e-6)
    assert hit.normal == pytest.approx((-1.0, 0.0))
    assert hit.fraction == pytest.approx(4.0 / 7.0, abs=1e-6)
    down = world.raycast((0.0, 1.0), (0.0, -3.0), Category.ALL)
    assert down is not None and down.owner is None  # the level
    assert down.point[1] == pytest.approx(0.02, abs=1e-6)  # segments are WALL_RADIUS thick


def test_raycast_skips_the_ignored_owner_sensors_and_masked_categories() -> None:
    world = PhysicsWorld()
    shooter, guard, crate = Owner("shooter"), Owner("guard"), Owner("crate")
    box(world, -0.3, 0.0, 0.3, 1.8, Category.PLAYER, shooter)
    sensor = pymunk.Segment(world.space.static_body, (1.0, 0.0), (1.0, 2.0), 0.1)
    sensor.sensor = True
    sensor.owner = None
    world.space.add(sensor)
    box(world, 2.0, 0.0, 2.6, 1.8, Category.GUARD, guard)
    box(world, 4.0, 0.0, 5.0, 1.0, Category.CRATE, crate)
    ray = ((0.0, 0.5), (8.0, 0.5))
    assert world.raycast(*ray, Category.ALL).owner is shooter
    assert world.raycast(*ray, Category.ALL, ignore=shooter).owner is guard
    assert world.raycast(*ray, Category.SOLID, ignore=shooter).owner is crate  # guards are not solid
    assert world.raycast(*ray, Category.STATIC) is None  # only the sensor and movers there


def test_line_of_sight_is_blocked_by_level_doors_and_crates_only() -> None:
    world = PhysicsWorld()
    world.add_static_polylines([np.array([(10.0, 0.0), (10.5, 0.0), (10.5, 3.0), (10.0, 3.0)])], closed=True)
    box(world, 2.0, 0.0, 2.6, 1.8, Category.GUARD, Owner("guard"))
    box(world, 4.0, 0.0, 4.4, 2.6, Category.MOVER, Owner("door"))
    box(world, 6.0, 0.0, 7.0, 1.0, Category.CRATE, Owner("crate"))
    eye = (0.0, 1.5)
    assert world.line_of_sight(eye, (3.5, 1.5))  # through a character
    assert not world.line_of_sight(eye, (5.0, 1.5))  # the door
    assert world.line_of_sight((5.0, 2.0), (8.0, 2.0))  # over the crate
    assert not world.line_of_sight((5.0, 0.5), (8.0, 0.5))  # into it
    assert not world.line_of_sight((8.0, 1.5), (12.0, 1.5))  # the wall
    assert world.line_of_sight((8.0, 3.5), (12.0, 3.5))  # above it


def test_gravity_pulls_down_at_the_tuned_rate() -> None:
    world = PhysicsWorld()
    body = pymunk.Body(1.0, pymunk.moment_for_circle(1.0, 0, 0.1))
    world.space.add(body, pymunk.Circle(body, 0.1))
    for _ in range(60):
        world.step()
    assert body.velocity.y == pytest.approx(GRAVITY * 60 * STEP)
    assert body.velocity.x == 0.0
    assert -GRAVITY / 2 * 1.1 > -body.position.y > -GRAVITY / 2 * 0.9  # about g t^2 / 2 after 1 s


def test_categories_keep_characters_and_sensors_out_of_solid() -> None:
    assert Category.SOLID & Category.CHARACTERS == 0
    assert Category.SOLID & (Category.SENSOR | Category.CORPSE) == 0
    assert Category.SOLID & Category.STATIC and Category.SOLID & Category.MOVER and Category.SOLID & Category.CRATE
    bits = [Category.STATIC, Category.PLAYER, Category.GUARD, Category.SENSOR, Category.MOVER, Category.CRATE]
    assert len({*bits, Category.CORPSE}) == 7 and all(b & (b - 1) == 0 for b in bits)  # one bit each
