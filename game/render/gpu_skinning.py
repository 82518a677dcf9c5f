"""GPU skinning read back through transform feedback, with the game's own mesh.vert.

``gpu_skin`` runs shaders/mesh.vert (SKINNED) exactly as the game draws it, with an
identity model matrix, and captures v_world_position and v_world_normal: the compiler's
``export --gpu`` and the CPU/GPU parity tests use it, so they check the shader players see.
"""
from __future__ import annotations

import moderngl
import numpy as np

from game.render.meshes import upload_arrays
from game.render.palette import PaletteTexture
from game.render.shaders import ShaderLibrary

PALETTE_UNIT = 2


def _library(ctx: moderngl.Context) -> ShaderLibrary:
    if not isinstance(ctx.extra, dict):
        ctx.extra = {}
    lib = ctx.extra.get("shader_library")
    if lib is None:
        lib = ctx.extra["shader_library"] = ShaderLibrary(ctx)
    return lib


def gpu_skin(ctx: moderngl.Context, positions: np.ndarray, normals: np.ndarray,
             tangents: np.ndarray | None, skin_joints: np.ndarray, skin_weights: np.ndarray,
             palette: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Skinned (V, 3) positions and unit normals for palette (J, 4, 4) = model @ inverse_bind."""
    palette = np.asarray(palette, np.float32)
    if palette.ndim != 3 or palette.shape[1:] != (4, 4):
        raise ValueError(f"palette must be (J, 4, 4), got {palette.shape}")
    joints = np.asarray(skin_joints)
    if joints.size and int(joints.max()) >= len(palette):
        raise ValueError(f"skin joint {int(joints.max())} out of range for a {len(palette)}-joint palette")
    v = len(positions)
    mesh = upload_arrays(ctx, positions, normals, np.zeros((0, 3), np.uint32), tangents=tangents,
                         skin_joints=skin_joints, skin_weights=skin_weights, name="gpu_skin")
    lib = _library(ctx)
    prog = lib.program("mesh.vert", defines={"SKINNED": None, "INFLUENCES": mesh.influences},
                       varyings=("v_world_position", "v_world_normal"))
    pal = PaletteTexture(ctx)
    pal.upload(palette)
    instance = ctx.buffer(np.concatenate([np.eye(4, dtype=np.float32).T.ravel(), [0.0]]).astype(np.float32))
    content = [(buf, fmt, *attrs) for buf, fmt, attrs in mesh.streams]
    content.append((instance, "4f 4f 4f 4f 1f/i", "in_model0", "in_model1", "in_model2",
                    "in_model3", "in_palette_base"))
    vao = ctx.vertex_array(prog, content, skip_errors=True)
    out = ctx.buffer(reserve=v * 6 * 4)
    try:
        _bind_some_framebuffer(ctx)  # EGL transform feedback needs one bound (KNOWHOW.md)
        pal.texture.use(PALETTE_UNIT)
        prog["u_palette"].value = PALETTE_UNIT
        vao.transform(out, mode=moderngl.POINTS, vertices=v, instances=1)
        data = np.frombuffer(out.read(), np.float32).reshape(v, 6)
    finally:
        for obj in (vao, out, instance):
            obj.release()
        pal.release()
        mesh.release()
    return data[:, :3].copy(), data[:, 3:].copy()


def _bind_some_framebuffer(ctx: moderngl.Context) -> None:
    fbo = getattr(ctx, "_sw_dummy_fbo", None)
    if fbo is None:
        fbo = ctx._sw_dummy_fbo = ctx.simple_framebuffer((4, 4))  # type: ignore[attr-defined]
    fbo.use()
