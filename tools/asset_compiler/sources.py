"""Source files shared between kinds: the suffixes the importers recognize, and where an image bakes to.

Import-light, for discovery. Levels name the texture packs their materials use by
:func:`output_for_image`, the same rule texture discovery makes those packs by.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from game.assets.fileio import PACK_SUFFIX
from game.errors import LimitError, SourceError

IMAGE_SUFFIXES = (".png", ".tga", ".jpg", ".jpeg")  # what Pillow reads for textures and model skins
GLTF_SUFFIXES = (".gltf", ".glb")  # glTF scene files
LEVEL_SUFFIXES = (*GLTF_SUFFIXES, ".blend")  # a level's one scene file (.blend: exported through Blender)


def output_for_image(src_root: Path, image: Path, level_folder: Path | None = None) -> str | None:
    """The pack a source image bakes to, or None if it is outside the texture roots.

    Images under textures/ keep their relative name; images in a level's folder go to
    textures/levels/<level folder>/<name> (the level's folder, wherever it is).
    """
    image = image.resolve()
    try:
        rel = image.relative_to((src_root / "textures").resolve())
        return f"textures/{rel.with_suffix('').as_posix()}{PACK_SUFFIX}"
    except ValueError:
        pass
    folders = [level_folder.resolve()] if level_folder is not None else []
    levels = (src_root / "levels").resolve()
    if image.is_relative_to(levels) and len(image.relative_to(levels).parts) >= 2:
        folders.append(levels / image.relative_to(levels).parts[0])
    for folder in folders:
        if image.is_relative_to(folder):
            rel = image.relative_to(folder)
            return f"textures/levels/{folder.name}/{rel.with_suffix('').as_posix()}{PACK_SUFFIX}"
    return None


def read_source_bytes(path: str | os.PathLike[str], limit: int, what: str) -> bytes:
    """A source file's bytes; refused before reading when it is not a regular file (a FIFO
    or a device would block or never end) or is over ``limit`` bytes (LimitError)."""
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode):
            raise SourceError(path, None, f"{what} must be a regular file")
        if info.st_size > limit:
            raise LimitError(
                path, None, f"{what} of {info.st_size} bytes is over the limit of {limit} (docs/limits.md)"
            )
        with open(path, "rb") as handle:
            data = handle.read(limit + 1)
    except OSError as exc:
        raise SourceError(path, None, exc.strerror or str(exc)) from None
    if len(data) > limit:  # it grew since
        raise LimitError(path, None, f"{what} is over the limit of {limit} bytes (docs/limits.md)")
    return data
