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
AMBIENT = (0.2, 0.21, 0.25)
FLOOR_RADII = 4.0        # floor width in model radii: room for the shadow, few pixels to shade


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
        self.renders = 0              # frames actually drawn (the preview redraws on change)
        self._drawn_key: tuple | None = None
        self._floor_material = None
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
        for material in self.preview.materials:   # 8x anisotropic sampling costs llvmpipe dearly
            for texture in (material.base_texture, material.normal_texture):
                if texture is not None:
                    texture.anisotropy = 1.0
        if self.target is None:
            self.target = RenderTarget(self.ctx, self.size)
        if self._floor_material is None:
            self._floor_material = _checker_floor(self.ctx)
        self._drawn_key = None

    def key(self, mix: Mix) -> tuple:
        c = self.camera
        return (id(self.preview), mix.pose_key(), c.yaw, c.pitch, c.distance, c.target,
                self.show_skeleton, self.show_shadows)

    def render(self, mix: Mix, collect: bool = True) -> np.ndarray | bool | None:
        """Draw the mix's current pose when it changed (None when it did not).

        collect: read the frame back now and return the float RGBA pixels for the raw
        texture; else return True and leave the read to :meth:`collect` (the editor reads
        it on its next frame, so llvmpipe can finish it while Dear PyGui builds its own)."""
        if self.ctx is None or self._model is None or self.error is not None:
            return None
        try:
            return self._render(mix, collect)
        except Exception as exc:  # GL or shader trouble: shown in the window, the editor goes on
            self.error = f"preview failed: {type(exc).__name__}: {exc}"
            return None

    def _render(self, mix: Mix, collect: bool) -> np.ndarray | bool | None:
        from game.render.debug import DebugLines
        from game.render.lights import DirectionalLight
        from game.render.renderer import DrawItem
        t0 = time.perf_counter()
        if self.preview is None:
            self._upload()
        preview = self.preview
        key = self.key(mix)
        if key == self._drawn_key:
            return None                # nothing changed: the texture already shows it
        self._drawn_key = key
        lo, hi = self._bounds
        radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)
        floor_y = float(lo[1])
        floor = np.diag([radius * FLOOR_RADII, 1, radius * FLOOR_RADII, 1]).astype(np.float32)
        floor[:3, 3] = ((lo[0] + hi[0]) / 2, floor_y, (lo[2] + hi[2]) / 2)
        palette = mix.skin_palette()
        items = [DrawItem(preview.floor_mesh, self._floor_material, floor, cast_shadow=False)]
        items += [DrawItem(mesh, material, palette=palette)
                  for mesh, material in zip(preview.gpu_meshes, preview.materials)]
        lights = [
            DirectionalLight(direction=(-0.45, -1.0, -0.6), colour=(1.0, 0.96, 0.9), intensity=1.6,
                             shadow=self.show_shadows, shadow_distance=radius * 6)]
        scene = np.array([[lo[0] - radius * 2, floor_y, lo[2] - radius * 2],
                          [hi[0] + radius * 2, hi[1] + radius, hi[2] + radius * 2]])
        debug = None
        if self.show_skeleton:
            debug = DebugLines()
            debug.depth_test = False
            debug.skeleton(mix.model_matrices(), self._model.skeleton.parents,
                           colour=mix.joint_colours(), axes=False)
        camera = self.camera.camera(self.size[0] / self.size[1])
        preview.renderer.render(self.target, camera, items, lights, ambient=AMBIENT,
                                scene_bounds=scene, debug=debug, clear_colour=CLEAR)
        if self.ctx.screen is not None:
            self.ctx.screen.use()      # hand the window's framebuffer back to Dear PyGui
        self.render_ms = (time.perf_counter() - t0) * 1e3
        return self.collect() if collect else True

    def collect(self) -> np.ndarray:
        """Read the last drawn frame into ``pixels`` (float RGBA, top row first)."""
        t0 = time.perf_counter()
        self.target.output.read_into(self._readback, alignment=1)
        if self.ctx.screen is not None:
            self.ctx.screen.use()
        np.multiply(self._readback[::-1], np.float32(1.0 / 255.0),
                    out=self.pixels.reshape(self.size[1], self.size[0], 4), casting="unsafe")
        self.render_ms += (time.perf_counter() - t0) * 1e3
        self.renders += 1
        return self.pixels

    def image(self) -> np.ndarray:
        """The last frame as (H, W, 4) uint8, top row first (for tests and screenshots)."""
        return (self.pixels.reshape(self.size[1], self.size[0], 4) * 255 + 0.5).astype(np.uint8)


def _checker_floor(ctx):
    """A plain checker floor (nearest filtered): llvmpipe shades it far faster than the
    game preview's bevelled, normal-mapped tiles, and the preview must keep 30 fps."""
    import moderngl

    from game.render.materials import Material
    from game.render.textures import texture_from_image
    n, squares = 64, 4       # x 4 uv repeats: 16 squares across the floor
    yy, xx = np.mgrid[0:n, 0:n] * squares // n
    checker = ((xx + yy) % 2)[..., None] > 0
    rgba = np.where(checker, [150, 152, 158, 255], [108, 111, 118, 255]).astype(np.uint8)
    texture = texture_from_image(ctx, rgba, mipmaps=False)
    texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
    return Material(base_colour=(1, 1, 1, 1), base_texture=texture, specular=0.1, shininess=20)
