"""Texture importer: PNG/TGA/JPEG -> a pack holding every mip level, compressed or RGBA8.

Sources: every image under ``assets_src/textures/`` ("textures/<name>.swpak"), and the
images a level's glTF uses from its own folder ("textures/levels/<level>/<name>.swpak",
their kind taken from the material slot that uses them). Settings come from
``textures/textures.toml`` (see texture_settings).

Discovery stays import-light (no numpy or Pillow); the bake is in texture_pack.
"""

from __future__ import annotations

from pathlib import Path

from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.jobs import BakeResult, BuildJob
from tools.asset_compiler.level import gltf as level_gltf
from tools.asset_compiler.texture.settings import SETTINGS_FILE, read_settings_file, settings_for

KIND = "texture"
IMAGE_SUFFIXES = (".png", ".tga", ".jpg", ".jpeg")
LEVEL_SUFFIXES = (".gltf", ".glb", ".blend")


def output_for_image(src_root: Path, image: Path, level_folder: Path | None = None) -> str | None:
    """The pack a source image bakes to, or None if it is outside the texture roots.

    Images under textures/ keep their relative name; images in a level's folder go to
    textures/levels/<level folder>/<name> (the level's folder, wherever it is).
    """
    image = image.resolve()
    try:
        rel = image.relative_to((src_root / "textures").resolve())
        return f"textures/{rel.with_suffix('').as_posix()}.swpak"
    except ValueError:
        pass
    folders = [level_folder.resolve()] if level_folder is not None else []
    levels = (src_root / "levels").resolve()
    if image.is_relative_to(levels) and len(image.relative_to(levels).parts) >= 2:
        folders.append(levels / image.relative_to(levels).parts[0])
    for folder in folders:
        if image.is_relative_to(folder):
            rel = image.relative_to(folder).with_suffix("").as_posix()
            return f"textures/levels/{folder.name}/{rel}.swpak"
    return None


def discover(src_root: Path) -> list[BuildJob]:
    """One job per image in textures/ and per image a level's glTF uses from its folder."""
    src_root = Path(src_root)
    jobs: list[BuildJob] = []
    tex_root = src_root / "textures"
    file_settings = read_settings_file(tex_root / SETTINGS_FILE)
    if tex_root.is_dir():
        for image in sorted(p for p in tex_root.rglob("*") if p.suffix.lower() in IMAGE_SUFFIXES):
            name = image.relative_to(tex_root).with_suffix("").as_posix()
            jobs.append(BuildJob(KIND, name, f"textures/{name}.swpak", (image,), settings_for(name, file_settings)))
    seen = {job.output for job in jobs}
    for image, usage in _level_images(src_root):
        output = output_for_image(src_root, image)
        if output is None or output in seen:
            continue
        seen.add(output)
        name = output[len("textures/") : -len(".swpak")]
        kind = {"color": "color", "normal": "normal", "by_name": None}.get(usage, "linear")
        jobs.append(BuildJob(KIND, name, output, (image,), settings_for(name, file_settings, kind)))
    return sorted(jobs, key=lambda job: job.output)


def _level_images(src_root: Path) -> list[tuple[Path, str]]:
    """(file, usage) for images that level glTF files reference beside themselves."""
    out = []
    levels = src_root / "levels"
    if not levels.is_dir():
        return out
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


def bake(job: BuildJob, warnings: BuildWarnings) -> BakeResult:
    """Bake one image (the work, with numpy, Pillow and etcpak, is in texture_pack)."""
    from tools.asset_compiler.texture.bake import bake_job

    return bake_job(job, warnings)
