"""A bullet: moves fast, checked by a segment cast every step so it never tunnels."""

from __future__ import annotations

from typing import TYPE_CHECKING

from game.gameplay.entities.base import Entity
from game.physics.world import Category

if TYPE_CHECKING:
    from game.gameplay.world import GameWorld

LIFETIME = 1.5


class Projectile(Entity):
    kind = "projectile"

    def __init__(
        self,
        world: GameWorld,
        name: str,
        x: float,
        y: float,
        vx: float,
        vy: float,
        damage: float,
        owner: Entity,
        team: str,
        cast_from: tuple[float, float] | None = None,
    ) -> None:
        super().__init__(world, name, x, y)
        # The first cast starts here (inside the shooter), so a muzzle poking through a wall or
        # door the shooter stands against does not put the bullet past it.
        self.cast_from = cast_from
        self.velocity = (vx, vy)
        self.damage_amount = damage
        self.owner = owner
        self.team = team
        self.age = 0.0
        target = Category.GUARD if team == "player" else Category.PLAYER
        self.mask = Category.SOLID | target

    def update(self, dt: float) -> None:
        self.age += dt
        if self.age > LIFETIME:
            self.remove()
            return
        x, y = self.position
        vx, vy = self.velocity
        vy += self.world.physics.space.gravity.y * dt * 0.05  # bullets barely drop
        end = (x + vx * dt, y + vy * dt)
        start, self.cast_from = self.cast_from or (x, y), None
        hit = self.world.physics.raycast(start, end, self.mask, ignore=self.owner)
        if hit is None:
            self.position = end
            self.velocity = (vx, vy)
            return
        self.position = hit.point
        target = hit.owner
        if target is not None and hasattr(target, "health") and not getattr(target, "dead", True):
            target.damage(self.damage_amount, 1.0 if vx > 0 else -1.0, self.owner)
            self.world.emit("impact_flesh", self, position=hit.point, normal=hit.normal)
        else:
            if target is not None and hasattr(target, "push"):
                target.push(vx * 0.02 * self.damage_amount, hit.point)
            self.world.emit("impact", self, position=hit.point, normal=hit.normal)
        self.remove()
