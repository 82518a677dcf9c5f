"""The physics world: pymunk (Chipmunk2D) in the game's play plane (x right, y up, metres).

The game is 2.5D: play happens in the plane z = 0, so the level's collision is its
cross-section there (baked by the compiler as segments and polygons) and every body is
2D. Collision categories keep bullets, sensors and characters apart.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pymunk

GRAVITY = -25.0  # m/s^2: snappier than 9.81, as platformers are
STEP = 1.0 / 60.0
WALL_RADIUS = 0.02


class Category:
    """Collision category bits (pymunk.ShapeFilter)."""

    STATIC = 1 << 0
    PLAYER = 1 << 1
    GUARD = 1 << 2
    SENSOR = 1 << 3  # pickups, triggers
    MOVER = 1 << 4  # doors, elevators
    CRATE = 1 << 5
    CORPSE = 1 << 6
    SOLID = STATIC | MOVER | CRATE
    CHARACTERS = PLAYER | GUARD
    ALL = 0xFFFFFFFF


def shape_filter(category: int, collides_with: int) -> pymunk.ShapeFilter:
    return pymunk.ShapeFilter(categories=category, mask=collides_with)


@dataclass
class RayHit:
    point: tuple[float, float]
    normal: tuple[float, float]
    fraction: float
    shape: pymunk.Shape
    owner: Any  # the entity the shape belongs to, or None for the level


class PhysicsWorld:
    """A pymunk space holding the level's collision and the entities' bodies."""

    def __init__(self, gravity: float = GRAVITY) -> None:
        self.space = pymunk.Space()
        self.space.gravity = (0.0, gravity)
        self.space.collision_slop = 0.005
        self.space.iterations = 20
        self.static_shapes: list[pymunk.Shape] = []

    def add_static_polylines(self, lines: Iterable[np.ndarray], closed: bool, friction: float = 0.9) -> int:
        """Level collision: each polyline's edges as static segments; returns the count."""
        count = 0
        for points in lines:
            pts = np.asarray(points, dtype=np.float64)
            if len(pts) < 2:
                continue
            ends = np.roll(pts, -1, axis=0) if closed else pts[1:]
            starts = pts if closed else pts[:-1]
            for a, b in zip(starts, ends, strict=True):
                if np.allclose(a, b):
                    continue
                seg = pymunk.Segment(self.space.static_body, tuple(a), tuple(b), WALL_RADIUS)
                seg.friction = friction
                seg.filter = shape_filter(Category.STATIC, Category.ALL)
                seg.owner = None
                self.space.add(seg)
                self.static_shapes.append(seg)
                count += 1
        return count

    def add_level_collision(self, collision: Any) -> int:
        """Add a level's baked play-plane section (game.assets.level.Collision)."""
        count = self.add_static_polylines(collision.polygons, closed=True)
        count += self.add_static_polylines(collision.chains, closed=False)
        if count == 0 and len(collision.segments):
            count += self.add_static_polylines(list(collision.segments), closed=False)
        return count

    def raycast(
        self, start: tuple[float, float], end: tuple[float, float], mask: int, ignore: Any = None
    ) -> RayHit | None:
        """The first shape a segment hits (shapes of ``ignore`` skipped)."""
        query_filter = shape_filter(Category.ALL, mask)
        hits = self.space.segment_query(start, end, 0.0, query_filter)
        best = None
        for hit in hits:
            owner = getattr(hit.shape, "owner", None)
            if ignore is not None and owner is ignore:
                continue
            if hit.shape.sensor:
                continue
            if best is None or hit.alpha < best.alpha:
                best = hit
        if best is None:
            return None
        return RayHit(
            (best.point.x, best.point.y),
            (best.normal.x, best.normal.y),
            best.alpha,
            best.shape,
            getattr(best.shape, "owner", None),
        )

    def line_of_sight(self, start: tuple[float, float], end: tuple[float, float]) -> bool:
        """True when no level geometry, door or crate lies between the two points."""
        return self.raycast(start, end, Category.SOLID) is None

    def step(self, dt: float = STEP) -> None:
        self.space.step(dt)
