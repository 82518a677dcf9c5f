"""Golden images (128x128, headless EGL). Regenerate: SWEETWATER_UPDATE_GOLDENS=1 (see conftest)."""

import numpy as np
import pytest

from game.render.context import RenderTarget
from game.render.particles import ParticleBatch

from . import scenes
from .conftest import compare_golden

pytestmark = pytest.mark.gl
SIZE = (128, 128)


def render(ctx, renderer, items, camera, lights, **kw):
    target = RenderTarget(ctx, SIZE)
    stats = renderer.render(target, camera, items, lights, **kw)
    image = target.read()
    target.release()
    return image, stats


def test_lit_normal_mapped_quad(ctx, renderer):
    image, stats = render(ctx, renderer, *scenes.lit_quad(ctx))
    compare_golden(image, "lit_normal_quad")
    flat, _ = render(ctx, renderer, *scenes.lit_quad(ctx, normal_map=False))
    # the normal map changes the shading a lot, and only inside the quad
    diff = np.abs(image.astype(int) - flat.astype(int)).max(axis=2)
    assert diff[40:88, 40:88].mean() > 8 and diff[:4, :4].max() == 0
    assert stats.draw_calls == 2 and stats.triangles == 2


def test_shadowed_scene(ctx, renderer):
    items, camera, lights, bounds = scenes.shadowed(ctx)
    image, stats = render(ctx, renderer, items, camera, lights, scene_bounds=bounds)
    compare_golden(image, "shadowed_scene")
    assert stats.shadow_maps == 2
    for light in lights:
        light.shadow = False
    unshadowed, _ = render(ctx, renderer, items, camera, lights, scene_bounds=bounds)
    darker = (unshadowed.astype(int) - image.astype(int)).sum(axis=2)
    assert (darker > 30).mean() > 0.03  # real shadows fall somewhere
    assert (darker < -6).mean() < 0.001  # and shadows never brighten anything


def test_skinned_mesh_at_pose(ctx, renderer):
    items, camera, lights, _, _ = scenes.skinned(ctx, 18.0)
    image, _ = render(ctx, renderer, items, camera, lights)
    compare_golden(image, "skinned_pose")
    straight, _ = render(ctx, renderer, *scenes.skinned(ctx, 0.0)[:3])
    assert np.abs(image.astype(int) - straight.astype(int)).max(axis=2).mean() > 3


def test_particles_blending(ctx, renderer):
    items, camera, lights, bounds = scenes.shadowed(ctx)
    n = 12
    x = np.linspace(-1.5, 1.5, n)
    batches = [
        ParticleBatch(
            np.stack([x, np.full(n, 1.6), np.full(n, 1.2)], 1),
            np.full(n, 0.6),
            np.tile([1.0, 0.45, 0.1, 1.0], (n, 1)),
            blend="additive",
        ),
        ParticleBatch(
            np.stack([x, np.full(n, 0.9), np.linspace(-1, 1.5, n)], 1),
            np.full(n, 0.7),
            np.tile([0.1, 0.8, 0.3, 0.6], (n, 1)),
            blend="alpha",
        ),
        ParticleBatch(
            np.stack([x, np.full(n, 0.05), np.full(n, 1.5)], 1),
            np.full(n, 0.8),
            np.tile([0.0, 0.0, 0.0, 0.85], (n, 1)),
            blend="premultiplied",
            soft_distance=0.3,
        ),
    ]
    image, stats = render(ctx, renderer, items, camera, lights, scene_bounds=bounds, particles=batches)
    compare_golden(image, "particles_blend")
    assert stats.particles == 3 * n


def test_materials_that_do_not_receive_shadows_show_none(ctx, renderer):
    from dataclasses import replace

    items, camera, lights, bounds = scenes.shadowed(ctx)
    shadowed, _ = render(ctx, renderer, items, camera, lights, scene_bounds=bounds)
    bare = [replace(item, material=replace(item.material, receive_shadows=False)) for item in items]
    unshadowed, _ = render(ctx, renderer, bare, camera, lights, scene_bounds=bounds)
    for light in lights:
        light.shadow = False
    no_lights_shadow, _ = render(ctx, renderer, items, camera, lights, scene_bounds=bounds)
    assert (np.abs(shadowed.astype(int) - unshadowed.astype(int)).sum(axis=2) > 30).mean() > 0.03
    assert np.abs(unshadowed.astype(int) - no_lights_shadow.astype(int)).max() <= 1
