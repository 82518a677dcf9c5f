"""Joint palettes on the GPU: an RGBA32F texture, 64 joints (4 texels each) per row.

Any number of characters share one texture per frame; each draw names its first row
through the per-instance palette base (see shaders/common/skinning.glsl).
"""

from __future__ import annotations

import moderngl
import numpy as np

JOINTS_PER_ROW = 64


class PaletteTexture:
    """A growable float texture holding (N, 4, 4) skinning matrices."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.texture: moderngl.Texture | None = None
        self.rows = 0

    def upload(self, matrices: np.ndarray) -> None:
        """Write (N, 4, 4) column-vector matrices; joint k lands at palette index k."""
        m = np.asarray(matrices, np.float32)
        n = max(len(m), 1)
        rows = -(-n // JOINTS_PER_ROW)
        data = np.zeros((rows * JOINTS_PER_ROW, 4, 4), np.float32)
        data[: len(m)] = m.transpose(0, 2, 1)  # texel c = column c
        if self.texture is None or rows > self.rows:
            if self.texture is not None:
                self.texture.release()
            self.rows = max(rows, self.rows * 2 if self.rows else rows)
            self.texture = self.ctx.texture((JOINTS_PER_ROW * 4, self.rows), 4, dtype="f4")
            self.texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.texture.write(data.tobytes(), viewport=(0, 0, JOINTS_PER_ROW * 4, rows))

    def release(self) -> None:
        if self.texture is not None:
            self.texture.release()
            self.texture = None
