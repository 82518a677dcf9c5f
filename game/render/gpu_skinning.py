"""GPU skinning read back through transform feedback, with the game's own mesh.vert.

``gpu_skin`` runs shaders/mesh.vert (SKINNED) exactly as the game draws it, with an
identity model matrix, and captures v_world_position and v_world_normal: the compiler's
``export --gpu`` and the CPU/GPU parity tests use it, so they check the shader players
see. :class:`GpuSkinner` keeps one mesh uploaded for repeated poses (benchmarks, tools).
"""

from __future__ import annotations

import moderngl
import numpy as np

from game.render.context import bind_some_framebuffer
from game.render.gl_cache import context_cache
from game.render.meshes import upload_arrays
from game.render.palette import PaletteTexture
from game.render.shaders import ShaderLibrary, uniform

PALETTE_UNIT = 2


def shader_library(ctx: moderngl.Context) -> ShaderLibrary:
    """The context's shared ShaderLibrary (created on first use)."""
    cache = context_cache(ctx)
    lib = cache.get("shader_library")
    if lib is None:
        lib = cache["shader_library"] = ShaderLibrary(ctx)
    return lib


class GpuSkinner:
    """One skinned mesh on the GPU; ``skin(palette)`` returns posed positions and normals."""

    def __init__(
        self,
        ctx: moderngl.Context,
        positions: np.ndarray,
        normals: np.ndarray,
        tangents: np.ndarray | None,
        skin_joints: np.ndarray,
        skin_weights: np.ndarray,
    ) -> None:
        self.ctx = ctx
        self.vertex_count = len(positions)
        self.max_joint = int(np.max(skin_joints)) if np.size(skin_joints) else -1
        self.mesh = upload_arrays(
            ctx,
            positions,
            normals,
            np.zeros((0, 3), np.uint32),
            tangents=tangents,
            skin_joints=skin_joints,
            skin_weights=skin_weights,
            name="gpu_skin",
        )
        self.program = shader_library(ctx).program(
            "mesh.vert",
            defines={"SKINNED": None, "INFLUENCES": self.mesh.influences},
            varyings=("v_world_position", "v_world_normal"),
        )
        self.palette = PaletteTexture(ctx)
        identity = np.concatenate([np.eye(4, dtype=np.float32).T.ravel(), [0.0]]).astype(np.float32)
        self.instance = ctx.buffer(identity)
        content = [(buf, fmt, *attrs) for buf, fmt, attrs in self.mesh.streams]
        content.append(
            (self.instance, "4f 4f 4f 4f 1f/i", "in_model0", "in_model1", "in_model2", "in_model3", "in_palette_base")
        )
        self.vao = ctx.vertex_array(self.program, content, skip_errors=True)
        self.output = ctx.buffer(reserve=max(self.vertex_count, 1) * 6 * 4)

    def skin(self, palette: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(V, 3) positions and (V, 3) unit normals for palette (J, 4, 4) = model @ inverse_bind."""
        palette = np.asarray(palette, np.float32)
        if palette.ndim != 3 or palette.shape[1:] != (4, 4):
            raise ValueError(f"palette must be (J, 4, 4), got {palette.shape}")
        if self.max_joint >= len(palette):
            raise ValueError(f"skin joint {self.max_joint} out of range for a {len(palette)}-joint palette")
        if self.vertex_count == 0:
            return np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32)
        self.palette.upload(palette)
        assert self.palette.texture is not None  # upload() made it
        bind_some_framebuffer(self.ctx)  # EGL transform feedback needs one bound
        self.palette.texture.use(PALETTE_UNIT)
        uniform(self.program, "u_palette").value = PALETTE_UNIT
        self.vao.transform(self.output, mode=moderngl.POINTS, vertices=self.vertex_count, instances=1)
        data = np.frombuffer(self.output.read(), np.float32).reshape(self.vertex_count, 6)
        return data[:, :3].copy(), data[:, 3:].copy()

    def release(self) -> None:
        for obj in (self.vao, self.output, self.instance):
            obj.release()
        self.palette.release()
        self.mesh.release()


def gpu_skin(
    ctx: moderngl.Context,
    positions: np.ndarray,
    normals: np.ndarray,
    tangents: np.ndarray | None,
    skin_joints: np.ndarray,
    skin_weights: np.ndarray,
    palette: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Skinned (V, 3) positions and unit normals for palette (J, 4, 4) = model @ inverse_bind."""
    palette = np.asarray(palette, np.float32)
    if palette.ndim != 3 or palette.shape[1:] != (4, 4):
        raise ValueError(f"palette must be (J, 4, 4), got {palette.shape}")
    skinner = GpuSkinner(ctx, positions, normals, tangents, skin_joints, skin_weights)
    try:
        return skinner.skin(palette)
    finally:
        skinner.release()
