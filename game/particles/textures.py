"""Sprite textures of an effect: read from the PNGs its emitters name (JSON sources).

Texture names are paths relative to the effect file's folder (e.g.
``textures/puff.png``). Packs carry the decoded RGBA8 images instead, so the game
never reads PNGs; the compiler's bake uses this same reader.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError

from game.particles.effect import Effect
from game.particles.errors import EffectError

MAX_TEXTURE_SIZE = 4096


def texture_paths(effect: Effect, base_dir: str | os.PathLike[str]) -> dict[str, tuple[str, Path]]:
    """Texture name -> (field path of its first use, file path), in a stable order."""
    out: dict[str, tuple[str, Path]] = {}
    for where, emitter in effect.walk():
        name = emitter.render.texture
        if name and name not in out:
            out[name] = (f"{where}.render.texture", Path(base_dir) / name)
    return out


def read_texture(path: Path, source: str, field: str) -> np.ndarray:
    """(H, W, 4) uint8 RGBA of an image file, or an EffectError naming the field."""
    try:
        with Image.open(path) as image:
            image.load()
            rgba = np.asarray(image.convert("RGBA"), np.uint8)
    except FileNotFoundError:
        raise EffectError(source, field, f"texture not found: {path}") from None
    except (OSError, UnidentifiedImageError) as exc:
        raise EffectError(source, field, f"cannot read texture {path}: {exc}") from None
    h, w = rgba.shape[:2]
    if max(h, w) > MAX_TEXTURE_SIZE:
        raise EffectError(source, field, f"texture {path} is {w}x{h}, larger than {MAX_TEXTURE_SIZE}")
    return np.ascontiguousarray(rgba)


def load_effect_textures(
    effect: Effect, base_dir: str | os.PathLike[str], source: str = "<effect>"
) -> dict[str, np.ndarray]:
    """Every texture the effect names, decoded (raises EffectError for a missing one)."""
    return {name: read_texture(path, source, field) for name, (field, path) in texture_paths(effect, base_dir).items()}
