"""An animation clip and its sampling (ARCHITECTURE.md, "Animation").

Time t (seconds) reads frames floor/ceil of t * frameRate and interpolates in
parent-relative space: lerp positions, shortest-path slerp rotations. A looping clip
wraps as Doom 3 does: its cycle is (frames - 1) / frameRate long, the last frame being
the first again. A one-shot holds its last frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from game.anim.quat import slerp


@dataclass
class Clip:
    name: str
    frame_rate: float
    pos: np.ndarray  # (F, J, 3) parent-relative
    quat: np.ndarray  # (F, J, 4)
    loop: bool = True
    priority: int = 0
    prioritized: np.ndarray | None = None  # (J,) bool: joints this clip overrides
    fade: float = 0.0
    bounds: np.ndarray | None = None  # (F, 2, 3)

    def __post_init__(self) -> None:
        if self.prioritized is None:
            self.prioritized = np.ones(self.num_joints, dtype=bool)

    @property
    def num_frames(self) -> int:
        return self.pos.shape[0]

    @property
    def num_joints(self) -> int:
        return self.pos.shape[1]

    @property
    def duration(self) -> float:
        """Seconds from the first frame to the last (a loop's cycle length)."""
        return (self.num_frames - 1) / self.frame_rate

    def frame_coords(self, time: float, loop: bool | None = None) -> tuple[int, int, float]:
        """(frame0, frame1, alpha) for a time; see :func:`frame_coords`."""
        f0, f1, a = frame_coords(
            np.asarray([time], dtype=np.float64), self.frame_rate, self.num_frames, self.loop if loop is None else loop
        )
        return int(f0[0]), int(f1[0]), float(a[0])

    def sample(self, time: float, loop: bool | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Parent-relative pose (J, 3), (J, 4) at ``time`` seconds."""
        f0, f1, alpha = self.frame_coords(time, loop)
        pos0, pos1 = self.pos[f0].astype(np.float64), self.pos[f1].astype(np.float64)
        q0, q1 = self.quat[f0].astype(np.float64), self.quat[f1].astype(np.float64)
        if alpha == 0.0:
            return pos0, q0
        return pos0 + alpha * (pos1 - pos0), slerp(q0, q1, alpha)


def frame_coords(
    time: np.ndarray, frame_rate: np.ndarray | float, num_frames: np.ndarray | int, loop: np.ndarray | bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vectorized frame pair and blend factor for times (any shape, broadcasting)."""
    time = np.asarray(time, dtype=np.float64)
    rate = np.asarray(frame_rate, dtype=np.float64)
    frames = np.asarray(num_frames, dtype=np.int64)
    last = frames - 1
    duration = last / rate
    safe = np.where(duration > 0, duration, 1.0)
    looped = np.where(duration > 0, np.mod(time, safe), 0.0)
    clamped = np.clip(time, 0.0, duration)
    t = np.where(loop, looped, clamped)
    f = t * rate
    f0 = np.minimum(np.floor(f).astype(np.int64), last)
    f0 = np.maximum(f0, 0)
    f1 = np.minimum(f0 + 1, last)
    alpha = np.where(f1 > f0, f - f0, 0.0)
    return f0, f1, alpha
