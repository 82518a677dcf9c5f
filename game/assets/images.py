"""Untrusted image files: their size checked on the header, before a single pixel is decoded.

Textures, model skins and particle sprites come from mods as PNG, TGA or JPEG. Pillow's
``Image.open`` reads only the header, so the file size, the dimensions and the decoded
size are checked there (Pillow's own decompression-bomb guard would otherwise say
"internal error", or warn and go on). Every limit is in docs/limits.md.

Pillow is imported when an image is opened, not with game.assets (the format layer
stays numpy-only for everything else).
"""

from __future__ import annotations

import os
import stat
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from game.assets.limits import (  # the one table of limits (docs/limits.md)
    MAX_IMAGE_BYTES,
    MAX_IMAGE_PIXELS,
    MAX_IMAGE_SIDE,
)

DECODED_BYTES_PER_PIXEL = 4  # every image is baked as RGBA8


class ImageProblem(ValueError):
    """Why an image is refused; ``limit`` says whether a documented limit was hit."""

    def __init__(self, message: str, limit: bool = False) -> None:
        super().__init__(message)
        self.limit = limit


def check_size(width: int, height: int, max_side: int = MAX_IMAGE_SIDE, max_pixels: int = MAX_IMAGE_PIXELS) -> None:
    """Refuse dimensions over the limits (ImageProblem with ``limit`` set)."""
    if width < 1 or height < 1:
        raise ImageProblem(f"{width}x{height} has no pixels")
    if max(width, height) > max_side:
        raise ImageProblem(f"{width}x{height} is larger than {max_side} on a side (docs/limits.md)", limit=True)
    if width * height > max_pixels:
        decoded = width * height * DECODED_BYTES_PER_PIXEL
        raise ImageProblem(
            f"{width}x{height} decodes to {decoded >> 20} MiB, over the limit of "
            f"{max_pixels * DECODED_BYTES_PER_PIXEL >> 20} MiB ({max_pixels} pixels; docs/limits.md)",
            limit=True,
        )


@contextmanager
def open_image(
    path: str | os.PathLike[str],
    max_side: int = MAX_IMAGE_SIDE,
    max_pixels: int = MAX_IMAGE_PIXELS,
    max_bytes: int = MAX_IMAGE_BYTES,
) -> Iterator[Any]:
    """A lazily opened ``PIL.Image`` whose file size and dimensions are within the limits.

    Raises FileNotFoundError for a missing file and ImageProblem for anything else: not
    a regular file, too large a file, not an image, too many pixels. Decoding happens
    when the caller asks for pixels (``load``, ``convert``, ``crop``).
    """
    from PIL import Image, UnidentifiedImageError

    path = Path(path)
    info = os.stat(path)  # FileNotFoundError for the caller to phrase
    if not stat.S_ISREG(info.st_mode):
        raise ImageProblem("is not a regular file")
    if info.st_size > max_bytes:
        raise ImageProblem(f"the file is {info.st_size} bytes, over the limit of {max_bytes} (docs/limits.md)", True)
    guard = Image.MAX_IMAGE_PIXELS
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            Image.MAX_IMAGE_PIXELS = None  # our own limits decide, below, with their own message
            image = Image.open(path)
    except Image.DecompressionBombError as exc:
        raise ImageProblem(f"{exc} (docs/limits.md)", limit=True) from None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as exc:
        raise ImageProblem(str(exc) or type(exc).__name__) from None
    finally:
        Image.MAX_IMAGE_PIXELS = guard
    with image:
        check_size(*image.size, max_side=max_side, max_pixels=max_pixels)
        yield image


def decode_errors() -> tuple[type[BaseException], ...]:
    """What decoding a checked image may still raise on a corrupt file (truncated data, a
    bad chunk): catch these around ``load``/``convert``/``crop`` and refuse the file."""
    from PIL import Image, UnidentifiedImageError

    return (OSError, ValueError, SyntaxError, UnidentifiedImageError, Image.DecompressionBombError, EOFError)
