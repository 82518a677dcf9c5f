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

from game.engine.audio.backends import (
    LISTENER_Z,
    MAX_DISTANCE,
    MIN_DISTANCE,
    AudioUnavailable,
    Backend,
    OpenALBackend,
    PlayRecord,
    SilentBackend,
    open_backend,
)
from game.engine.audio.mixer import (
    MAX_VOICES,
    REPEAT_GAP,
    AudioSystem,
    create_audio,
    create_audio_system,
)
from game.engine.audio.sounds import Sound, SoundError, load_sound, load_sound_dir

__all__ = [
    "LISTENER_Z",
    "MAX_DISTANCE",
    "MAX_VOICES",
    "MIN_DISTANCE",
    "REPEAT_GAP",
    "AudioSystem",
    "AudioUnavailable",
    "Backend",
    "OpenALBackend",
    "PlayRecord",
    "SilentBackend",
    "Sound",
    "SoundError",
    "create_audio",
    "create_audio_system",
    "load_sound",
    "load_sound_dir",
    "open_backend",
]
