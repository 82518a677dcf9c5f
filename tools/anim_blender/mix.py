"""The preview's playback: several animations at once through the game's own Animator.

The document's settings are applied to the model's clips (priority, loop, fade,
prioritized mask) without a re-bake, so an edit shows at once and the preview blends
exactly as the game will with the saved pack. Each animation has its own transport
(in the mix or not, paused, speed, time); the whole mix can be paused and restarted.
A one-shot that ends while it is still in the mix starts again, so its fade-in and
fade-out keep showing. Taking an animation out of the mix stops it over its fade.
No GUI and no GL here.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from game.anim.animator import Animator, AnimInstance
from game.anim.blend import ClipBank
from game.anim.clip import Clip
from tools.anim_blender.document import ClipSettings

# overlay colours by which animation drives a joint (linear RGB: saturated, since the
# preview encodes to sRGB); joints no one drives: grey
DRIVER_COLOURS = [
    (1.0, 0.03, 0.02),
    (0.0, 0.35, 1.0),
    (1.0, 0.75, 0.0),
    (0.05, 1.0, 0.05),
    (1.0, 0.0, 0.75),
    (0.0, 0.85, 0.9),
    (1.0, 0.25, 0.0),
    (0.45, 0.1, 1.0),
]
UNDRIVEN = (0.3, 0.3, 0.3)


@dataclass
class Track:
    """One animation's transport in the preview."""

    active: bool = False
    paused: bool = False
    speed: float = 1.0
    colour: int = -1  # index into DRIVER_COLOURS, given when it joins the mix


class Mix:
    def __init__(self, model, settings: dict[str, ClipSettings]) -> None:
        self.model = model
        self.base_clips: dict[str, Clip] = dict(model.clips)
        self.names = list(self.base_clips)
        self.tracks = {name: Track() for name in self.names}
        self.playing = True
        self.settings_version = 0
        self.animator = Animator(model.skeleton, list(self.base_clips.values()))
        self.apply_settings(settings)

    # ------------------------------------------------------------------ settings
    def apply_settings(self, settings: dict[str, ClipSettings]) -> None:
        """Re-make the clips from edited settings; running animations keep their times."""
        joints = self.model.skeleton.num_joints
        clips = []
        for name in self.names:
            s = settings[name]
            mask = np.zeros(joints, dtype=bool)
            mask[sorted(s.prioritized)] = True
            clips.append(
                replace(self.base_clips[name], priority=s.priority, loop=s.loop, fade=s.fade, prioritized=mask)
            )
        self.settings_version += 1
        animator = self.animator
        animator.clips = {c.name: c for c in clips}
        animator.bank = ClipBank.from_clips(clips)
        for inst in animator.instances:
            clip = animator.clips[inst.name]
            inst.clip, inst.loop, inst.priority = clip, clip.loop, clip.priority
            inst.clip_index = animator.bank.index(inst.name)

    def colour_of(self, name: str | None) -> tuple[float, float, float]:
        track = self.tracks.get(name) if name is not None else None
        if track is None or track.colour < 0:
            return UNDRIVEN
        return DRIVER_COLOURS[track.colour]

    def _give_colour(self, name: str) -> None:
        """The first overlay colour no other animation in the mix has."""
        taken = {t.colour for n, t in self.tracks.items() if t.active and n != name}
        self.tracks[name].colour = next(
            (i for i in range(len(DRIVER_COLOURS)) if i not in taken), len(taken) % len(DRIVER_COLOURS)
        )

    # ------------------------------------------------------------------ transport
    def instance(self, name: str) -> AnimInstance | None:
        return self.animator.instance(name)

    def set_active(self, name: str, on: bool) -> None:
        """Put an animation in the mix (it fades in) or take it out (it fades out)."""
        track = self.tracks[name]
        if on and not track.active:
            self._give_colour(name)
        track.active = bool(on)
        if on:
            if not self.animator.is_playing(name):
                self._start(name)
        else:
            self.animator.stop(name)

    def _start(self, name: str, time: float = 0.0) -> AnimInstance:
        track = self.tracks[name]
        inst = self.animator.play(name, speed=track.speed, time=time)
        inst.paused = track.paused
        return inst

    def set_paused(self, name: str, paused: bool) -> None:
        self.tracks[name].paused = bool(paused)
        inst = self.instance(name)
        if inst is not None:
            inst.paused = bool(paused)

    def set_speed(self, name: str, speed: float) -> None:
        self.tracks[name].speed = float(speed)
        inst = self.instance(name)
        if inst is not None:
            inst.speed = float(speed)

    def scrub(self, name: str, time: float) -> None:
        """Set an animation's time (it joins the mix if it was not in it)."""
        clip = self.animator.clips[name]
        time = min(max(float(time), 0.0), clip.duration)
        inst = self.instance(name)
        if inst is None or inst.stopping is not None:
            if not self.tracks[name].active:
                self._give_colour(name)
            self.tracks[name].active = True
            inst = self._start(name, time)
            inst.age = clip.fade  # scrubbing shows the pose, not the fade-in
        inst.time = time

    def restart(self) -> None:
        """Every animation in the mix from its start (fading in again)."""
        self.animator.stop_all()
        for name in self.names:
            if self.tracks[name].active:
                self._start(name)

    def advance(self, dt: float) -> None:
        if not self.playing:
            return
        self.animator.advance(dt)
        for name in self.names:
            if self.tracks[name].active and self.instance(name) is None:
                self._start(name)  # a one-shot ended: play it again

    # ------------------------------------------------------------------ pose
    def weight(self, name: str) -> float:
        """The animation's blend weight now (0 when not playing): shows the fades. The
        bottom layer sets every joint whatever its fade (the seed's rule), so it is 1."""
        inst = self.instance(name)
        if inst is None:
            return 0.0
        return 1.0 if inst is self.animator.layers()[0] else inst.weight()

    def time(self, name: str) -> float:
        inst = self.instance(name)
        return (
            0.0
            if inst is None
            else min(inst.time, inst.clip.duration)
            if not inst.loop
            else inst.time % max(inst.clip.duration, 1e-9)
        )

    def pose_key(self) -> tuple:
        """Changes whenever the pose may have: the preview redraws only then."""
        return (self.settings_version,) + tuple(
            (inst.name, inst.time, inst.weight()) for inst in self.animator.layers()
        )

    def cli_specs(self) -> list[str]:
        """The mix as ``sweetwater-assets preview/export --anim NAME@SECONDS`` arguments,
        in start order (the same pose when each was started that long ago at speed 1)."""
        running = sorted((i for i in self.animator.instances if i.stopping is None), key=lambda i: i.order)
        return [f"{i.name}@{i.time:.3f}" for i in running]

    def drivers(self) -> list[str | None]:
        if not self.animator.instances:
            return [None] * self.model.skeleton.num_joints
        return self.animator.joint_drivers()

    def joint_colours(self) -> np.ndarray:
        return np.array([self.colour_of(d) for d in self.drivers()], dtype=np.float32)

    def model_matrices(self) -> np.ndarray:
        return self.animator.model_matrices()

    def skin_palette(self) -> np.ndarray:
        return self.animator.skin_palette()
