"""Sprite textures of an effect: read from the PNGs its emitters name (JSON sources).

Texture names are paths relative to the effect file's folder (e.g.
``textures/puff.png``). Packs carry the decoded RGBA8 images instead, so the game
never reads PNGs; the compiler's bake uses this same reader.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from game.assets.images import ImageProblem, decode_errors, open_image
from game.assets.limits import MAX_SPRITE_SIZE as MAX_TEXTURE_SIZE
from game.assets.names import PathRefused, resolve_source
from game.particles.effect import Effect
from game.particles.errors import EffectError


def texture_paths(effect: Effect, base_dir: str | os.PathLike[str]) -> dict[str, tuple[str, Path]]:
    """Texture name -> (field path of its first use, file path), in a stable order.

    A name is a relative path below the effect's folder: an absolute one, or one that
    climbs out with ``..`` or through a symlink, is refused (EffectError naming the field),
    so an effect can never embed a file from outside its source tree.
    """
    out: dict[str, tuple[str, Path]] = {}
    for where, emitter in effect.walk():
        name = emitter.render.texture
        if name and name not in out:
            field = f"{where}.render.texture"
            try:
                out[name] = (field, resolve_source(base_dir, base_dir, name))
            except PathRefused as exc:
                raise EffectError(
                    str(base_dir), field, f"texture {exc}: it must be a file below the effect's folder"
                ) from None
    return out


def read_texture(path: Path, source: str, field: str) -> np.ndarray:
    """(H, W, 4) uint8 RGBA of an image file, or an EffectError naming the field; its size
    is checked on the header before it is decoded (at most MAX_TEXTURE_SIZE on a side)."""
    try:
        with open_image(path, max_side=MAX_TEXTURE_SIZE) as image:
            rgba = np.asarray(image.convert("RGBA"), np.uint8)
    except FileNotFoundError:
        raise EffectError(source, field, f"texture not found: {path}") from None
    except ImageProblem as exc:
        what = "texture" if exc.limit else "cannot read texture"
        raise EffectError(source, field, f"{what} {path}: {exc}") from None
    except decode_errors() as exc:
        raise EffectError(source, field, f"cannot read texture {path}: {exc}") from None
    return np.ascontiguousarray(rgba)


def load_effect_textures(
    effect: Effect, base_dir: str | os.PathLike[str], source: str = "<effect>"
) -> dict[str, np.ndarray]:
    """Every texture the effect names, decoded (raises EffectError for a missing one)."""
    return {name: read_texture(path, source, field) for name, (field, path) in texture_paths(effect, base_dir).items()}
