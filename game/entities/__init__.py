"""Entities: everything that lives in a level. All derive from :class:`Entity`."""
from game.entities.base import Entity
from game.entities.character import Character
from game.entities.player import Player
from game.entities.guard import Guard
from game.entities.projectile import Projectile
from game.entities.props import Checkpoint, Crate, Door, Elevator, Exit, Pickup

__all__ = ["Entity", "Character", "Player", "Guard", "Projectile", "Pickup", "Door", "Elevator",
           "Exit", "Checkpoint", "Crate"]
