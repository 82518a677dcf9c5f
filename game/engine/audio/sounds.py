"""Baked sounds: a sound pack read into int16 PCM, and a folder of them for the mixer."""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from game.engine.log import warn_bad_data

log = logging.getLogger(__name__)


@dataclass
class Sound:
    name: str
    pcm: np.ndarray  # int16 (frames, channels)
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
