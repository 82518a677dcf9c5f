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
    offset: np.ndarray       # (C,) first frame of each clip in the stack
    frames: np.ndarray       # (C,)
    rate: np.ndarray         # (C,)
    loop: np.ndarray         # (C,) bool
    priority: np.ndarray     # (C,)
    mask: np.ndarray         # (C, J) bool prioritized joints

    @classmethod
    def from_clips(cls, clips: list[Clip]) -> "ClipBank":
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


def sample_layers(bank: ClipBank, clip: np.ndarray, time: np.ndarray,
                  loop: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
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


def blend_layers(pos: np.ndarray, quat: np.ndarray, masks: np.ndarray, weights: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Blend sampled layers (N, L, J, .) ordered bottom to top.

    Layer 0 sets every joint; layer l > 0 overrides the joints in masks[:, l] by
    weights[:, l] (0 leaves the result alone, 1 replaces it). Padding layers have
    weight 0.
    """
    out_pos = pos[:, 0].copy()
    out_quat = quat[:, 0].copy()
    for layer in range(1, pos.shape[1]):
        w = masks[:, layer] * weights[:, layer, None].astype(np.float32)   # (N, J)
        full = w >= 1.0
        np.copyto(out_pos, pos[:, layer], where=full[..., None])
        np.copyto(out_quat, quat[:, layer], where=full[..., None])
        partial = np.nonzero((w > 0.0) & ~full)
        if partial[0].size:
            wp = w[partial][:, None]
            out_pos[partial] += wp * (pos[:, layer][partial] - out_pos[partial])
            out_quat[partial] = slerp(out_quat[partial], quat[:, layer][partial], wp[:, 0])
    return out_pos, out_quat


def evaluate_batch(bank: ClipBank, skeleton: Skeleton, clip: np.ndarray, time: np.ndarray,
                   weight: np.ndarray, loop: np.ndarray | None = None) -> np.ndarray:
    """Sample + blend + compose for N characters with L layers each, sorted bottom up.

    ``clip``, ``time``, ``weight``: (N, L). Returns model-space joint matrices
    (N, J, 4, 4), float32.
    """
    pos, quat = sample_layers(bank, clip, time, loop)
    masks = bank.mask[np.asarray(clip, dtype=np.int64)]
    local_pos, local_quat = blend_layers(pos, quat, masks, np.asarray(weight))
    return compose_matrices(skeleton.parents, skeleton.levels, local_pos, local_quat)
