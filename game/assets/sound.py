"""Sound packs (``kind: "sound"``): the section, the metadata, the writer and the reader.

One section ``pcm``: int16 (frames, channels), mono or stereo, played as is. The
metadata carries the rate, the length and the loop (frames, end exclusive). The
compiler's sound bake (its own WAV reader) lays a sound out with :func:`sound_pack`;
:func:`read_sound` checks it; game.engine.audio.sounds makes the mixer's sounds of it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from game.assets.pack import Pack, PackError

KIND = "sound"
VERSION = 1  # meta "format"
PCM = "pcm"
MIN_RATE, MAX_RATE = 8000, 192000  # Hz
CHANNELS = (1, 2)


@dataclass
class SoundData:
    """A sound as stored: read from a pack, ``pcm`` is a view into it."""

    pcm: np.ndarray  # int16 (frames, channels)
    sample_rate: int
    loop: tuple[int, int] | None = None  # frames, end exclusive


def sound_pack(
    sound: SoundData, source: str, source_bits: int, peak: int
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The pack's metadata and arrays; ``source``, ``source_bits`` and ``peak`` are for people."""
    frames = int(sound.pcm.shape[0])
    loop = sound.loop
    meta = {
        "kind": KIND,
        "format": VERSION,
        "source": source,
        "sample_rate": sound.sample_rate,
        "channels": int(sound.pcm.shape[1]),
        "frames": frames,
        "duration": frames / sound.sample_rate,
        "source_bits": source_bits,
        "loop": loop is not None,
        "loop_start": loop[0] if loop else 0,
        "loop_end": loop[1] if loop else frames,
        "peak": peak,
    }
    return meta, {PCM: sound.pcm}


def read_sound(pack: Pack) -> SoundData:
    """The samples, rate and loop of an open sound pack; anything wrong is a one-line PackError."""
    path, meta = pack.path, pack.meta
    if pack.kind != KIND or PCM not in pack:
        raise PackError(f"{path}: not a sound pack")
    pcm = pack[PCM]
    rate = meta.get("sample_rate")
    if pcm.dtype != np.int16 or pcm.ndim != 2 or pcm.shape[1] not in CHANNELS or not pcm.shape[0]:
        raise PackError(f"{path}: pcm must be int16 frames x 1 or 2 channels, got {pcm.dtype} {pcm.shape}")
    if not isinstance(rate, int) or not MIN_RATE <= rate <= MAX_RATE:
        raise PackError(f"{path}: bad sample_rate {rate!r}")
    loop = None
    if meta.get("loop"):
        start, end = meta.get("loop_start"), meta.get("loop_end")
        if not (isinstance(start, int) and isinstance(end, int) and 0 <= start < end <= pcm.shape[0]):
            raise PackError(f"{path}: bad loop {start!r}..{end!r}")
        loop = (start, end)
    return SoundData(pcm, rate, loop)
