"""The editors' cheap sRGB target (hdr=False: no resolve pass) draws what the HDR path does."""

import numpy as np
import pytest

from game.render.context import RenderTarget
from game.render.particles import ParticleBatch

from . import scenes

pytestmark = pytest.mark.gl
SIZE = (128, 128)


def both(ctx, renderer, items, camera, lights, **kw):
    images = []
    for hdr in (True, False):
        target = RenderTarget(ctx, SIZE, hdr=hdr)
        renderer.render(target, camera, items, lights, **kw)
        images.append(target.read().astype(int))
        target.release()
    return images


@pytest.mark.parametrize("scene", ["lit_quad", "shadowed", "skinned"])
def test_opaque_scenes_match_the_hdr_resolve(ctx, renderer, scene):
    made = getattr(scenes, scene)(ctx)
    items, camera, lights = made[:3]
    bounds = made[3] if scene == "shadowed" else None
    hdr, srgb = both(ctx, renderer, items, camera, lights, scene_bounds=bounds)
    assert np.abs(hdr - srgb).max() <= 1  # the same 8-bit encode, one rounding apart


def test_particles_blend_in_linear_light_on_the_srgb_target(ctx, renderer):
    items, camera, lights, bounds = scenes.shadowed(ctx)
    n = 8
    x = np.linspace(-1.2, 1.2, n)
    batches = [
        ParticleBatch(
            np.stack([x, np.full(n, 1.0), np.full(n, 1.2)], 1),
            np.full(n, 0.7),
            np.tile([0.1, 0.8, 0.3, 0.6], (n, 1)),
            blend="alpha",
        )
    ]
    hdr, srgb = both(ctx, renderer, items, camera, lights, scene_bounds=bounds, particles=batches)
    # blended in linear light, as on the HDR target; only 8-bit storage between draws differs
    assert np.abs(hdr - srgb).max() <= 3
