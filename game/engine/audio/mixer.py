"""The mix: volumes from the settings, the voice limit, repeat gaps, and world events to sounds.

The game talks to :class:`AudioSystem` only; it decides what plays, and a backend plays it.
"""

from __future__ import annotations

import logging
import math
import os
import random
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from game.engine.audio.backends import LISTENER_Z, MAX_DISTANCE, Backend, open_backend
from game.engine.audio.sounds import Sound, load_sound_dir
from game.engine.log import warn_bad_data

log = logging.getLogger(__name__)

MAX_VOICES = 32
REPEAT_GAP = 0.03  # seconds: the same sound again sooner than this is dropped


@dataclass
class _Voice:
    name: str
    base_gain: float
    music: bool
    started: float
    end: float
    follow: Any = None  # an entity whose position the voice tracks


# event kind -> (sound or variant group, volume, pitch); "shot" is chosen by who fired
EVENT_SOUNDS: dict[str, tuple[str, float, float]] = {
    "impact": ("impact_metal", 0.8, 1.0),
    "impact_flesh": ("hit_flesh", 1.0, 1.0),
    "death": ("death", 1.0, 1.0),
    "jump": ("jump", 0.8, 1.0),
    "land": ("land", 0.9, 1.0),
    "footstep": ("footstep", 0.7, 1.0),
    "door": ("door_open", 1.0, 1.0),
    "locked": ("dry_fire", 1.0, 0.6),
    "pickup": ("pickup", 0.9, 1.0),
    "checkpoint": ("pickup", 0.7, 0.75),
    "heal": ("pickup", 0.7, 0.6),
    "reload": ("reload", 0.9, 1.0),
    "dry_fire": ("dry_fire", 1.0, 1.0),
    "switch": ("dry_fire", 0.6, 1.4),
    "alert": ("alarm", 0.35, 1.0),
    "intro_event": ("explosion", 1.0, 0.8),
    "explosion": ("explosion", 1.0, 1.0),
}
SHOT_SOUNDS = {"pistol": "pistol_shot", "rifle": "rifle_shot"}
MIN_GAPS = {"alarm": 3.0, "footstep": 0.12}  # per sound or group, beyond REPEAT_GAP
PITCH_JITTER = {
    "pistol_shot": 0.03,
    "rifle_shot": 0.03,
    "guard_shot": 0.04,
    "impact_metal": 0.08,
    "hit_flesh": 0.06,
    "footstep": 0.05,
    "land": 0.04,
}


def _clamp01(value: float) -> float:
    return max(0.0, min(1.0, float(value)))


class AudioSystem:
    """What the game calls: effects, music, the listener and the volumes."""

    def __init__(
        self,
        backend: Backend,
        sounds: Mapping[str, Sound],
        master: float = 0.8,
        music: float = 0.6,
        effects: float = 1.0,
        max_voices: int = MAX_VOICES,
        seed: int = 0,
    ) -> None:
        self.backend = backend
        self.sounds = dict(sounds)
        self.max_voices = max_voices
        self.master, self.music_volume, self.effects_volume = _clamp01(master), _clamp01(music), _clamp01(effects)
        self.listener = (0.0, 0.0)
        self.time = 0.0
        self.music_name: str | None = None
        self._music_voice: int | None = None
        self._voices: dict[int, _Voice] = {}
        self._next_voice = 1
        self._last_start: dict[str, float] = {}
        self._variants = _variant_groups(self.sounds)
        self._variant_turn: dict[str, int] = {}
        self._loops_by_source: dict[int, int] = {}  # id(entity) -> voice
        self._rng = random.Random(seed)
        for sound in self.sounds.values():
            backend.load(sound)

    # -- effects
    def play(
        self,
        name: str,
        position: tuple[float, float] | None = None,
        volume: float = 1.0,
        pitch: float = 1.0,
        loop: bool = False,
        follow: Any = None,
    ) -> int | None:
        """Start an effect (a variant group such as ``"footstep"`` picks its next variant).

        ``position`` is in the play plane; None plays it at the listener (UI). Returns the
        voice id, or None when it was not started (unknown, too far, too soon again).
        """
        sound = self._resolve(name)
        if sound is None:
            return None
        if position is not None:
            dx, dy = position[0] - self.listener[0], position[1] - self.listener[1]
            if math.hypot(dx, dy, LISTENER_Z) > MAX_DISTANCE and not loop:
                return None
            position = (float(position[0]), float(position[1]))
        gap = max(REPEAT_GAP, MIN_GAPS.get(name, 0.0), MIN_GAPS.get(sound.name, 0.0))
        last = self._last_start.get(name)
        if last is not None and self.time - last < gap:
            return None
        self._last_start[name] = self.time
        self._make_room()
        jitter = PITCH_JITTER.get(name, PITCH_JITTER.get(sound.name, 0.0))
        if jitter:
            pitch *= 1.0 + self._rng.uniform(-jitter, jitter)
        pitch = max(0.25, pitch)
        base = _clamp01(volume)
        voice = self._new_voice(sound, base, False, loop, pitch, follow)
        self.backend.start(voice, sound, position, base * self.effects_volume * self.master, pitch, loop)
        return voice

    def stop(self, voice: int | None) -> None:
        if voice is not None and voice in self._voices:
            self._voices.pop(voice)
            self.backend.stop(voice)
            if voice == self._music_voice:
                self._music_voice, self.music_name = None, None

    def set_position(self, voice: int, position: tuple[float, float]) -> None:
        if voice in self._voices:
            self.backend.set_position(voice, (float(position[0]), float(position[1])))

    # -- music
    def play_music(self, name: str, loop: bool = True) -> int | None:
        """Start a music track (the same one already playing carries on)."""
        if name == self.music_name and self._music_voice in self._voices:
            return self._music_voice
        self.stop_music()
        sound = self._resolve(name)
        if sound is None:
            return None
        voice = self._new_voice(sound, 1.0, True, loop, 1.0, None)
        self.backend.start(voice, sound, None, self.music_volume * self.master, 1.0, loop)
        self._music_voice, self.music_name = voice, name
        return voice

    def stop_music(self) -> None:
        self.stop(self._music_voice)

    # -- the mix and the listener
    def set_volumes(
        self, master: float | None = None, music: float | None = None, effects: float | None = None
    ) -> None:
        """New volumes (0..1) apply to what is playing now, too."""
        if master is not None:
            self.master = _clamp01(master)
        if music is not None:
            self.music_volume = _clamp01(music)
        if effects is not None:
            self.effects_volume = _clamp01(effects)
        for voice, info in self._voices.items():
            self.backend.set_gain(voice, self._gain(info))

    def apply_settings(self, audio_settings: Any) -> None:
        """Volumes from game.engine.settings.AudioSettings."""
        self.set_volumes(audio_settings.master, audio_settings.music, audio_settings.effects)

    def set_listener(self, x: float, y: float) -> None:
        """The camera's position in the play plane."""
        self.listener = (float(x), float(y))
        self.backend.set_listener(*self.listener)

    def update(self, dt: float) -> None:
        """Advance time: finished voices are dropped, followed entities moved."""
        self.time += dt
        self.backend.update(dt)
        for voice in [v for v, info in self._voices.items() if info.end <= self.time]:
            self._voices.pop(voice)
            if voice == self._music_voice:
                self._music_voice, self.music_name = None, None
        for voice, info in self._voices.items():
            if info.follow is not None:
                x, y = info.follow.position[0], info.follow.position[1]
                self.backend.set_position(voice, (float(x), float(y)))

    def close(self) -> None:
        self._voices.clear()
        self._music_voice, self.music_name = None, None
        self.backend.close()

    @property
    def active_voices(self) -> int:
        return len(self._voices)

    # -- world events
    def handle_event(self, event: Any) -> int | None:
        """Play what a game.gameplay.world.GameEvent sounds like (kind, source, data)."""
        kind, source, data = event.kind, event.source, event.data
        position = data.get("position")
        if position is None and source is not None and hasattr(source, "position"):
            position = source.position
        if kind == "shot":
            return self.play(_shot_sound(source), position)
        if kind == "elevator_start" and source is not None:
            self.stop(self._loops_by_source.pop(id(source), None))
            voice = self.play("elevator_hum", position, 0.8, loop=True, follow=source)
            if voice is not None:
                self._loops_by_source[id(source)] = voice
            return voice
        if kind == "elevator_stop" and source is not None:
            self.stop(self._loops_by_source.pop(id(source), None))
            return None
        entry = EVENT_SOUNDS.get(kind)
        if entry is None:
            return None
        name, volume, pitch = entry
        return self.play(name, position, volume, pitch)

    # -- internals
    def _resolve(self, name: str) -> Sound | None:
        if name in self.sounds:
            return self.sounds[name]
        group = self._variants.get(name)
        if group:
            turn = self._variant_turn.get(name, 0)
            self._variant_turn[name] = turn + 1
            return self.sounds[group[turn % len(group)]]
        warn_bad_data(f"audio: no sound named {name!r} (is it baked into sounds/?)", log)
        return None

    def _new_voice(self, sound: Sound, base: float, music: bool, loop: bool, pitch: float, follow: Any) -> int:
        voice = self._next_voice
        self._next_voice += 1
        end = math.inf if loop else self.time + sound.duration / pitch
        self._voices[voice] = _Voice(sound.name, base, music, self.time, end, follow)
        return voice

    def _make_room(self) -> None:
        """At the voice limit the oldest effect that does not loop gives way."""
        effects = [v for v, info in self._voices.items() if not info.music]
        if len(effects) < self.max_voices:
            return
        candidates = [v for v in effects if self._voices[v].end != math.inf] or effects
        self.stop(min(candidates, key=lambda v: self._voices[v].started))

    def _gain(self, info: _Voice) -> float:
        return info.base_gain * (self.music_volume if info.music else self.effects_volume) * self.master


def _shot_sound(source: Any) -> str:
    if source is not None and getattr(source, "kind", "") == "player":
        inventory = getattr(source, "inventory", None)
        return SHOT_SOUNDS.get(getattr(inventory, "current", ""), "pistol_shot")
    return "guard_shot"


def _variant_groups(sounds: Mapping[str, Sound]) -> dict[str, list[str]]:
    """``footstep_1``, ``footstep_2`` -> {"footstep": [...]} (names ending in _<digits>)."""
    groups: dict[str, list[str]] = {}
    for name in sorted(sounds):
        base, _, suffix = name.rpartition("_")
        if base and suffix.isdigit():
            groups.setdefault(base, []).append(name)
    return groups


def create_audio_system(
    sound_dir: str | os.PathLike[str] | None, audio_settings: Any = None, backend: str = "auto"
) -> AudioSystem:
    """The game's audio: sounds from ``sound_dir`` (baked packs), volumes from settings."""
    sounds = load_sound_dir(sound_dir) if sound_dir is not None else {}
    system = AudioSystem(open_backend(backend), sounds)
    if audio_settings is not None:
        system.apply_settings(audio_settings)
    log.info("audio: %d sounds loaded from %s", len(sounds), sound_dir)
    return system


def create_audio(
    audio_settings: Any = None, asset_root: str | os.PathLike[str] | None = None, backend: str = "auto"
) -> AudioSystem:
    """The game's audio from a built asset tree: sounds from ``<asset_root>/sounds``."""
    sound_dir = Path(asset_root) / "sounds" if asset_root is not None else None
    return create_audio_system(sound_dir, audio_settings, backend)
