"""Block compression of one mip level (BC1, BC3, BC5) with etcpak, or raw RGBA8.

etcpak is a maintained, fast, deterministic encoder. It wants whole 4x4 blocks, so a
level smaller than or not a multiple of 4 is padded by repeating its edge texels;
the real width and height stay in the pack's metadata (the GPU reads only those).
"""

from __future__ import annotations

import numpy as np

from game.assets.texture import BLOCK_BYTES, FORMATS


def pad_to_blocks(rgba: np.ndarray) -> np.ndarray:
    """Edge-repeat an (H, W, 4) image up to multiples of 4."""
    h, w = rgba.shape[:2]
    ph, pw = -h % 4, -w % 4
    if ph == 0 and pw == 0:
        return np.ascontiguousarray(rgba)
    return np.pad(rgba, ((0, ph), (0, pw), (0, 0)), mode="edge")


def encode_level(rgba: np.ndarray, fmt: str) -> np.ndarray:
    """One level as a u1 array: (H, W, 4) for rgba8, (blocks_y, blocks_x, bytes) for BCn."""
    if fmt == "rgba8":
        return np.ascontiguousarray(rgba, dtype=np.uint8)
    if fmt not in BLOCK_BYTES:
        raise ValueError(f"unknown texture format {fmt!r}; known: {', '.join(FORMATS)}")
    import etcpak  # imported here: only block-compressed bakes need it

    padded = pad_to_blocks(rgba.astype(np.uint8, copy=False))
    h, w = padded.shape[:2]
    if fmt == "bc5":
        # etcpak's BC5 encodes the red and green channels: the normal's x and y
        encoder = etcpak.compress_bc5
    elif fmt == "bc3":
        encoder = etcpak.compress_bc3
    else:
        encoder = etcpak.compress_bc1
    blocks = encoder(padded.tobytes(), w, h)
    out = np.frombuffer(blocks, dtype=np.uint8).reshape(h // 4, w // 4, BLOCK_BYTES[fmt])
    return out.copy()
