"""The player: moves, jumps, aims left or right, fires while running, reloads, respawns."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from game.engine.events import PlayerInput
from game.gameplay.entities.character import Character
from game.gameplay.inventory import HEALTH_PACK, MAX_HEALTH, Inventory
from game.physics.world import Category

if TYPE_CHECKING:
    from game.gameplay.world import GameWorld

RESPAWN_DELAY = 2.5
LIVES = 3


class Player(Character):
    kind = "player"
    model_name = "soldier"

    def __init__(
        self,
        world: GameWorld,
        name: str,
        x: float,
        y: float,
        properties: dict[str, Any] | None = None,
        inventory: Inventory | None = None,
    ) -> None:
        super().__init__(world, name, x, y, Category.PLAYER, MAX_HEALTH, properties)
        self.inventory = inventory or Inventory.starting()
        self.checkpoint = (x, y)
        self.lives = LIVES
        self.reloading = 0.0
        self.input = PlayerInput()
        self.shots_fired = 0
        self.play("idle")

    def update(self, dt: float) -> None:
        inp = self.input
        if self.dead:
            self.dead_time += dt
            self.body.control(dt, 0.0, False, False)
            if self.dead_time >= RESPAWN_DELAY:
                self.world.player_died(self)
            self.animate(dt)
            return
        self.stun = max(0.0, self.stun - dt)
        move = 0.0 if self.stun > 0 else max(-1.0, min(1.0, inp.move))
        if inp.aim:
            self.facing = 1 if inp.aim > 0 else -1
        elif move:
            self.facing = 1 if move > 0 else -1
        backward = move * self.facing < 0
        speed = self.body.tuning.backward_speed if backward else None
        if self.stun > 0:
            self.body.sense_contacts()
        else:
            self.body.control(dt, move, inp.jump, inp.jump_held, speed)
        if self.body.jumped:
            self.world.emit("jump", self, position=self.position)
        if self.body.landed and self.body.landing_speed > 4.0:
            self.play("land")
            self.world.emit("land", self, position=self.position, speed=self.body.landing_speed)
        self._weapons(dt, inp)
        self._locomotion(move, backward)
        self.animate(dt)
        if self.position[1] < self.world.kill_height:
            self.health = 0.0
            self.die()

    def _weapons(self, dt: float, inp: PlayerInput) -> None:
        inv = self.inventory
        self.fire_cooldown = max(0.0, self.fire_cooldown - dt)
        if inp.use_health and inv.health_packs and self.health < self.max_health:
            inv.health_packs -= 1
            self.heal(HEALTH_PACK)
        if inp.switch_weapon and not self.reloading:
            inv.switch()
            self.world.emit("switch", self, weapon=inv.current)
        if self.reloading:
            self.reloading -= dt
            if self.reloading <= 0:
                self.reloading = 0.0
                inv.reload()
            return
        spec = inv.weapon.spec
        wants = inp.fire if spec.automatic else inp.fire_pressed
        if (inp.reload or (wants and not inv.can_fire())) and inv.needs_reload():
            self.reloading = spec.reload_time
            self.play("reload")
            self.world.emit("reload", self, weapon=inv.current)
            return
        if wants and self.fire_cooldown <= 0:
            if inv.can_fire():
                inv.use_round()
                self.fire_cooldown = spec.fire_interval
                spread = float(self.world.rng.normal(0.0, spec.spread)) if spec.spread > 0 else 0.0
                self.fire_bullet(spec.damage, spec.bullet_speed, "player", angle=spread)
                self.shots_fired += 1
                self.play("fire")
            else:
                self.fire_cooldown = spec.fire_interval
                self.world.emit("dry_fire", self, position=self.muzzle())

    def _locomotion(self, move: float, backward: bool) -> None:
        body = self.body
        if not body.grounded:
            self.set_locomotion("jump" if body.velocity[1] > 0.5 else "fall")
        elif abs(move) < 0.05:
            self.set_locomotion("idle")
        elif backward:
            self.set_locomotion("walk_backward")
        else:
            self.set_locomotion("run")

    def heal(self, amount: float) -> None:
        self.health = min(self.max_health, self.health + amount)
        self.world.emit("heal", self, amount=amount)

    def respawn(self) -> None:
        x, y = self.checkpoint
        self.body.teleport(x, y + 0.05)
        self.body.set_collides(True)
        self.health = self.max_health
        self.dead_time = 0.0
        self.reloading = 0.0
        if self.animator is not None:
            self.animator.stop_all()
        self.play("idle")
        self.prev_position = self.position
