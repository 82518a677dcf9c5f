"""The window-sized frame made from a smaller 3D frame: scaled up, with the HUD on top.

A quality tier may draw the 3D scene at a fraction of the window's size
(game/render/quality.py). :class:`ScaledOutput` is then what the window shows: one
full-screen pass samples the resolved scene bilinearly and lays the HUD overlay (drawn at
the window's own size, so text stays sharp) over it. One pass at the window's size,
instead of a scaled blit plus a blended overlay pass.
"""

from __future__ import annotations

import moderngl
import numpy as np


class ScaledOutput:
    """An RGBA8 frame of the window's size, composed from a RenderTarget and an overlay."""

    def __init__(self, ctx: moderngl.Context, size: tuple[int, int]) -> None:
        self.ctx = ctx
        self.size = (int(size[0]), int(size[1]))
        self.output = ctx.texture(self.size, 4)
        self.output_fbo = ctx.framebuffer([self.output])

    def compose(self, library, scene, overlay: moderngl.Texture | None) -> None:
        """Draw ``scene`` (a RenderTarget, resolved) scaled up, with ``overlay`` over it."""
        from game.render.fullscreen import draw_fullscreen

        prog = library.program("fullscreen.vert", "present.frag", defines={"OVERLAY": 1} if overlay else None)
        self.output_fbo.use()
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)
        scene.output.filter = (moderngl.LINEAR, moderngl.LINEAR)
        scene.output.use(0)
        prog["u_scene"].value = 0
        if overlay is not None:
            overlay.use(1)
            prog["u_overlay"].value = 1
        draw_fullscreen(self.ctx, prog)

    def present(self, framebuffer: moderngl.Framebuffer | None = None) -> None:
        """Copy to the window (default: ctx.screen); same size, so a plain copy."""
        self.ctx.copy_framebuffer(framebuffer or self.ctx.screen, self.output_fbo)

    def read(self) -> np.ndarray:
        """The frame as (H, W, 4) uint8 RGBA, top row first (screenshots)."""
        w, h = self.size
        data = np.frombuffer(self.output.read(alignment=1), dtype=np.uint8)
        return data.reshape(h, w, 4)[::-1].copy()

    def release(self) -> None:
        self.output_fbo.release()
        self.output.release()
