import numpy as np
import pytest

from game.render import primitives
from game.render.camera import Camera
from game.render.context import RenderTarget
from game.render.materials import Material
from game.render.particles import ParticleBatch, pack_instances
from game.render.renderer import DrawItem

from .conftest import upload

pytestmark = pytest.mark.gl


def test_alpha_sorted_back_to_front_additive_untouched():
    camera = Camera(position=(0, 0, 5), target=(0, 0, 0))
    z = np.array([1.0, -3.0, 0.0, 2.0])
    pos = np.stack([np.zeros(4), np.zeros(4), z], 1)
    batch = ParticleBatch(pos, np.ones(4), np.ones((4, 4)), frames=np.arange(4.0))
    data = pack_instances(batch, camera.view())
    assert list(data[:, 2]) == [-3.0, 0.0, 1.0, 2.0]  # farthest first
    assert list(data[:, 9]) == [1.0, 2.0, 0.0, 3.0]  # every attribute moved with it
    add = ParticleBatch(pos, np.ones(4), np.ones((4, 4)), blend="additive")
    assert list(pack_instances(add, camera.view())[:, 2]) == list(z)


def test_bad_particle_input_is_one_clear_error():
    with pytest.raises(ValueError, match="blend 'glow'"):
        ParticleBatch(np.zeros((1, 3)), np.ones(1), np.ones((1, 4)), blend="glow")
    with pytest.raises(ValueError, match="positions"):
        ParticleBatch(np.zeros((2, 3)), np.ones(3), np.ones((2, 4)))


def render_one(ctx, renderer, batch, wall=True):
    items = []
    if wall:
        items.append(DrawItem(upload(ctx, primitives.quad_facing_z(4.0)), Material(base_colour=(0.2, 0.2, 0.2, 1))))
    target = RenderTarget(ctx, (64, 64))
    renderer.render(
        target,
        Camera(position=(0, 0, 3), target=(0, 0, 0), fov_y=40),
        items,
        [],
        ambient=(1, 1, 1),
        particles=[batch],
        clear_colour=(0, 0, 0, 1),
    )
    return target.read()


def test_blend_modes_and_depth(ctx, renderer):
    red = np.array([[1.0, 0.0, 0.0, 0.5]])
    front = np.array([[0.0, 0.0, 1.0]])
    add = render_one(ctx, renderer, ParticleBatch(front, np.array([1.0]), red, blend="additive", soft_distance=0))
    alpha = render_one(ctx, renderer, ParticleBatch(front, np.array([1.0]), red, blend="alpha", soft_distance=0))
    wall = render_one(ctx, renderer, ParticleBatch(front, np.array([0.0]), red))
    c_add, c_alpha, c_wall = (im[32, 32, :3].astype(int) for im in (add, alpha, wall))
    assert c_add[0] > c_alpha[0] > c_wall[0]  # additive brightest; alpha mixes
    assert c_alpha[1] < c_wall[1] and c_add[1] == c_wall[1]  # alpha covers, additive only adds
    hidden = render_one(ctx, renderer, ParticleBatch(np.array([[0.0, 0.0, -1.0]]), np.array([1.0]), red))
    assert np.array_equal(hidden[32, 32], wall[32, 32])  # behind the wall: not drawn


def test_soft_fade_near_geometry(ctx, renderer):
    red = np.array([[1.0, 0.0, 0.0, 1.0]])
    near_wall = np.array([[0.0, 0.0, 0.05]])
    hard = render_one(ctx, renderer, ParticleBatch(near_wall, np.array([1.0]), red, soft_distance=0.0))
    soft = render_one(ctx, renderer, ParticleBatch(near_wall, np.array([1.0]), red, soft_distance=0.5))
    assert hard[32, 32, 0] > soft[32, 32, 0] + 30


def test_flipbook_frames_pick_cells_top_left_first(ctx, renderer):
    from game.render.textures import texture_from_image

    colours = [(255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 0)]  # frames 0..3, row-major from top-left
    sheet = np.zeros((16, 16, 4), np.uint8)
    for f, c in enumerate(colours):
        r, col = divmod(f, 2)
        sheet[r * 8 : (r + 1) * 8, col * 8 : (col + 1) * 8] = (*c, 255)
    tex = texture_from_image(ctx, sheet, mipmaps=False)
    tex.filter = (0x2600, 0x2600)  # GL_NEAREST
    xs = np.array([-1.5, -0.5, 0.5, 1.5])
    batch = ParticleBatch(
        np.stack([xs, np.zeros(4), np.zeros(4)], 1),
        np.full(4, 0.8),
        np.ones((4, 4)),
        frames=np.arange(4.0) + 4.0,
        blend="alpha",
        texture=tex,
        flipbook=(2, 2),
        soft_distance=0.0,
    )  # frames wrap: 4..7 are 0..3
    target = RenderTarget(ctx, (128, 64))
    renderer.render(
        target,
        Camera(position=(0, 0, 3), target=(0, 0, 0), fov_y=40),
        [],
        [],
        particles=[batch],
        clear_colour=(0, 0, 0, 1),
    )
    image = target.read()
    px_per_m = 32 / (3 * np.tan(np.radians(20)))
    for x, c in zip(xs, colours, strict=False):
        assert tuple(image[32, int(64 + x * px_per_m), :3]) == c


def test_rotation_turns_the_sprite(ctx, renderer):
    from game.render.textures import texture_from_image

    sheet = np.zeros((8, 8, 4), np.uint8)
    sheet[:4] = (255, 255, 255, 255)  # top half opaque white
    tex = texture_from_image(ctx, sheet, mipmaps=False)
    target = RenderTarget(ctx, (64, 64))
    shots = []
    for angle in (0.0, np.pi):
        batch = ParticleBatch(
            np.zeros((1, 3)),
            np.array([1.5]),
            np.ones((1, 4)),
            rotations=np.array([angle]),
            texture=tex,
            soft_distance=0.0,
        )
        renderer.render(
            target,
            Camera(position=(0, 0, 3), target=(0, 0, 0), fov_y=40),
            [],
            [],
            particles=[batch],
            clear_colour=(0, 0, 0, 1),
        )
        shots.append(target.read()[..., 0].astype(int))
    upright, flipped = shots
    assert upright[20, 32] > 200 and upright[44, 32] < 20  # texture top at the sprite's top
    assert flipped[20, 32] < 20 and flipped[44, 32] > 200  # rotated half a turn


def _sprites(ctx, renderer, texture, rotations=None, size=(64, 48)):
    rng = np.random.default_rng(3)
    n = 40
    pos = np.column_stack([rng.uniform(-1.2, 1.2, n), rng.uniform(-0.8, 0.8, n), rng.uniform(-0.5, 0.5, n)])
    batch = ParticleBatch(
        pos,
        rng.uniform(0.2, 0.5, n),
        np.tile([1.0, 0.6, 0.2, 0.8], (n, 1)),
        rotations=rotations if rotations is None else rotations[:n],
        blend="alpha",
        texture=texture,
        flipbook=(2, 2),
        frames=np.arange(n) % 4.0,
    )
    target = RenderTarget(ctx, size)
    renderer.render(
        target, Camera(position=(0, 0, 3), target=(0, 0, 0)), [], [], particles=[batch], clear_colour=(0, 0, 0, 1)
    )
    image = target.read().astype(int)
    target.release()
    return image


def test_point_sprites_draw_like_quads_rotated_and_flipbooked(ctx, renderer, monkeypatch):
    """Small sprites go out as GL points; forcing quads gives the same picture."""
    from game.render import particles as particles_module
    from game.render.textures import texture_from_image

    yy, xx = np.mgrid[0:32, 0:32]
    sheet = np.dstack([(xx * 8) % 256, (yy * 8) % 256, np.full((32, 32), 200), np.full((32, 32), 255)]).astype(np.uint8)
    tex = texture_from_image(ctx, sheet, repeat=False, anisotropy=1.0)
    rotations = np.random.default_rng(5).uniform(0, 6.3, 40)
    seen = []
    real = particles_module.point_sprite_rows
    monkeypatch.setattr(particles_module, "point_sprite_rows", lambda *a: seen.append(real(*a)) or seen[-1])
    as_points = _sprites(ctx, renderer, tex, rotations)
    assert seen and seen[-1].all()  # every sprite was a point
    monkeypatch.setattr(particles_module, "point_sprite_rows", lambda data, *a: np.zeros(len(data), bool))
    as_quads = _sprites(ctx, renderer, tex, rotations)
    differ = np.abs(as_points - as_quads).max(axis=2) > 24
    assert as_points.std() > 5 and differ.mean() < 0.02  # edge pixels only


def test_point_sprite_rows_rotation_band_is_the_full_bound():
    """Only sprites whose rotation can decide get the |cos| + |sin| factor: the same
    flags as applying it to every sprite."""
    from game.render.camera import Camera
    from game.render.particles import MAX_POINT_PIXELS, point_sprite_rows

    generator = np.random.default_rng(3)
    n = 5000
    data = np.zeros((n, 10), np.float32)
    data[:, 0:3] = generator.uniform(-5, 5, (n, 3))
    data[:, 3] = generator.uniform(0.05, 1.5, n)
    data[:, 4] = generator.uniform(-4, 4, n)
    camera = Camera(position=(0.0, 1.0, 8.0), target=(0.0, 0.0, 0.0))
    view_proj, projection = camera.view_proj(), camera.projection()
    got = point_sprite_rows(data, view_proj, projection, 720)
    m = np.asarray(view_proj, np.float32)
    p = data[:, 0:3]
    w = p @ m[3, :3] + m[3, 3]
    inside = w > 0
    for axis in range(3):
        inside &= np.abs(p @ m[axis, :3] + m[axis, 3]) <= w
    pixels = data[:, 3] * (float(projection[1, 1]) * 0.5 * 720) / np.maximum(w, 1e-6)
    pixels *= np.abs(np.cos(data[:, 4])) + np.abs(np.sin(data[:, 4]))
    np.testing.assert_array_equal(got, inside & (pixels <= MAX_POINT_PIXELS))
    assert 0 < got.sum() < inside.sum()
