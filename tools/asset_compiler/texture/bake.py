"""The texture bake: an image -> every mip level, filtered and compressed (layout: game.assets.texture).

The image's size is checked on its header before anything is decoded (game.assets.images:
file bytes, dimensions, decoded bytes; docs/limits.md). The levels above ``max_size``
are dropped, but built first from the full image, in strips of rows
(:class:`~tools.asset_compiler.texture.mips.StripChain`), so memory stays bounded: the
decoded image, one float level a quarter its size, and the kept levels.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from game.assets.images import ImageProblem, decode_errors, open_image
from game.assets.texture import texture_pack
from game.errors import LimitError
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.jobs import BakeResult, BuildJob
from tools.asset_compiler.texture.encode import encode_level
from tools.asset_compiler.texture.mips import StripChain, first_kept, height_strip, mip_sizes, strip_bounds


def _refuse(path: Path, exc: BaseException) -> SourceError:
    if isinstance(exc, FileNotFoundError):
        return SourceError(path, None, "cannot read image: file not found")
    if isinstance(exc, ImageProblem) and exc.limit:
        return LimitError(path, None, f"image {exc}")
    return SourceError(path, None, f"cannot read image: {exc}")


def load_rgba(path: Path) -> np.ndarray:
    """An image file as (H, W, 4) u1 RGBA, top row first (size checked on the header first)."""
    try:
        with open_image(path) as image:
            return np.asarray(image.convert("RGBA"), dtype=np.uint8).copy()
    except (FileNotFoundError, ImageProblem, *decode_errors()) as exc:
        raise _refuse(path, exc) from None


def load_height(path: Path) -> np.ndarray:
    """A height map as (H, W) floats in [0, 1]; 16-bit greyscale keeps its precision."""
    try:
        with open_image(path) as image:
            image.load()
            return _height_rows(image)
    except (FileNotFoundError, ImageProblem, *decode_errors()) as exc:
        raise _refuse(path, exc) from None


def _height_rows(image: Any) -> np.ndarray:
    if image.mode.startswith("I"):
        return np.asarray(image, dtype=np.float32) / 65535.0
    return np.asarray(image.convert("L"), dtype=np.float32) / 255.0


def _rows(image: Any, r0: int, r1: int) -> Any:
    return image.crop((0, r0, image.size[0], r1))


def _top_strips(image: Any, kind: str, strength: float) -> Iterator[tuple[int, np.ndarray]]:
    """(first row, RGBA8 rows) of the level-0 image the chain starts from, strip by strip:
    the source converted to RGBA, or for a height map the normals made from it."""
    width, height = image.size
    for r0, r1 in strip_bounds(height):
        if kind != "height":
            yield r0, np.asarray(_rows(image, r0, r1).convert("RGBA"), dtype=np.uint8)
            continue
        above, below = (r0 - 1) % height, r1 % height  # the map tiles: neighbours wrap around
        rows = np.concatenate(
            [
                _height_rows(_rows(image, above, above + 1)),
                _height_rows(_rows(image, r0, r1)),
                _height_rows(_rows(image, below, below + 1)),
            ]
        )
        yield r0, height_strip(rows, strength)


def choose_format(settings: dict[str, Any], usage: str, opaque: bool) -> str:
    fmt = settings.get("compression", "auto")
    if fmt != "auto":
        return fmt
    if usage == "normal":
        return "bc5"
    return "bc1" if opaque else "bc3"


def build_levels(source: Path, settings: dict[str, Any], max_size: int = 1 << 30) -> tuple[list[np.ndarray], str]:
    """The RGBA8 mip levels that fit ``max_size`` and the usage ("color" or "normal")."""
    kind = settings.get("kind", "color")
    usage = "normal" if kind in ("normal", "height") else "color"
    try:
        with open_image(source) as image:
            image.load()
            width, height = image.size
            start = first_kept(mip_sizes(width, height), max_size)
            srgb = bool(settings.get("srgb", kind == "color"))
            chain = StripChain(width, height, usage, srgb, start)
            for row, rgba in _top_strips(image, kind, float(settings.get("strength", 2.0))):
                chain.add(row, rgba)
    except (FileNotFoundError, ImageProblem, *decode_errors()) as exc:
        raise _refuse(source, exc) from None
    return chain.levels(), usage


def bake(job: BuildJob, warnings: BuildWarnings) -> BakeResult:
    """One image (the job's only input) with its resolved settings."""
    source = Path(job.inputs[0])
    settings = dict(job.settings)
    levels, usage = build_levels(source, settings, int(settings.get("max_size", 2048)))
    opaque = bool(np.all(levels[0][..., 3] == 255))
    fmt = choose_format(settings, usage, opaque)
    if fmt == "bc1" and not opaque:
        warnings.warn(source, None, 'bc1 drops alpha; use compression = "bc3" to keep it')
    if fmt == "bc5" and usage != "normal":
        warnings.warn(source, None, "bc5 keeps only red and green")
    height, width = levels[0].shape[:2]
    if width % 4 or height % 4:
        warnings.warn(source, None, f"{width}x{height} is not a multiple of 4; block compression pads the edges")
    sizes = [(int(level.shape[1]), int(level.shape[0])) for level in levels]
    encoded = []
    for index in range(len(levels)):
        encoded.append(encode_level(levels[index], fmt))
        levels[index] = None  # type: ignore[call-overload]  # free each RGBA level once encoded
    return texture_pack(
        job.name,
        fmt,
        usage,
        srgb=bool(usage == "color" and settings.get("srgb", True)),
        source_kind=settings.get("kind", "color"),
        opaque=opaque,
        levels=encoded,
        sizes=sizes,
    )
