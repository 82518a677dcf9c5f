"""CPU skinning: the sparse product equals the seed's per-vertex loop, on every model."""

from __future__ import annotations

import numpy as np
import pytest

from game.anim.animator import Animator
from game.anim.model import load_model
from game.anim.quat import qrot, transform_matrices
from game.anim.skinning import CpuSkin, skin_gpu_form
from tests.conftest import REAL_MODELS


def loop_skin(mesh, pos, quat):
    """The seed's loop: for every vertex, for every weight, joint.pos + joint.q * weight."""
    w = mesh.weights
    out = np.zeros((mesh.num_vertices, 3))
    for v in range(mesh.num_vertices):
        for k in range(int(w["weight_start"][v]), int(w["weight_start"][v] + w["weight_count"][v])):
            j = int(w["weight_joint"][k])
            out[v] += float(w["weight_bias"][k]) * (
                pos[j] + qrot(quat[j].astype(np.float64), w["weight_pos"][k].astype(np.float64))
            )
    return out


@pytest.mark.parametrize("name", REAL_MODELS)
def test_sparse_skin_equals_loop_and_gpu_form(real_packs, name):
    model = load_model(real_packs[name])
    animator = Animator.from_model(model)
    if model.clips:
        first = sorted(model.clips)[0]
        animator.play(first, time=model.clips[first].duration * 0.37)
    pos, quat = animator.model_pose()
    mats = transform_matrices(pos.astype(np.float64), quat.astype(np.float64))
    palette = mats @ model.skeleton.inverse_bind.astype(np.float64)
    diag = float(np.linalg.norm(model.bounds[1] - model.bounds[0]))
    for mesh in model.meshes[:3]:
        if mesh.num_vertices == 0:
            continue
        skin = CpuSkin.from_pack_mesh({**mesh.weights, "triangles": mesh.triangles}, model.skeleton.num_joints)
        fast = skin.positions(mats)
        subset = slice(0, min(mesh.num_vertices, 150))
        want = loop_skin(mesh, pos.astype(np.float64), quat)[subset]
        np.testing.assert_allclose(fast[subset], want, atol=1e-5 * diag)
        gpu_pos, _ = skin_gpu_form(
            mesh.positions.astype(np.float64), mesh.normals, mesh.skin_joints, mesh.skin_weights, palette
        )
        np.testing.assert_allclose(gpu_pos, fast, atol=1e-4 * diag)


def test_batched_skinning_and_normals():
    rng = np.random.default_rng(2)
    verts, joints = 40, 4
    count = rng.integers(1, 4, verts)
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    nw = int(count.sum())
    tris = np.array([[i, i + 1, i + 2] for i in range(verts - 2)])
    skin = CpuSkin(start, count, rng.integers(0, joints, nw), rng.random(nw), rng.normal(size=(nw, 3)), tris, joints)
    mats = np.tile(np.eye(4), (3, joints, 1, 1))
    mats[..., :3, 3] = rng.normal(size=(3, joints, 3))
    batched = skin.positions(mats)
    for n in range(3):
        np.testing.assert_allclose(batched[n], skin.positions(mats[n]), atol=1e-12)
    from tools.asset_compiler.tangents import vertex_normals

    normals = skin.normals(batched)
    for n in range(3):
        np.testing.assert_allclose(normals[n], vertex_normals(batched[n], tris), atol=1e-9)
