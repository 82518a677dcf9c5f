"""Per-character animation state: the seed's AnimPer instances and the animate step.

Characters of one model share its clips (a :class:`ClipBank`); each :class:`Animator`
holds only its running instances. ``advance(dt)`` moves time on, ends one-shots and
finished fades; the pose functions run sample + priority blend + compose.
:func:`evaluate_animators` does the same for many characters in one batched call.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from game.anim import jit
from game.anim.blend import ClipBank, evaluate_batch, evaluate_layers
from game.anim.clip import Clip
from game.anim.quat import matrix_to_quat, transform_matrices
from game.anim.skeleton import Skeleton


@dataclass
class AnimInstance:
    """One running animation on one character (the seed's AnimPer)."""

    clip: Clip
    clip_index: int
    loop: bool
    priority: int
    order: int  # start order: ties in priority put the later on top
    time: float = 0.0  # seconds into the clip
    speed: float = 1.0
    paused: bool = False
    running: bool = True
    age: float = 0.0  # seconds since play(), for the fade-in
    stopping: float | None = None  # seconds since stop() while fading out

    @property
    def name(self) -> str:
        return self.clip.name

    @property
    def fade(self) -> float:
        return self.clip.fade

    def weight(self) -> float:
        """Override weight in [0, 1]: fade-in after play, fade-out on stop or at a
        one-shot's end."""
        fade = self.clip.fade
        if fade <= 0:
            return 1.0
        w = min(1.0, self.age / fade)
        if not self.loop:
            w = min(w, max(0.0, (self.clip.duration - self.time) / fade))
        if self.stopping is not None:
            w = min(w, max(0.0, 1.0 - self.stopping / fade))
        return w


class Animator:
    """The running animations of one character and its current pose."""

    def __init__(self, skeleton: Skeleton, clips: dict[str, Clip] | list[Clip], bank: ClipBank | None = None) -> None:
        clip_list = list(clips.values()) if isinstance(clips, dict) else list(clips)
        self.skeleton = skeleton
        self.clips = {c.name: c for c in clip_list}
        self.bank = bank or (ClipBank.from_clips(clip_list) if clip_list else None)
        self.instances: list[AnimInstance] = []
        self._order = 0

    @classmethod
    def from_model(cls, model) -> Animator:
        """An animator for a ModelAsset; the clip bank is shared by all its characters."""
        bank = getattr(model, "_clip_bank", None)
        if bank is None and model.clips:
            bank = ClipBank.from_clips(list(model.clips.values()))
            model._clip_bank = bank
        return cls(model.skeleton, model.clips, bank)

    # -- control ---------------------------------------------------------------
    def play(
        self,
        name: str,
        *,
        restart: bool = True,
        speed: float = 1.0,
        time: float = 0.0,
        loop: bool | None = None,
        priority: int | None = None,
    ) -> AnimInstance:
        """Start (or restart) an animation; it goes on top of others of its priority."""
        clip = self.clips.get(name)
        if clip is None:
            raise KeyError(f"no animation {name!r} (has: {', '.join(sorted(self.clips))})")
        current = self.instance(name)
        if current is not None:
            if not restart and current.stopping is None:
                return current
            self.instances.remove(current)
        self._order += 1
        assert self.bank is not None  # the clip was found, so the bank holds it
        inst = AnimInstance(
            clip=clip,
            clip_index=self.bank.index(name),
            loop=clip.loop if loop is None else loop,
            priority=clip.priority if priority is None else priority,
            order=self._order,
            time=time,
            speed=speed,
        )
        self.instances.append(inst)
        return inst

    def stop(self, name: str, immediate: bool = False) -> None:
        """Stop an animation: at once, or over its fade time when it has one."""
        inst = self.instance(name)
        if inst is None:
            return
        if immediate or inst.fade <= 0:
            self.instances.remove(inst)
        elif inst.stopping is None:
            inst.stopping = 0.0

    def stop_all(self) -> None:
        self.instances.clear()

    def instance(self, name: str) -> AnimInstance | None:
        for inst in self.instances:  # a loop, not next(generator): called per character per step
            if inst.name == name:
                return inst
        return None

    def is_playing(self, name: str) -> bool:
        inst = self.instance(name)
        return inst is not None and inst.stopping is None

    def advance(self, dt: float) -> None:
        """Move every running animation on by dt seconds (frame-rate independent)."""
        keep = []
        for inst in self.instances:
            inst.age += dt
            if not inst.paused:
                inst.time += dt * inst.speed
            if inst.stopping is not None:
                inst.stopping += dt
                if inst.stopping >= inst.fade:
                    inst.running = False
            if not inst.loop and inst.time >= inst.clip.duration:
                inst.time = inst.clip.duration
                if not inst.paused:
                    inst.running = False
            if inst.running:
                keep.append(inst)
        self.instances = keep

    # -- evaluation ------------------------------------------------------------
    def layers(self) -> list[AnimInstance]:
        """Running instances bottom to top: by priority, then start order."""
        return sorted(self.instances, key=lambda i: (i.priority, i.order))

    def layer_arrays(self, count: int | None = None) -> tuple[np.ndarray, ...]:
        """(clip, time, weight, loop) arrays of the sorted layers, padded to ``count``."""
        layers = self.layers()
        n = max(1, len(layers) if count is None else count)
        clip = np.zeros(n, dtype=np.int64)
        time = np.zeros(n)
        weight = np.zeros(n)
        loop = np.zeros(n, dtype=bool)
        for k, inst in enumerate(layers[:n]):
            clip[k], time[k], weight[k], loop[k] = inst.clip_index, inst.time, inst.weight(), inst.loop
        return clip, time, weight, loop

    def layer_rows(self) -> list[tuple[float, float, float, float]]:
        """The sorted layers as the kernels take them: (clip, time, weight, loop 1/0)."""
        return [(i.clip_index, i.time, i.weight(), 1.0 if i.loop else 0.0) for i in self.layers()]

    def model_matrices(self) -> np.ndarray:
        """(J, 4, 4) float32 model-space joint matrices of the current pose (bind if idle)."""
        if not self.instances:
            return bind_matrices(self.skeleton).copy()
        assert self.bank is not None  # instances play clips of the bank
        k = jit.kernels()
        if k is not None:
            return evaluate_layers(self.bank, self.skeleton, np.array([self.layer_rows()]), k)[0]
        clip, time, weight, loop = self.layer_arrays()
        return evaluate_batch(self.bank, self.skeleton, clip[None], time[None], weight[None], loop[None])[0]

    def model_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Model-space joint positions (J, 3) and rotations (J, 4) of the current pose."""
        mats = self.model_matrices()
        return mats[:, :3, 3].copy(), matrix_to_quat(mats[:, :3, :3]).astype(np.float32)

    def skin_palette(self) -> np.ndarray:
        """(J, 4, 4) skinning matrices: model matrix @ inverse bind."""
        return skin_palettes(self.model_matrices()[None], self.skeleton)[0]

    def joint_drivers(self) -> list[str | None]:
        """Which animation sets each joint (the top one with weight > 0), for overlays."""
        drivers: list[str | None] = [None] * self.skeleton.num_joints
        for k, inst in enumerate(self.layers()):
            mask = np.ones(self.skeleton.num_joints, bool) if k == 0 else inst.clip.prioritized
            if k and inst.weight() <= 0:
                continue
            assert mask is not None  # Clip.__post_init__ fills prioritized
            for j in np.flatnonzero(mask):
                drivers[j] = inst.name
        return drivers


def bind_matrices(skeleton: Skeleton) -> np.ndarray:
    """(J, 4, 4) float32 bind-pose model matrices, computed once per skeleton (read-only)."""
    mats = skeleton.__dict__.get("_bind_matrices")
    if mats is None:
        mats = transform_matrices(np.asarray(skeleton.bind_pos, np.float32), np.asarray(skeleton.bind_quat, np.float32))
        mats.flags.writeable = False
        skeleton.__dict__["_bind_matrices"] = mats
    return mats


def skin_palettes(mats: np.ndarray, skeleton: Skeleton) -> np.ndarray:
    """(N, J, 4, 4) float32 skinning palettes (model @ inverse bind) of (N, J, 4, 4) poses."""
    inverse_bind = skeleton.__dict__.get("_inverse_bind32")
    if inverse_bind is None:
        inverse_bind = skeleton.__dict__["_inverse_bind32"] = np.array(skeleton.inverse_bind, np.float32, order="C")
    k = jit.kernels()
    if k is None or mats.dtype != np.float32 or not mats.flags.c_contiguous:
        return np.matmul(mats, inverse_bind, dtype=np.float32)
    out = np.empty(mats.shape, np.float32)
    k.palettes(mats, inverse_bind, out)
    return out


def evaluate_animators(animators: Iterable[Animator]) -> np.ndarray:
    """Model-space joint matrices (N, J, 4, 4) of many characters of ONE model, batched."""
    animators = list(animators)
    if not animators:
        raise ValueError("no animators")
    first = animators[0]
    count = max(1, max(len(a.instances) for a in animators))
    assert first.bank is not None  # ClipBank.from_clips raises for a model without clips
    k = jit.kernels()
    if k is not None:
        layers = np.zeros((len(animators), count, 4))
        for n, a in enumerate(animators):
            if a.instances:
                rows = a.layer_rows()
                layers[n, : len(rows)] = rows
        mats = evaluate_layers(first.bank, first.skeleton, layers, k)
    else:
        arrays = [a.layer_arrays(count) for a in animators]
        clip, time, weight, loop = (np.stack([r[i] for r in arrays]) for i in range(4))
        mats = evaluate_batch(first.bank, first.skeleton, clip, time, weight, loop)
    idle = [n for n, a in enumerate(animators) if not a.instances]
    if idle:
        mats[idle] = bind_matrices(first.skeleton)
    return mats
