"""Mip chains done right: colour maps filtered in linear light, normal maps renormalized.

Pillow resizes stored sRGB values as if they were linear, which darkens every small
mip of a contrasty texture (a black/white checker averages to 128 instead of ~188).
Here every level is made from the previous level's float data, so no rounding error
accumulates down the chain; rounding to bytes happens once per level at the end.
"""

from __future__ import annotations

import numpy as np

from game.color import linear_to_srgb, srgb_to_linear

_DECODE = srgb_to_linear(np.arange(256, dtype=np.float32) / 255.0)
_ENCODE_STEPS = 1 << 16
_ENCODE = np.clip(
    np.rint(linear_to_srgb(np.arange(_ENCODE_STEPS + 1, dtype=np.float32) / _ENCODE_STEPS) * 255.0), 0, 255
).astype(np.uint8)


def _encode_srgb_bytes(linear: np.ndarray) -> np.ndarray:
    """Linear floats to sRGB bytes through a 65537-entry table (exact to the byte
    except within 1/65536 of a rounding boundary)."""
    index = np.rint(np.clip(linear, 0.0, 1.0) * _ENCODE_STEPS).astype(np.int32)
    return _ENCODE[index]


def to_bytes(values: np.ndarray) -> np.ndarray:
    """Floats in [0, 1] to u1, rounded to nearest."""
    return np.clip(np.rint(np.asarray(values) * 255.0), 0, 255).astype(np.uint8)


def halve(image: np.ndarray) -> np.ndarray:
    """One box-filtered 2x2 reduction of a float (H, W, C) image; odd edges are clamped.

    The next size is max(1, n // 2) per axis, the OpenGL mip rule. An odd axis folds
    its last row/column into the previous output sample with 1/3 weights, so no
    source texel is dropped.
    """
    h, w = image.shape[:2]
    out = image
    if h > 1:
        out = _halve_axis(out, 0)
    if w > 1:
        out = _halve_axis(out, 1)
    return out


def _halve_axis(image: np.ndarray, axis: int) -> np.ndarray:
    n = image.shape[axis]
    if n % 2 == 0:  # the common case, as a reshape (no gathers)
        shape = image.shape[:axis] + (n // 2, 2) + image.shape[axis + 1 :]
        return image.reshape(shape).mean(axis=axis + 1, dtype=np.float32)
    half = n // 2

    def take(start: int, stop: int, step: int = 1) -> np.ndarray:
        return np.take(image, np.arange(start, stop, step), axis=axis)

    if n % 2 == 0:
        return (take(0, n, 2) + take(1, n, 2)) * 0.5
    # odd: a 3-tap box on the last output, 2-tap elsewhere
    out = (take(0, n - 1, 2) + take(1, n - 1, 2)) * 0.5
    last = (
        np.take(image, [n - 3], axis=axis) + np.take(image, [n - 2], axis=axis) + np.take(image, [n - 1], axis=axis)
    ) / 3.0
    index = [slice(None)] * image.ndim
    index[axis] = slice(half - 1, half)
    out[tuple(index)] = last
    return out


def level_count(width: int, height: int) -> int:
    """Levels of a full chain down to 1x1."""
    return int(max(width, height)).bit_length()


def color_chain(rgba: np.ndarray, srgb: bool = True) -> list[np.ndarray]:
    """Every mip of an (H, W, 4) u1 colour image; RGB averaged in linear light when sRGB.

    Alpha is coverage, always linear; colour is weighted by nothing else (textures here
    are opaque or use cut-out alpha, where premultiplying would bleed black halos).
    """
    f = rgba.astype(np.float32) / 255.0
    if srgb:
        f[..., :3] = _DECODE[rgba[..., :3]]
    levels = [f]
    while max(levels[-1].shape[:2]) > 1:
        levels.append(halve(levels[-1]))
    out = []
    for level in levels:
        encoded = to_bytes(level)
        if srgb:
            encoded[..., :3] = _encode_srgb_bytes(level[..., :3])
        out.append(encoded)
    return out


def decode_normals(rgb: np.ndarray) -> np.ndarray:
    """u1 (H, W, 3) tangent-space normal map -> unit float vectors."""
    n = rgb.astype(np.float32) / 127.5 - 1.0
    return _normalize(n)


def encode_normals(normals: np.ndarray) -> np.ndarray:
    """Unit float vectors -> u1 RGB (x, y, z mapped from [-1, 1])."""
    return to_bytes(normals * 0.5 + 0.5)


def _normalize(n: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(n, axis=-1, keepdims=True)
    flat = length[..., 0] < 1e-6
    n = n / np.maximum(length, 1e-6)
    n[flat] = (0.0, 0.0, 1.0)
    return n


def normal_chain(rgba: np.ndarray) -> list[np.ndarray]:
    """Every mip of a normal map: averaged as vectors, then renormalized per level.

    Averaging shortens vectors where normals diverge; renormalizing keeps lighting from
    going dark in the distance. Alpha is set to 255.
    """
    n = decode_normals(rgba[..., :3])
    levels = [n]
    while max(levels[-1].shape[:2]) > 1:
        levels.append(_normalize(halve(levels[-1])))
    out = []
    for level in levels:
        rgb = encode_normals(level)
        alpha = np.full(rgb.shape[:2] + (1,), 255, np.uint8)
        out.append(np.concatenate([rgb, alpha], axis=-1))
    return out


def height_to_normals(height: np.ndarray, strength: float) -> np.ndarray:
    """A height map (H, W) in [0, 1] to a u1 RGBA normal map (OpenGL/glTF convention).

    Sobel gradients with wrap-around (textures tile); ``strength`` scales the slope:
    1.0 means a full 0..1 height step across one texel rises one texel. +X follows
    the image's columns, +Y points up the image (green up), as glTF expects.
    """
    h = np.asarray(height, dtype=np.float32)
    up, down = np.roll(h, 1, axis=0), np.roll(h, -1, axis=0)

    def rows(a: np.ndarray) -> np.ndarray:  # vertical [1, 2, 1] smoothing
        return np.roll(a, 1, axis=0) + 2.0 * a + np.roll(a, -1, axis=0)

    def cols(a: np.ndarray) -> np.ndarray:  # horizontal [1, 2, 1] smoothing
        return np.roll(a, 1, axis=1) + 2.0 * a + np.roll(a, -1, axis=1)

    grad_col = (rows(np.roll(h, -1, axis=1)) - rows(np.roll(h, 1, axis=1))) / 8.0
    grad_row = (cols(down) - cols(up)) / 8.0
    n = np.stack([-grad_col * strength, grad_row * strength, np.ones_like(h)], axis=-1)
    rgb = encode_normals(_normalize(n))
    return np.concatenate([rgb, np.full(h.shape + (1,), 255, np.uint8)], axis=-1)


def fit_max_size(levels: list[np.ndarray], max_size: int) -> list[np.ndarray]:
    """Drop the top mips until the base fits ``max_size`` on both axes."""
    start = 0
    while start < len(levels) - 1 and max(levels[start].shape[:2]) > max_size:
        start += 1
    return levels[start:]
