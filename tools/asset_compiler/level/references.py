"""What a level's glTF names: its buffer files and its image files with how materials use them.

Both level discovery (a level's inputs) and texture discovery (the packs of the images a
level uses) need this; it is scanned once per changed glTF and remembered between
builds (:mod:`tools.asset_compiler.scans`), so a no-op build imports no numpy for it.
Import-light: the glTF reader is imported only when a file is scanned.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from tools.asset_compiler.errors import SourceError
from tools.asset_compiler.scans import from_names, relative_names, remembered

SCAN = "gltf-references/1"


@dataclass
class GltfReferences:
    buffers: list[Path]  # external .bin files, in the file's order
    images: list[tuple[Path, str]]  # external image files by image index, with "color", "normal" or "linear"


def gltf_references(gltf: Path) -> GltfReferences | None:
    """The files ``gltf`` names (whether or not they exist), or None when it does not parse
    (the level's bake reports that with the real message)."""

    def scan() -> list | None:
        from tools.asset_compiler.level import gltf as level_gltf  # numpy at its top

        try:
            doc = level_gltf.read_gltf(gltf)
        except SourceError:
            return None
        images = []
        for index, usage in sorted(level_gltf.image_usages(doc).items()):
            try:
                image = level_gltf.image_file(gltf, doc, index)
            except SourceError:
                continue  # outside the source root: the level bake reports it
            if image is not None:
                images.append([relative_names([image], gltf.parent)[0], usage])
        return [relative_names(level_gltf.buffer_files(gltf, doc), gltf.parent), images]

    found = remembered(SCAN, gltf, scan)
    if found is None:
        return None
    buffers, images = found
    return GltfReferences(from_names(buffers, gltf.parent), [(gltf.parent / name, usage) for name, usage in images])
