"""Small deterministic scenes shared by the golden and behaviour tests."""

from __future__ import annotations

import numpy as np

from game.render import primitives
from game.render.camera import Camera
from game.render.lights import DirectionalLight, PointLight, SpotLight
from game.render.materials import Material
from game.render.renderer import DrawItem
from game.render.textures import normal_map_from_height, texture_from_image

from .conftest import translate, upload


def checker_image(n: int = 64, cells: int = 8, a=(200, 60, 40), b=(240, 220, 190)) -> np.ndarray:
    yy, xx = np.mgrid[0:n, 0:n] * cells // n
    mask = ((xx + yy) % 2).astype(bool)[..., None]
    rgb = np.where(mask, np.array(a, np.uint8), np.array(b, np.uint8))
    return np.concatenate([rgb, np.full((n, n, 1), 255, np.uint8)], axis=2)


def bumps_normal_map(n: int = 64, bumps: int = 4, strength: float = 4.0) -> np.ndarray:
    yy, xx = np.mgrid[0:n, 0:n] / n
    height = np.sin(xx * 2 * np.pi * bumps) * np.sin(yy * 2 * np.pi * bumps)
    return normal_map_from_height(height, strength)


def lit_quad(ctx, normal_map: bool = True):
    quad = upload(ctx, primitives.quad_facing_z(2.0))
    material = Material(
        base_colour=(1, 1, 1, 1),
        base_texture=texture_from_image(ctx, checker_image()),
        normal_texture=texture_from_image(ctx, bumps_normal_map(), srgb=False) if normal_map else None,
        specular=0.4,
        shininess=24,
    )
    camera = Camera(position=(0, 0, 3.2), target=(0, 0, 0), fov_y=40)
    lights = [
        DirectionalLight(direction=(0.5, -0.4, -1.0), intensity=0.6),
        PointLight(position=(-0.8, 0.8, 1.0), colour=(1.0, 0.9, 0.7), intensity=1.5, range=6),
    ]
    return [DrawItem(quad, material)], camera, lights


def shadowed(ctx):
    floor = upload(ctx, primitives.plane(8.0))
    box = upload(ctx, primitives.box((1, 1, 1)))
    ball = upload(ctx, primitives.uv_sphere(0.45))
    grey = Material(base_colour=(0.42, 0.42, 0.42, 1), specular=0.05)
    red = Material(base_colour=(0.7, 0.12, 0.1, 1), specular=0.3, shininess=48)
    items = [
        DrawItem(floor, grey),
        DrawItem(box, red, translate(0, 0.5, 0)),
        DrawItem(ball, red, translate(1.4, 1.1, 0.8)),
    ]
    camera = Camera(position=(3.5, 3.5, 5.0), target=(0.3, 0.4, 0), fov_y=45)
    lights = [
        DirectionalLight(direction=(-0.6, -1.0, -0.35), intensity=0.9, shadow=True),
        SpotLight(
            position=(-2.5, 3.5, 2.0),
            direction=(0.55, -1.0, -0.45),
            colour=(0.5, 0.6, 1.0),
            intensity=14,
            range=12,
            inner_angle=20,
            outer_angle=32,
            shadow=True,
        ),
    ]
    bounds = np.array([[-4, 0, -4], [4, 2, 4]], np.float32)
    return items, camera, lights, bounds


def skinned(ctx, angle: float = 18.0):
    tube = primitives.skinned_tube(joints=5, length=2.0, radius=0.22, influences=4)
    mesh = upload(ctx, tube)
    floor = upload(ctx, primitives.plane(6.0))
    pose = primitives.bend_pose(tube["bind"], tube["parents"], angle)
    items = [
        DrawItem(floor, Material(base_colour=(0.5, 0.5, 0.5, 1))),
        DrawItem(
            mesh,
            Material(base_colour=(0.15, 0.35, 0.8, 1), specular=0.4),
            translate(0.5, 0, 0),
            palette=pose @ tube["inverse_bind"],
        ),
    ]
    camera = Camera(position=(0.0, 1.6, 4.5), target=(0, 0.9, 0), fov_y=45)
    lights = [DirectionalLight(direction=(0.5, -1.0, -0.6), intensity=1.0, shadow=True)]
    return items, camera, lights, tube, pose
