"""The humanoid skeleton shared by both characters, in its bind pose.

MD5 frame: Z up, inches, facing +X, so the character's left is +Y. Every bind joint
rotation is the identity, which keeps weight offsets and authored angles simple:
a joint's local axes in the bind pose are the body's axes (X forward, Y left, Z up).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# name, parent, bind position (model space, inches) for a 70-inch soldier
_JOINTS = [
    ("hips", None, (0.0, 0.0, 37.0)),
    ("spine_1", "hips", (0.0, 0.0, 41.0)),
    ("spine_2", "spine_1", (0.0, 0.0, 47.0)),
    ("neck", "spine_2", (0.0, 0.0, 57.5)),
    ("head", "neck", (0.3, 0.0, 61.0)),
    ("l_shoulder", "spine_2", (0.0, 1.5, 55.5)),
    ("l_upper_arm", "l_shoulder", (0.0, 7.6, 55.5)),
    ("l_lower_arm", "l_upper_arm", (0.0, 8.7, 44.5)),
    ("l_hand", "l_lower_arm", (0.0, 9.4, 34.5)),
    ("r_shoulder", "spine_2", (0.0, -1.5, 55.5)),
    ("r_upper_arm", "r_shoulder", (0.0, -7.6, 55.5)),
    ("r_lower_arm", "r_upper_arm", (0.0, -8.7, 44.5)),
    ("r_hand", "r_lower_arm", (0.0, -9.4, 34.5)),
    ("weapon", "r_hand", (2.47, -9.4, 32.73)),
    ("l_thigh", "hips", (0.0, 4.0, 35.0)),
    ("l_shin", "l_thigh", (0.0, 4.2, 19.0)),
    ("l_foot", "l_shin", (0.0, 4.3, 3.5)),
    ("l_toe", "l_foot", (5.0, 4.3, 1.0)),
    ("r_thigh", "hips", (0.0, -4.0, 35.0)),
    ("r_shin", "r_thigh", (0.0, -4.2, 19.0)),
    ("r_foot", "r_shin", (0.0, -4.3, 3.5)),
    ("r_toe", "r_foot", (5.0, -4.3, 1.0)),
]

@dataclass(frozen=True)
class Skeleton:
    """Joint names, parents (a parent always before its child) and bind positions."""

    names: tuple[str, ...]
    parents: tuple[int, ...]
    bind: np.ndarray  # (J, 3) model space

    def index(self, name: str) -> int:
        return self.names.index(name)

    def offset(self, name: str) -> np.ndarray:
        """Bind offset of a joint from its parent (also its constant local position)."""
        j = self.index(name)
        p = self.parents[j]
        return self.bind[j] - (self.bind[p] if p >= 0 else 0.0)

    def subtree(self, name: str) -> list[int]:
        """The joint and all its descendants, in file order."""
        root = self.index(name)
        inside = {root}
        for j, p in enumerate(self.parents):
            if p in inside:
                inside.add(j)
        return sorted(inside)


def build_skeleton(scale: float = 1.0) -> Skeleton:
    """The skeleton scaled about the origin (the feet stay on z = 0)."""
    names = tuple(n for n, _, _ in _JOINTS)
    parents = tuple(-1 if p is None else names.index(p) for _, p, _ in _JOINTS)
    bind = np.array([pos for _, _, pos in _JOINTS], dtype=float) * scale
    return Skeleton(names, parents, bind)
