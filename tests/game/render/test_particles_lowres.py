"""Low-resolution particles (Renderer(particle_scale=0.5)): close to full resolution for
every blend mode, still hidden behind geometry, no halo at silhouettes."""

import numpy as np
import pytest

from game.render import primitives
from game.render.camera import Camera
from game.render.context import RenderTarget
from game.render.materials import Material
from game.render.particles import ParticleBatch, check_scale, low_res_size
from game.render.renderer import DrawItem, Renderer

from .conftest import upload

pytestmark = pytest.mark.gl
SIZE = (96, 72)


@pytest.fixture(scope="module")
def renderers(ctx):
    return {scale: Renderer(ctx, shadow_resolution=256, particle_scale=scale) for scale in (1.0, 0.5)}


@pytest.fixture(scope="module")
def wall(ctx):
    """A grey wall at z=0 and a narrow bright post in front of it (x 0.3..0.7, z 0.5..0.9)."""
    return [
        DrawItem(upload(ctx, primitives.quad_facing_z(6.0)), Material(base_colour=(0.2, 0.2, 0.2, 1))),
        DrawItem(
            upload(ctx, primitives.box((0.4, 3.0, 0.4), (0.5, 0.0, 0.7))), Material(base_colour=(0.1, 0.6, 0.2, 1))
        ),
    ]


def cloud(blend: str, z_range=(0.1, 0.45), n=60, seed=1) -> ParticleBatch:
    rng = np.random.default_rng(seed)
    pos = np.stack([rng.uniform(-1.0, 1.0, n), rng.uniform(-0.6, 0.6, n), rng.uniform(*z_range, n)], 1)
    colours = np.column_stack([rng.uniform(0.2, 1.0, (n, 3)), rng.uniform(0.3, 0.8, n)])
    if blend == "premultiplied":
        colours[:, :3] *= colours[:, 3:4]
    return ParticleBatch(pos, rng.uniform(0.3, 0.6, n), colours, blend=blend, soft_distance=0.2)


def shoot(ctx, renderer, items, batches, resolve=True):
    target = RenderTarget(ctx, SIZE)
    renderer.render(
        target,
        Camera(position=(0, 0, 3), target=(0, 0, 0), fov_y=50),
        items,
        [],
        ambient=(1, 1, 1),
        particles=batches,
        clear_colour=(0, 0, 0, 1),
        resolve=resolve,
    )
    if not resolve:
        target.resolve(renderer.library)
    image = target.read()[..., :3].astype(int)
    target.release()
    return image


@pytest.mark.parametrize("blend", ["additive", "alpha", "premultiplied"])
def test_half_resolution_close_to_full(ctx, renderers, wall, blend):
    batches = [cloud(blend)]
    full, half = (shoot(ctx, renderers[s], wall, batches) for s in (1.0, 0.5))
    bare = shoot(ctx, renderers[1.0], wall, [])
    assert np.abs(full - bare).mean() > 5  # the particles do show
    diff = np.abs(full - half)
    # premultiplied: particles.frag's untextured dot keeps rgb over the whole square (only
    # alpha fades), so hard quad edges alias differently at half resolution: looser bound
    assert diff.mean() < (3.5 if blend == "premultiplied" else 1.5), diff.mean()
    assert np.percentile(diff.max(axis=2), 99) < (70 if blend == "premultiplied" else 40)


def test_mixed_blend_modes_compose_like_full_resolution(ctx, renderers, wall):
    batches = [cloud("additive", seed=2), cloud("alpha", seed=3), cloud("premultiplied", seed=4)]
    full, half = (shoot(ctx, renderers[s], wall, batches) for s in (1.0, 0.5))
    assert np.abs(full - half).mean() < 3.0


def test_particles_behind_geometry_stay_hidden(ctx, renderers, wall):
    behind = cloud("alpha", z_range=(-1.0, -0.3))  # all behind the wall
    bare = shoot(ctx, renderers[0.5], wall, [])
    assert np.array_equal(shoot(ctx, renderers[0.5], wall, [behind]), bare)


def test_no_halo_at_silhouettes(ctx, renderers, wall):
    """Particles between the wall and the post: the post's pixels, right up to its edges,
    stay exactly as without particles, and the wall right beside it still gets them."""
    between = ParticleBatch(
        np.array([[0.5, 0.0, 0.2]]), np.array([2.5]), np.array([[1.0, 0.0, 0.0, 0.9]]), blend="alpha", soft_distance=0.0
    )
    bare = shoot(ctx, renderers[1.0], wall, [])
    full, half = (shoot(ctx, renderers[s], wall, [between]) for s in (1.0, 0.5))
    post = bare[..., 1] > bare[..., 0] + 20  # the post (green), edges included
    assert 100 < post.sum() < 2000
    assert np.array_equal(half[post], bare[post])
    covered = (np.abs(full - bare).max(axis=2) > 30) & ~post
    assert covered.sum() > 200
    assert (np.abs(half - bare).max(axis=2) > 30)[covered].mean() > 0.97  # no gap around the post


def test_separate_composite_matches_fused_resolve(ctx, renderers, wall):
    batches = [cloud("alpha"), cloud("additive", seed=5)]
    fused = shoot(ctx, renderers[0.5], wall, batches)
    separate = shoot(ctx, renderers[0.5], wall, batches, resolve=False)
    assert np.abs(fused - separate).max() <= 2


def test_scale_is_checked_and_sizes_round():
    assert low_res_size((513, 384), 0.5) == (256, 192) and low_res_size((1, 1), 0.25) == (1, 1)
    for bad in (0.1, 0.0, 1.5):
        with pytest.raises(ValueError, match="particle_scale"):
            check_scale(bad)


def test_renderer_rejects_bad_scale(ctx):
    with pytest.raises(ValueError, match="particle_scale"):
        Renderer(ctx, particle_scale=2.0)


def test_composite_rect_holds_every_sprite_and_only_them(ctx, renderers, wall):
    from game.render.particles import screen_rect

    camera = Camera(position=(0, 0, 3), target=(0, 0, 0), fov_y=50)
    camera.aspect = SIZE[0] / SIZE[1]
    corner = ParticleBatch(
        np.array([[-0.8, 0.5, 0.2]]), np.array([0.2]), np.array([[1.0, 1.0, 1.0, 1.0]]), blend="additive"
    )
    x, y, w, h = screen_rect([corner], camera, SIZE)
    assert 0 < w < SIZE[0] / 3 and 0 < h < SIZE[1] / 3 and x < SIZE[0] / 3 and y > SIZE[1] / 2
    # the sprite drawn at full resolution lands inside the rectangle
    image = shoot(ctx, renderers[1.0], [], [corner])[::-1]  # bottom row first, as GL
    lit = np.argwhere(image.max(axis=2) > 0)
    assert len(lit) and lit[:, 1].min() >= x and lit[:, 1].max() < x + w
    assert lit[:, 0].min() >= y and lit[:, 0].max() < y + h
    # scissoring the composite to it changes nothing: the half-resolution frame matches
    # the full one as in the unscissored case
    low = shoot(ctx, renderers[0.5], [], [corner])[::-1]
    assert (low.max(axis=2) > 0)[:y].sum() == 0 and (low.max(axis=2) > 0)[y + h :].sum() == 0
    behind = ParticleBatch(np.array([[0.0, 0.0, 4.0]]), np.array([0.2]), np.array([[1.0, 1.0, 1.0, 1.0]]))
    assert screen_rect([corner, behind], camera, SIZE) is None  # behind the camera: whole frame
    away = ParticleBatch(np.array([[40.0, 0.0, 0.0]]), np.array([0.2]), np.array([[1.0, 1.0, 1.0, 1.0]]))
    assert screen_rect([away], camera, SIZE)[2] == 0  # nothing in view: nothing to do
