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


def _read_errors() -> tuple[type[BaseException], ...]:
    """What reading a source image may raise: a missing file, a refused header, a corrupt body."""
    return (FileNotFoundError, ImageProblem, *decode_errors())


def load_rgba(path: Path) -> np.ndarray:
    """An image file as (H, W, 4) u1 RGBA, top row first (size checked on the header first)."""
    try:
        with open_image(path) as image:
            return np.asarray(image.convert("RGBA"), dtype=np.uint8).copy()
    except _read_errors() as exc:
        raise _refuse(path, exc) from None


def load_height(path: Path) -> np.ndarray:
    """A height map as (H, W) floats in [0, 1]; 16-bit greyscale keeps its precision."""
    try:
        with open_image(path) as image:
            image.load()
            return _height_rows(image)
    except _read_errors() as exc:
        raise _refuse(path, exc) from None


def _height_rows(image: Any) -> np.ndarray:
    if image.mode.startswith("I"):
        return np.asarray(image, dtype=np.float32) / 65535.0
    return np.asarray(image.convert("L"), dtype=np.float32) / 255.0


def _rows(image: Any, r0: int, r1: int) -> Any:
    return image.crop((0, r0, image.size[0], r1))


def choose_format(settings: dict[str, Any], usage: str, opaque: bool) -> str:
    fmt = settings.get("compression", "auto")
    if fmt != "auto":
        return fmt
    if usage == "normal":
        return "bc5"
    return "bc1" if opaque else "bc3"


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


def _source_opaque(image: Any) -> bool:
    """Whether every texel of the image converted to RGBA has alpha 255 (the top level's
    alpha is the source's): modes without alpha are, the rest are checked strip by strip."""
    if image.mode in ("1", "L", "I", "I;16", "F", "RGB", "CMYK", "YCbCr", "LAB", "HSV") and (
        "transparency" not in image.info
    ):
        return True
    return all(
        np.asarray(_rows(image, r0, r1).convert("RGBA"))[..., 3].min() == 255 for r0, r1 in strip_bounds(image.size[1])
    )


def _chain(
    source: Path, settings: dict[str, Any], max_size: int, encode_top: Any = None
) -> tuple[StripChain, str, bool | None]:
    """The image's mip chain, strip by strip; (chain, usage, opaque of the top if it is kept).

    ``encode_top(opaque) -> encoder``: how to encode the kept top level's strips, chosen
    once whether the top is opaque is known."""
    kind = settings.get("kind", "color")
    usage = "normal" if kind in ("normal", "height") else "color"
    try:
        with open_image(source) as image:
            image.load()
            width, height = image.size
            start = first_kept(mip_sizes(width, height), max_size)
            opaque = None
            encoder = None
            if start == 0:
                opaque = usage == "normal" or _source_opaque(image)
                encoder = encode_top(opaque) if encode_top is not None else None
            srgb = bool(settings.get("srgb", kind == "color"))
            chain = StripChain(width, height, usage, srgb, start, encoder)
            for _, rgba in _top_strips(image, kind, float(settings.get("strength", 2.0))):
                chain.add(rgba)
    except _read_errors() as exc:
        raise _refuse(source, exc) from None
    return chain, usage, opaque


def build_levels(source: Path, settings: dict[str, Any], max_size: int = 1 << 30) -> tuple[list[np.ndarray], str]:
    """The RGBA8 mip levels that fit ``max_size`` and the usage ("color" or "normal")."""
    chain, usage, _ = _chain(source, settings, max_size)
    top = chain.top()
    return ([top] if top is not None else []) + chain.smaller_levels(), usage


def bake(job: BuildJob, warnings: BuildWarnings) -> BakeResult:
    """One image (the job's only input) with its resolved settings.

    Memory stays bounded: the decoded image, level 1 as floats, and the kept levels as
    they are encoded (the top level strip by strip); never the whole chain as floats.
    """
    source = Path(job.inputs[0])
    settings = dict(job.settings)
    chosen: dict[str, str] = {}

    def top_encoder(opaque: bool) -> Any:
        fmt = chosen["fmt"] = choose_format(settings, usage_of(settings), opaque)
        return lambda rgba: encode_level(rgba, fmt)

    chain, usage, opaque = _chain(source, settings, int(settings.get("max_size", 2048)), top_encoder)
    top = chain.top()
    smaller = chain.smaller_levels()
    if top is None:  # the top is dropped: the first kept level decides, as it would have
        opaque = bool(np.all(smaller[0][..., 3] == 255))
        chosen["fmt"] = choose_format(settings, usage, opaque)
    fmt = chosen["fmt"]
    sizes = [(w, h) for w, h in chain.sizes[chain.start :]]
    if fmt == "bc1" and not opaque:
        warnings.warn(source, None, 'bc1 drops alpha; use compression = "bc3" to keep it')
    if fmt == "bc5" and usage != "normal":
        warnings.warn(source, None, "bc5 keeps only red and green")
    width, height = sizes[0]
    if width % 4 or height % 4:
        warnings.warn(source, None, f"{width}x{height} is not a multiple of 4; block compression pads the edges")
    encoded = [top] if top is not None else []
    while smaller:
        encoded.append(encode_level(smaller.pop(0), fmt))  # each RGBA level freed once encoded
    return texture_pack(
        job.name,
        fmt,
        usage,
        srgb=bool(usage == "color" and settings.get("srgb", True)),
        source_kind=settings.get("kind", "color"),
        opaque=bool(opaque),
        levels=encoded,
        sizes=[(int(w), int(h)) for w, h in sizes],
    )


def usage_of(settings: dict[str, Any]) -> str:
    return "normal" if settings.get("kind", "color") in ("normal", "height") else "color"
