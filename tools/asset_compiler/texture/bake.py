"""The texture bake: an image -> every mip level, filtered and compressed (layout: game.assets.texture)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image, UnidentifiedImageError

from game.assets.texture import texture_pack
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.jobs import BakeResult, BuildJob
from tools.asset_compiler.texture.encode import encode_level
from tools.asset_compiler.texture.mips import color_chain, fit_max_size, height_to_normals, normal_chain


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
    """One image (the job's only input) with its resolved settings."""
    source = Path(job.inputs[0])
    settings = dict(job.settings)
    levels, usage = build_levels(source, settings)
    levels = fit_max_size(levels, int(settings.get("max_size", 2048)))
    opaque = bool(np.all(levels[0][..., 3] == 255))
    fmt = choose_format(settings, usage, opaque)
    if fmt == "bc1" and not opaque:
        warnings.warn(source, None, 'bc1 drops alpha; use compression = "bc3" to keep it')
    if fmt == "bc5" and usage != "normal":
        warnings.warn(source, None, "bc5 keeps only red and green")
    height, width = levels[0].shape[:2]
    if width % 4 or height % 4:
        warnings.warn(source, None, f"{width}x{height} is not a multiple of 4; block compression pads the edges")
    return texture_pack(
        job.name,
        fmt,
        usage,
        srgb=bool(usage == "color" and settings.get("srgb", True)),
        source_kind=settings.get("kind", "color"),
        opaque=opaque,
        levels=[encode_level(level, fmt) for level in levels],
        sizes=[(int(level.shape[1]), int(level.shape[0])) for level in levels],
    )
