"""Lights and the std140 ``Lights`` uniform block (mirrors shaders/common/lights.glsl)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

MAX_LIGHTS = 16
MAX_SHADOWS = 4
_TYPES = {"directional": 0, "point": 1, "spot": 2}
UBO_FLOATS = 4 + 4 + MAX_LIGHTS * 16 + MAX_SHADOWS * 16 + MAX_SHADOWS * 4 + MAX_SHADOWS * 4


@dataclass
class DirectionalLight:
    """Sun-like light; direction is the way the light travels. shadow=True: the key light."""

    direction: tuple[float, float, float] = (-0.4, -1.0, -0.3)
    colour: tuple[float, float, float] = (1.0, 1.0, 1.0)  # linear RGB
    intensity: float = 1.0  # 1: a white surface facing it shows its albedo
    shadow: bool = False
    shadow_distance: float = 30.0  # metres of the view the shadow covers


@dataclass
class PointLight:
    position: tuple[float, float, float] = (0.0, 2.0, 0.0)
    colour: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 5.0  # radiance * m^2 (inverse square)
    range: float = 10.0


@dataclass
class SpotLight:
    position: tuple[float, float, float] = (0.0, 3.0, 0.0)
    direction: tuple[float, float, float] = (0.0, -1.0, 0.0)
    colour: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 10.0
    range: float = 15.0
    inner_angle: float = 20.0  # degrees from the axis, full brightness
    outer_angle: float = 30.0  # degrees, zero beyond
    shadow: bool = False


Light = DirectionalLight | PointLight | SpotLight


def light_type(light: Light) -> str:
    return {DirectionalLight: "directional", PointLight: "point", SpotLight: "spot"}[type(light)]


def pack_lights(
    lights: Sequence[Light],
    ambient: tuple[float, float, float],
    shadow_slot_of: dict[int, int],
    shadow_data: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
) -> bytes:
    """The Lights block as bytes: shadow_slot_of maps light index -> slot; shadow_data per slot
    is (atlas matrix 4x4, rect (4,), params (4,))."""
    if len(lights) > MAX_LIGHTS:
        raise ValueError(f"{len(lights)} lights given; at most {MAX_LIGHTS} at once")
    data = np.zeros(UBO_FLOATS, np.float32)
    data[0:3] = ambient
    data[4:8].view(np.int32)[0] = len(lights)
    base = 8
    for i, light in enumerate(lights):
        rec = data[base + i * 16 : base + (i + 1) * 16]
        kind = light_type(light)
        rec[3] = _TYPES[kind]
        rec[8:11] = light.colour
        rec[8:11] *= light.intensity  # in float32, as before
        rec[14] = shadow_slot_of.get(i, -1)
        if not isinstance(light, DirectionalLight):  # kind != "directional"
            rec[0:3] = light.position
            rec[7] = light.range
        if not isinstance(light, PointLight):  # kind != "point"
            dx, dy, dz = (float(x) for x in light.direction)  # plain floats: every light, every frame
            length = max(math.sqrt(dx * dx + dy * dy + dz * dz), 1e-12)
            rec[4:7] = (dx / length, dy / length, dz / length)
        if isinstance(light, SpotLight):  # kind == "spot"
            rec[12] = math.cos(math.radians(light.inner_angle))
            rec[13] = math.cos(math.radians(max(light.outer_angle, light.inner_angle + 1e-3)))
    base += MAX_LIGHTS * 16
    for slot, (matrix, rect, params) in enumerate(shadow_data[:MAX_SHADOWS]):
        data[base + slot * 16 : base + (slot + 1) * 16] = np.asarray(matrix, np.float32).T.ravel()
        data[base + MAX_SHADOWS * 16 + slot * 4 : base + MAX_SHADOWS * 16 + slot * 4 + 4] = rect
        data[base + MAX_SHADOWS * 20 + slot * 4 : base + MAX_SHADOWS * 20 + slot * 4 + 4] = params
    return data.tobytes()


def lights_in_view(lights: list[Light], view_proj: np.ndarray, planes: np.ndarray | None = None) -> list[Light]:
    """The lights that can light something the camera sees: directional ones, and the
    point and spot lights whose range (a sphere) meets the view frustum. The rest add
    nothing to any visible pixel (their attenuation is windowed to zero at the range)
    but cost every shaded pixel its loop iteration, which a software rasterizer pays."""
    from game.render.camera import frustum_planes, spheres_in_frustum

    ranged = [light for light in lights if not isinstance(light, DirectionalLight)]
    if not ranged:
        return list(lights)
    if planes is None:  # the caller's, when it has them (game.render.camera.frustum_planes of view_proj)
        planes = frustum_planes(view_proj)
    seen = spheres_in_frustum(planes, [light.position for light in ranged], [light.range for light in ranged])
    answers = iter(seen.tolist())  # one per ranged light, in the list's order
    return [light for light in lights if isinstance(light, DirectionalLight) or next(answers)]
