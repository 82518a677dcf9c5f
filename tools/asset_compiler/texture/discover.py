"""Texture discovery: PNG/TGA/JPEG -> one job each, for a pack of every mip level.

Sources: every image under ``assets_src/textures/`` ("textures/<name>.swpak"), and the
images a level's glTF uses from its own folder ("textures/levels/<level>/<name>.swpak",
their kind taken from the material slot that uses them). Settings come from
``textures/textures.toml`` (see :mod:`tools.asset_compiler.texture.settings`).

Import-light (no numpy or Pillow); the bake is :mod:`tools.asset_compiler.texture.bake`.
"""

from __future__ import annotations

from pathlib import Path

from game.assets.fileio import PACK_SUFFIX
from tools.asset_compiler.errors import SourceError
from tools.asset_compiler.jobs import BuildJob
from tools.asset_compiler.sources import IMAGE_SUFFIXES, LEVEL_SUFFIXES, output_for_image
from tools.asset_compiler.texture.settings import SETTINGS_FILE, read_settings_file, settings_for

KIND = "texture"


def discover(src_root: Path) -> list[BuildJob]:
    """One job per image in textures/ and per image a level's glTF uses from its folder."""
    src_root = Path(src_root)
    jobs: list[BuildJob] = []
    tex_root = src_root / "textures"
    file_settings = read_settings_file(tex_root / SETTINGS_FILE)
    if tex_root.is_dir():
        for image in sorted(p for p in tex_root.rglob("*") if p.suffix.lower() in IMAGE_SUFFIXES):
            name = image.relative_to(tex_root).with_suffix("").as_posix()
            jobs.append(
                BuildJob(KIND, name, f"textures/{name}{PACK_SUFFIX}", (image,), settings_for(name, file_settings))
            )
    seen = {job.output for job in jobs}
    for image, usage in _level_images(src_root):
        output = output_for_image(src_root, image)
        if output is None or output in seen:
            continue
        seen.add(output)
        name = output[len("textures/") : -len(PACK_SUFFIX)]
        kind = {"color": "color", "normal": "normal", "by_name": None}.get(usage, "linear")
        jobs.append(BuildJob(KIND, name, output, (image,), settings_for(name, file_settings, kind)))
    return sorted(jobs, key=lambda job: job.output)


def _level_images(src_root: Path) -> list[tuple[Path, str]]:
    """(file, usage) for images that level glTF files reference beside themselves."""
    out: list[tuple[Path, str]] = []
    levels = src_root / "levels"
    if not levels.is_dir():
        return out
    from tools.asset_compiler.level import gltf as level_gltf  # numpy at its top: only when there are levels

    for gltf in sorted(p for p in levels.glob("*/*") if p.suffix.lower() in LEVEL_SUFFIXES):
        if gltf.suffix.lower() == ".blend":  # its images are known to Blender only: bake the folder's
            images = sorted(p for p in gltf.parent.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
            out += [(image, "by_name") for image in images]
            continue
        try:
            doc = level_gltf.read_gltf(gltf)
        except SourceError:
            continue  # the level job reports it
        for index, usage in sorted(level_gltf.image_usages(doc).items()):
            image = level_gltf.image_file(gltf, doc, index)
            if image is not None and image.is_file() and image.suffix.lower() in IMAGE_SUFFIXES:
                out.append((image, usage))
    return out
