"""The particles hook: instanced camera-facing quads drawn from plain numpy arrays.

The simulation (game/particles/) hands over one :class:`ParticleBatch` per emitter or
per blend mode each frame::

    ParticleBatch(
        positions,            # (N, 3) float, world metres
        sizes,                # (N,)   float, quad edge length in metres
        colours,              # (N, 4) float, LINEAR RGBA (premultiplied when blend="premultiplied")
        rotations=None,       # (N,)   float radians about the view axis, default 0
        frames=None,          # (N,)   float flipbook frame (floor, wraps), default 0
        blend="alpha",        # "additive" | "alpha" | "premultiplied"
        texture=None,         # moderngl.Texture (RGBA, sRGB colour map) or None: soft round dot
        flipbook=(1, 1),      # (columns, rows) of the sprite sheet, frame 0 top-left, row-major
        soft_distance=0.25,   # metres over which particles fade in front of scene geometry; 0 = hard
    )

``Renderer.render(..., particles=[batch, ...])`` draws them after opaque geometry:
additive batches first, then alpha / premultiplied batches sorted back to front
(each batch's particles sorted by view depth). Particles hidden by scene geometry are
discarded and those close to it fade (soft depth), reading the scene depth texture.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import moderngl
import numpy as np

from game.render.camera import Camera, gl_matrix

BLEND_MODES = {"additive": 0, "alpha": 1, "premultiplied": 2}
_FLOATS = 10  # centre 3, size 1, rotation 1, colour 4, frame 1


@dataclass(eq=False)
class ParticleBatch:
    positions: np.ndarray
    sizes: np.ndarray
    colours: np.ndarray
    rotations: np.ndarray | None = None
    frames: np.ndarray | None = None
    blend: str = "alpha"
    texture: moderngl.Texture | None = None
    flipbook: tuple[int, int] = (1, 1)
    soft_distance: float = 0.25

    def __post_init__(self) -> None:
        if self.blend not in BLEND_MODES:
            raise ValueError(f"particle blend {self.blend!r}: expected one of {', '.join(BLEND_MODES)}")
        n = len(self.positions)
        if np.shape(self.positions) != (n, 3) or np.shape(self.sizes) != (n,) \
                or np.shape(self.colours) != (n, 4):
            raise ValueError(f"particle arrays must be positions (N,3), sizes (N,), colours (N,4); got "
                             f"{np.shape(self.positions)}, {np.shape(self.sizes)}, {np.shape(self.colours)}")

    def __len__(self) -> int:
        return len(self.positions)


def pack_instances(batch: ParticleBatch, view: np.ndarray) -> np.ndarray:
    """(N, 10) float32 instance data, sorted back to front unless blending is additive."""
    n = len(batch)
    data = np.empty((n, _FLOATS), np.float32)
    data[:, 0:3] = batch.positions
    data[:, 3] = batch.sizes
    data[:, 4] = 0.0 if batch.rotations is None else batch.rotations
    data[:, 5:9] = batch.colours
    data[:, 9] = 0.0 if batch.frames is None else batch.frames
    if batch.blend != "additive" and n > 1:
        depth = data[:, 0:3] @ view[2, :3].astype(np.float32)  # view z (more negative = farther)
        lo, hi = float(depth.min()), float(depth.max())
        # 16-bit depth keys: numpy radix-sorts them (stable, linear time), far first
        keys = ((depth - lo) * (65535.0 / max(hi - lo, 1e-12))).astype(np.uint16)
        data = np.take(data, np.argsort(keys, kind="stable"), axis=0)   # take: 4x faster than data[order]
    return data


class ParticleRenderer:
    """Draws ParticleBatches into a RenderTarget's colour-only framebuffer."""

    def __init__(self, ctx: moderngl.Context, library) -> None:
        self.ctx = ctx
        self.library = library
        self.buffer = ctx.buffer(reserve=_FLOATS * 4 * 1024, dynamic=True)
        self._vao = None
        self._vao_key = None

    def _vertex_array(self, prog: moderngl.Program) -> moderngl.VertexArray:
        key = (prog.glo, self.buffer.glo, getattr(self.library, "reloads", 0))
        if self._vao is None or self._vao_key != key:
            self._vao = self.ctx.vertex_array(prog, [(self.buffer, "3f 1f 1f 4f 1f/i", "in_center",
                                                      "in_size", "in_rotation", "in_colour", "in_frame")],
                                              skip_errors=True)
            self._vao_key = key
        return self._vao

    def draw(self, target, camera: Camera, batches: list[ParticleBatch]) -> tuple[int, int, float]:
        """Draw all batches; returns (draw calls, particles, seconds spent inside draw calls)."""
        batches = [b for b in batches if len(b)]
        if not batches:
            return 0, 0, 0.0
        view = camera.view()
        order = [b for b in batches if b.blend == "additive"]
        rest = [b for b in batches if b.blend != "additive"]
        centres = [np.asarray(b.positions, np.float64).mean(axis=0) @ view[2, :3] for b in rest]
        order += [rest[i] for i in np.argsort(centres, kind="stable")]
        prog = self.library.program("particles.vert", "particles.frag")
        ctx = self.ctx
        td = time.thread_time()
        target.colour_only_fbo.use()  # a framebuffer switch: llvmpipe flushes queued work here
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.enable(moderngl.BLEND)
        prog["u_view"].write(gl_matrix(view))
        prog["u_proj"].write(gl_matrix(camera.projection()))
        prog["u_near_far"].value = (camera.near, camera.far)
        prog["u_viewport"].value = tuple(float(s) for s in target.size)
        target.depth.use(5)
        prog["u_scene_depth"].value = 5
        prog["u_texture"].value = 6
        calls = total = 0
        driver = time.thread_time() - td
        for batch in order:
            data = pack_instances(batch, view)
            td = time.thread_time()
            if data.nbytes > self.buffer.size:
                self.buffer.orphan(max(data.nbytes, self.buffer.size * 2))
            self.buffer.write(data)
            driver += time.thread_time() - td
            vao = self._vertex_array(prog)
            ctx.blend_func = (moderngl.ONE, moderngl.ONE) if batch.blend == "additive" \
                else (moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
            prog["u_blend_mode"].value = BLEND_MODES[batch.blend]
            prog["u_soft_distance"].value = float(batch.soft_distance)
            prog["u_flipbook"].value = (int(batch.flipbook[0]), int(batch.flipbook[1]))
            prog["u_has_texture"].value = batch.texture is not None
            if batch.texture is not None:
                batch.texture.use(6)
            td = time.thread_time()
            vao.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=len(data))
            driver += time.thread_time() - td
            calls += 1
            total += len(data)
        ctx.disable(moderngl.BLEND)
        ctx.blend_func = moderngl.DEFAULT_BLENDING
        return calls, total, driver
