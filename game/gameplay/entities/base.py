"""The Entity base class: a named thing in the level, updated every fixed step."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from game.gameplay.world import GameWorld


class Entity:
    """Base of player, guards, projectiles, pickups, doors, elevators, the exit...

    ``update(dt)`` runs once per fixed simulation step. ``prev_position`` is the
    position at the start of the step, so rendering can interpolate between steps.
    """

    kind = "entity"

    def __init__(
        self, world: GameWorld, name: str, x: float, y: float, properties: dict[str, Any] | None = None
    ) -> None:
        self.world = world
        self.name = name
        self.properties = dict(properties or {})
        self.alive = True
        self._position = (float(x), float(y))
        self.prev_position = self._position

    @property
    def position(self) -> tuple[float, float]:
        return self._position

    @position.setter
    def position(self, value: tuple[float, float]) -> None:
        self._position = (float(value[0]), float(value[1]))

    def begin_step(self) -> None:
        self.prev_position = self.position

    def update(self, dt: float) -> None:
        """Advance one fixed step (override)."""

    def damage(self, amount: float, knock_x: float, source: Entity | None) -> None:
        """Take a hit (override where it matters)."""

    def remove(self) -> None:
        """Leave the world (bodies are removed from physics)."""
        self.alive = False

    def interpolated(self, alpha: float) -> tuple[float, float]:
        (x0, y0), (x1, y1) = self.prev_position, self.position
        return (x0 + (x1 - x0) * alpha, y0 + (y1 - y0) * alpha)

    def __repr__(self) -> str:
        x, y = self.position
        return f"{type(self).__name__}({self.name!r}, {x:.2f}, {y:.2f})"
