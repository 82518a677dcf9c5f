"""Small hand-built worlds for entity tests: a floor, a player, whatever a test adds."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from game.engine.events import PlayerInput
from game.gameplay.world import GameEvent, GameWorld

IDLE = PlayerInput()
FLOOR = [(-40.0, -2.0), (40.0, -2.0), (40.0, 0.0), (-40.0, 0.0)]  # its top at y = 0


def make_world(*solids: list[tuple[float, float]], player: tuple[float, float] | None = (0.0, 0.0)) -> GameWorld:
    """A GameWorld with no level: a long floor, extra closed solids, the player (settled) and no intro event."""
    world = GameWorld(seed=3)
    world.physics.add_static_polylines([np.array(s) for s in (FLOOR, *solids)], closed=True)
    world.intro_done = True  # tests that want the blast call world._intro_event or reset this
    if player is not None:
        world.spawn_player(*player)
        run(world, IDLE, steps=30)
    return world


def wall(x0: float, x1: float, height: float = 4.0, bottom: float = 0.0) -> list[tuple[float, float]]:
    """A closed block standing on the floor from x0 to x1."""
    return [(x0, bottom), (x1, bottom), (x1, bottom + height), (x0, bottom + height)]


def run(
    world: GameWorld,
    inputs: PlayerInput | Callable[[], PlayerInput] = IDLE,
    seconds: float = 0.0,
    steps: int | None = None,
    until: Callable[[], bool] | None = None,
) -> int:
    """Step the world; returns the steps run (fewer when ``until`` came true or the level ended)."""
    count = steps if steps is not None else round(seconds * 60)
    for i in range(count):
        world.step(inputs() if callable(inputs) else inputs)
        if world.state != "playing" or (until is not None and until()):
            return i + 1
    return count


def record(world: GameWorld) -> list[GameEvent]:
    """Every event the world emits from now on."""
    seen: list[GameEvent] = []
    world.listeners.append(seen.append)
    return seen


def kinds(events: list[GameEvent]) -> list[str]:
    return [e.kind for e in events]


def put_player(world: GameWorld, x: float, y: float = 0.0) -> None:
    world.player.body.teleport(x, y + 0.02)
    world.player.prev_position = world.player.position
