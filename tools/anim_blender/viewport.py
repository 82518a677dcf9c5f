"""The live 3D preview: the model posed by the mix, drawn by game.render offscreen.

Dear PyGui exposes no GPU texture handle, so the frame is rendered into a RenderTarget
in Dear PyGui's own GL context (moderngl attached to it after the viewport is shown),
read back and copied into a float raw texture (KNOWHOW.md). The scene is the game's
model preview (meshes, textures, tiled floor, a shadowed key light and a fill) seen
through the orbit camera, plus a skeleton overlay coloured by the driving animation.
"""
from __future__ import annotations

import time

import numpy as np

from tools.anim_blender.camera import OrbitCamera
from tools.anim_blender.mix import Mix

CLEAR = (0.11, 0.12, 0.14, 1.0)


class Viewport:
    def __init__(self, size: tuple[int, int] = (512, 512)) -> None:
        self.size = (int(size[0]), int(size[1]))
        self.pixels = np.zeros(self.size[0] * self.size[1] * 4, np.float32)
        self.ctx = None
        self.error: str | None = None
        self.preview = None           # game.render.preview.ModelPreview of the open model
        self.target = None
        self.camera = OrbitCamera()
        self.show_skeleton = True
        self.show_shadows = True
        self.render_ms = 0.0
        self._model = None
        self._bounds = None
        self._readback = np.zeros((self.size[1], self.size[0], 4), np.uint8)

    def attach(self) -> None:
        """Attach moderngl to the GL context current on this (the main) thread."""
        if self.ctx is not None or self.error is not None:
            return
        try:
            from game.render.context import RenderUnavailable, wrap_window_context
            self.ctx = wrap_window_context()
        except (ImportError, RenderUnavailable) as exc:
            self.error = f"preview unavailable: {exc}"

    def set_model(self, model) -> None:
        """Show another model (uploaded on the next render) and frame it."""
        self._model = model
        self.preview = None
        bounds = np.asarray(model.bounds, np.float64)
        self._bounds = bounds
        self.camera = OrbitCamera.framing(bounds)

    def _upload(self) -> None:
        from game.render.context import RenderTarget
        from game.render.preview import ModelPreview
        self.preview = ModelPreview(self._model, self.ctx, shadow_resolution=512)
        if self.target is None:
            self.target = RenderTarget(self.ctx, self.size)

    def render(self, mix: Mix) -> np.ndarray | None:
        """Draw the mix's current pose; returns the float RGBA pixels for the raw texture."""
        if self.ctx is None or self._model is None:
            return None
        from game.render.debug import DebugLines
        from game.render.lights import DirectionalLight
        from game.render.renderer import DrawItem
        t0 = time.perf_counter()
        if self.preview is None:
            self._upload()
        preview = self.preview
        lo, hi = self._bounds
        radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)
        floor_y = float(lo[1])
        floor = np.diag([radius * 8, 1, radius * 8, 1]).astype(np.float32)
        floor[:3, 3] = ((lo[0] + hi[0]) / 2, floor_y, (lo[2] + hi[2]) / 2)
        palette = mix.skin_palette()
        items = [DrawItem(preview.floor_mesh, preview.floor_material, floor, cast_shadow=False)]
        items += [DrawItem(mesh, material, palette=palette)
                  for mesh, material in zip(preview.gpu_meshes, preview.materials)]
        lights = [
            DirectionalLight(direction=(-0.45, -1.0, -0.6), colour=(1.0, 0.96, 0.9), intensity=1.6,
                             shadow=self.show_shadows, shadow_distance=radius * 6),
            DirectionalLight(direction=(0.6, -0.3, 0.7), colour=(0.55, 0.65, 0.9), intensity=0.35),
        ]
        scene = np.array([[lo[0] - radius * 2, floor_y, lo[2] - radius * 2],
                          [hi[0] + radius * 2, hi[1] + radius, hi[2] + radius * 2]])
        debug = None
        if self.show_skeleton:
            debug = DebugLines()
            debug.depth_test = False
            debug.skeleton(mix.model_matrices(), self._model.skeleton.parents,
                           colour=mix.joint_colours(), axes=False)
        camera = self.camera.camera(self.size[0] / self.size[1])
        preview.renderer.render(self.target, camera, items, lights, ambient=(0.09, 0.09, 0.11),
                                scene_bounds=scene, debug=debug, clear_colour=CLEAR)
        self.target.output.read_into(self._readback, alignment=1)
        self.ctx.screen.use()          # hand the window's framebuffer back to Dear PyGui
        np.multiply(self._readback[::-1], np.float32(1.0 / 255.0),
                    out=self.pixels.reshape(self.size[1], self.size[0], 4), casting="unsafe")
        self.render_ms = (time.perf_counter() - t0) * 1e3
        return self.pixels

    def image(self) -> np.ndarray:
        """The last frame as (H, W, 4) uint8, top row first (for tests and screenshots)."""
        return (self.pixels.reshape(self.size[1], self.size[0], 4) * 255 + 0.5).astype(np.uint8)
