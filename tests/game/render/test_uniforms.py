"""The renderer's remembered uniforms (game/render/uniforms.py) give the same images as
setting every uniform on every draw, with two renderers sharing the context's programs."""

from __future__ import annotations

from typing import Any, cast

import moderngl
import numpy as np
import pytest

from game.render import primitives, uniforms
from game.render import renderer as renderer_module
from game.render.camera import Camera
from game.render.context import RenderTarget
from game.render.lights import DirectionalLight
from game.render.materials import Material
from game.render.renderer import DrawItem, Renderer

from .conftest import translate, upload

pytestmark = pytest.mark.gl


def plain_set(prog: moderngl.Program, name: str, value: Any) -> None:
    """The setter the renderer used before: every uniform written on every draw."""
    member = cast("moderngl.Uniform | None", prog.get(name, None))
    if member is not None:
        member.value = value


def frames(ctx) -> list[np.ndarray]:
    """Two renderers on one context, alternating, with materials that change per frame
    and share some values (specular, cut-off) across materials."""
    box = upload(ctx, primitives.box((0.3, 0.3, 0.3)))
    renderers = [Renderer(ctx, shadow_resolution=256), Renderer(ctx, shadow_resolution=256)]
    target = RenderTarget(ctx, (48, 48))
    camera = Camera(position=(0, 0.5, 6), target=(0, 0.5, 0))
    images = []
    for frame in range(6):
        mats = [
            Material(base_colour=(1, 0.2 * frame, 0, 1), specular=0.5),
            Material(base_colour=(0, 1, 0.1 * frame, 1), specular=0.5 if frame % 2 else 0.1, shininess=8 + frame),
            Material(base_colour=(0.3, 0.3, 1, 1), double_sided=frame % 3 == 0),
        ]
        items = [DrawItem(box, m, translate(x, y, 0)) for y, m in enumerate(mats) for x in (-1.0, 0.0, 1.0)]
        renderers[frame % 2].render(target, camera, items, [DirectionalLight(shadow=True)])
        images.append(target.read())
    return images


def test_remembered_uniforms_draw_what_setting_every_one_draws(ctx, monkeypatch):
    with monkeypatch.context() as patch:
        patch.setattr(renderer_module, "set_uniform", plain_set)
        reference = frames(ctx)
    uniforms._last.clear()  # the plain setter wrote behind the memory's back
    cached = frames(ctx)
    assert len({img.tobytes() for img in reference}) > 3  # the frames do differ
    for i, (want, got) in enumerate(zip(reference, cached, strict=True)):
        assert np.array_equal(want, got), i


def test_set_uniform_skips_only_unchanged_values(ctx):
    prog = ctx.program(
        vertex_shader="#version 330\nuniform float u_a; uniform vec2 u_b;\n"
        "void main() { gl_Position = vec4(u_a, u_b, 1.0); }"
    )
    uniforms.set_uniform(prog, "u_a", 1.5)
    uniforms.set_uniform(prog, "u_b", (1.0, 2.0))
    uniforms.set_uniform(prog, "u_missing", 3.0)  # not in the program: nothing to do
    plain_set(prog, "u_a", 9.0)  # behind its back: the next equal value is skipped
    uniforms.set_uniform(prog, "u_a", 1.5)
    assert cast(moderngl.Uniform, prog["u_a"]).value == 9.0
    uniforms.set_uniform(prog, "u_a", 2.5)
    uniforms.set_uniform(prog, "u_b", (1.0, 3.0))
    assert cast(moderngl.Uniform, prog["u_a"]).value == 2.5
    assert tuple(cast(moderngl.Uniform, prog["u_b"]).value) == (1.0, 3.0)
    prog.release()
