"""Hands simulation batches to the renderer's instanced particle path (game.render).

Converts each :class:`RenderBatch` into a ``game.render.particles.ParticleBatch``:
uploads each sprite image once (cached by identity), premultiplies colours for the
premultiplied blend mode, and passes the flipbook as the renderer's (cols, rows).
Once the particle kernels are loaded each batch brings the kernel that packs its
instance rows and picks its point sprites in one pass (``ParticleBatch.packer``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from game.particles import jit
from game.particles.simulation import RenderBatch


def _pack(batch, view: np.ndarray, view_proj: np.ndarray, projection: np.ndarray, height: int):
    """The renderer's pack_instances + point_sprite_rows in one kernel pass."""
    from game.render.particles import MAX_POINT_PIXELS

    k = jit.kernels(wait=False)
    assert k is not None  # set as a batch's packer only once loaded
    return k.pack_sprites(
        batch.positions,
        batch.sizes,
        batch.rotations,
        batch.colours,
        batch.frames,
        batch.blend != "additive",
        np.ascontiguousarray(view[2, :3], np.float32),
        np.ascontiguousarray(view_proj, np.float32),
        np.float32(float(projection[1, 1]) * 0.5 * height),
        np.float32(MAX_POINT_PIXELS),
    )


class ParticleDrawer:
    def __init__(self, ctx) -> None:
        self.ctx = ctx
        self._textures: dict[int, tuple[np.ndarray, Any]] = {}  # image -> (image, moderngl Texture)

    def _texture(self, image: np.ndarray | None):
        if image is None:
            return None
        entry = self._textures.get(id(image))
        if entry is None or entry[0] is not image:
            from game.render.textures import texture_from_image

            entry = (
                image,
                texture_from_image(self.ctx, np.ascontiguousarray(image), srgb=True, repeat=False, anisotropy=1.0),
            )  # sprites face the camera
            self._textures[id(image)] = entry
        return entry[1]

    def convert(self, batches: list[RenderBatch]) -> list:
        from game.render.particles import ParticleBatch

        packer = _pack if jit.kernels(wait=False) is not None else None
        out = []
        for b in batches:
            colours = b.colors
            if b.blend == "premultiplied":
                colours = colours.copy()
                colours[:, :3] *= colours[:, 3:4]
            out.append(
                ParticleBatch(
                    b.positions,
                    b.sizes,
                    colours,
                    b.rotations,
                    b.frames,
                    b.blend,
                    self._texture(b.texture_image),
                    (b.flipbook[1], b.flipbook[0]),
                    b.soft_fade,
                    packer,
                )
            )
        return out

    def release(self) -> None:
        for _, tex in self._textures.values():
            tex.release()
        self._textures.clear()
