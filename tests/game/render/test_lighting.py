"""Behaviour of lighting, normal maps and shadows, checked by reading pixels."""

import numpy as np
import pytest

from game.color import srgb_to_linear
from game.render import primitives
from game.render.camera import Camera
from game.render.context import RenderTarget
from game.render.lights import DirectionalLight, PointLight, SpotLight
from game.render.materials import Material
from game.render.renderer import DrawItem
from game.render.shadows import fit_directional
from game.render.textures import normal_map_from_height, texture_from_image

from .conftest import translate, upload

pytestmark = pytest.mark.gl


def draw(ctx, renderer, items, camera, lights, size=(96, 96), **kw):
    target = RenderTarget(ctx, size)
    renderer.render(target, camera, items, lights, **kw)
    image = target.read()
    target.release()
    return image


def luminance(image):
    return srgb_to_linear(image[..., :3] / 255.0).mean(axis=-1)


def test_lambert_is_linear_and_output_srgb(ctx, renderer):
    quad = upload(ctx, primitives.quad_facing_z(2.0))
    camera = Camera(position=(0, 0, 2.0), target=(0, 0, 0), fov_y=40)
    white = Material(base_colour=(1, 1, 1, 1), specular=0.0)
    # light at 60 degrees: N.L = 0.5 -> linear 0.5 -> sRGB 188
    light = DirectionalLight(direction=(0.0, -np.sin(np.radians(60)), -0.5), intensity=1.0)
    image = draw(ctx, renderer, [DrawItem(quad, white)], camera, [light], ambient=(0, 0, 0))
    assert abs(int(image[48, 48, 0]) - 188) <= 1


def test_normal_map_tilts_towards_the_slope(ctx, renderer):
    n = 64
    yy, xx = np.mgrid[0:n, 0:n] / n
    height = np.exp(-((xx - 0.5) ** 2 + (yy - 0.5) ** 2) / 0.02) * 3.0  # one bump in the middle
    nm = texture_from_image(ctx, normal_map_from_height(height, 4.0), srgb=False, mipmaps=False)
    quad = upload(ctx, primitives.quad_facing_z(2.0))
    camera = Camera(position=(0, 0, 2.6), target=(0, 0, 0), fov_y=45)
    mat = Material(base_colour=(1, 1, 1, 1), normal_texture=nm, specular=0.0)
    results = {}
    for name, d in {"from_right": (-1, 0, -0.4), "from_top": (0, -1, -0.4)}.items():
        img = luminance(
            draw(ctx, renderer, [DrawItem(quad, mat)], camera, [DirectionalLight(direction=d)], ambient=(0, 0, 0))
        )
        results[name] = img
    img = results["from_right"]
    assert img[48, 56] > img[48, 40] + 0.1  # the bump's right flank faces a light on the right
    img = results["from_top"]
    assert img[40, 48] > img[56, 48] + 0.1  # image rows run top first: the upper flank is lit


def test_many_lights_add_up(ctx, renderer):
    floor = upload(ctx, primitives.plane(10.0))
    camera = Camera(position=(0, 8, 0), target=(0, 0, 0), up=(0, 0, -1), fov_y=60)
    mat = Material(base_colour=(1, 1, 1, 1), specular=0.0)
    xs = np.linspace(-3, 3, 10)
    lights = [PointLight(position=(x, 0.5, 0), intensity=0.08, range=1.5) for x in xs]
    image = luminance(draw(ctx, renderer, [DrawItem(floor, mat)], camera, lights, size=(128, 128), ambient=(0, 0, 0)))
    row = image[64]
    peaks = (row[1:-1] > row[:-2]) & (row[1:-1] >= row[2:]) & (row[1:-1] > 0.05)
    assert peaks.sum() == 10  # all ten point lights (>= 8 at once) are lit
    spot = [SpotLight(position=(0, 2, 0), direction=(0, -1, 0), intensity=4, inner_angle=10, outer_angle=15)]
    image = luminance(draw(ctx, renderer, [DrawItem(floor, mat)], camera, spot, size=(128, 128), ambient=(0, 0, 0)))
    assert image[64, 64] > 0.5 and image[64, 120] == 0.0  # cone edge: dark outside


def test_no_shadow_acne_on_an_open_floor(ctx, renderer):
    floor = upload(ctx, primitives.plane(20.0))
    camera = Camera(position=(0, 2.0, 6.0), target=(0, 0, -2), fov_y=60)
    mat = Material(base_colour=(0.8, 0.8, 0.8, 1), specular=0.0)
    for tilt in (0.3, 1.0, 3.0):  # light from near the zenith down to a grazing 18 degrees
        lights = [DirectionalLight(direction=(tilt, -1.0, -0.3 * tilt), shadow=True)]
        with_shadow = draw(ctx, renderer, [DrawItem(floor, mat)], camera, lights)
        lights[0].shadow = False
        without = draw(ctx, renderer, [DrawItem(floor, mat)], camera, lights)
        assert np.abs(with_shadow.astype(int) - without.astype(int)).max() <= 2, tilt
    for tilt in (0.0, 0.8):  # spot light shadows: straight down and slanted
        spot = SpotLight(
            position=(0, 3, 0),
            direction=(tilt, -1, -0.5 * tilt),
            intensity=12,
            range=15,
            inner_angle=35,
            outer_angle=45,
            shadow=True,
        )
        with_shadow = draw(ctx, renderer, [DrawItem(floor, mat)], camera, [spot])
        spot.shadow = False
        without = draw(ctx, renderer, [DrawItem(floor, mat)], camera, [spot])
        assert np.abs(with_shadow.astype(int) - without.astype(int)).max() <= 2, tilt


def test_no_peter_panning_shadow_touches_the_caster(ctx, renderer):
    floor = upload(ctx, primitives.plane(8.0))
    box = upload(ctx, primitives.box((1, 1, 1)))
    mat = Material(base_colour=(0.8, 0.8, 0.8, 1), specular=0.0)
    camera = Camera(position=(0, 6, 0), target=(0, 0, 0), up=(0, 0, -1), fov_y=40)  # top-down, +X right
    light = DirectionalLight(direction=(-1.0, -1.0, 0.0), shadow=True)  # 45 degrees: shadow 1 m long to -X
    items = [DrawItem(floor, mat), DrawItem(box, mat, translate(0, 0.5, 0))]
    image = luminance(
        draw(
            ctx,
            renderer,
            items,
            camera,
            [light],
            size=(128, 128),
            ambient=(0.05, 0.05, 0.05),
            scene_bounds=np.array([[-4, 0, -4], [4, 1, 4]]),
        )
    )
    px_per_m = 64 / (6 * np.tan(np.radians(20)))

    def at(x):
        return image[64, int(round(64 + x * px_per_m))]

    lit = at(-2.0)
    # from above, the box top (1 m up) hides the floor out to x = -0.6: sample just past it
    assert at(-0.7) < 0.3 * lit  # right by the foot of the box: in shadow, no gap
    assert at(-1.4) < 0.3 * lit  # the far end of the shadow
    assert at(-1.7) > 0.9 * lit  # beyond it: lit again


def test_directional_fit_covers_the_view():
    camera = Camera(position=(4, 3, 6), target=(0, 1, 0), aspect=16 / 9)
    vp, texel = fit_directional((-0.5, -1, -0.3), camera, None, 20.0, 1024)
    pts = camera.frustum_corners(camera.near, camera.near + 20.0)
    clip = (vp @ np.c_[pts, np.ones(8)].T).T
    assert np.all(np.abs(clip[:, :3] / clip[:, 3:]) <= 1.0 + 1e-6)
    assert 0 < texel < 0.1
    # moving the camera by a fraction of a texel keeps the shadow grid still (snapped)
    camera.position = (4 + texel * 0.3, 3, 6)
    camera.target = (texel * 0.3, 1, 0)
    vp2, _ = fit_directional((-0.5, -1, -0.3), camera, None, 20.0, 1024)
    shift = (vp2 @ [0, 0, 0, 1.0])[:2] - (vp @ [0, 0, 0, 1.0])[:2]
    in_texels = shift / (2 / 1024)
    assert np.all(np.abs(in_texels - np.round(in_texels)) < 1e-3)
