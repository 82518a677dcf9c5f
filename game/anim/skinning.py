"""CPU skinning with every MD5 weight, exactly, and normals skinned as the GPU does.

A vertex is sum over its weights of bias * (joint.pos + joint.q * weight.pos), which is
sum_w M_joint(w) @ [bias*weight.pos, bias] with M the joint's 3x4 model-space matrix.
The bracketed vectors never change; a pose costs one pass over the weights (numba
kernel, ``game.anim.kernels``) or, without numba, one sparse matrix product S @ B
with S (V, 4J) constant and B (4J, 3) the stacked joint matrices.

:meth:`CpuSkin.skin`, the runtime's CPU skin, uses the formula of
``shaders/common/skinning.glsl`` with every weight (the GPU keeps at most 8): the
weight-blended palette (model @ inverse bind; each vertex's biases normalized, as the
compiler does for the GPU) times the bind position, its rotation part times the bind
normal and tangent, renormalized. For MD5 weights that agree on the bind position (as
exporters write them) both formulas give the same positions; on the real models they
differ by at most 6e-6 of the model's size.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from game.anim import jit

if TYPE_CHECKING:  # scipy is imported only when the numpy path needs it
    import scipy.sparse as sp


class CpuSkin:
    """Skinning data of one mesh, prepared once; :meth:`positions` (exact, float64) or
    :meth:`skin` (positions, normals, tangents; float32) per pose."""

    def __init__(
        self,
        weight_start: np.ndarray,
        weight_count: np.ndarray,
        weight_joint: np.ndarray,
        weight_bias: np.ndarray,
        weight_pos: np.ndarray,
        triangles: np.ndarray | None,
        num_joints: int,
        *,
        normals: np.ndarray | None = None,
        tangents: np.ndarray | None = None,
        inverse_bind: np.ndarray | None = None,
        bind_positions: np.ndarray | None = None,
    ) -> None:
        start = np.asarray(weight_start, dtype=np.int64)
        count = np.asarray(weight_count, dtype=np.int64)
        num_verts = len(start)
        self.num_verts = num_verts
        self.num_joints = num_joints
        # the weights in vertex order (a CSR layout): vertex v owns rows offsets[v]:offsets[v + 1]
        rows = np.repeat(np.arange(num_verts), count)
        self.rows = rows
        self.offsets = np.concatenate([[0], np.cumsum(count)]).astype(np.int64)
        index = np.repeat(start, count) + (np.arange(len(rows)) - np.repeat(self.offsets[:-1], count))
        self.joint = np.asarray(weight_joint, dtype=np.int32)[index]
        bias = np.asarray(weight_bias, dtype=np.float64)[index]
        wpos = np.asarray(weight_pos, dtype=np.float64)[index]
        self.homo = np.ascontiguousarray(np.concatenate([wpos * bias[:, None], bias[:, None]], axis=1))  # (W, 4)
        self.homo32 = self.homo.astype(np.float32)
        self.bias = bias
        totals = np.bincount(rows, weights=bias, minlength=num_verts)
        self.weight32 = (bias / np.where(totals > 0, totals, 1.0)[rows]).astype(np.float32)  # normalized per vertex
        self.joint16 = self.joint.astype(np.uint16) if num_joints <= 1 << 16 else self.joint
        self.skin_layout = skin_layout(self.offsets, self.joint16, self.weight32)
        self.triangles = None if triangles is None else np.ascontiguousarray(triangles, dtype=np.int64)
        self.bind_normals = None if normals is None else np.array(normals, dtype=np.float32, order="C")
        self.bind_tangents = (
            None if tangents is None or len(tangents) == 0 else np.array(tangents, np.float32, order="C")
        )
        self.inverse_bind = None if inverse_bind is None else np.array(inverse_bind, dtype=np.float32, order="C")
        self.bind_positions = None if bind_positions is None else np.array(bind_positions, np.float32, order="C")
        self._matrix: sp.csr_matrix | None = None  # the sparse form, built when numpy does the work

    @classmethod
    def from_pack_mesh(cls, arrays: dict, num_joints: int, inverse_bind: np.ndarray | None = None) -> CpuSkin:
        """From a model pack's ``mesh.i.*`` arrays (keys without the prefix); ``normals``
        (and ``positions``, ``tangents``) among them, with ``inverse_bind``, enable
        :meth:`skin`."""
        return cls(
            arrays["weight_start"],
            arrays["weight_count"],
            arrays["weight_joint"],
            arrays["weight_bias"],
            arrays["weight_pos"],
            arrays.get("triangles"),
            num_joints,
            normals=arrays.get("normals"),
            tangents=arrays.get("tangents"),
            inverse_bind=inverse_bind,
            bind_positions=arrays.get("positions"),
        )

    @classmethod
    def from_mesh(cls, mesh, skeleton) -> CpuSkin:
        """From a loaded model's mesh (``game.assets.model.MeshAsset``) and skeleton."""
        return cls.from_pack_mesh(
            {
                **mesh.weights,
                "triangles": mesh.triangles,
                "positions": mesh.positions,
                "normals": mesh.normals,
                "tangents": mesh.tangents,
            },
            skeleton.num_joints,
            skeleton.inverse_bind,
        )

    @property
    def matrix(self) -> sp.csr_matrix:
        """The constant sparse matrix S (V, 4J) of the numpy path (scipy, built on demand)."""
        if self._matrix is None:
            import scipy.sparse as sp

            cols = self.joint.astype(np.int64)[:, None] * 4 + np.arange(4)
            matrix = sp.csr_matrix(
                (self.homo.ravel(), (np.repeat(self.rows, 4), cols.ravel())),
                shape=(self.num_verts, 4 * self.num_joints),
            )
            matrix.sum_duplicates()
            self._matrix = matrix
        return self._matrix

    def positions(self, joint_matrices: np.ndarray, compiled: bool = True) -> np.ndarray:
        """Skinned positions (float64) from model-space joint matrices.

        ``joint_matrices``: (J, 4, 4) or (J, 3, 4) -> (V, 3); or batched (N, J, ...) ->
        (N, V, 3). ``compiled=False``: the sparse product even where numba's kernels
        load, so numba is never imported for it: the asset compiler's bake skins whole
        clips at once, where the product is as fast, and a build worker would otherwise
        pay numba's import (about 100 MiB and half a second) for it.
        """
        mats = np.asarray(joint_matrices)[..., :3, :]
        batched = mats.ndim == 4
        if not batched:
            mats = mats[None]
        count = mats.shape[0]
        k = jit.kernels() if compiled else None
        if k is not None:
            out = np.empty((count, self.num_verts, 3))
            k.skin_positions(self.offsets, self.joint, self.homo, np.ascontiguousarray(mats, dtype=np.float64), out)
            return out if batched else out[0]
        # B[4j + c, 3n + r] = M[n, j, r, c]
        stacked = mats.transpose(1, 3, 0, 2).reshape(4 * self.num_joints, 3 * count)
        out = self.matrix @ stacked
        out = out.reshape(self.num_verts, count, 3).transpose(1, 0, 2)
        return out if batched else out[0]

    def skin(
        self, joint_matrices: np.ndarray, parallel: bool = False
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(V, 3) positions, (V, 3) unit normals and (V, 4) tangents (None without bind
        tangents), float32, for model-space joint matrices (J, 4, 4) of one pose: the
        GPU's formula with every weight (see the module docstring). ``parallel`` spreads
        the vertices over the cores.
        """
        if self.bind_normals is None or self.inverse_bind is None:
            raise ValueError("skin() needs the bind normals and inverse bind matrices (use CpuSkin.from_mesh)")
        if self.bind_positions is None:  # the compiler's bind positions: the exact skin of the bind pose
            bind = np.linalg.inv(self.inverse_bind.astype(np.float64))
            self.bind_positions = self.positions(bind).astype(np.float32)
        mats = np.ascontiguousarray(joint_matrices, dtype=np.float32)
        verts = self.num_verts
        pos = np.empty((verts, 3), np.float32)
        nrm = np.empty((verts, 3), np.float32)
        tangents = self.bind_tangents
        tan = np.empty((verts, 4), np.float32) if tangents is not None else None
        k = jit.kernels()
        if k is not None:
            table = np.empty((self.num_joints, 12), np.float32)
            k.palette_table(mats, self.inverse_bind, table)
            args = (
                *self.skin_layout,
                table,
                self.bind_positions,
                self.bind_normals,
                tangents if tangents is not None else _NO_TANGENTS,
                pos,
                nrm,
                tan if tan is not None else _NO_TANGENTS,
            )
            if parallel:
                k.skin_parallel(*args, SKIN_CHUNK)
            else:
                k.skin(*args)
            return pos, nrm, tan
        palette = np.einsum("jrk,jkc->jrc", mats[:, :3, :].astype(np.float64), self.inverse_bind.astype(np.float64))
        flat = np.zeros((verts, 12))
        np.add.at(flat, self.rows, self.weight32[:, None].astype(np.float64) * palette.reshape(-1, 12)[self.joint])
        blended = flat.reshape(verts, 3, 4)
        pos[:] = np.einsum("vrc,vc->vr", blended[:, :, :3], self.bind_positions) + blended[:, :, 3]
        nrm[:] = _unit(np.einsum("vrc,vc->vr", blended[:, :, :3], self.bind_normals))
        if tan is not None and tangents is not None:
            tan[:, :3] = _unit(np.einsum("vrc,vc->vr", blended[:, :, :3], tangents[:, :3]))
            tan[:, 3] = tangents[:, 3]
        return pos, nrm, tan


SKIN_CHUNK = 4096  # vertices per parallel task (a multiple of the kernel's 4-vertex groups)
DENSE_MAX_INFLUENCES = 8  # the dense layout's widest row
DENSE_MAX_PADDING = 2.0  # ... and most slots per weight (see skin_layout)
GROUP = 4  # vertices the kernel blends at once (kernels.LANES): the layouts hold whole groups


def skin_layout(
    offsets: np.ndarray, joint: np.ndarray, weight: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The skinning kernel's (start, joint, weight), built once per mesh, every weight
    kept. Dense, (V', K) rows padded with zero weights on joint 0, where that costs
    little (K <= 8 influences, at most 2 slots per weight): one loop of K steps for 4
    vertices at once, no per-vertex bounds, a trip count the branch predictor learns.
    Otherwise CSR: the weights flat, ``start`` the offsets, one loop per vertex. V' is V
    rounded up to the kernel's groups of 4 vertices (padded rows and offsets weigh
    nothing). Measured on 100k vertices (bench_anim's mesh, counts drawn uniformly):
    1..4 weights (1.6 slots per weight) dense 78 M v/s, CSR 56; 1..8 (1.8 slots) dense
    62, CSR 50: a mispredicted loop exit per vertex costs more than the zero weights."""
    verts = len(offsets) - 1
    padded = -(-verts // GROUP) * GROUP
    counts = np.diff(offsets)
    most = int(counts.max(initial=0))
    if most <= DENSE_MAX_INFLUENCES and padded * most <= DENSE_MAX_PADDING * len(joint):
        slot = np.arange(len(joint)) - np.repeat(offsets[:-1], counts)
        rows = np.repeat(np.arange(verts), counts)
        dense_joint = np.zeros((padded, most), joint.dtype)
        dense_weight = np.zeros((padded, most), np.float32)
        dense_joint[rows, slot] = joint
        dense_weight[rows, slot] = weight
        return np.zeros(0, np.int64), dense_joint, dense_weight
    start = np.concatenate([offsets, np.full(padded - verts, offsets[-1])]).astype(np.int64)
    return start, joint, weight


_NO_TANGENTS = np.zeros((0, 4), np.float32)


def _unit(v: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(length > 0, length, 1.0)


def skin_gpu_form(
    positions: np.ndarray, normals: np.ndarray, skin_joints: np.ndarray, skin_weights: np.ndarray, palette: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The GPU skinning formula on the CPU (bind pose x palette, K influences).

    Used to check the shader and for tools without a GL context. ``palette`` is
    (J, 4, 4) = model matrix @ inverse bind.
    """
    mats = palette[skin_joints.astype(np.int64)]  # (V, K, 4, 4)
    blended = np.einsum("vk,vkij->vij", skin_weights, mats)  # (V, 4, 4)
    pos = np.einsum("vij,vj->vi", blended[:, :3, :3], positions) + blended[:, :3, 3]
    nrm = np.einsum("vij,vj->vi", blended[:, :3, :3], normals)
    length = np.linalg.norm(nrm, axis=-1, keepdims=True)
    return pos, nrm / np.where(length > 0, length, 1.0)
