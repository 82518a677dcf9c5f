"""A physical character controller: run, jump with coyote time and jump buffering.

The body is a capsule that never rotates; horizontal speed is steered toward the wanted
speed (so the character still pushes crates and is pushed by knock-back), vertical
motion is physics. Ground and wall contact come from the body's contact normals, and
the ground's own velocity is inherited so elevators and moving platforms carry it.
"""

from __future__ import annotations

from dataclasses import dataclass

import pymunk

from game.physics import contacts
from game.physics.world import Category, PhysicsWorld, shape_filter


@dataclass
class MoveTuning:
    run_speed: float = 6.0
    walk_speed: float = 2.2
    backward_speed: float = 3.2
    ground_accel: float = 60.0
    air_accel: float = 22.0
    jump_speed: float = 10.5
    jump_cut: float = 0.45  # vertical speed kept when jump is released early
    coyote_time: float = 0.10  # jump still allowed this long after leaving a ledge
    jump_buffer: float = 0.12  # a jump pressed this long before landing still happens
    max_fall: float = 22.0


class CharacterBody:
    """The physics half of a character: a capsule of ``height`` standing at its feet."""

    def __init__(
        self,
        world: PhysicsWorld,
        x: float,
        y: float,
        owner: object,
        category: int,
        height: float = 1.8,
        radius: float = 0.3,
        mass: float = 80.0,
        tuning: MoveTuning | None = None,
    ) -> None:
        self.world = world
        self.tuning = tuning or MoveTuning()
        self.height = height
        self.radius = radius
        self.body = pymunk.Body(mass, float("inf"))
        self.body.position = (x, y)
        self.shape = pymunk.Segment(self.body, (0, radius), (0, height - radius), radius)
        self.shape.friction = 0.0
        self.shape.elasticity = 0.0
        self.shape.owner = owner
        self.category = category
        others = Category.ALL & ~Category.CORPSE
        self.shape.filter = shape_filter(category, others)
        world.space.add(self.body, self.shape)
        self.grounded = False
        self.ground_velocity = (0.0, 0.0)
        self.wall = 0  # -1 wall on the left, +1 on the right, 0 none
        self.since_ground = 0.0
        self.jump_buffered = 0.0
        self.jumped = False  # set for one step when a jump starts
        self.landed = False  # set for one step on landing
        self.landing_speed = 0.0
        self._was_grounded = False
        self._sent_vy = 0.0  # the vertical speed the last control step sent the body off with

    # -- state -----------------------------------------------------------------
    @property
    def position(self) -> tuple[float, float]:
        return contacts.position(self.body)  # no Vec2d: read ~160 times a frame

    @property
    def velocity(self) -> tuple[float, float]:
        return contacts.velocity(self.body)

    def center(self) -> tuple[float, float]:
        x, y = self.position
        return (x, y + self.height * 0.5)

    def teleport(self, x: float, y: float) -> None:
        self.body.position = (x, y)
        self.body.velocity = (0.0, 0.0)
        self.world.space.reindex_shapes_for_body(self.body)

    def set_collides(self, solid: bool) -> None:
        """Dead characters stop blocking others (they still lie on the floor)."""
        category = self.category if solid else Category.CORPSE
        mask = (Category.ALL & ~Category.CORPSE) if solid else Category.SOLID
        self.shape.filter = shape_filter(category, mask)

    def remove(self) -> None:
        if self.body.space is not None:
            self.world.space.remove(self.body, self.shape)

    def sense_contacts(self) -> None:
        """Read ground and wall contact from this step's arbiters."""
        self.grounded, self.wall, self.ground_velocity = contacts.sense(self.body, self.shape)

    # -- control ---------------------------------------------------------------
    def control(self, dt: float, move: float, jump_pressed: bool, jump_held: bool, speed: float | None = None) -> None:
        """Steer for one fixed step. ``move`` in [-1, 1]; ``speed`` overrides run speed."""
        t = self.tuning
        self.sense_contacts()
        self.landed = self.grounded and not self._was_grounded
        if self.landed:
            # the contact has already stopped the body: the speed it came down with is the one it was sent with
            self.landing_speed = -self._sent_vy
        self.since_ground = 0.0 if self.grounded else self.since_ground + dt
        self.jump_buffered = t.jump_buffer if jump_pressed else max(0.0, self.jump_buffered - dt)
        self.jumped = False

        vx, vy = contacts.velocity(self.body)
        gx, gy = self.ground_velocity
        target = move * (t.run_speed if speed is None else speed) + gx
        accel = t.ground_accel if self.grounded else t.air_accel
        step = accel * dt
        vx = min(target, vx + step) if vx < target else max(target, vx - step)
        if self.wall and move * self.wall < 0 and not self.grounded:
            pass  # no wall-climbing: physics stops it
        if self.jump_buffered > 0 and self.since_ground <= t.coyote_time:
            vy = t.jump_speed + max(0.0, gy)
            self.jump_buffered = 0.0
            self.since_ground = t.coyote_time + 1.0
            self.jumped = True
        elif not jump_held and vy > 0 and not self.grounded:
            vy *= t.jump_cut ** (dt * 60.0)  # released early: a shorter hop
        if self.grounded and not self.jumped and gy != 0.0:
            vy = gy  # ride the elevator, do not bounce on it
        elif self.grounded and not self.jumped and move == 0.0 and vy < 0.0:
            vy = 0.0  # standing still on a slope: do not slide down it (a knock still lifts)
        vy = max(vy, -t.max_fall)
        contacts.set_velocity(self.body, vx, vy)
        self._sent_vy = vy
        self._was_grounded = self.grounded

    def knock(self, impulse_x: float, impulse_y: float) -> None:
        """Knock-back from a hit: an impulse through the centre of mass."""
        self.body.apply_impulse_at_local_point((impulse_x, impulse_y))
