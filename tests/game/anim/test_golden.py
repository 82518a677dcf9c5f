"""The animation and skinning results equal those of the numpy code of commit 869aa92
(recorded in golden/anim_869aa92.npz by anim_cases.py) to 1e-6, on every path: the
JIT kernels, and the numpy fallback used where numba is missing or still loading.

One exception, measured: on the two synthetic 60-joint rigs (hierarchies 9 and 11 deep)
the recorded float32 outputs are themselves 1.4e-6 and 1.7e-6 away from the same
computation in float64, from rounding in their chains of float32 matrix products. The
kernels compute in float64 (3e-7 from it, the float32 rounding of alphas, weights and
the output); no reimplementation can get nearer to a rounding error than its size, so
those two compare to 2.5e-6. The real models (8 deep) and the small rigs hold 1e-6.
"""

from __future__ import annotations

import numpy as np
import pytest

from game.anim import jit
from game.anim.animator import evaluate_animators
from game.anim.blend import ClipBank, evaluate_batch
from game.anim.skinning import CpuSkin
from tests.game.anim import anim_cases

TOL = 1e-6
DEEP_TOL = {"random60": 2.5e-6, "humanoid60": 2.5e-6}  # see the module docstring


@pytest.fixture(scope="module")
def golden() -> dict[str, np.ndarray]:
    with np.load(anim_cases.GOLDEN) as data:
        return dict(data)


@pytest.fixture(params=["jit", "numpy"])
def path(request, monkeypatch):
    """Run the test once on the kernels and once on the numpy fallback."""
    if request.param == "jit":
        if jit.kernels() is None:
            pytest.skip("numba is not installed")
    else:
        monkeypatch.setattr(jit, "kernels", lambda wait=True: None)
    return request.param


def close(got: np.ndarray, want: np.ndarray, tol: float = TOL) -> None:
    assert got.shape == want.shape and got.dtype == want.dtype
    np.testing.assert_allclose(got, want, rtol=0, atol=tol)


@pytest.mark.parametrize("rig", list(anim_cases.RIGS))
def test_random_rigs_match_today(golden, path, rig):
    seed, joints, humanoid = anim_cases.RIGS[rig]
    skeleton, clips = anim_cases.random_rig(seed, joints, humanoid)
    bank = ClipBank.from_clips(clips)
    clip, time, weight, loop = anim_cases.batch_inputs(seed + 100, len(clips))
    tol = DEEP_TOL.get(rig, TOL) if path == "jit" else 0.0  # the numpy path is today's code
    close(evaluate_batch(bank, skeleton, clip, time, weight, loop), golden[f"{rig}.batch"], tol)
    close(evaluate_batch(bank, skeleton, clip, time, weight), golden[f"{rig}.batch_clip_loop"], tol)
    animators = anim_cases.scripted_animators(skeleton, clips, seed + 200)
    close(np.stack([a.model_matrices() for a in animators]), golden[f"{rig}.animators_one"], tol)
    close(evaluate_animators(animators), golden[f"{rig}.animators_batched"], tol)


@pytest.mark.parametrize("name", anim_cases.REAL_NAMES)
def test_real_models_match_today(golden, path, name):
    skeleton, clips = anim_cases.real_rig(golden, name)
    animators = anim_cases.real_poses(skeleton, clips)
    close(np.stack([a.model_matrices() for a in animators]), golden[f"{name}.poses_one"])
    close(evaluate_animators(animators), golden[f"{name}.poses_batched"])


@pytest.mark.parametrize("name", anim_cases.REAL_NAMES)
def test_real_skinned_positions_match_today(golden, path, name):
    poses = golden[f"{name}.poses_one"]
    picked = poses[[0, len(poses) // 2, -1]]
    for mesh in anim_cases.skin_case(golden, name):
        skin = CpuSkin(
            mesh["weight_start"],
            mesh["weight_count"],
            mesh["weight_joint"],
            mesh["weight_bias"],
            mesh["weight_pos"],
            np.zeros((0, 3), np.int64),
            len(golden[f"{name}.parents"]),
        )
        got = np.stack([skin.positions(m) for m in picked]).astype(np.float32)
        np.testing.assert_allclose(got, mesh["positions"], rtol=0, atol=TOL)
        np.testing.assert_allclose(skin.positions(picked).astype(np.float32), mesh["positions"], rtol=0, atol=TOL)
