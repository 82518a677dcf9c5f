"""Textures: sRGB colour maps (decoded to linear by the sampler), linear normal maps, defaults.

Images are (H, W, 3|4) uint8 with the top row first, uploaded as they are: pack UVs
have their origin at the image's top-left, which is GL's first uploaded row.
"""

from __future__ import annotations

import moderngl
import numpy as np

from game.render.gl_cache import context_cache

GL_SRGB8_ALPHA8 = 0x8C43


def texture_from_image(
    ctx: moderngl.Context,
    image: np.ndarray,
    srgb: bool = True,
    mipmaps: bool = True,
    repeat: bool = True,
    anisotropy: float = 8.0,
) -> moderngl.Texture:
    """Upload an (H, W, 3|4) uint8 image; srgb for colour maps, False for normal maps.
    anisotropy: for surfaces seen at grazing angles; camera-facing sprites want 1 (on
    llvmpipe every extra tap is paid per fragment)."""
    img = np.asarray(image)
    if img.ndim != 3 or img.shape[2] not in (3, 4) or img.dtype != np.uint8:
        raise ValueError(f"texture image must be (H, W, 3|4) uint8, got {img.shape} {img.dtype}")
    if img.shape[2] == 3:
        img = np.concatenate([img, np.full(img.shape[:2] + (1,), 255, np.uint8)], axis=2)
    img = np.ascontiguousarray(img)
    h, w = img.shape[:2]
    tex = ctx.texture((w, h), 4, img.tobytes(), internal_format=GL_SRGB8_ALPHA8 if srgb else None)
    tex.repeat_x = tex.repeat_y = repeat
    if mipmaps:
        tex.build_mipmaps()
        tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        tex.anisotropy = float(anisotropy)
    else:
        tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
    return tex


def default_textures(ctx: moderngl.Context) -> dict[str, moderngl.Texture]:
    """1x1 white colour map and flat normal map, cached on the context."""
    cache = context_cache(ctx)
    cached = cache.get("default_textures")
    if cached is None:
        cached = {
            "white": texture_from_image(ctx, np.full((1, 1, 4), 255, np.uint8), mipmaps=False),
            "flat_normal": texture_from_image(
                ctx, np.array([[[128, 128, 255, 255]]], np.uint8), srgb=False, mipmaps=False
            ),
        }
        cache["default_textures"] = cached
    return cached


def normal_map_from_height(height: np.ndarray, strength: float = 1.0) -> np.ndarray:
    """An OpenGL-convention (green = up the image) normal map (H, W, 4) uint8 from a
    height field (H, W) whose rows run top first; edges wrap."""
    h = np.asarray(height, dtype=np.float32)
    du = (np.roll(h, -1, axis=1) - np.roll(h, 1, axis=1)) * 0.5 * strength
    dv = (np.roll(h, -1, axis=0) - np.roll(h, 1, axis=0)) * 0.5 * strength
    n = np.stack([-du, dv, np.ones_like(h)], axis=-1)  # dv: rows go down the image
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    rgb = np.clip(np.round((n * 0.5 + 0.5) * 255.0), 0, 255).astype(np.uint8)
    return np.concatenate([rgb, np.full(h.shape + (1,), 255, np.uint8)], axis=-1)
