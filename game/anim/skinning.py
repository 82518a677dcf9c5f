"""CPU skinning with every MD5 weight, exactly, as one sparse matrix product.

A vertex is sum over its weights of bias * (joint.pos + joint.q * weight.pos), which is
sum_w M_joint(w) @ [bias*weight.pos, bias] with M the joint's 3x4 model-space matrix.
The bracketed vectors never change, so they form a constant sparse matrix S of shape
(V, 4J); skinning a pose is S @ B where B (4J, 3) stacks the transposed joint matrices.
Many characters of one model are one product: B (4J, 3N). Per-vertex normals are the
area-weighted sum of face normals (the seed's way), also a constant sparse product.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


class CpuSkin:
    """Skinning data of one mesh, prepared once; call :meth:`positions` per pose."""

    def __init__(
        self,
        weight_start: np.ndarray,
        weight_count: np.ndarray,
        weight_joint: np.ndarray,
        weight_bias: np.ndarray,
        weight_pos: np.ndarray,
        triangles: np.ndarray,
        num_joints: int,
    ) -> None:
        start = np.asarray(weight_start, dtype=np.int64)
        count = np.asarray(weight_count, dtype=np.int64)
        num_verts = len(start)
        self.num_verts = num_verts
        self.num_joints = num_joints
        # one row per (vertex, weight): which weight it is
        rows = np.repeat(np.arange(num_verts), count)
        offsets = np.arange(len(rows)) - np.repeat(np.cumsum(count) - count, count)
        weights = np.repeat(start, count) + offsets
        joint = np.asarray(weight_joint, dtype=np.int64)[weights]
        bias = np.asarray(weight_bias, dtype=np.float64)[weights]
        wpos = np.asarray(weight_pos, dtype=np.float64)[weights]
        homo = np.concatenate([wpos * bias[:, None], bias[:, None]], axis=1)  # (nnz, 4)
        cols = joint[:, None] * 4 + np.arange(4)
        matrix = sp.csr_matrix((homo.ravel(), (np.repeat(rows, 4), cols.ravel())), shape=(num_verts, 4 * num_joints))
        matrix.sum_duplicates()
        self.matrix = matrix
        self.triangles = np.ascontiguousarray(triangles, dtype=np.int64)
        tri_count = len(self.triangles)
        if tri_count:
            self.incidence: sp.csr_matrix | None = sp.csr_matrix(
                (np.ones(3 * tri_count), (self.triangles.ravel(), np.repeat(np.arange(tri_count), 3))),
                shape=(num_verts, tri_count),
            )
        else:
            self.incidence = None

    @classmethod
    def from_pack_mesh(cls, arrays: dict, num_joints: int) -> CpuSkin:
        """From a model pack's ``mesh.i.*`` arrays (keys without the prefix)."""
        return cls(
            arrays["weight_start"],
            arrays["weight_count"],
            arrays["weight_joint"],
            arrays["weight_bias"],
            arrays["weight_pos"],
            arrays["triangles"],
            num_joints,
        )

    def positions(self, joint_matrices: np.ndarray) -> np.ndarray:
        """Skinned positions from model-space joint matrices.

        ``joint_matrices``: (J, 4, 4) or (J, 3, 4) -> (V, 3); or batched (N, J, ...) ->
        (N, V, 3).
        """
        mats = np.asarray(joint_matrices)[..., :3, :]
        batched = mats.ndim == 4
        if not batched:
            mats = mats[None]
        count = mats.shape[0]
        # B[4j + c, 3n + r] = M[n, j, r, c]
        stacked = mats.transpose(1, 3, 0, 2).reshape(4 * self.num_joints, 3 * count)
        out = self.matrix @ stacked
        out = out.reshape(self.num_verts, count, 3).transpose(1, 0, 2)
        return out if batched else out[0]

    def normals(self, positions: np.ndarray) -> np.ndarray:
        """Unit per-vertex normals: area-weighted sums of the faces around each vertex."""
        if self.incidence is None:
            return np.zeros_like(positions)
        tri = self.triangles
        a, b, c = positions[..., tri[:, 0], :], positions[..., tri[:, 1], :], positions[..., tri[:, 2], :]
        face = np.cross(b - a, c - a)  # length = 2 * area: area weighting for free
        if face.ndim == 2:
            summed: np.ndarray = self.incidence @ face
        else:
            n = face.shape[0]
            summed = self.incidence @ face.transpose(1, 0, 2).reshape(len(tri), 3 * n)
            summed = summed.reshape(self.num_verts, n, 3).transpose(1, 0, 2)
        length = np.linalg.norm(summed, axis=-1, keepdims=True)
        return summed / np.where(length > 0, length, 1.0)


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
