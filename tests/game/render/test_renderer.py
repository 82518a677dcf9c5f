import numpy as np
import pytest

from game.render import primitives
from game.render.camera import Camera
from game.render.context import RenderTarget
from game.render.lights import DirectionalLight
from game.render.materials import Material
from game.render.renderer import DrawItem, Renderer
from game.render.shaders import ShaderLibrary

from .conftest import translate, upload

pytestmark = pytest.mark.gl


def test_repeated_meshes_are_instanced_and_counted(ctx, renderer):
    box = upload(ctx, primitives.box((0.3, 0.3, 0.3)))
    a, b = Material(base_colour=(1, 0, 0, 1)), Material(base_colour=(0, 1, 0, 1))
    items = [DrawItem(box, a, translate(x, 0, 0)) for x in np.linspace(-2, 2, 10)]
    items += [DrawItem(box, b, translate(x, 1, 0)) for x in np.linspace(-2, 2, 5)]
    target = RenderTarget(ctx, (64, 64))
    stats = renderer.render(
        target, Camera(position=(0, 0.5, 6), target=(0, 0.5, 0)), items, [DirectionalLight(shadow=True)], resolve=False
    )
    assert stats.draw_calls == 2 and stats.instances == 15
    assert stats.triangles == 15 * 12
    assert stats.shadow_draw_calls == 2 and stats.shadow_maps == 1
    assert stats.cpu_ms > 0 and 0 <= stats.python_ms <= stats.cpu_ms


def test_skinned_instances_each_use_their_own_palette(ctx, renderer):
    tube = primitives.skinned_tube(joints=4, length=1.5, radius=0.15)
    mesh = upload(ctx, tube)
    mat = Material(base_colour=(0.9, 0.9, 0.9, 1))
    camera = Camera(position=(0, 0.8, 4), target=(0, 0.8, 0))
    straight = tube["bind"] @ tube["inverse_bind"]
    bent = primitives.bend_pose(tube["bind"], tube["parents"], -25.0) @ tube["inverse_bind"]  # bends towards +X
    target = RenderTarget(ctx, (96, 96))

    def shot(palettes):
        items = [
            DrawItem(mesh, mat, translate(x, 0, 0), palette=p) for x, p in zip((-0.8, 0.8), palettes, strict=False)
        ]
        stats = renderer.render(target, camera, items, [DirectionalLight()])
        assert stats.draw_calls == 2  # one instanced draw + the resolve
        return target.read()

    both_straight = shot([straight, straight])
    right_bent = shot([straight, bent])
    diff = np.abs(both_straight.astype(int) - right_bent.astype(int)).max(axis=2)
    assert diff[:, :40].max() == 0  # the left character did not move
    assert diff[:, 48:].max() > 50  # the right one did


def test_instanced_items_draw_as_the_items_one_by_one(ctx, renderer):
    """One item with (N, 4, 4) transforms and (N, J, 4, 4) palettes, its palettes shared
    with a second mesh's item (a character's meshes), mixed with single items in the same
    group: the same image and draw counts as one item per instance and mesh."""
    tube = primitives.skinned_tube(joints=4, length=1.5, radius=0.15)
    body, outline = upload(ctx, tube), upload(ctx, primitives.skinned_tube(joints=4, length=1.5, radius=0.18))
    skin, shell = Material(base_colour=(0.9, 0.8, 0.7, 1)), Material(base_colour=(0.2, 0.3, 0.9, 0.5), matte=True)
    poses = np.stack(
        [primitives.bend_pose(tube["bind"], tube["parents"], a) @ tube["inverse_bind"] for a in (-30.0, 0.0, 25.0)]
    ).astype(np.float32)
    places = np.stack([translate(x, 0, 0) for x in (-1.2, 0.0, 1.2)]).astype(np.float32)
    extra = DrawItem(body, skin, translate(0.0, 1.6, 0), palette=poses[2])
    camera = Camera(position=(0, 1.2, 5), target=(0, 1.0, 0))
    lights = [DirectionalLight(direction=(0.4, -1.0, -0.5), shadow=True)]
    target = RenderTarget(ctx, (128, 96))

    def shot(items):
        stats = renderer.render(target, camera, items, lights)
        return target.read(), (stats.draw_calls, stats.instances, stats.shadow_draw_calls, stats.triangles)

    one_by_one = [
        DrawItem(m, mat, t, palette=p)
        for t, p in zip(places, poses, strict=True)
        for m, mat in ((body, skin), (outline, shell))
    ]
    batched = [DrawItem(body, skin, places, palette=poses), DrawItem(outline, shell, places, palette=poses)]
    expected, expected_stats = shot([*one_by_one, extra])
    image, image_stats = shot([*batched, extra])
    assert image_stats == expected_stats and expected_stats[1] == 7
    assert np.array_equal(image, expected)
    with pytest.raises(ValueError, match="3 transform"):
        shot([DrawItem(body, skin, places, palette=poses[0])])


def test_missing_palette_is_a_clear_error(ctx, renderer):
    mesh = upload(ctx, primitives.skinned_tube(joints=2))
    with pytest.raises(ValueError, match="has no palette"):
        renderer.render(RenderTarget(ctx, (8, 8)), Camera(), [DrawItem(mesh, Material())], [])


def test_renderer_hot_reload_swaps_programs(ctx, tmp_path):
    import shutil

    from game.render.shaders import SHADER_ROOT

    root = tmp_path / "shaders"
    shutil.copytree(SHADER_ROOT, root)
    lib = ShaderLibrary(ctx, root)
    r = Renderer(ctx, library=lib, shadow_resolution=64)
    quad = upload(ctx, primitives.quad_facing_z(2.0))
    items = [DrawItem(quad, Material(base_colour=(1, 1, 1, 1)))]
    camera = Camera(position=(0, 0, 2), target=(0, 0, 0))
    target = RenderTarget(ctx, (16, 16))
    r.render(target, camera, items, [DirectionalLight(direction=(0, 0, -1))])
    before = target.read()[8, 8].copy()
    frag = root / "mesh.frag"
    text = frag.read_text().replace("f_colour = vec4(shade(", "f_colour = vec4(vec3(0.0, 1.0, 0.0) + 0.0 * shade(")
    frag.write_text(text)
    import os
    import time

    os.utime(frag, ns=(time.time_ns() + 10**9,) * 2)
    assert r.hot_reload() == []
    r.render(target, camera, items, [DirectionalLight(direction=(0, 0, -1))])
    after = target.read()[8, 8]
    assert tuple(after[:3]) == (0, 255, 0) and tuple(before[:3]) != (0, 255, 0)


def test_wireframe_draws_edges_only(ctx, renderer):
    box = upload(ctx, primitives.box((1.5, 1.5, 1.5)))
    camera = Camera(position=(2, 2, 3), target=(0, 0, 0))
    target = RenderTarget(ctx, (64, 64))
    items = [DrawItem(box, Material(base_colour=(1, 1, 1, 1)))]
    renderer.render(target, camera, items, [DirectionalLight()], ambient=(1, 1, 1), clear_colour=(0, 0, 0, 1))
    solid = (target.read()[..., 0] > 100).sum()
    renderer.render(
        target, camera, items, [DirectionalLight()], ambient=(1, 1, 1), clear_colour=(0, 0, 0, 1), wireframe=True
    )
    wire = (target.read()[..., 0] > 100).sum()
    assert 0 < wire < solid * 0.6


def test_alpha_cutout_cuts_surface_and_shadow(ctx, renderer):
    from game.render.textures import texture_from_image

    image = np.full((8, 8, 4), 255, np.uint8)
    image[:, :4, 3] = 0  # left half transparent
    tex = texture_from_image(ctx, image, mipmaps=False)
    quad = upload(ctx, primitives.quad_facing_z(2.0))
    camera = Camera(position=(0, 0, 2.5), target=(0, 0, 0))
    target = RenderTarget(ctx, (64, 64))
    cut = Material(base_colour=(1, 1, 1, 1), base_texture=tex, alpha_cutoff=0.5)
    renderer.render(
        target, camera, [DrawItem(quad, cut)], [DirectionalLight(direction=(0, 0, -1))], clear_colour=(0, 0, 0, 1)
    )
    shot = target.read()
    assert shot[32, 16, :3].max() == 0 and shot[32, 48, 0] > 200
    # the hole lets light through onto a floor behind: seen from the side, unobstructed
    floor = upload(ctx, primitives.quad_facing_z(6.0))
    grey = Material(base_colour=(0.8, 0.8, 0.8, 1), specular=0.0)
    side = Camera(position=(-4, 0, 2), target=(0, 0, -1), aspect=1.0)
    light = DirectionalLight(direction=(0, 0, -1), shadow=True)
    bounds = np.array([[-3, -3, -1.5], [3, 3, 0.5]])
    clip = side.view_proj() @ np.array([-0.5, 0.0, -1.0, 1.0])  # floor behind the hole
    px = ((clip[:2] / clip[3]) * 0.5 + 0.5) * 64
    col, row = int(px[0]), 63 - int(px[1])

    def floor_at_hole(material):
        renderer.render(
            target,
            side,
            [DrawItem(floor, grey, translate(0, 0, -1.0)), DrawItem(quad, material)],
            [light],
            ambient=(0, 0, 0),
            scene_bounds=bounds,
        )
        return int(target.read()[row, col, 0])

    solid = Material(base_colour=(1, 1, 1, 1))
    assert floor_at_hole(cut) > 150 and floor_at_hole(solid) < 30


def test_single_tap_shadow_filter_matches_the_default_closely(ctx):
    """pcf2x2 (one hardware-PCF tap, for previews) differs from pcf3x3 only at shadow edges."""
    from game.render.context import RenderTarget
    from game.render.renderer import Renderer
    from tests.game.render.scenes import shadowed

    items, camera, lights, bounds = shadowed(ctx)
    images = []
    for name in ("pcf3x3", "pcf2x2"):
        target = RenderTarget(ctx, (128, 128))
        Renderer(ctx, shadow_filter=name).render(target, camera, items, lights, scene_bounds=bounds)
        images.append(target.read()[..., :3].astype(float))
    diff = np.abs(images[0] - images[1])
    assert diff.mean() < 2.0 and (diff.max(axis=2) > 40).mean() < 0.02
    with pytest.raises(ValueError, match="shadow_filter"):
        Renderer(ctx, shadow_filter="soft")
