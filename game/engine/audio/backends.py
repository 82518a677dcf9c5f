"""What plays the mix: OpenAL through pyglet.media, or silence that records what it would play.

The listener sits at the camera, in front of the play plane (z = LISTENER_Z); effects
sit at their event's (x, y) in the plane (z = 0), so OpenAL pans and attenuates them.
:func:`open_backend` tries OpenAL and falls back to silence with one log line; it never
raises because a machine has no sound card.
"""

from __future__ import annotations

import logging
import math
import os
import tempfile
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from game.engine.audio.sounds import Sound
from game.engine.log import warn_bad_data

log = logging.getLogger(__name__)

LISTENER_Z = 8.0  # metres from the play plane: the camera's distance
MIN_DISTANCE = 6.0  # full volume inside this (OpenAL inverse-distance clamped)
MAX_DISTANCE = 45.0  # effects further than this from the listener are not started
ROLLOFF = 1.0


@dataclass
class PlayRecord:
    """One sound a backend was asked to start (the silent backend keeps them all)."""

    voice: int
    name: str
    position: tuple[float, float] | None  # None: not positional (music, UI)
    gain: float
    pitch: float = 1.0
    loop: bool = False
    music: bool = False
    time: float = 0.0


class Backend(Protocol):
    name: str

    def load(self, sound: Sound) -> None: ...
    def start(
        self, voice: int, sound: Sound, position: tuple[float, float] | None, gain: float, pitch: float, loop: bool
    ) -> None: ...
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

    def start(
        self, voice: int, sound: Sound, position: tuple[float, float] | None, gain: float, pitch: float, loop: bool
    ) -> None:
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
        self._on_listener: set[int] = set()  # music and UI voices follow the listener
        self._time = 0.0
        self._listener = (0.0, 0.0)
        listener = driver.get_listener()
        listener.forward_orientation = (0.0, 0.0, -1.0)
        listener.up_orientation = (0.0, 1.0, 0.0)
        self.set_listener(0.0, 0.0)

    @classmethod
    def create(cls) -> OpenALBackend:
        """Open pyglet's OpenAL driver or raise AudioUnavailable (never another error)."""
        try:
            media, driver = _open_pyglet_openal()
        except AudioUnavailable:
            raise
        except Exception as exc:  # a driver failing to load is a missing device, not a crash
            raise AudioUnavailable(f"pyglet OpenAL failed: {exc}") from None
        return cls(media, driver)

    def load(self, sound: Sound) -> None:
        from pyglet.media.codecs.base import AudioFormat

        pcm = sound.pcm
        if sound.loop is not None and sound.loop != (0, sound.frames):
            if sound.loop[0] > 0:
                warn_bad_data(f"sound {sound.name}: OpenAL plays only the loop region {sound.loop}", log)
            pcm = pcm[sound.loop[0] : sound.loop[1]]
        data = np.ascontiguousarray(pcm, dtype="<i2").tobytes()
        fmt = AudioFormat(channels=sound.channels, sample_size=16, sample_rate=sound.sample_rate)
        self._sources[sound.name] = _pcm_source(data, fmt)

    def start(
        self, voice: int, sound: Sound, position: tuple[float, float] | None, gain: float, pitch: float, loop: bool
    ) -> None:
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
        def __init__(self) -> None:  # skips StaticSource's decoding: the data is ready
            self.audio_format = audio_format
            self._data = data  # type: ignore[assignment]  # pyglet's own __init__ (skipped here) types it None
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
        if (
            "pyglet.window" not in sys.modules
            and not os.environ.get("DISPLAY")
            and not os.environ.get("WAYLAND_DISPLAY")
            and sys.platform.startswith("linux")
        ):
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

    def __enter__(self) -> _captured_stderr:
        self.text = ""
        self._file = tempfile.TemporaryFile()
        try:
            self._saved: int | None = os.dup(2)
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
