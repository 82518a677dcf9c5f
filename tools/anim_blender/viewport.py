"""The live 3D preview: the model posed by the mix, drawn by game.render offscreen.

Dear PyGui exposes no GPU texture handle, so the frame is rendered into a RenderTarget
in Dear PyGui's own GL context (moderngl attached to it after the viewport is shown),
read back and copied into a float raw texture (KNOWHOW.md). Drawing, resolving and
reading back are pipelined over three editor frames on two targets, so llvmpipe's
threads rasterize while this thread builds the window's frame. The scene is the game's
model preview (meshes, textures, a checker floor, a shadowed key light) seen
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
KEY_LIGHT_DIRECTION = (-0.45, -1.0, -0.6)
CASTER_PAD = 0.12        # of the model's height: mesh beyond the joints (head, boots, rifle)
SHADOW_RESOLUTION = 256  # fitted to the model and its shadow: texels as fine as 512 on the floor


class Viewport:
    def __init__(self, size: tuple[int, int] = (512, 512)) -> None:
        self.size = (int(size[0]), int(size[1]))
        self.pixels = np.zeros(self.size[0] * self.size[1] * 4, np.float32)
        self.ctx = None
        self.error: str | None = None
        self.preview = None           # game.render.preview.ModelPreview of the open model
        self.target = None            # the RenderTarget drawn last
        self._targets: list = []
        self._read_target = None      # the one whose resolved output collect() reads
        self.camera = OrbitCamera()
        self.show_skeleton = True
        self.show_shadows = True
        self.render_ms = 0.0
        self.renders = 0              # frames actually drawn (the preview redraws on change)
        self._drawn_key: tuple | None = None
        self._unresolved = False      # the colour holds a drawn scene not yet resolved
        self._unread = False          # the output holds a resolved frame not yet read
        self._floor_material = None
        self._model = None
        self._bounds = None
        self._readback = np.zeros((self.size[1], self.size[0], 4), np.uint8)

    def attach(self) -> None:
        """Attach moderngl to the GL context current on this (the main) thread."""
        if self.ctx is not None or self.error is not None:
            return
        from game.render.context import try_wrap_window_context
        self.ctx, self.error = try_wrap_window_context()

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
        self.preview = ModelPreview(self._model, self.ctx, shadow_resolution=SHADOW_RESOLUTION,
                                    shadow_filter="pcf2x2")   # one hardware-PCF tap: cheap on llvmpipe
        for material in self.preview.materials:   # 8x anisotropic sampling costs llvmpipe dearly
            for texture in (material.base_texture, material.normal_texture):
                if texture is not None:
                    texture.anisotropy = 1.0
        if self.target is None:     # two: one resolves frame N-1 while the other draws N
            self._targets = [RenderTarget(self.ctx, self.size) for _ in range(2)]
            self.target = self._read_target = self._targets[0]
        if self._floor_material is None:
            self._floor_material = _checker_floor(self.ctx)
        self._drawn_key = None

    def key(self, mix: Mix) -> tuple:
        c = self.camera
        return (id(self.preview), mix.pose_key(), c.yaw, c.pitch, c.distance, c.target,
                self.show_skeleton, self.show_shadows)

    def render(self, mix: Mix, collect: bool = True) -> np.ndarray | bool | None:
        """Draw the mix's current pose when it changed; None when there is nothing new.

        A three-stage pipeline, so llvmpipe never makes this thread wait for a frame:
        the scene drawn now is resolved to sRGB on the next call, and that result read
        back by the :meth:`collect` after it (the window's frames in between finish
        each stage). collect=True: finish the current pose now (waits) and return its
        float RGBA pixels; else return True when :meth:`collect` has a frame to read."""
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
        if key == self._drawn_key:      # nothing changed: finish what is in the pipeline
            if self._unresolved:
                self._resolve(self.target)
                self._hand_back_screen()
            elif not self._unread:
                return None             # the texture already shows it
            return self.collect() if collect else True
        self._drawn_key = key
        previous = self.target if self._unresolved else None
        self.target = self._targets[1] if self.target is self._targets[0] else self._targets[0]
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
            DirectionalLight(direction=KEY_LIGHT_DIRECTION, colour=(1.0, 0.96, 0.9), intensity=1.6,
                             shadow=self.show_shadows, shadow_distance=radius * 6)]
        joints = mix.model_matrices()
        scene = shadow_bounds(self._bounds, joints[:, :3, 3], KEY_LIGHT_DIRECTION, floor_y)
        debug = None
        if self.show_skeleton:
            debug = DebugLines()
            debug.depth_test = False
            debug.skeleton(joints, self._model.skeleton.parents,
                           colour=mix.joint_colours(), axes=False)
        camera = self.camera.camera(self.size[0] / self.size[1])
        # resolve=False: resolving samples this frame's colour, which would make llvmpipe
        # finish the whole scene right here (about 20 ms at 512x512, this thread idle)
        preview.renderer.render(self.target, camera, items, lights, ambient=AMBIENT,
                                scene_bounds=scene, debug=debug, clear_colour=CLEAR, resolve=False)
        if previous is not None:
            # the last scene, finished while the window drew; resolved only now, after the
            # new scene is queued: before it, the shadow map's clear would wait for it
            self._resolve(previous)
        self._unresolved = True
        if collect:
            self._resolve(self.target)
        self._hand_back_screen()
        self.render_ms = (time.perf_counter() - t0) * 1e3
        if collect:
            return self.collect()
        return self._unread

    def _hand_back_screen(self) -> None:
        if self.ctx.screen is not None:
            self.ctx.screen.use()      # the window's framebuffer, for Dear PyGui

    def _resolve(self, target) -> None:
        """Queue a drawn scene's sRGB resolve into its output (read by collect)."""
        target.resolve(self.preview.renderer.library)
        self._read_target, self._unread = target, True
        if target is self.target:
            self._unresolved = False

    def collect(self) -> np.ndarray:
        """Read the resolved frame into ``pixels`` (float RGBA, top row first); ``pixels``
        unchanged when there is none."""
        if not self._unread:
            return self.pixels
        self._unread = False
        t0 = time.perf_counter()
        self._read_target.output.read_into(self._readback, alignment=1)
        self._hand_back_screen()
        np.multiply(self._readback[::-1], np.float32(1.0 / 255.0),
                    out=self.pixels.reshape(self.size[1], self.size[0], 4), casting="unsafe")
        self.render_ms += (time.perf_counter() - t0) * 1e3
        self.renders += 1
        return self.pixels

    def image(self) -> np.ndarray:
        """The last frame as (H, W, 4) uint8, top row first (for tests and screenshots)."""
        return (self.pixels.reshape(self.size[1], self.size[0], 4) * 255 + 0.5).astype(np.uint8)


def shadow_bounds(bounds: np.ndarray, joint_positions: np.ndarray,
                  light_direction, floor_y: float) -> np.ndarray:
    """(2, 3) box the key light's shadow map is fitted to: the posed model and the floor
    its shadow falls on, rather than the whole floor: the map's texels land where the
    shadow is, so a 256 map is as sharp as a 512 one fitted to the floor. (The floor
    outside still costs its shadow taps: llvmpipe runs the shader's early outs masked.)"""
    lo, hi = np.asarray(bounds, np.float64)
    joints = np.asarray(joint_positions, np.float64).reshape(-1, 3)
    pad = CASTER_PAD * max(float(hi[1] - lo[1]), 1e-3)
    if len(joints):     # the pose may leave the bind-pose box (a lunge, root motion)
        lo = np.minimum(lo, joints.min(axis=0) - pad)
        hi = np.maximum(hi, joints.max(axis=0) + pad)
    d = np.asarray(light_direction, np.float64)
    drop = max(float(hi[1] - floor_y), 0.0) / max(-d[1], 1e-3)   # top corner to floor
    tip = d[[0, 2]] * drop                   # xz shift of the highest point's shadow
    xz_lo = np.minimum(lo[[0, 2]], lo[[0, 2]] + tip)
    xz_hi = np.maximum(hi[[0, 2]], hi[[0, 2]] + tip)
    return np.array([[xz_lo[0], min(floor_y, lo[1]), xz_lo[1]],
                     [xz_hi[0], hi[1], xz_hi[1]]])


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
