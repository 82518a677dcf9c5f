"""A bot that plays the shipped levels: follows a route, fights the guards it sees.

Used by the headless demo (``sweetwater --headless --demo``) and by the gameplay tests
(the player can reach the exit). A route is a list of waypoints: ``("go", x, y)`` runs
to x (jumping over what blocks it, or up to y when y is higher and close);
``("leap", x, y, from_x)`` runs at full speed and jumps once past ``from_x`` (gaps);
``("ride", x, y)`` stands at x until carried up to y (elevators). Fighting overrides
the route while a guard is in sight.
"""

from __future__ import annotations

from dataclasses import dataclass

from game.engine.events import PlayerInput
from game.gameplay.entities.guard import Guard
from game.gameplay.world import GameWorld

Waypoint = tuple  # (mode, x, y) or ("leap", x, y, from_x)

ROUTES: dict[str, list[Waypoint]] = {
    "cellblock": [
        ("go", 41.0, 0.0),  # over the steps, down the ledge: the red keycard under the walkway
        ("go", 27.0, 1.3),
        ("go", 24.8, 2.6),  # back up the ledge and the top step
        ("leap", 30.0, 4.0, 25.7),  # across the gap onto the walkway
        ("go", 46.1, 4.0),  # through the red door onto the elevator
        ("ride", 46.1, 10.0),
        ("go", 62.0, 10.0),  # the exit
    ],
    "hangar": [
        ("go", 15.5, 1.2),
        ("go", 18.5, 2.4),
        ("go", 21.0, 3.6),
        ("go", 24.0, 4.8),
        ("go", 34.5, 4.8),  # the blue keycard on the low catwalk
        ("go", 38.5, 0.3),  # drop to the floor, onto the elevator
        ("ride", 38.5, 9.0),
        ("go", 59.5, 9.0),
        ("go", 61.5, 4.5),
        ("go", 64.0, 0.0),
        ("go", 76.0, 0.0),  # through the blue door to the escape ship
    ],
}
SIGHT = 13.0
ARRIVE = 0.35


@dataclass
class BotStats:
    shots: int = 0
    waypoint: int = 0


class Bot:
    """Produces one PlayerInput per fixed step for the world's player."""

    def __init__(self, world: GameWorld, route: list[Waypoint] | None = None) -> None:
        self.world = world
        self.route = list(route if route is not None else ROUTES.get(world.level_name, []))
        self.index = 0
        self.step_count = 0
        self.stuck_time = 0.0
        self.last_x: float | None = None
        self.stats = BotStats()

    def target_guard(self) -> Guard | None:
        player = self.world.player
        assert player is not None  # GameWorld raises when a level has no player_start
        px, py = player.center()
        best, best_d = None, SIGHT
        for guard in self.world.of_kind(Guard):
            if guard.dead:
                continue
            gx, gy = guard.center()
            d = abs(gx - px)
            if d < best_d and abs(gy - py) < 1.5 and self.world.physics.line_of_sight((px, py + 0.4), (gx, gy + 0.4)):
                best, best_d = guard, d
        return best

    def next_input(self, dt: float) -> PlayerInput:
        self.step_count += 1
        player = self.world.player
        inp = PlayerInput()
        if player is None or player.dead:
            return inp
        x, y = player.position
        guard = self.target_guard()
        if guard is not None:
            gx = guard.position[0]
            inp.aim = 1 if gx > x else -1
            inp.fire = True
            inp.fire_pressed = self.step_count % 10 == 0
            if abs(gx - x) < 6.0:  # close: stand and shoot
                return inp
        if player.inventory.weapon.loaded == 0:
            inp.reload = True
        if self.index >= len(self.route):
            return inp
        mode, tx, ty, *extra = self.route[self.index]
        dx = tx - x
        body = player.body
        if mode == "leap":
            direction = 1.0 if dx > 0 else -1.0
            inp.move = direction
            inp.jump_held = True
            if body.grounded and (x - extra[0]) * direction >= 0:
                if y >= ty - 0.3 and abs(dx) < 1.0:
                    self._advance()
                elif y < ty - 0.3:
                    inp.jump = True
            if guard is None:
                inp.aim = 0
            return inp
        if mode == "ride":
            if y >= ty - 0.25:
                self._advance()
            elif abs(dx) > 0.15:
                inp.move = max(-1.0, min(1.0, dx * 2.0))
            return inp
        if abs(dx) <= ARRIVE and (ty <= y + 0.6 or not body.grounded):
            self._advance()
            return inp
        direction = 1.0 if dx > 0 else -1.0
        inp.move = direction if abs(dx) > 1.0 else direction * max(0.35, abs(dx))
        if guard is None:
            inp.aim = 0
        blocked = body.wall == int(direction)
        higher = ty - y > 0.6 and abs(dx) < 2.4
        self._track_stuck(x, dt)
        if body.grounded and (blocked or higher or self.stuck_time > 0.5):
            inp.jump = True
            self.stuck_time = 0.0
        inp.jump_held = True
        return inp

    def _advance(self) -> None:
        self.index += 1
        self.stats.waypoint = self.index
        self.stuck_time = 0.0

    def _track_stuck(self, x: float, dt: float) -> None:
        if self.last_x is not None and abs(x - self.last_x) < 0.005:
            self.stuck_time += dt
        else:
            self.stuck_time = 0.0
        self.last_x = x
