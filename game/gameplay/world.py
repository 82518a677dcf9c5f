"""The game world: one level's physics, entities and rules, stepped at a fixed rate.

Everything here is deterministic: the same level, seed and inputs give the same run
(pymunk is deterministic for the same sequence of calls; randomness comes from one
seeded generator). Presentation (drawing, sound, particles) listens to the events the
world emits and never changes it.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from game.engine.events import PlayerInput
from game.errors import PackError
from game.gameplay.entities import Checkpoint, Crate, Door, Elevator, Entity, Exit, Guard, Pickup, Player
from game.gameplay.inventory import Inventory
from game.physics.world import STEP, PhysicsWorld

log = logging.getLogger(__name__)

INTRO_EVENT_TIME = 1.5  # the "mysterious event" that opens the cell doors
INTRO_RADIUS = 12.0


@dataclass
class GameEvent:
    """Something presentation may show or play: a shot, an impact, a pickup, a door..."""

    kind: str
    source: Entity | None
    data: dict[str, Any] = field(default_factory=dict)
    time: float = 0.0


class GameWorld:
    """A running level."""

    def __init__(
        self,
        level: Any = None,
        models: dict[str, Any] | None = None,
        seed: int = 1,
        inventory: Inventory | None = None,
        level_name: str = "",
    ) -> None:
        self.level = level
        self.level_name = level_name or (getattr(level, "name", "") if level is not None else "")
        self.models = models or {}
        self.rng = np.random.default_rng(seed)
        self.physics = PhysicsWorld()
        self.entities: list[Entity] = []
        self.player: Player | None = None
        self.time = 0.0
        self.steps = 0
        self.events: list[GameEvent] = []
        self.listeners: list[Callable[[GameEvent], None]] = []
        self.state = "playing"  # playing | complete | game_over
        self.next_level: str | None = None
        self.kill_height = -20.0
        self.intro_done = False
        self._pending: list[Entity] = []
        if level is not None:
            self._build_from_level(level, inventory)

    # -- construction ----------------------------------------------------------
    def _build_from_level(self, level: Any, inventory: Inventory | None) -> None:
        self.physics.add_level_collision(level.collision)
        ys = [p[:, 1].min() for p in level.collision.polygons if len(p)] or [0.0]
        self.kill_height = float(min(ys)) - 10.0
        start = None
        for ent in level.entities:
            x, y = float(ent.position[0]), float(ent.position[1])
            kind, props = ent.type, dict(ent.properties)
            if kind == "player_start":
                start = (x, y, props)
            elif kind == "guard":
                self.add(Guard(self, ent.name, x, y, props))
            elif kind == "pickup":
                self.add(Pickup(self, ent.name, x, y, props))
            elif kind == "door":
                self.add(Door(self, ent.name, x, y, props, ent.bounds))
            elif kind == "elevator":
                self.add(Elevator(self, ent.name, x, y, props, ent.bounds))
            elif kind == "exit":
                self.add(Exit(self, ent.name, x, y, props))
            elif kind == "checkpoint":
                self.add(Checkpoint(self, ent.name, x, y, props))
            elif kind == "crate":
                self.add(Crate(self, ent.name, x, y, props, ent.bounds))
            else:
                log.warning("level %s: unknown entity type %r (node %s) ignored", self.level_name, kind, ent.name)
        if start is None:
            where = getattr(level, "path", None) or f"level {self.level_name!r}"
            raise PackError(f"{where}: the level has no player_start entity")
        x, y, props = start
        self.spawn_player(x, y, props, inventory)

    def spawn_player(self, x: float, y: float, props: dict | None = None, inventory: Inventory | None = None) -> Player:
        self.player = Player(self, "player", x, y + 0.02, props, inventory)
        self.entities.insert(0, self.player)
        return self.player

    def add(self, entity: Entity) -> Entity:
        """Add an entity; during a step it joins at the end of that step."""
        self._pending.append(entity)
        return entity

    def make_animator(self, model_name: str):
        model = self.models.get(model_name)
        if model is None:
            return None
        from game.anim.animator import Animator

        return Animator.from_model(model)

    # -- events ------------------------------------------------------------------
    def emit(self, kind: str, source: Entity | None, **data: Any) -> None:
        event = GameEvent(kind, source, data, self.time)
        self.events.append(event)
        for listener in self.listeners:
            listener(event)

    def drain_events(self) -> list[GameEvent]:
        events, self.events = self.events, []
        return events

    # -- the step ------------------------------------------------------------------
    def step(self, player_input: PlayerInput | None = None, dt: float = STEP) -> None:
        """Advance the world one fixed step with the player's input for it."""
        if self._pending:
            self.entities.extend(self._pending)
            self._pending.clear()
        if self.state != "playing":
            return
        for entity in self.entities:
            entity.begin_step()
        if self.player is not None:
            self.player.input = player_input or PlayerInput()
        if not self.intro_done and self.time >= INTRO_EVENT_TIME:
            self._intro_event()
        for entity in self.entities:
            if entity.alive:
                entity.update(dt)
        self.physics.step(dt)
        self.entities = [e for e in self.entities if e.alive]
        if self._pending:
            self.entities.extend(self._pending)
            self._pending.clear()
        self.time += dt
        self.steps += 1

    def _intro_event(self) -> None:
        """The mysterious event: power fails, the cell doors near the start open."""
        self.intro_done = True
        self.emit("intro_event", None, position=self.player.position if self.player else (0, 0))
        px = self.player.position[0] if self.player else 0.0
        for door in self.of_kind(Door):
            if door.key == "none" and abs(door.base[0] - px) < INTRO_RADIUS:
                door.open()

    def of_kind(self, cls: type) -> list:
        return [e for e in self.entities + self._pending if isinstance(e, cls)]

    def find(self, name: str) -> Entity | None:
        return next((e for e in self.entities + self._pending if e.name == name), None)

    # -- rules ---------------------------------------------------------------------
    def level_complete(self, exit_entity: Exit) -> None:
        if self.state == "playing":
            self.state = "complete"
            self.next_level = exit_entity.next_level
            self.emit("level_complete", exit_entity, next=self.next_level)

    def player_died(self, player: Player) -> None:
        player.lives -= 1
        if player.lives <= 0:
            self.state = "game_over"
            self.emit("game_over", player)
        else:
            player.respawn()
            self.emit("respawn", player, position=player.position)

    def guards_alive(self) -> int:
        return sum(1 for g in self.of_kind(Guard) if not g.dead)
