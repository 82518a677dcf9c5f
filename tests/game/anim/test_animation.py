"""Sampling, the seed's priority blending, fades, and the batched path."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from game.anim.animator import Animator, evaluate_animators
from game.anim.blend import ClipBank
from game.anim.clip import Clip
from game.anim.quat import qnormalize, slerp, transform_matrices
from game.anim.skeleton import Skeleton, compose, compose_matrices, to_local

J = 5
PARENTS = np.array([-1, 0, 1, 1, 3])


def make_skeleton() -> Skeleton:
    return Skeleton(
        [f"j{i}" for i in range(J)],
        PARENTS,
        np.zeros((J, 3), np.float32),
        np.tile(np.array([0, 0, 0, 1], np.float32), (J, 1)),
        np.tile(np.eye(4, dtype=np.float32), (J, 1, 1)),
    )


def make_clip(name, seed, frames=5, rate=10.0, **kw) -> Clip:
    rng = np.random.default_rng(seed)
    pos = rng.normal(size=(frames, J, 3)).astype(np.float32)
    quat = qnormalize(rng.normal(size=(frames, J, 4))).astype(np.float32)
    return Clip(name, rate, pos, quat, **kw)


def local_of(animator: Animator):
    mats = animator.model_matrices()
    from game.anim.quat import matrix_to_quat

    return to_local(PARENTS, mats[:, :3, 3], matrix_to_quat(mats[:, :3, :3]))


def test_loop_wraps_like_doom():
    clip = make_clip("walk", 1, frames=5, rate=10.0)  # cycle 0.4 s
    assert clip.duration == pytest.approx(0.4)
    f0, _, a = clip.frame_coords(0.4)  # last frame is the first again
    assert (f0, a) == (0, 0.0)
    f0, f1, a = clip.frame_coords(0.45)
    assert (f0, f1) == (0, 1) and a == pytest.approx(0.5)
    f0, f1, a = clip.frame_coords(0.39)
    assert (f0, f1) == (3, 4) and a == pytest.approx(0.9)


def test_one_shot_holds_last_frame():
    clip = make_clip("fire", 1, frames=5, loop=False)
    assert clip.frame_coords(10.0) == (4, 4, 0.0)
    pos, quat = clip.sample(10.0)
    np.testing.assert_allclose(pos, clip.pos[4])


@settings(max_examples=50, deadline=None)
@given(st.floats(0, 3, allow_nan=False))
def test_sampling_interpolates_between_neighbours(t):
    clip = make_clip("walk", 2)
    f0, f1, a = clip.frame_coords(t)
    pos, quat = clip.sample(t)
    np.testing.assert_allclose(pos, clip.pos[f0] + a * (clip.pos[f1] - clip.pos[f0]), atol=1e-5)
    np.testing.assert_allclose(
        quat, slerp(clip.quat[f0].astype(np.float64), clip.quat[f1].astype(np.float64), a), atol=1e-5
    )


def test_priority_blend_lowest_sets_all_higher_only_prioritized():
    mask = np.array([False, False, True, False, False])
    run = make_clip("run", 1, priority=0)
    fire = make_clip("fire", 2, priority=3, prioritized=mask, loop=False)
    sk = make_skeleton()
    anim = Animator(sk, [run, fire])
    anim.play("fire", time=0.1)
    anim.play("run", time=0.2)  # started later but lower priority: stays below
    lp, lq = local_of(anim)
    run_p, run_q = run.sample(0.2)
    fire_p, fire_q = fire.sample(0.1)
    np.testing.assert_allclose(lp[~mask], run_p[~mask], atol=1e-4)
    np.testing.assert_allclose(lp[mask], fire_p[mask], atol=1e-4)


def test_ties_put_later_started_on_top():
    a = make_clip("a", 1, priority=1)
    b = make_clip("b", 2, priority=1)
    anim = Animator(make_skeleton(), [a, b])
    anim.play("a")
    anim.play("b")
    assert [i.name for i in anim.layers()] == ["a", "b"]
    lp, _ = local_of(anim)
    np.testing.assert_allclose(lp, b.sample(0.0)[0], atol=1e-4)
    anim.play("a")  # restarting puts it on top again
    assert [i.name for i in anim.layers()] == ["b", "a"]


def test_one_shot_stops_and_leaves_running_set():
    run = make_clip("run", 1)
    fire = make_clip("fire", 2, priority=3, loop=False)
    anim = Animator(make_skeleton(), [run, fire])
    anim.play("run")
    anim.play("fire")
    anim.advance(0.3)
    assert anim.is_playing("fire")
    anim.advance(0.2)  # past its 0.4 s
    assert not anim.is_playing("fire") and anim.is_playing("run")
    anim.advance(10.0)
    assert anim.is_playing("run")  # loops forever


def test_fade_in_and_out_weights():
    mask = np.ones(J, bool)
    base = make_clip("base", 1)
    over = make_clip("over", 2, priority=2, fade=0.2, prioritized=mask)
    anim = Animator(make_skeleton(), [base, over])
    anim.play("base")
    inst = anim.play("over")
    assert inst.weight() == 0.0
    anim.advance(0.1)
    assert inst.weight() == pytest.approx(0.5)
    lp, _ = local_of(anim)
    bp, op = base.sample(0.1)[0], over.sample(0.1)[0]
    np.testing.assert_allclose(lp[0], bp[0] + 0.5 * (op[0] - bp[0]), atol=1e-4)
    anim.advance(0.2)
    assert inst.weight() == 1.0
    anim.stop("over")
    assert anim.instance("over") is not None and not anim.is_playing("over")
    anim.advance(0.05)
    assert inst.weight() == pytest.approx(0.75)
    anim.advance(0.2)
    assert anim.instance("over") is None


def test_batched_equals_single():
    sk = make_skeleton()
    clips = [
        make_clip("a", 1),
        make_clip("b", 2, priority=2, prioritized=np.array([0, 1, 1, 0, 0], bool)),
        make_clip("c", 3, priority=4, fade=0.3, prioritized=np.array([0, 0, 0, 1, 1], bool)),
    ]
    bank = ClipBank.from_clips(clips)
    animators = []
    for k in range(7):
        a = Animator(sk, clips, bank)
        a.play("a", time=0.05 * k)
        if k % 2:
            a.play("b", time=0.1 * k)
        if k % 3 == 0:
            a.play("c", time=0.0)
            a.advance(0.02 * k)
        animators.append(a)
    animators.append(Animator(sk, clips, bank))  # idle: bind pose
    batched = evaluate_animators(animators)
    for a, mats in zip(animators, batched, strict=False):
        np.testing.assert_allclose(mats, a.model_matrices(), atol=1e-5)


def test_compose_matrices_agrees_with_quaternions():
    rng = np.random.default_rng(4)
    parents = np.array([-1, 0, 0, 2, 3, -1, 5])
    from game.anim.skeleton import depth_levels

    levels = depth_levels(parents)
    lp = rng.normal(size=(3, 7, 3))
    lq = qnormalize(rng.normal(size=(3, 7, 4)))
    p, q = compose(parents, levels, lp, lq)
    m = compose_matrices(parents, levels, lp, lq)
    np.testing.assert_allclose(m, transform_matrices(p, q), atol=1e-12)
    back_p, back_q = to_local(parents, p, q)
    np.testing.assert_allclose(back_p, lp, atol=1e-12)


def test_unknown_animation_is_a_clear_error():
    anim = Animator(make_skeleton(), [make_clip("a", 1)])
    with pytest.raises(KeyError, match="no animation 'zzz'"):
        anim.play("zzz")


def test_sparse_sampling_equals_sample_then_blend():
    """sample_blended (samples only what shows) == sampling every layer, then blending."""
    from game.anim.blend import blend_layers, sample_blended, sample_layers

    rng = np.random.default_rng(9)
    clips = [
        make_clip(f"c{k}", k, frames=6 + k, priority=k, prioritized=rng.random(J) < 0.6, loop=bool(k % 2))
        for k in range(4)
    ]
    bank = ClipBank.from_clips(clips)
    n, layers = 40, 4
    clip = np.stack([rng.permutation(4)[:layers] for _ in range(n)])
    time = rng.random((n, layers)) * 2
    weight = rng.choice([0.0, 0.3, 1.0, 1.0, 0.8], size=(n, layers))
    pos, quat = sample_layers(bank, clip, time)
    want_p, want_q = blend_layers(pos, quat, bank.mask[clip], weight)
    got_p, got_q = sample_blended(bank, clip, time, weight)
    np.testing.assert_allclose(got_p, want_p, atol=1e-5)
    same_sign = np.where(np.einsum("...i,...i->...", got_q, want_q)[..., None] < 0, -got_q, got_q)
    np.testing.assert_allclose(same_sign, want_q, atol=1e-5)
