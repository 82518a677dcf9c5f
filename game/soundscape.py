"""The world's sounds: game events mapped to positional effects, footsteps, music.

Listens to a GameWorld's events (shots, hits, doors, pickups...) and plays them through
an audio system (game.audio: OpenAL, or the silent backend), with the listener at the
camera so sounds pan and fade with distance in the play plane.
"""
from __future__ import annotations

from typing import Any

from game.world import GameEvent, GameWorld

# event kind -> sound names (the first that exists is played); None: no sound
EVENT_SOUNDS: dict[str, tuple[str, ...]] = {
    "shot": ("rifle_shot", "pistol_shot"),
    "impact": ("impact_metal", "ricochet", "bullet_impact"),
    "impact_flesh": ("flesh_hit", "hit"),
    "hit": ("flesh_hit", "hit"),
    "death": ("death",),
    "door": ("door_open", "door"),
    "elevator_start": ("elevator_hum", "elevator"),
    "pickup": ("pickup", "keycard"),
    "reload": ("reload",),
    "dry_fire": ("dry_fire", "click"),
    "jump": ("jump",),
    "land": ("land",),
    "alert": ("alarm",),
    "intro_event": ("explosion",),
    "locked": ("dry_fire", "click"),
}
FOOTSTEP_INTERVAL = 0.32


class Soundscape:
    def __init__(self, audio: Any) -> None:
        self.audio = audio
        self.world: GameWorld | None = None
        self.step_timer = 0.0
        self.footstep = 0
        self.music_started = False

    def attach(self, world: GameWorld) -> None:
        self.world = world
        world.listeners.append(self.on_event)
        if not self.music_started:
            self.music_started = True
            self._try(lambda: self.audio.play_music("music", loop=True))

    def _try(self, fn) -> None:
        try:
            fn()
        except (KeyError, ValueError):
            pass      # a sound that is not shipped: stay quiet rather than fail

    def sound_for(self, event: GameEvent) -> str | None:
        names = EVENT_SOUNDS.get(event.kind)
        if not names:
            return None
        if event.kind == "shot":
            source = event.source
            weapon = getattr(getattr(source, "inventory", None), "current", None)
            names = (f"{weapon}_shot",) + names if weapon else ("guard_shot",) + names
        known = getattr(self.audio, "sounds", None)
        for name in names:
            if known is None or name in known:
                return name
        return None

    def on_event(self, event: GameEvent) -> None:
        name = self.sound_for(event)
        if name is None:
            return
        position = event.data.get("position")
        pos = (float(position[0]), float(position[1])) if position is not None else None
        self._try(lambda: self.audio.play(name, position=pos))

    def step(self, dt: float, camera: Any) -> None:
        """Listener at the camera; footsteps while the player runs on the ground."""
        self._try(lambda: self.audio.set_listener(float(camera.x), float(camera.y)))
        world = self.world
        if world is None or world.player is None:
            return
        player = world.player
        moving = player.body.grounded and abs(player.body.velocity[0]) > 1.0 and not player.dead
        self.step_timer = self.step_timer - dt if moving else 0.0
        if moving and self.step_timer <= 0.0:
            self.step_timer = FOOTSTEP_INTERVAL
            self.footstep += 1
            name = f"footstep_{1 + self.footstep % 2}"
            self._try(lambda: self.audio.play(name, position=player.position, volume=0.6))
