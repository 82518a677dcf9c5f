import numpy as np
import pytest

from game.render import primitives
from game.render.gpu_skinning import gpu_skin

pytestmark = pytest.mark.gl


def random_rotations(rng, n):
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    x, y, z, w = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        1,
    )


def cpu_reference(positions, normals, joints, weights, palette):
    m = np.einsum("vk,vkij->vij", weights.astype(np.float64), palette.astype(np.float64)[joints])
    p = np.einsum("vij,vj->vi", m[:, :3, :3], positions) + m[:, :3, 3]
    n = np.einsum("vij,vj->vi", m[:, :3, :3], normals)
    return p, n / np.linalg.norm(n, axis=1, keepdims=True)


@pytest.mark.parametrize("k", [4, 8])
def test_gpu_matches_cpu_with_300_joints(ctx, k):
    rng = np.random.default_rng(k)
    v, j = 3000, 300
    positions = rng.normal(size=(v, 3)).astype(np.float32)
    normals = rng.normal(size=(v, 3))
    normals = (normals / np.linalg.norm(normals, axis=1, keepdims=True)).astype(np.float32)
    joints = rng.integers(0, j, size=(v, k)).astype(np.uint16)
    joints[0] = j - 1  # the last joint is reachable (palette holds >= 256)
    weights = rng.random((v, k)).astype(np.float32)
    weights /= weights.sum(axis=1, keepdims=True)
    palette = np.tile(np.eye(4, dtype=np.float32), (j, 1, 1))
    palette[:, :3, :3] = random_rotations(rng, j)
    palette[:, :3, 3] = rng.normal(size=(j, 3))
    gp, gn = gpu_skin(ctx, positions, normals, None, joints, weights, palette)
    cp, cn = cpu_reference(positions, normals, joints, weights, palette)
    diag = np.linalg.norm(cp.max(0) - cp.min(0))
    assert np.abs(gp - cp).max() <= 1e-5 * diag
    assert np.abs(gn - cn).max() <= 1e-5


@pytest.mark.parametrize("k", [4, 8])
def test_cpu_skin_equals_gpu_skin(ctx, k):
    """game.anim.skinning.CpuSkin (numba kernel, or numpy) == the shader, to 1e-5: with an
    identity inverse bind the model matrices are the palette and each weight's position
    is the bind position."""
    from game.anim.skinning import CpuSkin

    rng = np.random.default_rng(10 + k)
    v, j = 2000, 40
    positions = rng.normal(size=(v, 3)).astype(np.float32)
    normals = rng.normal(size=(v, 3))
    normals = (normals / np.linalg.norm(normals, axis=1, keepdims=True)).astype(np.float32)
    tangents = np.concatenate([rng.normal(size=(v, 3)), np.ones((v, 1))], 1).astype(np.float32)
    tangents[:, :3] /= np.linalg.norm(tangents[:, :3], axis=1, keepdims=True)
    joints = rng.integers(0, j, size=(v, k)).astype(np.uint16)
    weights = rng.random((v, k)).astype(np.float32)
    weights /= weights.sum(axis=1, keepdims=True)
    palette = np.tile(np.eye(4, dtype=np.float32), (j, 1, 1))
    palette[:, :3, :3] = random_rotations(rng, j)
    palette[:, :3, 3] = rng.normal(size=(j, 3))
    gp, gn = gpu_skin(ctx, positions, normals, tangents, joints, weights, palette)
    skin = CpuSkin(
        np.arange(v) * k,
        np.full(v, k),
        joints.ravel(),
        weights.ravel(),
        np.repeat(positions, k, axis=0),
        None,
        j,
        normals=normals,
        tangents=tangents,
        inverse_bind=np.tile(np.eye(4, dtype=np.float32), (j, 1, 1)),
    )
    cp, cn, ct = skin.skin(palette)
    diag = np.linalg.norm(cp.max(0) - cp.min(0))
    assert np.abs(gp - cp).max() <= 1e-5 * diag
    assert np.abs(gn - cn).max() <= 1e-5
    _, want_t = cpu_reference(positions, tangents[:, :3], joints, weights, palette)
    assert np.abs(ct[:, :3] - want_t).max() <= 1e-5


def test_skinned_tube_pose(ctx):
    tube = primitives.skinned_tube(joints=5, influences=4)
    pose = primitives.bend_pose(tube["bind"], tube["parents"], 15.0)
    palette = pose @ tube["inverse_bind"]
    gp, gn = gpu_skin(
        ctx, tube["positions"], tube["normals"], tube["tangents"], tube["skin_joints"], tube["skin_weights"], palette
    )
    cp, _ = cpu_reference(tube["positions"], tube["normals"], tube["skin_joints"], tube["skin_weights"], palette)
    assert np.abs(gp - cp).max() < 1e-5
    assert gp[:, 0].min() < -0.5  # the bend really moved the tip sideways


def test_bind_pose_is_identity(ctx):
    tube = primitives.skinned_tube(joints=3, influences=4)
    palette = tube["bind"] @ tube["inverse_bind"]
    gp, gn = gpu_skin(ctx, tube["positions"], tube["normals"], None, tube["skin_joints"], tube["skin_weights"], palette)
    assert np.abs(gp - tube["positions"]).max() < 1e-5
    assert np.abs(gn - tube["normals"]).max() < 1e-5


def test_bad_palette_is_one_clear_error(ctx):
    tube = primitives.skinned_tube(joints=3)
    with pytest.raises(ValueError, match="out of range for a 2-joint palette"):
        gpu_skin(
            ctx,
            tube["positions"],
            tube["normals"],
            None,
            tube["skin_joints"],
            tube["skin_weights"],
            np.tile(np.eye(4), (2, 1, 1)),
        )
    with pytest.raises(ValueError, match=r"palette must be \(J, 4, 4\)"):
        gpu_skin(ctx, tube["positions"], tube["normals"], None, tube["skin_joints"], tube["skin_weights"], np.eye(4))
