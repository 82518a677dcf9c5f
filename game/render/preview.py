"""Model previews: a model lit, shadowed and normal-mapped on a floor, framed from its bounds.

``render_model_preview`` is the one-shot form (``sweetwater-assets preview``); editors
keep a :class:`ModelPreview` so meshes upload once and each frame only sends palettes.
"""

from __future__ import annotations

import colorsys
import math
import zlib
from collections.abc import Mapping, Sequence
from typing import Any

import moderngl
import numpy as np

from game.render import primitives
from game.render.camera import Camera
from game.render.context import RenderTarget, create_headless_context
from game.render.gpu_skinning import gpu_skin
from game.render.lights import DirectionalLight
from game.render.materials import Material
from game.render.meshes import upload_arrays, upload_mesh
from game.render.renderer import DrawItem, FrameStats, Renderer
from game.render.textures import normal_map_from_height, texture_from_image

PaletteSpec = np.ndarray | Sequence[np.ndarray] | Mapping[str, np.ndarray] | None


def _clay(name: str) -> tuple[float, float, float, float]:
    """A stable, gentle tint per mesh name, so parts read apart without textures."""
    hue = (zlib.crc32(name.encode()) % 360) / 360.0
    r, g, b = colorsys.hsv_to_rgb(hue, 0.25, 0.75)
    return (r, g, b, 1.0)


def _floor_textures(ctx: moderngl.Context):
    n, tiles = 256, 4
    yy, xx = (np.mgrid[0:n, 0:n] + 0.5) / n * tiles
    fx, fy = xx % 1.0, yy % 1.0
    edge = np.minimum(np.minimum(fx, 1 - fx), np.minimum(fy, 1 - fy))
    height = np.clip(edge / 0.06, 0.0, 1.0) ** 0.5  # bevelled tiles with grooves
    checker = ((np.floor(xx) + np.floor(yy)) % 2)[..., None]
    rgb = np.where(checker > 0, [150, 150, 155], [120, 122, 128]) * (0.55 + 0.45 * height[..., None])
    colour = np.concatenate([rgb.astype(np.uint8), np.full((n, n, 1), 255, np.uint8)], axis=2)
    return (texture_from_image(ctx, colour), texture_from_image(ctx, normal_map_from_height(height, 6.0), srgb=False))


class ModelPreview:
    """A model's meshes on the GPU plus a floor, lights and a camera that frames the model."""

    def __init__(
        self,
        model: Any,
        ctx: moderngl.Context | None = None,
        materials: Mapping[str, Material] | None = None,
        shadow_resolution: int = 1024,
        shadow_filter: str = "pcf3x3",
    ) -> None:
        self.ctx = ctx or create_headless_context()
        self.model = model
        self.renderer = Renderer(self.ctx, shadow_resolution=shadow_resolution, shadow_filter=shadow_filter)
        self.meshes = [m for m in model.meshes if getattr(m, "visible", True)]
        self.gpu_meshes = [upload_mesh(self.ctx, m) for m in self.meshes]
        self.materials = []
        for mesh in self.meshes:
            given = (materials or {}).get(mesh.name) or (materials or {}).get(getattr(mesh, "shader", ""))
            self.materials.append(given or self._material_from_mesh(mesh))
        floor = primitives.plane(1.0, uv_repeat=4.0)  # scaled to 8 radii: tiles of half a radius
        self.floor_mesh = upload_arrays(
            self.ctx,
            floor["positions"],
            floor["normals"],
            floor["triangles"],
            tangents=floor["tangents"],
            uvs=floor["uvs"],
            name="floor",
        )
        base, normal = _floor_textures(self.ctx)
        self.floor_material = Material(
            base_colour=(1, 1, 1, 1), base_texture=base, normal_texture=normal, specular=0.15, shininess=40
        )
        self._target: RenderTarget | None = None

    def _material_from_mesh(self, mesh: Any) -> Material:
        tex = getattr(mesh, "textures", None) or {}
        colour = tex.get("color")
        normal = tex.get("normal")
        cutout = (
            colour is not None and np.asarray(colour).shape[-1] == 4 and int(np.asarray(colour)[..., 3].min()) < 128
        )
        return Material(
            base_colour=(1, 1, 1, 1) if colour is not None else _clay(mesh.name),
            base_texture=texture_from_image(self.ctx, np.asarray(colour)) if colour is not None else None,
            normal_texture=texture_from_image(self.ctx, np.asarray(normal), srgb=False) if normal is not None else None,
            specular=0.3,
            shininess=32,
            alpha_cutoff=0.5 if cutout else 0.0,
            double_sided=cutout,
        )

    def palettes(self, spec: PaletteSpec) -> list[np.ndarray | None]:
        """One palette per visible mesh from: None (bind pose), one (J,4,4), a list, or {name: (J,4,4)}."""
        out: list[np.ndarray | None] = []
        for i, mesh in enumerate(self.meshes):
            if getattr(mesh, "skin_joints", None) is None:
                out.append(None)
                continue
            if spec is None:
                p: np.ndarray | None = np.tile(np.eye(4, dtype=np.float32), (len(self.model.skeleton.parents), 1, 1))
            elif isinstance(spec, Mapping):
                p = spec.get(mesh.name)
                if p is None:
                    raise ValueError(f"no palette for mesh {mesh.name!r}")
            elif isinstance(spec, np.ndarray) and spec.ndim == 3:
                p = spec
            else:
                p = list(spec)[i]
            out.append(np.asarray(p, np.float32))
        return out

    def skinned_bounds(self, palettes: list[np.ndarray | None]) -> np.ndarray:
        """(2, 3) AABB of the posed model (GPU skinned, exact)."""
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
        for mesh, palette in zip(self.meshes, palettes, strict=False):
            if len(mesh.positions) == 0:
                continue
            if palette is None:
                pos = np.asarray(mesh.positions)
            else:
                pos, _ = gpu_skin(
                    self.ctx, mesh.positions, mesh.normals, None, mesh.skin_joints, mesh.skin_weights, palette
                )
            lo, hi = np.minimum(lo, pos.min(axis=0)), np.maximum(hi, pos.max(axis=0))
        if not np.all(np.isfinite(lo)):
            return np.asarray(self.model.bounds, np.float64)
        return np.stack([lo, hi])

    def frame_camera(self, bounds: np.ndarray, aspect: float) -> Camera:
        """A three-quarter view from the model's front (+X) and right, looking slightly down."""
        lo, hi = np.asarray(bounds, np.float64)
        centre = (lo + hi) / 2
        radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)
        fov = 35.0
        half = math.radians(fov) / 2
        fit = radius / math.sin(min(half, math.atan(math.tan(half) * aspect)))
        direction = np.array([0.75, 0.35, 0.56])
        direction /= np.linalg.norm(direction)
        eye = centre + direction * fit * 1.05
        return Camera(
            position=tuple(eye), target=tuple(centre), fov_y=fov, near=max(fit * 0.02, 1e-3), far=fit * 6, aspect=aspect
        )

    def render(
        self, palettes: PaletteSpec = None, size: tuple[int, int] = (512, 512), bounds: np.ndarray | None = None
    ) -> tuple[np.ndarray, FrameStats]:
        """(H, W, 4) uint8 RGBA image and frame stats; bounds default to the posed model's."""
        pals = self.palettes(palettes)
        if bounds is None:
            bounds = self.skinned_bounds(pals)
        if self._target is None or self._target.size != tuple(size):
            if self._target is not None:
                self._target.release()
            self._target = RenderTarget(self.ctx, size)
        lo, hi = np.asarray(bounds, np.float64)
        radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)
        camera = self.frame_camera(bounds, size[0] / size[1])
        floor_y = min(lo[1], float(np.asarray(self.model.bounds)[0][1]))
        floor_size = radius * 8
        floor = np.diag([floor_size, 1, floor_size, 1]).astype(np.float32)
        floor[:3, 3] = ((lo[0] + hi[0]) / 2, floor_y, (lo[2] + hi[2]) / 2)
        items = [DrawItem(self.floor_mesh, self.floor_material, floor, cast_shadow=False)]
        for mesh, material, palette in zip(self.gpu_meshes, self.materials, pals, strict=False):
            items.append(DrawItem(mesh, material, palette=palette))
        lights = [
            DirectionalLight(
                direction=(-0.45, -1.0, -0.6),
                colour=(1.0, 0.96, 0.9),
                intensity=1.6,
                shadow=True,
                shadow_distance=radius * 6,
            ),
            DirectionalLight(direction=(0.6, -0.3, 0.7), colour=(0.55, 0.65, 0.9), intensity=0.35),
        ]
        scene = np.array(
            [[lo[0] - radius * 2, floor_y, lo[2] - radius * 2], [hi[0] + radius * 2, hi[1], hi[2] + radius * 2]]
        )
        stats = self.renderer.render(
            self._target,
            camera,
            items,
            lights,
            ambient=(0.09, 0.09, 0.11),
            scene_bounds=scene,
            clear_colour=(0.11, 0.12, 0.14, 1.0),
        )
        return self._target.read(), stats


def render_model_preview(
    model: Any,
    palette_per_mesh_or_pose: PaletteSpec = None,
    size: tuple[int, int] = (512, 512),
    ctx: moderngl.Context | None = None,
    materials: Mapping[str, Material] | None = None,
) -> np.ndarray:
    """The model posed by the palette(s), lit, shadowed, on a floor: (H, W, 4) uint8 RGBA."""
    w, h = int(size[0]), int(size[1])
    if w <= 0 or h <= 0 or w > 8192 or h > 8192:
        raise ValueError(f"preview size {w}x{h}: each side must be 1..8192")
    image, _ = ModelPreview(model, ctx, materials).render(palette_per_mesh_or_pose, (w, h))
    return image
