"""The world's sounds: its events go to the audio system, plus footsteps and music.

game.engine.audio maps event kinds to positional effects (``AudioSystem.handle_event``); this
adds what no event says: the listener at the camera, footsteps while the player runs
on the ground, and the music loop.
"""

from __future__ import annotations

from typing import Any

from game.gameplay.world import GameWorld

FOOTSTEP_INTERVAL = 0.32
MUSIC = "music_loop"


class Soundscape:
    def __init__(self, audio: Any) -> None:
        self.audio = audio
        self.world: GameWorld | None = None
        self.step_timer = 0.0
        self.music_started = False

    def attach(self, world: GameWorld) -> None:
        self.world = world
        world.listeners.append(self.audio.handle_event)
        if not self.music_started:
            self.music_started = self.audio.play_music(MUSIC, loop=True) is not None

    def step(self, dt: float, camera: Any) -> None:
        """Once per fixed step: listener at the camera; footsteps; the audio clock."""
        self.audio.set_listener(float(camera.x), float(camera.y))
        self.audio.update(dt)
        world = self.world
        if world is None or world.player is None:
            return
        player = world.player
        moving = player.body.grounded and abs(player.body.velocity[0]) > 1.0 and not player.dead
        self.step_timer = self.step_timer - dt if moving else 0.0
        if moving and self.step_timer <= 0.0:
            self.step_timer = FOOTSTEP_INTERVAL
            self.audio.play("footstep", position=player.position, volume=0.6)
