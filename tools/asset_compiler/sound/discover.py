"""Sound discovery: ``sounds/<name>.wav`` -> one job, for ``sounds/<name>.swpak``.

Import-light (no numpy); the bake (the WAV reader) is :mod:`tools.asset_compiler.sound.bake`.
"""

from __future__ import annotations

import os
from pathlib import Path

from game.assets.fileio import PACK_SUFFIX
from tools.asset_compiler.jobs import BuildJob

KIND = "sound"
FOLDER = "sounds"


def discover(src_root: Path) -> list[BuildJob]:
    """One job per ``src_root/sounds/*.wav``."""
    folder = Path(src_root) / FOLDER
    if not folder.is_dir():
        return []
    with os.scandir(folder) as listing:
        files = sorted(entry.name for entry in listing if entry.name.endswith(".wav") and entry.is_file())
    return [
        BuildJob(
            kind=KIND,
            name=path.stem,
            output=f"{FOLDER}/{path.stem}{PACK_SUFFIX}",
            inputs=(path,),
            settings={"source": str(path)},
        )
        for path in (folder / file for file in files)
    ]
