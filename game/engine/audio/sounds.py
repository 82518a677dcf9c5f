"""Baked sounds: a sound pack read into int16 PCM, and a folder of them for the mixer."""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from game.assets.fileio import PACK_SUFFIX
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
    """One baked sound pack (``kind: sound``, read by game.assets.sound); anything wrong
    raises SoundError (one line)."""
    from game.assets.pack import PackError, open_pack
    from game.assets.sound import read_sound

    path = Path(path)
    try:
        pack = open_pack(path)
    except (PackError, OSError) as exc:
        raise SoundError(f"{path}: {exc}") from None
    try:
        data = read_sound(pack)
    except PackError as exc:
        raise SoundError(str(exc)) from None
    return Sound(path.stem, data.pcm, data.sample_rate, data.loop)


def load_sound_dir(folder: str | os.PathLike[str]) -> dict[str, Sound]:
    """Every ``*.swpak`` sound in a folder (``build/assets/sounds``); bad ones are warned and skipped."""
    sounds: dict[str, Sound] = {}
    folder = Path(folder)
    if not folder.is_dir():
        warn_bad_data(f"{folder}: no sound folder; the game plays without effects", log)
        return sounds
    for path in sorted(folder.glob(f"*{PACK_SUFFIX}")):
        try:
            sounds[path.stem] = load_sound(path)
        except SoundError as exc:
            warn_bad_data(str(exc), log)
    return sounds
