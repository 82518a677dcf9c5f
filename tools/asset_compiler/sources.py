"""Source files shared between kinds: the suffixes the importers recognize, and where an image bakes to.

Import-light, for discovery. Levels name the texture packs their materials use by
:func:`output_for_image`, the same rule texture discovery makes those packs by.
"""

from __future__ import annotations

from pathlib import Path

from game.assets.fileio import PACK_SUFFIX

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
