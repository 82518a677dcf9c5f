"""One full-screen triangle, shared by post passes (the sRGB resolve)."""

from __future__ import annotations

import moderngl

from game.render.gl_cache import context_cache


def draw_fullscreen(ctx: moderngl.Context, prog: moderngl.Program) -> None:
    """Draw a single triangle covering the viewport; the vertex shader makes it from gl_VertexID."""
    cache = context_cache(ctx)
    key = ("fullscreen_vao", prog.glo)
    vao = cache.get(key)
    if vao is None:
        vao = cache[key] = ctx.vertex_array(prog, [])
    vao.render(moderngl.TRIANGLES, vertices=3)
