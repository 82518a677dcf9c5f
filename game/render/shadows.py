"""Shadow maps: one depth atlas (2x2 slots), directional fit to the view, spot perspectives.

The directional key light's orthographic frustum is fitted to the part of the camera's
view within ``shadow_distance``, clipped to the scene bounds when given, with its depth
range covering the whole scene (so casters outside the view still cast) and its origin
snapped to whole texels (no shimmering as the camera moves). Spot lights get a
perspective frustum of their outer cone. Casters are drawn with slope-scaled polygon
offset; receivers use normal offset (shaders/common/shadows.glsl).
"""

from __future__ import annotations

import math

import moderngl
import numpy as np

from game.render.camera import Camera, look_at, orthographic, perspective

# depth -> atlas: NDC [-1, 1] to [0, 1]
_BIAS = np.array([[0.5, 0, 0, 0.5], [0, 0.5, 0, 0.5], [0, 0, 0.5, 0.5], [0, 0, 0, 1.0]])


class ShadowAtlas:
    """A square depth texture split into 2x2 slots of slot_size texels."""

    def __init__(self, ctx: moderngl.Context, slot_size: int = 1024) -> None:
        self.ctx = ctx
        self.slot_size = int(slot_size)
        side = self.slot_size * 2
        self.texture = ctx.depth_texture((side, side))
        self.texture.compare_func = "<="
        self.texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self.texture.repeat_x = self.texture.repeat_y = False
        self.fbo = ctx.framebuffer(depth_attachment=self.texture)

    def slot_viewport(self, slot: int) -> tuple[int, int, int, int]:
        s = self.slot_size
        return ((slot % 2) * s, (slot // 2) * s, s, s)

    def slot_rect(self, slot: int) -> np.ndarray:
        x, y = (slot % 2) * 0.5, (slot // 2) * 0.5
        return np.array([x, y, x + 0.5, y + 0.5], np.float32)

    def atlas_matrix(self, slot: int, view_proj: np.ndarray) -> np.ndarray:
        """World -> (atlas u, v, depth) for this slot."""
        x, y = (slot % 2) * 0.5, (slot // 2) * 0.5
        tile = np.array([[0.5, 0, 0, x], [0, 0.5, 0, y], [0, 0, 1, 0], [0, 0, 0, 1.0]])
        return tile @ _BIAS @ view_proj

    def release(self) -> None:
        self.fbo.release()
        self.texture.release()


_CORNER_PICK = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], bool)


def _box_corners(bounds: np.ndarray) -> np.ndarray:
    """The 8 corners of the box (lo, hi), x slowest, z fastest."""
    lo, hi = np.asarray(bounds, np.float64)
    return np.where(_CORNER_PICK, hi, lo)


def fit_directional(
    direction, camera: Camera | None, scene_bounds: np.ndarray | None, shadow_distance: float, resolution: int
) -> tuple[np.ndarray, float]:
    """(view_proj, texel size in metres) of a directional light's shadow frustum."""
    dx, dy, dz = (float(x) for x in direction)  # plain floats: this runs every frame
    length = max(math.sqrt(dx * dx + dy * dy + dz * dz), 1e-12)
    if camera is None and scene_bounds is None:
        raise ValueError("a directional shadow needs a camera or scene bounds to fit")
    if scene_bounds is not None:
        scene = _box_corners(scene_bounds)
    # light space anchored at the world origin, so texel snapping holds as the camera moves
    view = look_at((-dx / length, -dy / length, -dz / length), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))

    def to_light(points: np.ndarray) -> np.ndarray:
        return (view[:3, :3] @ points.T).T + view[:3, 3]

    if camera is not None:
        far = min(camera.far, camera.near + shadow_distance)
        fr = to_light(camera.frustum_corners(camera.near, far))
        lo, hi = fr.min(axis=0), fr.max(axis=0)
    if scene_bounds is not None:
        sc = to_light(scene)
        slo, shi = sc.min(axis=0), sc.max(axis=0)
        if camera is None:
            lo, hi = slo, shi
        else:
            lo2, hi2 = np.maximum(lo, slo), np.minimum(hi, shi)
            if np.all(lo2[:2] < hi2[:2]):
                lo[:2], hi[:2] = lo2[:2], hi2[:2]
            lo[2], hi[2] = slo[2], shi[2]  # the whole scene's depth: off-screen casters cast
    else:
        lo[2] -= shadow_distance  # casters up to shadow_distance behind the view towards the light
    # square, texel-snapped extent: stable under camera motion
    size = float(max(hi[0] - lo[0], hi[1] - lo[1], 1e-3)) * 1.02
    texel = size / resolution
    cx = math.floor((lo[0] + hi[0]) * 0.5 / texel) * texel
    cy = math.floor((lo[1] + hi[1]) * 0.5 / texel) * texel
    margin = 0.05 * max(hi[2] - lo[2], 1e-3) + 0.05
    proj = orthographic(
        cx - size / 2, cx + size / 2, cy - size / 2, cy + size / 2, -(hi[2] + margin), -(lo[2] - margin)
    )
    return proj @ view, texel


def spot_frustum(
    position, direction, outer_angle_deg: float, range_m: float, resolution: int
) -> tuple[np.ndarray, float]:
    """(view_proj, texel size per metre of distance) for a spot light's cone."""
    p = np.asarray(position, np.float64)
    d = np.asarray(direction, np.float64)
    d = d / max(float(np.linalg.norm(d)), 1e-12)
    fov = min(2.0 * outer_angle_deg + 4.0, 170.0)
    near = max(0.05, range_m * 0.002)
    view = look_at(p, p + d, (0.0, 1.0, 0.0))
    proj = perspective(fov, 1.0, near, range_m)
    texel_per_metre = 2.0 * math.tan(math.radians(fov) / 2.0) / resolution
    return proj @ view, texel_per_metre
