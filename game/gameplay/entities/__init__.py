"""Entities: everything that lives in a level. All derive from :class:`Entity`."""

from game.gameplay.entities.base import Entity
from game.gameplay.entities.character import Character
from game.gameplay.entities.guard import Guard
from game.gameplay.entities.player import Player
from game.gameplay.entities.projectile import Projectile
from game.gameplay.entities.props import Checkpoint, Crate, Door, Elevator, Exit, Pickup

__all__ = [
    "Entity",
    "Character",
    "Player",
    "Guard",
    "Projectile",
    "Pickup",
    "Door",
    "Elevator",
    "Exit",
    "Checkpoint",
    "Crate",
]
