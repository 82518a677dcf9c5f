"""CPU skinning: the sparse product equals the seed's per-vertex loop, on every model."""

from __future__ import annotations

import numpy as np
import pytest

from game.anim.animator import Animator
from game.anim.model import load_model
from game.anim.quat import qnormalize, qrot, transform_matrices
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


def test_batched_skinning():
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


def random_skin_case(seed: int, verts: int = 300, joints: int = 12, most: int = 9):
    """A mesh whose vertices have 1 to ``most`` weights (more than the GPU's 8, and
    shuffled weight order), a random pose, bind normals and tangents."""
    rng = np.random.default_rng(seed)
    count = rng.integers(1, most + 1, verts)
    nw = int(count.sum())
    order = rng.permutation(verts)  # the vertices' weight blocks stored out of vertex order
    start = np.empty(verts, np.int64)
    start[order] = np.concatenate([[0], np.cumsum(count[order])[:-1]])
    joint = rng.integers(0, joints, nw)
    bias = rng.random(nw) + 0.05
    sums = np.zeros(verts)
    for v in range(verts):
        sums[v] = bias[start[v] : start[v] + count[v]].sum()
    for v in range(verts):
        bias[start[v] : start[v] + count[v]] /= sums[v]
    wpos = rng.normal(size=(nw, 3))
    bind = transform_matrices(rng.normal(size=(joints, 3)), qnormalize(rng.normal(size=(joints, 4))))
    pose = transform_matrices(rng.normal(size=(joints, 3)), qnormalize(rng.normal(size=(joints, 4))))
    normals = qnormalize(rng.normal(size=(verts, 3)))
    tangents = np.concatenate([qnormalize(rng.normal(size=(verts, 3))), rng.choice([-1.0, 1.0], (verts, 1))], 1)
    skin = CpuSkin(
        start,
        count,
        joint,
        bias,
        wpos,
        None,
        joints,
        normals=normals,
        tangents=tangents,
        inverse_bind=np.linalg.inv(bind),
    )
    return skin, (start, count, joint, bias, wpos), pose.astype(np.float32), normals, tangents, np.linalg.inv(bind)


def test_skin_is_the_gpu_formula_with_every_weight():
    """skin(): the blended palette (biases normalized per vertex, all of them: up to 9
    here, where the GPU keeps 8) times the bind position, normal and tangent."""
    skin, (start, count, joint, bias, _), pose, normals, tangents, inv_bind = random_skin_case(5)
    pos, nrm, tan = skin.skin(pose)
    bind = skin.positions(np.linalg.inv(inv_bind))
    palette = pose.astype(np.float64) @ inv_bind
    for v in range(skin.num_verts):
        ws = range(start[v], start[v] + count[v])
        m = sum(bias[w] * palette[joint[w]] for w in ws) / sum(bias[w] for w in ws)
        n = m[:3, :3] @ normals[v]
        t = m[:3, :3] @ tangents[v, :3]
        np.testing.assert_allclose(pos[v], m[:3, :3] @ bind[v] + m[:3, 3], atol=2e-5)
        np.testing.assert_allclose(nrm[v], n / np.linalg.norm(n), atol=2e-6)
        np.testing.assert_allclose(tan[v, :3], t / np.linalg.norm(t), atol=2e-6)
        assert tan[v, 3] == tangents[v, 3]


def test_skin_positions_equal_the_exact_ones_when_weights_agree(real_packs):
    """On a real model (its MD5 weights agree on each bind position) the GPU formula and
    the exact MD5 one give the same positions."""
    model = load_model(real_packs["bob"])
    animator = Animator.from_model(model)
    animator.play(sorted(model.clips)[0], time=0.4)
    mats = animator.model_matrices()
    for mesh in model.meshes:
        if mesh.num_vertices:
            skin = CpuSkin.from_mesh(mesh, model.skeleton)
            exact = skin.positions(mats)
            diag = float(np.linalg.norm(exact.max(0) - exact.min(0)))
            assert np.abs(skin.skin(mats)[0] - exact).max() <= 1e-5 * diag


def test_skin_numpy_fallback_matches_the_kernels(monkeypatch):
    from game.anim import jit

    if jit.kernels() is None:
        pytest.skip("numba is not installed")
    skin, _, pose, *_ = random_skin_case(6)
    fast = skin.skin(pose)
    fast_parallel = skin.skin(pose, parallel=True)
    exact = skin.positions(pose)
    monkeypatch.setattr(jit, "kernels", lambda wait=True: None)
    slow = skin.skin(pose)
    np.testing.assert_allclose(skin.positions(pose), exact, atol=1e-12)
    for a, b, c in zip(fast, slow, fast_parallel, strict=True):
        np.testing.assert_allclose(a, b, atol=2e-6)
        np.testing.assert_array_equal(a, c)


def test_skin_without_tangents_and_without_bind_data():
    rng = np.random.default_rng(1)
    skin = CpuSkin([0, 1], [1, 1], [0, 0], [1.0, 1.0], rng.normal(size=(2, 3)), None, 1)
    with pytest.raises(ValueError, match="bind normals"):
        skin.skin(np.eye(4, dtype=np.float32)[None])
    skin = CpuSkin(
        [0, 1],
        [1, 1],
        [0, 0],
        [1.0, 1.0],
        rng.normal(size=(2, 3)),
        None,
        1,
        normals=np.array([[0, 0, 1.0], [0, 1.0, 0]]),
        inverse_bind=np.eye(4)[None],
    )
    pos, nrm, tan = skin.skin(np.eye(4, dtype=np.float32)[None])
    assert tan is None
    np.testing.assert_allclose(nrm, [[0, 0, 1], [0, 1, 0]])


def counts_case(name: str, verts: int, rng) -> np.ndarray:
    """Per-vertex weight counts: the layouts the kernel chooses between."""
    if name == "all 4":
        return np.full(verts, 4)
    if name == "1..8":
        return rng.integers(1, 9, verts)
    if name == "1..12":  # more than the GPU's 8: CSR
        return rng.integers(1, 13, verts)
    counts = np.ones(verts, np.int64)  # mostly 1, a few 8: padding would cost 8x, CSR
    counts[:: verts // 10] = 8
    return counts


COUNTS = {"all 4": 2, "1..8": 2, "1..12": 1, "mostly 1": 1}  # and the dense row width's ndim


@pytest.mark.parametrize("with_tangents", [True, False])
@pytest.mark.parametrize("name", sorted(COUNTS))
def test_skin_layouts_equal_the_gpu_formula(monkeypatch, name, with_tangents):
    """Dense and CSR layouts, vertex counts that are not whole 4-vertex groups or
    64-vertex blocks, one thread and parallel chunks (small, so many chunk edges): the
    blended palette times the bind data, every weight, to 1e-5 of skin_gpu_form in
    float64; parallel == one thread exactly; numpy fallback == kernels."""
    from game.anim import jit, skinning

    rng = np.random.default_rng(len(name) + 7 * with_tangents)
    verts, joints = 1003, 30
    count = counts_case(name, verts, rng)
    count[5] = 0  # a vertex without weights: zero position and normal, as the GPU gives
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    nw = int(count.sum())
    joint = rng.integers(0, joints, nw)
    bias = rng.random(nw) + 0.05
    bind = transform_matrices(rng.normal(size=(joints, 3)), qnormalize(rng.normal(size=(joints, 4))))
    pose = transform_matrices(rng.normal(size=(joints, 3)), qnormalize(rng.normal(size=(joints, 4))))
    normals = qnormalize(rng.normal(size=(verts, 3)))
    tangents = np.concatenate([qnormalize(rng.normal(size=(verts, 3))), rng.choice([-1.0, 1.0], (verts, 1))], 1)
    skin = CpuSkin(
        start,
        count,
        joint,
        bias,
        rng.normal(size=(nw, 3)),
        None,
        joints,
        normals=normals,
        tangents=tangents if with_tangents else None,
        inverse_bind=np.linalg.inv(bind),
    )
    assert skin.skin_layout[1].ndim == COUNTS[name]
    pose32 = pose.astype(np.float32)
    pos, nrm, tan = skin.skin(pose32)
    assert (tan is not None) == with_tangents
    # the GPU formula in float64 on the same (normalized, all) weights, padded to K slots
    most = int(count.max())
    dense_joint = np.zeros((verts, most), np.int64)
    dense_weight = np.zeros((verts, most))
    for v in range(verts):
        ws = slice(skin.offsets[v], skin.offsets[v + 1])
        dense_joint[v, : count[v]] = skin.joint[ws]
        dense_weight[v, : count[v]] = skin.weight32[ws]
    palette = pose32.astype(np.float64) @ skin.inverse_bind.astype(np.float64)
    bind_pos = skin.bind_positions.astype(np.float64)
    want_pos, want_nrm = skin_gpu_form(bind_pos, normals, dense_joint, dense_weight, palette)
    diag = float(np.linalg.norm(want_pos.max(0) - want_pos.min(0)))
    assert np.abs(pos - want_pos).max() <= 1e-5 * diag
    assert np.abs(nrm - want_nrm).max() <= 1e-5
    np.testing.assert_array_equal(pos[5], 0.0)
    np.testing.assert_array_equal(nrm[5], 0.0)
    if tan is not None:
        _, want_tan = skin_gpu_form(bind_pos, tangents[:, :3], dense_joint, dense_weight, palette)
        assert np.abs(tan[:, :3] - want_tan).max() <= 1e-5
        np.testing.assert_array_equal(tan[:, 3], tangents[:, 3].astype(np.float32))
    if jit.kernels() is None:
        return
    for chunk in (6, 64, 100):  # rounded up to 4-vertex groups by the kernel
        monkeypatch.setattr(skinning, "SKIN_CHUNK", chunk)
        for a, b in zip(skin.skin(pose32, parallel=True), (pos, nrm, tan), strict=True):
            np.testing.assert_array_equal(a, b)  # exact: None == None without tangents
    monkeypatch.setattr(jit, "kernels", lambda wait=True: None)
    slow = skin.skin(pose32)
    np.testing.assert_allclose(slow[0], pos, atol=2e-6 * diag)
    np.testing.assert_allclose(slow[1], nrm, atol=2e-6)
    if tan is not None:
        np.testing.assert_allclose(slow[2], tan, atol=2e-6)


def test_skin_layout_keeps_every_weight():
    """The dense rows hold each vertex's weights in order then zero-weight slots on joint
    0; the CSR form is the weights as given with offsets padded to whole 4-vertex groups."""
    from game.anim.skinning import skin_layout

    counts = np.array([2, 1, 3, 0, 1, 3, 3, 2, 3, 3, 2])  # 23 weights; 12 rows (3 groups of 4) x 3 slots
    offsets = np.concatenate([[0], np.cumsum(counts)])
    joint = np.arange(1, 24, dtype=np.uint16)
    weight = np.arange(1, 24, dtype=np.float32)
    start, dense_joint, dense_weight = skin_layout(offsets, joint, weight)
    assert start.shape == (0,)
    assert dense_joint.shape == dense_weight.shape == (12, 3)
    np.testing.assert_array_equal(dense_joint[:4], [[1, 2, 0], [3, 0, 0], [4, 5, 6], [0, 0, 0]])
    np.testing.assert_array_equal(dense_weight[:4], [[1, 2, 0], [3, 0, 0], [4, 5, 6], [0, 0, 0]])
    np.testing.assert_array_equal(np.sort(dense_joint[dense_weight > 0]), joint)
    assert not dense_weight[11:].any() and not dense_joint[11:].any()
    many = np.array([0, 9, 10, 11, 12, 13])  # one vertex of 9 weights: CSR
    start, flat_joint, flat_weight = skin_layout(many, np.zeros(13, np.uint16), np.ones(13, np.float32))
    np.testing.assert_array_equal(start, [0, 9, 10, 11, 12, 13, 13, 13, 13])
    assert flat_joint.shape == flat_weight.shape == (13,)
