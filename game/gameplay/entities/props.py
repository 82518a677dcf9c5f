"""Level props: pickups, doors, elevators, crates, checkpoints and the exit."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import pymunk

from game.gameplay.entities.base import Entity
from game.gameplay.inventory import HEALTH_PACK
from game.physics.world import Category, shape_filter

if TYPE_CHECKING:
    from game.gameplay.world import GameWorld

PICKUP_RADIUS = 0.6
DOOR_WIDTH = 0.4
DOOR_HEIGHT = 2.6
DOOR_OPEN_TIME = 0.8
DOOR_REACH = 1.6


def _extent(bounds, default: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    """An entity mesh's box in the play plane, relative to its node (or a default)."""
    if bounds:
        (x0, y0, *_), (x1, y1, *_) = bounds
        if x1 - x0 > 0.05 and y1 - y0 > 0.05:
            return (float(x0), float(y0), float(x1), float(y1))
    return default


class Trigger(Entity):
    """An area that notices the player (pickups, checkpoints, the exit)."""

    radius = PICKUP_RADIUS
    height = 1.8

    def player_inside(self) -> bool:
        player = self.world.player
        if player is None or player.dead:
            return False
        (px, py), (x, y) = player.position, self.position
        return abs(px - x) <= self.radius + 0.3 and y - 0.5 <= py + 0.9 <= y + self.height + 0.5


class Pickup(Trigger):
    kind = "pickup"

    def __init__(
        self, world: GameWorld, name: str, x: float, y: float, properties: dict[str, Any] | None = None
    ) -> None:
        super().__init__(world, name, x, y, properties)
        self.item = str(self.properties.get("item", "ammo"))
        self.amount = int(self.properties.get("amount", 12))
        self.spin = 0.0
        self.height = 1.2

    def update(self, dt: float) -> None:
        self.spin += dt
        if self.player_inside() and self.give(self.world.player):
            self.world.emit("pickup", self, item=self.item, position=self.position)
            self.remove()

    def give(self, player) -> bool:
        inv = player.inventory
        if self.item == "health":
            if player.health >= player.max_health:
                inv.health_packs += 1  # kept for later (H)
            else:
                player.heal(HEALTH_PACK)
            return True
        if self.item == "ammo":
            inv.add_ammo(self.amount)
            return True
        if self.item in ("rifle", "pistol"):
            inv.add_weapon(self.item)
            return True
        if self.item.startswith("keycard_"):
            inv.keys.add(self.item[len("keycard_") :])
            return True
        return False


class Checkpoint(Trigger):
    kind = "checkpoint"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.reached = False
        self.radius = 1.0

    def update(self, dt: float) -> None:
        if not self.reached and self.player_inside():
            assert self.world.player is not None  # player_inside() says there is one
            self.reached = True
            self.world.player.checkpoint = self.position
            self.world.emit("checkpoint", self, position=self.position)


class Exit(Trigger):
    kind = "exit"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.radius = 1.0
        self.height = 2.5
        self.next_level = self.properties.get("next")

    def update(self, dt: float) -> None:
        if self.player_inside():
            self.world.level_complete(self)


class BodyEntity(Entity):
    """An entity whose position is its pymunk body's (once the body exists)."""

    @property
    def position(self) -> tuple[float, float]:
        if hasattr(self, "body"):
            return (self.body.position.x, self.body.position.y)
        return self._position

    @position.setter
    def position(self, value: tuple[float, float]) -> None:
        self._position = (float(value[0]), float(value[1]))


class Mover(BodyEntity):
    """A kinematic box in the play plane: doors and elevators.

    ``extent`` is the box relative to the entity's position: (x0, y0, x1, y1).
    """

    def __init__(
        self,
        world: GameWorld,
        name: str,
        x: float,
        y: float,
        extent: tuple[float, float, float, float],
        properties: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(world, name, x, y, properties)
        x0, y0, x1, y1 = extent
        self.extent = extent
        self.size = (x1 - x0, y1 - y0)
        self.body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.body.position = (x, y)
        self.shape = pymunk.Poly(self.body, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
        self.shape.friction = 1.0
        self.shape.owner = self
        self.shape.filter = shape_filter(Category.MOVER, Category.ALL)
        world.physics.space.add(self.body, self.shape)
        self.base = (x, y)

    @property
    def top(self) -> float:
        return self.body.position.y + self.extent[3]

    def move_towards(self, target_y: float, speed: float, dt: float) -> bool:
        """Set the velocity to reach target_y; True when there."""
        y = self.body.position.y
        if abs(target_y - y) <= speed * dt:
            self.body.velocity = (0.0, (target_y - y) / dt if dt > 0 else 0.0)
            return abs(target_y - y) < 1e-4
        self.body.velocity = (0.0, speed if target_y > y else -speed)
        return False


class Door(Mover):
    kind = "door"

    def __init__(
        self, world: GameWorld, name: str, x: float, y: float, properties: dict[str, Any] | None = None, bounds=None
    ) -> None:
        props = properties or {}
        height = float(props.get("open_height", DOOR_HEIGHT))
        extent = _extent(bounds, (-DOOR_WIDTH / 2, 0.0, DOOR_WIDTH / 2, height))
        super().__init__(world, name, x, y, extent, props)
        self.key = str(self.properties.get("key", "none"))
        self.open_height = float(self.properties.get("open_height", self.size[1]))
        self.opening = False
        self.locked_notice = 0.0

    @property
    def is_open(self) -> bool:
        return self.body.position.y >= self.base[1] + self.open_height - 1e-3

    def open(self) -> None:
        if not self.opening:
            self.opening = True
            self.world.emit("door", self, position=self.position)

    def update(self, dt: float) -> None:
        self.locked_notice = max(0.0, self.locked_notice - dt)
        player = self.world.player
        if not self.opening and player is not None and not player.dead:
            near = abs(player.position[0] - self.base[0]) < DOOR_REACH and abs(player.position[1] - self.base[1]) < 2.0
            if near and self.key != "none":
                if self.key in player.inventory.keys:
                    self.open()
                elif self.locked_notice <= 0:
                    self.locked_notice = 2.0
                    self.world.emit("locked", self, key=self.key, position=self.position)
        if self.opening:
            speed = self.open_height / DOOR_OPEN_TIME
            self.move_towards(self.base[1] + self.open_height, speed, dt)
        else:
            self.body.velocity = (0.0, 0.0)


class Elevator(Mover):
    """A platform that carries whoever stands on it to the other end of its travel."""

    kind = "elevator"
    WAIT = 0.6

    def __init__(
        self, world: GameWorld, name: str, x: float, y: float, properties: dict[str, Any] | None = None, bounds=None
    ) -> None:
        props = properties or {}
        super().__init__(world, name, x, y, _extent(bounds, (-1.0, -0.3, 1.0, 0.0)), props)
        self.travel = float(self.properties.get("travel", 6.0))
        self.speed = float(self.properties.get("speed", 2.0))
        self.wait = float(self.properties.get("wait", self.WAIT))
        self.at_top = False
        self.moving = False
        self.occupied_time = 0.0
        self.trips = 0
        self.rider_must_leave = False  # after a trip it waits for its rider to step off

    def _player_at(self, floor_y: float, margin: float, tolerance: float) -> bool:
        """Is the (living) player standing in the shaft's width at height ``floor_y``?"""
        player = self.world.player
        if player is None or player.dead:
            return False
        px, py = player.position
        x0, _, x1, _ = self.extent
        x = self.position[0]
        return x + x0 - margin < px < x + x1 + margin and abs(py - floor_y) < tolerance

    def rider_on(self) -> bool:
        return self._player_at(self.top, 0.1, 0.25)

    def called_from_other_end(self) -> bool:
        """The player waits where the platform is not (it fell, or came back): fetch them."""
        other_top = self.base[1] + self.extent[3] + (0.0 if self.at_top else self.travel)
        return self._player_at(other_top, 0.5, 0.3)

    def update(self, dt: float) -> None:
        if self.moving:
            target = self.base[1] + (self.travel if self.at_top else 0.0)
            if self.move_towards(target, self.speed, dt):
                self.moving = False
                self.body.velocity = (0.0, 0.0)
                self.trips += 1
                self.rider_must_leave = True
                self.world.emit("elevator_stop", self, position=self.position)
            return
        self.body.velocity = (0.0, 0.0)
        riding = self.rider_on()
        if not riding:
            self.rider_must_leave = False
        if (riding and not self.rider_must_leave) or (not riding and self.called_from_other_end()):
            self.occupied_time += dt
            if self.occupied_time >= self.wait:
                self.at_top = not self.at_top
                self.moving = True
                self.occupied_time = 0.0
                self.world.emit("elevator_start", self, position=self.position)
        else:
            self.occupied_time = 0.0


class Crate(BodyEntity):
    """A pushable box: a dynamic body the characters can shove along."""

    kind = "crate"

    def __init__(
        self, world: GameWorld, name: str, x: float, y: float, properties: dict[str, Any] | None = None, bounds=None
    ) -> None:
        super().__init__(world, name, x, y, properties)
        x0, y0, x1, y1 = _extent(bounds, (-0.6, -0.6, 0.6, 0.6))
        w, h = x1 - x0, y1 - y0
        self.size = (w, h)
        mass = float(self.properties.get("mass", 25.0))
        self.body = pymunk.Body(mass, pymunk.moment_for_box(mass, (w, h)))
        self.body.position = (x, y)
        self.shape = pymunk.Poly.create_box(self.body, (w, h), radius=0.01)
        self.shape.friction = 0.6
        self.shape.owner = self
        self.shape.filter = shape_filter(Category.CRATE, Category.ALL)
        world.physics.space.add(self.body, self.shape)

    @property
    def angle(self) -> float:
        return float(self.body.angle)

    def push(self, impulse: float, point: tuple[float, float]) -> None:
        self.body.apply_impulse_at_world_point((impulse, 0.0), point)
