"""A prison guard: a small state machine (patrol, alert, attack, cover, advance, hit, dead)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from game.gameplay.entities.character import Character
from game.physics.character import MoveTuning
from game.physics.world import Category

if TYPE_CHECKING:
    from game.gameplay.world import GameWorld

SIGHT_RANGE = 14.0
SIGHT_HEIGHT = 3.5  # how far above or below the guard it looks
REACTION = 0.55  # seconds from noticing to the first shot (the aim)
BURST = 3
BURST_GAP = 0.16
BURST_PAUSE = 1.3
GIVE_UP = 3.0
COVER_HEALTH = 35.0
COVER_TIME = 2.0
ADVANCE_BEYOND = 9.0
GUARD_DAMAGE = 9.0
GUARD_BULLET_SPEED = 28.0
GUARD_SPREAD = 0.05


class Guard(Character):
    kind = "guard"
    model_name = "guard"

    def __init__(
        self, world: GameWorld, name: str, x: float, y: float, properties: dict[str, Any] | None = None
    ) -> None:
        tuning = MoveTuning(run_speed=3.6, walk_speed=1.6)
        super().__init__(world, name, x, y, Category.GUARD, 60.0, properties, tuning)
        patrol = float(self.properties.get("patrol", 4.0))
        self.home = x
        self.patrol_min, self.patrol_max = x - patrol / 2, x + patrol / 2
        self.state = "patrol"
        self.state_time = 0.0
        self.last_seen = -1e9
        self.burst_left = 0
        self.shots_fired = 0
        self.play("idle")

    def set_state(self, state: str) -> None:
        if state != self.state:
            self.state = state
            self.state_time = 0.0
            self.world.emit("guard_state", self, state=state)

    def sees_player(self) -> bool:
        player = self.world.player
        if player is None or player.dead:
            return False
        (gx, gy), (px, py) = self.center(), player.center()
        dx, dy = px - gx, py - gy
        if abs(dx) > SIGHT_RANGE or abs(dy) > SIGHT_HEIGHT:
            return False
        if self.state in ("patrol",) and dx * self.facing < 0:
            return False  # it is behind him
        eye = (gx, gy + 0.6)
        return self.world.physics.line_of_sight(eye, (px, py + 0.3))

    def update(self, dt: float) -> None:
        if self.dead:
            self.dead_time += dt
            self.body.control(dt, 0.0, False, False)
            self.animate(dt)
            return
        self.state_time += dt
        self.stun = max(0.0, self.stun - dt)
        self.fire_cooldown = max(0.0, self.fire_cooldown - dt)
        sees = self.sees_player()
        if sees:
            self.last_seen = self.world.time
        move, speed = self._think(dt, sees)
        if self.stun > 0:
            move = 0.0
            self.body.sense_contacts()
        else:
            self.body.control(dt, move, False, False, speed)
        if abs(move) > 0.05 and self.body.grounded:
            self.set_locomotion("patrol")
        else:
            self.set_locomotion("idle")
        self.animate(dt)

    def _think(self, dt: float, sees: bool) -> tuple[float, float]:
        """Decide this step's movement and shooting; returns (move, speed)."""
        player = self.world.player
        tuning = self.body.tuning
        if self.state == "patrol":
            if sees:
                self.set_state("alert")
                self.world.emit("alert", self, position=self.center())
                return 0.0, 0.0
            if self.patrol_max <= self.patrol_min:
                return 0.0, 0.0  # a sentry (patrol 0): stands facing its way, not turning on the spot each step
            x = self.position[0]
            if x >= self.patrol_max:
                self.facing = -1
            elif x <= self.patrol_min:
                self.facing = 1
            if self.body.wall == self.facing:
                self.facing = -self.facing
            return float(self.facing), tuning.walk_speed
        dx = player.position[0] - self.position[0] if player else 0.0
        if dx:
            self.facing = 1 if dx > 0 else -1
        lost = self.world.time - self.last_seen > GIVE_UP
        if lost:
            self.stop("aim")
            self.set_state("patrol")
            return 0.0, 0.0
        if self.state == "alert":
            self.play("aim", restart=False)
            if self.state_time >= REACTION:
                self.set_state("attack")
                self.burst_left = BURST
            return 0.0, 0.0
        if self.state == "cover":
            if self.state_time >= COVER_TIME:
                self.set_state("attack")
                self.burst_left = BURST
            return -float(self.facing), tuning.run_speed  # back away from the player
        if self.state == "advance":
            if abs(dx) < ADVANCE_BEYOND * 0.7 or not sees:
                self.set_state("attack")
            return float(self.facing), tuning.walk_speed * 1.5
        # attack
        self.play("aim", restart=False)
        if self.health < COVER_HEALTH and self.state_time > 0.5 and abs(dx) < ADVANCE_BEYOND:
            self.set_state("cover")
            return 0.0, 0.0
        if sees and abs(dx) > ADVANCE_BEYOND:
            self.set_state("advance")
            return 0.0, 0.0
        if sees and self.fire_cooldown <= 0:
            if self.burst_left > 0:
                self._shoot()
                self.burst_left -= 1
                self.fire_cooldown = BURST_GAP
            else:
                self.burst_left = BURST
                self.fire_cooldown = BURST_PAUSE
        return 0.0, 0.0

    def _shoot(self) -> None:
        player = self.world.player
        assert player is not None  # guards shoot only at a player they see
        mx, my = self.muzzle()
        px, py = player.center()
        aim = math.atan2(py + 0.2 - my, abs(px - mx))  # at the chest
        spread = float(self.world.rng.normal(0.0, GUARD_SPREAD))
        self.fire_bullet(GUARD_DAMAGE, GUARD_BULLET_SPEED, "guards", angle=aim + spread)
        self.shots_fired += 1
        self.play("fire")

    def damage(self, amount: float, knock_x: float, source) -> None:
        super().damage(amount, knock_x, source)
        if not self.dead:
            self.last_seen = self.world.time  # being shot reveals the shooter
            if self.state == "patrol":
                self.set_state("alert")

    def die(self) -> None:
        super().die()
        self.set_state("dead")
