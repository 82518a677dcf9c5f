"""Texture importer: PNG/TGA/JPEG -> a pack holding every mip level, compressed or RGBA8.

Sources: every image under ``assets_src/textures/`` ("textures/<name>.swpak"), and the
images a level's glTF uses from its own folder ("textures/levels/<level>/<name>.swpak",
their kind taken from the material slot that uses them). Settings come from
``textures/textures.toml`` (see texture_settings).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image, UnidentifiedImageError

from tools.asset_compiler import level_gltf
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.jobs import BakeResult, BuildJob
from tools.asset_compiler.texture_encode import encode_level
from tools.asset_compiler.texture_mips import (color_chain, fit_max_size, height_to_normals,
                                               normal_chain)
from tools.asset_compiler.texture_settings import SETTINGS_FILE, read_settings_file, settings_for

KIND = "texture"
IMAGE_SUFFIXES = (".png", ".tga", ".jpg", ".jpeg")
LEVEL_SUFFIXES = (".gltf", ".glb")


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
            jobs.append(BuildJob(KIND, name, f"textures/{name}.swpak", (image,),
                                 settings_for(name, file_settings)))
    seen = {job.output for job in jobs}
    for image, usage in _level_images(src_root):
        output = output_for_image(src_root, image)
        if output is None or output in seen:
            continue
        seen.add(output)
        name = output[len("textures/"):-len(".swpak")]
        kind = "color" if usage == "color" else ("normal" if usage == "normal" else "linear")
        jobs.append(BuildJob(KIND, name, output, (image,), settings_for(name, file_settings, kind)))
    return sorted(jobs, key=lambda job: job.output)


def _level_images(src_root: Path) -> list[tuple[Path, str]]:
    """(file, usage) for images that level glTF files reference beside themselves."""
    out = []
    levels = src_root / "levels"
    if not levels.is_dir():
        return out
    for gltf in sorted(p for p in levels.glob("*/*") if p.suffix.lower() in LEVEL_SUFFIXES):
        try:
            doc = level_gltf.read_gltf(gltf)
        except SourceError:
            continue   # the level job reports it
        for index, usage in sorted(level_gltf.image_usages(doc).items()):
            image = level_gltf.image_file(gltf, doc, index)
            if image is not None and image.is_file() and image.suffix.lower() in IMAGE_SUFFIXES:
                out.append((image, usage))
    return out


def load_rgba(path: Path) -> np.ndarray:
    """An image file as (H, W, 4) u1 RGBA, top row first."""
    try:
        with Image.open(path) as image:
            image.load()
            return np.asarray(image.convert("RGBA"), dtype=np.uint8).copy()
    except (OSError, UnidentifiedImageError, ValueError) as exc:
        raise SourceError(path, None, f"cannot read image: {exc}") from None


def load_height(path: Path) -> np.ndarray:
    """A height map as (H, W) floats in [0, 1]; 16-bit greyscale keeps its precision."""
    try:
        with Image.open(path) as image:
            image.load()
            if image.mode.startswith("I"):
                return np.asarray(image, dtype=np.float32) / 65535.0
            return np.asarray(image.convert("L"), dtype=np.float32) / 255.0
    except (OSError, UnidentifiedImageError, ValueError) as exc:
        raise SourceError(path, None, f"cannot read image: {exc}") from None


def choose_format(settings: dict[str, Any], usage: str, opaque: bool) -> str:
    fmt = settings.get("compression", "auto")
    if fmt != "auto":
        return fmt
    if usage == "normal":
        return "bc5"
    return "bc1" if opaque else "bc3"


def build_levels(source: Path, settings: dict[str, Any]) -> tuple[list[np.ndarray], str]:
    """The RGBA8 mip chain for a source image and its usage ("color" or "normal")."""
    kind = settings.get("kind", "color")
    if kind == "height":
        normals = height_to_normals(load_height(source), float(settings.get("strength", 2.0)))
        return normal_chain(normals), "normal"
    rgba = load_rgba(source)
    if kind == "normal":
        return normal_chain(rgba), "normal"
    return color_chain(rgba, srgb=bool(settings.get("srgb", kind == "color"))), "color"


def bake(job: BuildJob, warnings: BuildWarnings) -> BakeResult:
    source = Path(job.inputs[0])
    settings = dict(job.settings)
    levels, usage = build_levels(source, settings)
    levels = fit_max_size(levels, int(settings.get("max_size", 2048)))
    opaque = bool(np.all(levels[0][..., 3] == 255))
    fmt = choose_format(settings, usage, opaque)
    if fmt == "bc1" and not opaque:
        warnings.warn(source, None, "bc1 drops alpha; use compression = \"bc3\" to keep it")
    if fmt == "bc5" and usage != "normal":
        warnings.warn(source, None, "bc5 keeps only red and green")
    height, width = levels[0].shape[:2]
    if width % 4 or height % 4:
        warnings.warn(source, None, f"{width}x{height} is not a multiple of 4; "
                                    "block compression pads the edges")
    arrays = {f"mip.{i}": encode_level(level, fmt) for i, level in enumerate(levels)}
    meta = {
        "kind": KIND,
        "name": job.name,
        "format": fmt,
        "usage": usage,
        "srgb": bool(usage == "color" and settings.get("srgb", True)),
        "source_kind": settings.get("kind", "color"),
        "opaque": opaque,
        "levels": [[int(l.shape[1]), int(l.shape[0])] for l in levels],
    }
    return meta, arrays
