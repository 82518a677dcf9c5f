"""Priority blending, vectorized over joints and batched over characters.

The seed's algorithm: running animations sorted by priority (ties: the later-started
on top); the lowest sets every joint; each higher one overrides only its prioritized
joints. A fade weight w in [0, 1] blends an override in (lerp / shortest-path slerp)
instead of replacing outright. Then the hierarchy is composed into model space.

:class:`ClipBank` stacks every clip of a model into one array so that a single gather
samples any mix of clips for any number of characters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from game.anim.clip import Clip, frame_coords
from game.anim.quat import slerp
from game.anim.skeleton import Skeleton, compose_matrices


@dataclass
class ClipBank:
    """All clips of one model, concatenated: (total_frames, J, 3/4) plus per-clip data."""

    names: list[str]
    pos: np.ndarray
    quat: np.ndarray
    offset: np.ndarray  # (C,) first frame of each clip in the stack
    frames: np.ndarray  # (C,)
    rate: np.ndarray  # (C,)
    loop: np.ndarray  # (C,) bool
    priority: np.ndarray  # (C,)
    mask: np.ndarray  # (C, J) bool prioritized joints
    tracks: np.ndarray | None = None  # (total_frames * J, 7): pos and quat side by side, flat

    def __post_init__(self) -> None:
        if self.tracks is None:
            both = np.concatenate([self.pos, self.quat], axis=-1).astype(np.float32)
            self.tracks = both.reshape(-1, 7)

    @classmethod
    def from_clips(cls, clips: list[Clip]) -> ClipBank:
        if not clips:
            raise ValueError("a clip bank needs at least one clip")
        frames = np.array([c.num_frames for c in clips], dtype=np.int64)
        return cls(
            names=[c.name for c in clips],
            pos=np.concatenate([np.asarray(c.pos, dtype=np.float32) for c in clips]),
            quat=np.concatenate([np.asarray(c.quat, dtype=np.float32) for c in clips]),
            offset=np.concatenate([[0], np.cumsum(frames)[:-1]]).astype(np.int64),
            frames=frames,
            rate=np.array([c.frame_rate for c in clips], dtype=np.float64),
            loop=np.array([c.loop for c in clips], dtype=bool),
            priority=np.array([c.priority for c in clips], dtype=np.int64),
            mask=np.stack([np.asarray(c.prioritized, dtype=bool) for c in clips]),
        )

    def index(self, name: str) -> int:
        return self.names.index(name)


def sample_layers(
    bank: ClipBank, clip: np.ndarray, time: np.ndarray, loop: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Sample clip[i] at time[i] for every layer at once: (..., J, 3), (..., J, 4)."""
    clip = np.asarray(clip, dtype=np.int64)
    loops = bank.loop[clip] if loop is None else loop
    f0, f1, alpha = frame_coords(time, bank.rate[clip], bank.frames[clip], loops)
    g0 = bank.offset[clip] + f0
    g1 = bank.offset[clip] + f1
    p0, p1 = bank.pos[g0], bank.pos[g1]
    a = alpha[..., None, None].astype(np.float32)
    pos = p0 + a * (p1 - p0)
    quat = slerp(bank.quat[g0], bank.quat[g1], a[..., 0])
    return pos, quat


def blend_layers(
    pos: np.ndarray, quat: np.ndarray, masks: np.ndarray, weights: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Blend sampled layers (N, L, J, .) ordered bottom to top.

    Layer 0 sets every joint; layer l > 0 overrides the joints in masks[:, l] by
    weights[:, l] (0 leaves the result alone, 1 replaces it). Padding layers have
    weight 0.
    """
    out_pos = pos[:, 0].copy()
    out_quat = quat[:, 0].copy()
    for layer in range(1, pos.shape[1]):
        w = masks[:, layer] * weights[:, layer, None].astype(np.float32)  # (N, J)
        full = w >= 1.0
        np.copyto(out_pos, pos[:, layer], where=full[..., None])
        np.copyto(out_quat, quat[:, layer], where=full[..., None])
        partial = np.nonzero((w > 0.0) & ~full)
        if partial[0].size:
            wp = w[partial][:, None]
            out_pos[partial] += wp * (pos[:, layer][partial] - out_pos[partial])
            out_quat[partial] = slerp(out_quat[partial], quat[:, layer][partial], wp[:, 0])
    return out_pos, out_quat


def sample_blended(
    bank: ClipBank, clip: np.ndarray, time: np.ndarray, weight: np.ndarray, loop: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The blended local pose (N, J, 3/4) of N characters, sampling only what shows.

    Same result as :func:`sample_layers` then :func:`blend_layers`, but each joint is
    sampled from the topmost layer that fully sets it (the seed's override rule), and
    only fading layers above that are sampled and blended in: a three-layer mix costs
    about one layer of sampling instead of three.
    """
    clip = np.asarray(clip, dtype=np.int64)
    weight = np.asarray(weight, dtype=np.float64)
    count, layers = clip.shape
    joints = bank.mask.shape[1]
    loops = bank.loop[clip] if loop is None else loop
    f0, f1, alpha = frame_coords(time, bank.rate[clip], bank.frames[clip], loops)
    g0 = bank.offset[clip] + f0  # (N, L) rows of the stacked tracks
    g1 = bank.offset[clip] + f1
    masks = bank.mask[clip]  # (N, L, J)
    full = masks & (weight[..., None] >= 1.0)
    full[:, 0] = True  # the lowest layer sets every joint
    top = layers - 1 - np.argmax(full[:, ::-1], axis=1)  # (N, J): the layer each joint shows
    rows = np.arange(count)[:, None]
    cols = np.arange(joints)[None, :]
    pos, quat = _sample_at(bank, g0[rows, top], g1[rows, top], alpha[rows, top], cols)
    partial = masks & ((weight > 0.0) & (weight < 1.0))[..., None]
    for layer in range(1, layers):
        fading = partial[:, layer] & (layer > top)  # a fade above the shown layer
        if not fading.any():
            continue
        n, j = np.nonzero(fading)
        p, q = _sample_at(bank, g0[n, layer], g1[n, layer], alpha[n, layer], j)
        w = weight[n, layer].astype(np.float32)
        pos[n, j] += w[:, None] * (p - pos[n, j])
        quat[n, j] = slerp(quat[n, j], q, w)
    return pos, quat


def _sample_at(
    bank: ClipBank, g0: np.ndarray, g1: np.ndarray, alpha: np.ndarray, joint: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Interpolated local pose of ``joint`` between stacked frames g0 and g1."""
    joints = bank.mask.shape[1]
    assert bank.tracks is not None  # __post_init__ fills it
    k0 = bank.tracks[g0 * joints + joint]  # one flat gather: pos and quat together
    k1 = bank.tracks[g1 * joints + joint]
    a = alpha.astype(np.float32)[..., None]
    pos = k0[..., :3] + a * (k1[..., :3] - k0[..., :3])
    return pos, slerp(k0[..., 3:], k1[..., 3:], a)


def evaluate_batch(
    bank: ClipBank,
    skeleton: Skeleton,
    clip: np.ndarray,
    time: np.ndarray,
    weight: np.ndarray,
    loop: np.ndarray | None = None,
) -> np.ndarray:
    """Sample + blend + compose for N characters with L layers each, sorted bottom up.

    ``clip``, ``time``, ``weight``: (N, L). Returns model-space joint matrices
    (N, J, 4, 4), float32.
    """
    local_pos, local_quat = sample_blended(bank, clip, time, weight, loop)
    return compose_matrices(skeleton.parents, skeleton.levels, local_pos, local_quat)
