"""Quaternion maths: property tests against rotation matrices and the slerp rules."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from game.anim.quat import matrix_to_quat, qconj, qmul, qnormalize, qrot, quat_to_matrix, slerp, transform_matrices

finite = st.floats(-1.0, 1.0, allow_nan=False)
quats = arrays(np.float64, (4,), elements=finite).filter(lambda q: np.linalg.norm(q) > 0.1).map(qnormalize)
vectors = arrays(np.float64, (3,), elements=st.floats(-10, 10, allow_nan=False))
unit = st.floats(0.0, 1.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(quats, quats, vectors)
def test_product_composes_rotations(a, b, v):
    np.testing.assert_allclose(qrot(qmul(a, b), v), qrot(a, qrot(b, v)), atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(quats, quats, quats)
def test_product_is_associative(a, b, c):
    np.testing.assert_allclose(qmul(qmul(a, b), c), qmul(a, qmul(b, c)), atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(quats, vectors)
def test_rotation_matches_matrix_and_keeps_length(q, v):
    np.testing.assert_allclose(qrot(q, v), quat_to_matrix(q) @ v, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(qrot(q, v)), np.linalg.norm(v), atol=1e-9)
    np.testing.assert_allclose(qrot(qconj(q), qrot(q, v)), v, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(quats)
def test_matrix_round_trip_up_to_sign(q):
    back = matrix_to_quat(quat_to_matrix(q))
    assert min(np.abs(back - q).max(), np.abs(back + q).max()) < 1e-9


@settings(max_examples=200, deadline=None)
@given(quats, quats, unit)
def test_slerp_endpoints_norm_and_shortest_path(a, b, t):
    out = slerp(a, b, t)
    np.testing.assert_allclose(np.linalg.norm(out), 1.0, atol=1e-9)
    start, end = slerp(a, b, 0.0), slerp(a, b, 1.0)
    np.testing.assert_allclose(start, a, atol=1e-9)
    assert min(np.abs(end - b).max(), np.abs(end + b).max()) < 1e-9
    # same rotation whichever sign b has: shortest path (ambiguous only at 180 degrees)
    if abs(float(a @ b)) > 1e-6:
        other = slerp(a, -b, t)
        assert min(np.abs(other - out).max(), np.abs(other + out).max()) < 1e-9
    # constant angular speed: the angle to a grows linearly with t
    assert abs(rotation_angle(a, out) - t * rotation_angle(a, b)) < 1e-6


def rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    """The angle of the rotation taking a to b, accurate for tiny angles too (atan2)."""
    d = qmul(qconj(a), b)
    return 2.0 * float(np.arctan2(np.linalg.norm(d[:3]), abs(d[3])))


def test_slerp_broadcasts_over_joints():
    rng = np.random.default_rng(0)
    a = qnormalize(rng.normal(size=(5, 7, 4)))
    b = qnormalize(rng.normal(size=(5, 7, 4)))
    t = rng.random((5, 1))
    out = slerp(a, b, t)
    for i in range(5):
        for j in range(7):
            np.testing.assert_allclose(out[i, j], slerp(a[i, j], b[i, j], t[i, 0]), atol=1e-12)


def test_transform_matrices():
    q = qnormalize(np.array([0.1, 0.2, 0.3, 0.9]))
    m = transform_matrices(np.array([1.0, 2.0, 3.0]), q)
    v = np.array([0.5, -1.0, 2.0])
    np.testing.assert_allclose((m @ np.append(v, 1.0))[:3], qrot(q, v) + [1, 2, 3], atol=1e-12)
