"""Sound discovery: ``sounds/<name>.wav`` -> one job, for ``sounds/<name>.swpak``.

Import-light (no numpy); the bake (the WAV reader) is :mod:`tools.asset_compiler.sound.bake`.
"""

from __future__ import annotations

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
    return [
        BuildJob(
            kind=KIND,
            name=path.stem,
            output=f"{FOLDER}/{path.stem}{PACK_SUFFIX}",
            inputs=(path,),
            settings={"source": str(path)},
        )
        for path in sorted(folder.glob("*.wav"))
        if path.is_file()
    ]
