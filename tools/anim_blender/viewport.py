"""The live 3D preview: the model posed by the mix, drawn by game.render offscreen.

The frame is drawn in Dear PyGui's own GL context (moderngl attached to it after the
viewport is shown) into an sRGB render target (no resolve pass) and blitted straight
into the texture the image widget shows (tools/preview_texture.py): nothing is read
back or uploaded, and llvmpipe's threads rasterize while this thread builds the rest of
the window's frame. The scene is the game's model preview (meshes, textures, a checker
floor, a shadowed key light) seen through the orbit camera, plus a skeleton overlay
coloured by the driving animation.

``scale`` < 1 draws into the lower-left part of the texture only (``shown_uv`` is that
part, for the image widget, which scales it up): the window's frame budget
(tools/anim_blender/budget.py) lowers it when the preview is slow to draw.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np

from tools.anim_blender.camera import OrbitCamera
from tools.anim_blender.floor import SplitFloor
from tools.anim_blender.mix import Mix

if TYPE_CHECKING:  # imported where used: GL comes up after the window
    import moderngl

    from game.render.context import RenderTarget
    from game.render.preview import ModelPreview
    from tools.preview_texture import PreviewTexture

CLEAR = (0.11, 0.12, 0.14, 1.0)
AMBIENT = (0.2, 0.21, 0.25)
FLOOR_RADII = 3.0  # floor width in model radii: room for the shadow, few pixels to shade
KEY_LIGHT_DIRECTION = (-0.45, -1.0, -0.6)
CASTER_PAD = 0.12  # of the model's height: mesh beyond the joints (head, boots, rifle)
SHADOW_RESOLUTION = 256  # fitted to the model and its shadow: texels as fine as 512 on the floor


class Viewport:
    def __init__(self, size: tuple[int, int] = (512, 512)) -> None:
        self.size = (int(size[0]), int(size[1]))
        self.ctx: moderngl.Context | None = None
        self.error: str | None = None
        self.output: PreviewTexture | None = None  # shown by the window
        self.preview: ModelPreview | None = None  # of the open model
        self.target: RenderTarget | None = None  # the sRGB target frames are drawn into
        self.camera = OrbitCamera()
        self.show_skeleton = True
        self.show_shadows = True
        self.render_ms = 0.0
        self.renders = 0  # frames actually drawn (the preview redraws on change)
        self.scale = 1.0  # fraction of the size to draw at (the frame budget's choice)
        self.drawn_scale = 1.0  # the scale of the frame the texture holds
        self.last_uploaded = False  # the last render uploaded a model (slow; not a frame cost)
        self._drawn_key: tuple | None = None
        self._floor: SplitFloor | None = None
        self._model: Any = None  # the open game.anim.model.ModelAsset
        self._bounds: np.ndarray | None = None

    def attach(self) -> None:
        """Attach moderngl to the GL context current on this (the main) thread."""
        if self.ctx is not None or self.error is not None:
            return
        from tools.preview_texture import attach_to_window

        self.ctx, self.error = attach_to_window(self.output)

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

        assert self.ctx is not None  # render() checked it
        self.preview = ModelPreview(
            self._model, self.ctx, shadow_resolution=SHADOW_RESOLUTION, shadow_filter="pcf2x2"
        )  # one hardware-PCF tap: cheap on llvmpipe
        for material in self.preview.materials:  # 8x anisotropic sampling costs llvmpipe dearly
            for texture in (material.base_texture, material.normal_texture):
                if texture is not None:
                    texture.anisotropy = 1.0
        if self.target is None:  # the widget's own texture when there is one
            self.target = (
                self.output.target
                if self.output is not None and self.output.target
                else RenderTarget(self.ctx, self.size, hdr=False)
            )
        if self._floor is None:
            self._floor = SplitFloor(self.ctx, _checker_floor(self.ctx))
        self._drawn_key = None

    def key(self, mix: Mix) -> tuple:
        c = self.camera
        return (
            id(self.preview),
            mix.pose_key(),
            c.yaw,
            c.pitch,
            c.distance,
            c.target,
            self.show_skeleton,
            self.show_shadows,
            self.scale,
        )

    def render(self, mix: Mix) -> bool | None:
        """Draw the mix's current pose into the output when it changed: True when drawn,
        None when there was nothing new (or nothing to draw with)."""
        if self.ctx is None or self._model is None or self.error is not None:
            return None
        try:
            return self._render(mix)
        except Exception as exc:  # GL or shader trouble: shown in the window, the editor goes on
            self.error = f"preview failed: {type(exc).__name__}: {exc}"
            return None

    def _render(self, mix: Mix) -> bool | None:
        from game.render.debug import DebugLines
        from game.render.lights import DirectionalLight
        from game.render.renderer import DrawItem

        t0 = time.perf_counter()
        self.last_uploaded = self.preview is None
        if self.preview is None:
            self._upload()
        preview = self.preview
        assert preview is not None and self._floor is not None and self.target is not None  # _upload() made them
        assert self._bounds is not None and self.ctx is not None  # set_model() and render() saw to them
        key = self.key(mix)
        if key == self._drawn_key:
            return None  # the texture already shows it
        self._drawn_key = key
        lo, hi = self._bounds
        radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)
        floor_y = float(lo[1])
        palette = mix.skin_palette()
        joints = mix.model_matrices()
        scene = shadow_bounds(self._bounds, joints[:, :3, 3], KEY_LIGHT_DIRECTION, floor_y)
        centre = ((lo[0] + hi[0]) / 2, (lo[2] + hi[2]) / 2)
        items = self._floor.items(centre, radius * FLOOR_RADII / 2, floor_y, scene if self.show_shadows else None)
        items += [
            DrawItem(mesh, material, palette=palette)
            for mesh, material in zip(preview.gpu_meshes, preview.materials, strict=False)
        ]
        lights = [
            DirectionalLight(
                direction=KEY_LIGHT_DIRECTION,
                colour=(1.0, 0.96, 0.9),
                intensity=1.6,
                shadow=self.show_shadows,
                shadow_distance=radius * 6,
            )
        ]
        debug = None
        if self.show_skeleton:
            debug = DebugLines()
            debug.depth_test = False
            debug.skeleton(joints, self._model.skeleton.parents, colour=mix.joint_colours(), axes=False)
        camera = self.camera.camera(self.size[0] / self.size[1])
        drawn = self.drawn_size()
        for fbo in (self.target.scene_fbo, self.target.colour_only_fbo):
            fbo.viewport = (0, 0, *drawn)
        preview.renderer.render(
            self.target, camera, items, lights, ambient=AMBIENT, scene_bounds=scene, debug=debug, clear_colour=CLEAR
        )
        if self.output is not None:
            self.output.present()
        elif self.ctx.screen is not None:
            self.ctx.screen.use()
        self.renders += 1
        self.drawn_scale = self.scale
        self.render_ms = (time.perf_counter() - t0) * 1e3
        return True

    def drawn_size(self, scale: float | None = None) -> tuple[int, int]:
        """Pixels drawn at ``scale`` (default: the current one)."""
        s = self.scale if scale is None else scale
        return (max(1, int(round(self.size[0] * s))), max(1, int(round(self.size[1] * s))))

    def shown_uv(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """(uv_min, uv_max) of the drawn part, GL rows bottom-up shown top-down."""
        w, h = self.drawn_size(self.drawn_scale)
        return (0.0, h / self.size[1]), (w / self.size[0], 0.0)

    def image(self) -> np.ndarray:
        """The last frame as the widget shows it: (H, W, 4) uint8, top row first, the drawn
        part scaled to the full size (for tests and screenshots)."""
        if self.target is None:
            return np.zeros((self.size[1], self.size[0], 4), np.uint8)
        full = self.target.read()
        w, h = self.drawn_size(self.drawn_scale)
        if (w, h) == self.size:
            return full
        from PIL import Image

        part = np.ascontiguousarray(full[self.size[1] - h :, :w])
        return np.asarray(Image.fromarray(part).resize(self.size, Image.Resampling.BILINEAR))


def shadow_bounds(bounds: np.ndarray, joint_positions: np.ndarray, light_direction, floor_y: float) -> np.ndarray:
    """(2, 3) box the key light's shadow map is fitted to: the posed model and the floor
    its shadow falls on, rather than the whole floor: the map's texels land where the
    shadow is, so a 256 map is as sharp as a 512 one fitted to the floor. (The floor
    outside still costs its shadow taps: llvmpipe runs the shader's early outs masked.)"""
    lo, hi = np.asarray(bounds, np.float64)
    joints = np.asarray(joint_positions, np.float64).reshape(-1, 3)
    pad = CASTER_PAD * max(float(hi[1] - lo[1]), 1e-3)
    if len(joints):  # the pose may leave the bind-pose box (a lunge, root motion)
        lo = np.minimum(lo, joints.min(axis=0) - pad)
        hi = np.maximum(hi, joints.max(axis=0) + pad)
    d = np.asarray(light_direction, np.float64)
    drop = max(float(hi[1] - floor_y), 0.0) / max(-d[1], 1e-3)  # top corner to floor
    tip = d[[0, 2]] * drop  # xz shift of the highest point's shadow
    xz_lo = np.minimum(lo[[0, 2]], lo[[0, 2]] + tip)
    xz_hi = np.maximum(hi[[0, 2]], hi[[0, 2]] + tip)
    return np.array([[xz_lo[0], min(floor_y, lo[1]), xz_lo[1]], [xz_hi[0], hi[1], xz_hi[1]]])


def _checker_floor(ctx):
    """A plain checker floor (nearest filtered): llvmpipe shades it far faster than the
    game preview's bevelled, normal-mapped tiles, and the preview must keep 30 fps."""
    import moderngl

    from game.render.materials import Material
    from game.render.textures import texture_from_image

    n, squares = 64, 4  # x 4 uv repeats: 16 squares across the floor
    yy, xx = np.mgrid[0:n, 0:n] * squares // n
    checker = ((xx + yy) % 2)[..., None] > 0
    rgba = np.where(checker, [150, 152, 158, 255], [108, 111, 118, 255]).astype(np.uint8)
    texture = texture_from_image(ctx, rgba, mipmaps=False)
    texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
    return Material(base_colour=(1, 1, 1, 1), base_texture=texture, matte=True)
