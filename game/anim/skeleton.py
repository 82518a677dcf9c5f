"""A skeleton: joint names, parents, bind pose, and composing local poses to model space."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from game.anim.quat import qmul, qrot, transform_matrices


@dataclass
class Skeleton:
    """Joint hierarchy; a parent always comes before its child (roots have -1)."""

    names: list[str]
    parents: np.ndarray  # (J,) int
    bind_pos: np.ndarray  # (J, 3) model space
    bind_quat: np.ndarray  # (J, 4) model space (x, y, z, w)
    inverse_bind: np.ndarray  # (J, 4, 4)
    levels: list[np.ndarray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.parents = np.asarray(self.parents, dtype=np.int64)
        self.levels = depth_levels(self.parents)

    @property
    def num_joints(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Index of the first joint of that name (KeyError if none)."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"no joint named {name!r}") from None

    def descendants(self, joint: int) -> np.ndarray:
        """The joint and every joint below it, as a boolean mask."""
        mask = np.zeros(self.num_joints, dtype=bool)
        mask[joint] = True
        for j in range(joint + 1, self.num_joints):
            p = self.parents[j]
            if p >= 0 and mask[p]:
                mask[j] = True
        return mask

    def to_model(self, local_pos: np.ndarray, local_quat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Compose parent-relative poses (..., J, 3/4) into model space."""
        return compose(self.parents, self.levels, local_pos, local_quat)


def depth_levels(parents: np.ndarray) -> list[np.ndarray]:
    """Joint indices grouped by depth, roots first: each group composes in one step."""
    depth = np.zeros(len(parents), dtype=np.int64)
    for j, p in enumerate(parents):
        if p >= 0:
            depth[j] = depth[p] + 1
    return [np.flatnonzero(depth == d) for d in range(int(depth.max(initial=0)) + 1)]


def compose(
    parents: np.ndarray, levels: list[np.ndarray], local_pos: np.ndarray, local_quat: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Model-space poses from local ones, one vectorized step per hierarchy depth.

    model_q = parent_q * local_q; model_p = parent_p + parent_q * local_p.
    Leading axes (characters, frames) are batched.
    """
    pos = np.array(local_pos, copy=True)
    quat = np.array(local_quat, copy=True)
    for joints in levels[1:]:
        par = parents[joints]
        pq = quat[..., par, :]
        pos[..., joints, :] = pos[..., par, :] + qrot(pq, local_pos[..., joints, :])
        quat[..., joints, :] = qmul(pq, local_quat[..., joints, :])
    return pos, quat


def compose_matrices(
    parents: np.ndarray, levels: list[np.ndarray], local_pos: np.ndarray, local_quat: np.ndarray
) -> np.ndarray:
    """Model-space 4x4 joint matrices (..., J, 4, 4) from local poses: one batched
    matrix product per hierarchy depth (fewer, larger numpy calls than quaternions)."""
    mats = transform_matrices(local_pos, local_quat)
    for joints in levels[1:]:
        mats[..., joints, :, :] = mats[..., parents[joints], :, :] @ mats[..., joints, :, :]
    return mats


def to_local(parents: np.ndarray, model_pos: np.ndarray, model_quat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`compose`: parent-relative poses from model-space ones."""
    from game.anim.quat import qconj

    pos = np.array(model_pos, copy=True)
    quat = np.array(model_quat, copy=True)
    child = np.flatnonzero(parents >= 0)
    if child.size:
        par = parents[child]
        inv = qconj(model_quat[..., par, :])
        pos[..., child, :] = qrot(inv, model_pos[..., child, :] - model_pos[..., par, :])
        quat[..., child, :] = qmul(inv, model_quat[..., child, :])
    return pos, quat


def model_matrices(pos: np.ndarray, quat: np.ndarray) -> np.ndarray:
    """4x4 model-space joint matrices (..., J, 4, 4) from a model-space pose."""
    return transform_matrices(pos, quat)
