"""What player and guards share: a physical body, health, a weapon hand, animations."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from game.gameplay.entities.base import Entity
from game.physics.character import CharacterBody, MoveTuning

if TYPE_CHECKING:
    from game.gameplay.world import GameWorld

MUZZLE_HEIGHT = 1.38
MUZZLE_FORWARD = 0.62


class Character(Entity):
    """A walking, shooting, animated entity with a capsule body."""

    model_name = ""

    def __init__(
        self,
        world: GameWorld,
        name: str,
        x: float,
        y: float,
        category: int,
        health: float,
        properties: dict[str, Any] | None = None,
        tuning: MoveTuning | None = None,
    ) -> None:
        super().__init__(world, name, x, y, properties)
        self.body = CharacterBody(world.physics, x, y, self, category, tuning=tuning)
        self.health = health
        self.max_health = health
        facing = self.properties.get("facing", "right")
        self.facing = -1 if facing == "left" else 1
        self.stun = 0.0
        self.dead_time = 0.0
        self.animator = world.make_animator(self.model_name)
        self.fire_cooldown = 0.0

    @property
    def position(self) -> tuple[float, float]:
        try:  # read about 100 times a step: a try costs nothing where hasattr costs a lookup
            return self.body.position
        except AttributeError:  # during __init__, before the body exists
            return self._position

    @position.setter
    def position(self, value: tuple[float, float]) -> None:
        self._position = (float(value[0]), float(value[1]))

    @property
    def dead(self) -> bool:
        return self.health <= 0

    def center(self) -> tuple[float, float]:
        return self.body.center()

    def muzzle(self) -> tuple[float, float]:
        x, y = self.position
        return (x + self.facing * MUZZLE_FORWARD, y + MUZZLE_HEIGHT)

    def damage(self, amount: float, knock_x: float, source: Entity | None) -> None:
        if self.dead:
            return
        self.health = max(0.0, self.health - amount)
        self.body.knock(knock_x * 60.0, 120.0)
        self.stun = 0.18
        self.world.emit("hit", self, position=self.center(), amount=amount)
        if self.dead:
            self.die()
        else:
            self.play("hit")

    def die(self) -> None:
        self.body.set_collides(False)
        self.dead_time = 0.0
        self.stop_all_but("die")
        self.play("die")
        self.world.emit("death", self, position=self.center())

    # -- animation helpers (no-ops when the world has no models) --------------
    def play(self, name: str, restart: bool = True) -> None:
        if self.animator is not None and name in self.animator.clips:
            self.animator.play(name, restart=restart)

    def stop(self, name: str) -> None:
        if self.animator is not None:
            self.animator.stop(name)

    def is_playing(self, name: str) -> bool:
        return self.animator is not None and self.animator.is_playing(name)

    def stop_all_but(self, keep: str) -> None:
        if self.animator is not None:
            for inst in list(self.animator.instances):
                if inst.name != keep:
                    self.animator.stop(inst.name, immediate=True)

    def set_locomotion(self, name: str) -> None:
        """Switch the priority-0/1 base animation (idle, run, jump...), keeping actions."""
        animator = self.animator
        if animator is None or name not in animator.clips:
            return
        current = None  # the first instance of ``name``: what is_playing(name) looks at
        for inst in list(animator.instances):
            if inst.name == name:
                current = current or inst
            elif inst.priority <= 1 and inst.stopping is None:
                animator.stop(inst.name)
        if current is None or current.stopping is not None:
            animator.play(name, restart=False)

    def animate(self, dt: float) -> None:
        if self.animator is not None:
            self.animator.advance(dt)

    def fire_bullet(self, damage: float, speed: float, team: str, angle: float = 0.0) -> None:
        """Spawn a projectile from the muzzle in the facing direction, ``angle`` radians
        above the horizontal."""
        from game.gameplay.entities.projectile import Projectile

        mx, my = self.muzzle()
        vx = self.facing * speed * math.cos(angle)
        vy = speed * math.sin(angle)
        cast_from = (self.position[0], my)  # from inside the shooter: see Projectile
        self.world.add(Projectile(self.world, f"{self.name}.bullet", mx, my, vx, vy, damage, self, team, cast_from))
        self.world.emit("shot", self, position=(mx, my), facing=self.facing)
