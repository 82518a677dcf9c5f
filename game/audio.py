"""Sound: positional effects and music, played through OpenAL (pyglet) or silently.

The game talks to :class:`AudioSystem` only. It owns the mix (master / music / effects
volumes from the settings), the voice limit, the repeat gap that stops ten guards'
shots in one step from stacking, and the mapping from world events to sounds
(:meth:`AudioSystem.handle_event`). The backend only plays:

- :class:`OpenALBackend`: pyglet.media on its OpenAL driver. The listener sits at the
  camera, in front of the play plane (z = LISTENER_Z); effects sit at their event's
  (x, y) in the plane (z = 0), so OpenAL pans and attenuates them.
- :class:`SilentBackend`: used headless, in tests, or when no audio device opens; it
  plays nothing but keeps what would have played (:attr:`SilentBackend.plays`).

:func:`open_backend` tries OpenAL and falls back to silence with one log line; it never
raises because a machine has no sound card.
"""
from __future__ import annotations

import logging
import math
import os
import random
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Protocol

import numpy as np

from game.log import warn_bad_data

log = logging.getLogger(__name__)

LISTENER_Z = 8.0          # metres from the play plane: the camera's distance
MIN_DISTANCE = 6.0        # full volume inside this (OpenAL inverse-distance clamped)
MAX_DISTANCE = 45.0       # effects further than this from the listener are not started
ROLLOFF = 1.0
MAX_VOICES = 32
REPEAT_GAP = 0.03         # seconds: the same sound again sooner than this is dropped


# -- sounds ---------------------------------------------------------------------------------
@dataclass
class Sound:
    name: str
    pcm: np.ndarray                      # int16 (frames, channels)
    sample_rate: int
    loop: tuple[int, int] | None = None  # frames, end exclusive

    @property
    def frames(self) -> int:
        return int(self.pcm.shape[0])

    @property
    def channels(self) -> int:
        return int(self.pcm.shape[1])

    @property
    def duration(self) -> float:
        return self.frames / self.sample_rate


class SoundError(ValueError):
    pass


def load_sound(path: str | os.PathLike[str]) -> Sound:
    """One baked sound pack (``kind: sound``); anything wrong raises SoundError (one line)."""
    from game.assets.pack import PackError, open_pack

    path = Path(path)
    try:
        pack = open_pack(path)
    except (PackError, OSError) as exc:
        raise SoundError(f"{path}: {exc}") from None
    meta = pack.meta
    if pack.kind != "sound" or "pcm" not in pack:
        raise SoundError(f"{path}: not a sound pack")
    pcm = pack["pcm"]
    rate = meta.get("sample_rate")
    if pcm.dtype != np.int16 or pcm.ndim != 2 or pcm.shape[1] not in (1, 2) or not pcm.shape[0]:
        raise SoundError(f"{path}: pcm must be int16 frames x 1 or 2 channels, got {pcm.dtype} {pcm.shape}")
    if not isinstance(rate, int) or not 8000 <= rate <= 192000:
        raise SoundError(f"{path}: bad sample_rate {rate!r}")
    loop = None
    if meta.get("loop"):
        start, end = meta.get("loop_start"), meta.get("loop_end")
        if not (isinstance(start, int) and isinstance(end, int) and 0 <= start < end <= pcm.shape[0]):
            raise SoundError(f"{path}: bad loop {start!r}..{end!r}")
        loop = (start, end)
    return Sound(path.stem, pcm, rate, loop)


def load_sound_dir(folder: str | os.PathLike[str]) -> dict[str, Sound]:
    """Every ``*.swpak`` sound in a folder (``build/assets/sounds``); bad ones are warned and skipped."""
    sounds: dict[str, Sound] = {}
    folder = Path(folder)
    if not folder.is_dir():
        warn_bad_data(f"{folder}: no sound folder; the game plays without effects", log)
        return sounds
    for path in sorted(folder.glob("*.swpak")):
        try:
            sounds[path.stem] = load_sound(path)
        except SoundError as exc:
            warn_bad_data(str(exc), log)
    return sounds


# -- backends --------------------------------------------------------------------------------
@dataclass
class PlayRecord:
    """One sound a backend was asked to start (the silent backend keeps them all)."""

    voice: int
    name: str
    position: tuple[float, float] | None      # None: not positional (music, UI)
    gain: float
    pitch: float = 1.0
    loop: bool = False
    music: bool = False
    time: float = 0.0


class Backend(Protocol):
    name: str

    def load(self, sound: Sound) -> None: ...
    def start(self, voice: int, sound: Sound, position: tuple[float, float] | None, gain: float,
              pitch: float, loop: bool) -> None: ...
    def stop(self, voice: int) -> None: ...
    def set_gain(self, voice: int, gain: float) -> None: ...
    def set_position(self, voice: int, position: tuple[float, float]) -> None: ...
    def set_listener(self, x: float, y: float) -> None: ...
    def update(self, dt: float) -> None: ...
    def close(self) -> None: ...


class SilentBackend:
    """Plays nothing; keeps every start, the live voices and the listener for tests and headless runs."""

    name = "silent"

    def __init__(self) -> None:
        self.plays: list[PlayRecord] = []
        self.loaded: set[str] = set()
        self.voices: dict[int, PlayRecord] = {}
        self.gains: dict[int, float] = {}
        self.positions: dict[int, tuple[float, float]] = {}
        self.listener = (0.0, 0.0)
        self.time = 0.0
        self.closed = False
        self._ends: dict[int, float] = {}

    def load(self, sound: Sound) -> None:
        self.loaded.add(sound.name)

    def start(self, voice: int, sound: Sound, position: tuple[float, float] | None, gain: float,
              pitch: float, loop: bool) -> None:
        record = PlayRecord(voice, sound.name, position, gain, pitch, loop, time=self.time)
        self.plays.append(record)
        self.voices[voice] = record
        self.gains[voice] = gain
        if position is not None:
            self.positions[voice] = position
        self._ends[voice] = math.inf if loop else self.time + sound.duration / pitch

    def stop(self, voice: int) -> None:
        self.voices.pop(voice, None)
        self._ends.pop(voice, None)

    def set_gain(self, voice: int, gain: float) -> None:
        if voice in self.voices:
            self.gains[voice] = gain

    def set_position(self, voice: int, position: tuple[float, float]) -> None:
        if voice in self.voices:
            self.positions[voice] = position

    def set_listener(self, x: float, y: float) -> None:
        self.listener = (x, y)

    def update(self, dt: float) -> None:
        self.time += dt
        for voice in [v for v, end in self._ends.items() if end <= self.time]:
            self.stop(voice)

    def is_playing(self, voice: int) -> bool:
        return voice in self.voices

    def close(self) -> None:
        self.voices.clear()
        self._ends.clear()
        self.closed = True


class AudioUnavailable(RuntimeError):
    """No OpenAL device could be opened."""


class OpenALBackend:
    """pyglet.media players on the OpenAL driver: one player per voice, cleaned up by time."""

    name = "openal"

    def __init__(self, media: Any, driver: Any) -> None:
        self._media = media
        self._driver = driver
        self._sources: dict[str, Any] = {}
        self._players: dict[int, Any] = {}
        self._ends: dict[int, float] = {}
        self._on_listener: set[int] = set()          # music and UI voices follow the listener
        self._time = 0.0
        self._listener = (0.0, 0.0)
        listener = driver.get_listener()
        listener.forward_orientation = (0.0, 0.0, -1.0)
        listener.up_orientation = (0.0, 1.0, 0.0)
        self.set_listener(0.0, 0.0)

    @classmethod
    def create(cls) -> "OpenALBackend":
        """Open pyglet's OpenAL driver or raise AudioUnavailable (never another error)."""
        try:
            media, driver = _open_pyglet_openal()
        except AudioUnavailable:
            raise
        except Exception as exc:      # a driver failing to load is a missing device, not a crash
            raise AudioUnavailable(f"pyglet OpenAL failed: {exc}") from None
        return cls(media, driver)

    def load(self, sound: Sound) -> None:
        from pyglet.media.codecs.base import AudioFormat

        pcm = sound.pcm
        if sound.loop is not None and sound.loop != (0, sound.frames):
            if sound.loop[0] > 0:
                warn_bad_data(f"sound {sound.name}: OpenAL plays only the loop region {sound.loop}", log)
            pcm = pcm[sound.loop[0]:sound.loop[1]]
        data = np.ascontiguousarray(pcm, dtype="<i2").tobytes()
        fmt = AudioFormat(channels=sound.channels, sample_size=16, sample_rate=sound.sample_rate)
        self._sources[sound.name] = _pcm_source(data, fmt)

    def start(self, voice: int, sound: Sound, position: tuple[float, float] | None, gain: float,
              pitch: float, loop: bool) -> None:
        player = self._media.Player()
        player.queue(self._sources[sound.name])
        player.volume = gain
        player.pitch = pitch
        player.loop = loop
        player.min_distance = MIN_DISTANCE
        player.max_distance = MAX_DISTANCE
        x, y = position if position is not None else self._listener
        player.position = (x, y, 0.0 if position is not None else LISTENER_Z)
        player.play()
        self._players[voice] = player
        self._ends[voice] = math.inf if loop else self._time + sound.duration / pitch + 0.1
        if position is None:
            self._on_listener.add(voice)

    def stop(self, voice: int) -> None:
        player = self._players.pop(voice, None)
        self._ends.pop(voice, None)
        self._on_listener.discard(voice)
        if player is not None:
            player.pause()
            player.delete()

    def set_gain(self, voice: int, gain: float) -> None:
        if voice in self._players:
            self._players[voice].volume = gain

    def set_position(self, voice: int, position: tuple[float, float]) -> None:
        if voice in self._players:
            self._players[voice].position = (position[0], position[1], 0.0)

    def set_listener(self, x: float, y: float) -> None:
        self._listener = (x, y)
        self._driver.get_listener().position = (x, y, LISTENER_Z)
        for voice in self._on_listener:
            self._players[voice].position = (x, y, LISTENER_Z)

    def update(self, dt: float) -> None:
        self._time += dt
        for voice in [v for v, end in self._ends.items() if end <= self._time]:
            self.stop(voice)

    def close(self) -> None:
        for voice in list(self._players):
            self.stop(voice)
        self._sources.clear()


def _pcm_source(data: bytes, audio_format: Any) -> Any:
    """A pyglet StaticSource over PCM bytes already in memory (pyglet only builds them by decoding)."""
    from pyglet.media.codecs.base import StaticSource

    class PCMSource(StaticSource):
        def __init__(self) -> None:      # skips StaticSource's decoding: the data is ready
            self.audio_format = audio_format
            self._data = data
            self._duration = len(data) / audio_format.bytes_per_second

    return PCMSource()


def _open_pyglet_openal() -> tuple[Any, Any]:
    """Import pyglet.media with OpenAL preferred; the C libraries' chatter goes to the debug log."""
    import sys

    import pyglet

    if "pyglet.media" not in sys.modules:
        pyglet.options["audio"] = ("openal", "silent")
        # pyglet.media imports pyglet.gl, which opens a shadow window: without a display
        # that needs pyglet's headless (EGL) mode, or the import fails
        if ("pyglet.window" not in sys.modules and not os.environ.get("DISPLAY")
                and not os.environ.get("WAYLAND_DISPLAY") and sys.platform.startswith("linux")):
            pyglet.options["headless"] = True
    os.environ.setdefault("ALSOFT_LOGLEVEL", "0")
    try:
        with _captured_stderr() as chatter:
            import pyglet.media as media

            driver = media.get_audio_driver()
    except Exception:
        # the half-imported driver module's exit hook would fail again at exit
        drivers = sys.modules.get("pyglet.media.drivers")
        if drivers is not None and hasattr(drivers, "_delete_audio_driver"):
            import atexit

            atexit.unregister(drivers._delete_audio_driver)
        raise
    if chatter.text.strip():
        log.debug("audio driver output: %s", chatter.text.strip().replace("\n", " | "))
    if driver is None or "openal" not in type(driver).__module__:
        raise AudioUnavailable(f"no OpenAL device (pyglet chose {type(driver).__name__})")
    return media, driver


class _captured_stderr:
    """Redirect file descriptor 2 (C libraries write there) into a temp file for a moment."""

    def __enter__(self) -> "_captured_stderr":
        self.text = ""
        self._file = tempfile.TemporaryFile()
        try:
            self._saved = os.dup(2)
        except OSError:
            self._saved = None
            return self
        os.dup2(self._file.fileno(), 2)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._saved is not None:
            os.dup2(self._saved, 2)
            os.close(self._saved)
        self._file.seek(0)
        self.text = self._file.read().decode("utf-8", "replace")
        self._file.close()


def open_backend(choice: str = "auto") -> Backend:
    """``"auto"`` / ``"openal"``: OpenAL if a device opens, else silent; ``"silent"``: silent.

    Logs one line saying which backend plays and why.
    """
    if choice not in ("auto", "openal", "silent"):
        raise ValueError(f"unknown audio backend {choice!r} (auto, openal, silent)")
    if choice == "silent":
        log.info("audio: silent backend (asked for)")
        return SilentBackend()
    try:
        backend = OpenALBackend.create()
    except AudioUnavailable as exc:
        (log.warning if choice == "openal" else log.info)("audio: silent backend (%s)", exc)
        return SilentBackend()
    log.info("audio: OpenAL through pyglet")
    return backend


# -- the system -------------------------------------------------------------------------------
@dataclass
class _Voice:
    name: str
    base_gain: float
    music: bool
    started: float
    end: float
    follow: Any = None          # an entity whose position the voice tracks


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
MIN_GAPS = {"alarm": 3.0, "footstep": 0.12}     # per sound or group, beyond REPEAT_GAP
PITCH_JITTER = {"pistol_shot": 0.03, "rifle_shot": 0.03, "guard_shot": 0.04, "impact_metal": 0.08,
                "hit_flesh": 0.06, "footstep": 0.05, "land": 0.04}


def _clamp01(value: float) -> float:
    return max(0.0, min(1.0, float(value)))


class AudioSystem:
    """What the game calls: effects, music, the listener and the volumes."""

    def __init__(self, backend: Backend, sounds: Mapping[str, Sound], master: float = 0.8,
                 music: float = 0.6, effects: float = 1.0, max_voices: int = MAX_VOICES, seed: int = 0) -> None:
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
        self._loops_by_source: dict[int, int] = {}     # id(entity) -> voice
        self._rng = random.Random(seed)
        for sound in self.sounds.values():
            backend.load(sound)

    # -- effects
    def play(self, name: str, position: tuple[float, float] | None = None, volume: float = 1.0,
             pitch: float = 1.0, loop: bool = False, follow: Any = None) -> int | None:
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
    def set_volumes(self, master: float | None = None, music: float | None = None,
                    effects: float | None = None) -> None:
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
        """Volumes from game.settings.AudioSettings."""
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
                self.backend.set_position(voice, tuple(map(float, info.follow.position)))

    def close(self) -> None:
        self._voices.clear()
        self._music_voice, self.music_name = None, None
        self.backend.close()

    @property
    def active_voices(self) -> int:
        return len(self._voices)

    # -- world events
    def handle_event(self, event: Any) -> int | None:
        """Play what a game.world.GameEvent sounds like (kind, source, data)."""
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


def create_audio_system(sound_dir: str | os.PathLike[str] | None, audio_settings: Any = None,
                        backend: str = "auto") -> AudioSystem:
    """The game's audio: sounds from ``sound_dir`` (baked packs), volumes from settings."""
    sounds = load_sound_dir(sound_dir) if sound_dir is not None else {}
    system = AudioSystem(open_backend(backend), sounds)
    if audio_settings is not None:
        system.apply_settings(audio_settings)
    log.info("audio: %d sounds loaded from %s", len(sounds), sound_dir)
    return system



def create_audio(audio_settings: Any = None, asset_root: str | os.PathLike[str] | None = None,
                 backend: str = "auto") -> AudioSystem:
    """The game's audio from a built asset tree: sounds from ``<asset_root>/sounds``."""
    sound_dir = Path(asset_root) / "sounds" if asset_root is not None else None
    return create_audio_system(sound_dir, audio_settings, backend)
