"""The animation clips, authored as pose controls over time (see rig.NEUTRAL).

Locomotion is in place (the game moves the character): a stance foot slides backward
at the ground speed with its sole on the floor, rolling heel to toe; the hips height
follows from the legs' reach, which gives the bob. Loops sample phase (f % n) / n, so
the last frame equals the first exactly. Upper-body clips only author spine_2 and its
descendants; everything else stays in the bind pose (and is not written).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .mathutil import lerp, smoothstep
from .rig import NEUTRAL

FPS = 30
LEG = 31.5          # thigh + shin, inches
HIP_ABOVE_THIGH = 2.0
ANKLE = np.array([0.0, 3.5])    # (x, z) in the foot, bind
BALL = np.array([5.0, 1.0])
HEEL = np.array([-2.6, 0.0])

Controls = dict[str, float]


@dataclass
class Clip:
    """One animation: per-frame controls and how it is played."""

    name: str
    frames: list[tuple[Controls, str]]
    root: str | None = None          # only this joint's subtree is animated (None: all)
    priority: int = 0
    loop: bool = True
    fade: float = 0.0
    prioritized: list[str] | None = None
    ground: bool = False             # keep the skinned body from going under the floor


def controls(**changes: float) -> Controls:
    out = dict(NEUTRAL)
    for key, value in changes.items():
        if key not in out:
            raise KeyError(key)
        out[key] = float(value)
    return out


def mix(a: Controls, b: Controls, t: float) -> Controls:
    return {k: lerp(a[k], b[k], t) for k in a}


def keyed(keys: list[tuple[float, Controls]], t: float) -> Controls:
    """Smoothstep between timed key poses."""
    if t <= keys[0][0]:
        return dict(keys[0][1])
    for (t0, a), (t1, b) in zip(keys, keys[1:]):
        if t <= t1:
            return mix(a, b, smoothstep((t - t0) / (t1 - t0)))
    return dict(keys[-1][1])


def _rot(v: np.ndarray, pitch: float) -> np.ndarray:
    """Rotate an (x, z) offset by a foot pitch (toe down positive, like +Y)."""
    a = np.radians(pitch)
    return np.array([v[0] * np.cos(a) + v[1] * np.sin(a), -v[0] * np.sin(a) + v[1] * np.cos(a)])


def ankle_about(pivot_name: str, pivot_x: float, pitch: float) -> np.ndarray:
    """Ankle (x, z) for a foot pitched about its heel or ball resting on the floor."""
    pivot = HEEL if pivot_name == "heel" else BALL
    return np.array([pivot_x, pivot[1]]) + _rot(ANKLE - pivot, pitch)


@dataclass(frozen=True)
class Gait:
    period: float          # seconds per cycle (two steps)
    speed: float           # inches per second
    stance: float          # fraction of the cycle a foot is on the ground
    lift: float            # swing foot clearance
    ball_centre: float     # stance track centre of the ball, relative to the hips
    strike: float = 12.0   # toe-up at heel strike, degrees
    push: float = 28.0     # toe-down at push off
    heel_kick: float = 0.0

    @property
    def track(self) -> float:
        return self.speed * self.period * self.stance


def foot(g: Gait, phase: float) -> tuple[float, float, float, float]:
    """Ankle x, ankle z, foot pitch and toe bend at a foot's own phase (0 = heel strike)."""
    L = g.track
    front = g.ball_centre + L / 2
    if phase < g.stance:
        s = phase / g.stance
        ball_x = front - L * s
        if s < 0.15:
            pitch = -g.strike * (1 - s / 0.15) ** 2
            ax, az = ankle_about("heel", ball_x - (BALL[0] - HEEL[0]), pitch)
            return ax, az, pitch, 0.0
        if s > 0.6:
            pitch = g.push * ((s - 0.6) / 0.4) ** 2
            ax, az = ankle_about("ball", ball_x, pitch)
            return ax, az, pitch, pitch
        return ball_x - BALL[0] + ANKLE[0], ANKLE[1], 0.0, 0.0
    r = (phase - g.stance) / (1 - g.stance)
    x0, z0 = ankle_about("ball", front - L, g.push)
    x1, z1 = ankle_about("heel", front - (BALL[0] - HEEL[0]), -g.strike)
    ease = 0.5 - 0.5 * np.cos(np.pi * r)
    x = lerp(x0, x1, ease) - g.heel_kick * np.sin(np.pi * r) ** 2 * (1 - r)
    z = lerp(z0, z1, r) + g.lift * np.sin(np.pi * r) ** 1.2 + g.heel_kick * np.sin(np.pi * min(1.0, r * 1.4)) * (1 - r)
    pitch = lerp(g.push, -g.strike, smoothstep(r))
    toe = g.push * (1 - smoothstep(r / 0.4))
    return x, z, pitch, toe


def _softmin(values: list[float], k: float = 0.8) -> float:
    v = np.array(values)
    m = v.min()
    return float(m - k * np.log(np.exp(-(v - m) / k).sum()))


def locomotion(g: Gait, base: Controls, phase: float, backward: bool, hip_bob: Callable[[float], float],
               reach: float = 0.985) -> Controls:
    """Both legs from one gait at the left foot's phase; the hips height respects reach."""
    c = dict(base)
    p = (1.0 - phase) % 1.0 if backward else phase
    for side, offset in (("l", 0.0), ("r", 0.5)):
        ax, az, pitch, toe = foot(g, (p + offset) % 1.0)
        c[f"{side}_ax"], c[f"{side}_az"], c[f"{side}_pitch"], c[f"{side}_toe"] = ax, az, pitch, toe
    limits = [hip_bob(p)]
    for side in ("l", "r"):
        dx = c[f"{side}_ax"] - c["hx"]
        limits.append(c[f"{side}_az"] + np.sqrt(max(0.0, (reach * LEG) ** 2 - dx * dx)) + HIP_ABOVE_THIGH)
    c["hz"] = _softmin(limits)
    return c


def sample_loop(n: int, make: Callable[[float], tuple[Controls, str]]) -> list[tuple[Controls, str]]:
    return [make((f % n) / n) for f in range(n + 1)]


def sample_once(duration: float, make: Callable[[float], tuple[Controls, str]]) -> list[tuple[Controls, str]]:
    n = int(round(duration * FPS))
    return [make(f / FPS) for f in range(n + 1)]


# -- shared poses ----------------------------------------------------------------------
STAND = dict(hz=36.5, l_ax=1.2, l_ay=5.0, r_ax=-1.4, r_ay=-5.2, l_knee_out=10.0, r_knee_out=10.0, h_yaw=-4.0)
LOW_READY = dict(rx=8.5, ry=-2.5, rz=-1.0, w_yaw=28.0, w_pitch=32.0, s2_yaw=-8.0, neck_yaw=8.0,
                 l_clav_fwd=6.0)
AIM = dict(rx=13.5, ry=-0.5, rz=9.8, w_yaw=25.0, w_pitch=0.0, s2_yaw=-25.0, s1_yaw=0.0, neck_yaw=15.0,
           head_yaw=10.0, head_pitch=12.0, neck_pitch=4.0, l_clav_fwd=14.0, r_clav_up=6.0, r_clav_fwd=4.0)
UPPER_ONLY = {"hz", "hx", "hy", "h_yaw", "h_pitch", "h_roll", "s1_pitch", "s1_yaw", "s1_roll"}


def stand(**extra: float) -> Controls:
    return controls(**{**STAND, **LOW_READY, **extra})


def upper(**extra: float) -> Controls:
    """Controls for an upper-body clip: the lower body stays exactly in the bind pose."""
    c = controls(**{**LOW_READY, **extra})
    for key in UPPER_ONLY:
        c[key] = NEUTRAL[key]
    return c


def aim(**extra: float) -> Controls:
    return upper(**{**AIM, **extra})


def pulse(t: float, peak: float) -> float:
    """A kick that rises to 1 at `peak` seconds and decays: x e^(1 - x)."""
    x = max(0.0, t) / peak
    return float(x * np.exp(1.0 - x))


# -- locomotion --------------------------------------------------------------------------
def walk_clip(name: str = "walk", backward: bool = False) -> Clip:
    g = Gait(period=1.0, speed=36.0 if backward else 45.0, stance=0.62, lift=2.0,
             ball_centre=3.0 if backward else 4.2)
    n = int(round(g.period * FPS))

    def make(phase: float) -> tuple[Controls, str]:
        p = (1.0 - phase) % 1.0 if backward else phase
        cyc = np.cos(2 * np.pi * p)
        base = controls(**STAND)
        base.update(hx=0.0, hy=0.8 * np.sin(2 * np.pi * (p - 0.06)), h_yaw=-5.0 * cyc, h_roll=-2.0 * np.sin(2 * np.pi * (p - 0.06)),
                    s1_pitch=3.0, s1_yaw=3.0 * cyc, s2_yaw=6.0 * cyc, neck_yaw=-4.0 * cyc,
                    l_fwd=4.0 - 20.0 * cyc, l_out=7.0, l_elbow=22.0 - 10.0 * cyc,
                    r_fwd=12.0 + 3.0 * cyc, r_out=11.0, r_elbow=62.0, carry_pitch=14.0 + 2.0 * np.sin(4 * np.pi * p),
                    l_ay=4.6, r_ay=-4.6)
        c = locomotion(g, base, phase, backward, lambda q: 36.6)
        return c, "carry"

    return Clip(name, sample_loop(n, make), priority=0, loop=True, fade=0.2)


def run_clip() -> Clip:
    g = Gait(period=20 / FPS, speed=120.0, stance=0.34, lift=5.0, ball_centre=2.5, strike=6.0, push=35.0,
             heel_kick=7.0)
    n = 20

    def make(phase: float) -> tuple[Controls, str]:
        cyc = np.cos(2 * np.pi * phase)
        base = controls(**STAND)
        base.update(hx=0.0, hy=0.6 * np.sin(2 * np.pi * (phase - 0.08)), h_yaw=-8.0 * cyc, h_pitch=6.0,
                    s1_pitch=6.0, s1_yaw=4.0 * cyc, s2_pitch=2.0, s2_yaw=9.0 * cyc, neck_pitch=-6.0,
                    head_pitch=-4.0, neck_yaw=-5.0 * cyc,
                    l_fwd=10.0 - 38.0 * cyc, l_out=8.0, l_elbow=80.0 - 12.0 * cyc,
                    r_fwd=20.0 + 6.0 * cyc, r_out=12.0, r_elbow=78.0, carry_pitch=6.0 + 3.0 * np.sin(4 * np.pi * phase),
                    l_ay=4.2, r_ay=-4.2, l_knee_out=4.0, r_knee_out=4.0)
        bob = lambda q: 35.2 + 1.4 * np.cos(4 * np.pi * (q - 0.17 - 0.25))
        return locomotion(g, base, phase, False, bob, reach=0.975), "carry"

    return Clip("run", sample_loop(n, make), priority=0, loop=True, fade=0.15)


def patrol_clip() -> Clip:
    g = Gait(period=1.1, speed=34.0, stance=0.62, lift=1.8, ball_centre=4.0)
    n = int(round(g.period * FPS))

    def make(phase: float) -> tuple[Controls, str]:
        cyc = np.cos(2 * np.pi * phase)
        base = stand(hx=0.0, hy=0.7 * np.sin(2 * np.pi * (phase - 0.06)), h_yaw=-4.0 * cyc,
                     h_roll=-1.5 * np.sin(2 * np.pi * (phase - 0.06)), s1_pitch=2.0, s1_yaw=2.0 * cyc,
                     s2_yaw=-8.0 + 1.5 * cyc, neck_yaw=8.0 - 3.0 * cyc,
                     rz=-1.0 + 0.4 * np.sin(4 * np.pi * phase), head_yaw=10.0 * np.sin(2 * np.pi * phase),
                     l_ay=4.6, r_ay=-4.6)
        return locomotion(g, base, phase, False, lambda q: 36.7), "rifle"

    return Clip("patrol", sample_loop(n, make), priority=0, loop=True, fade=0.2)


def idle_clip(look: float) -> Clip:
    n = 60

    def make(phase: float) -> tuple[Controls, str]:
        b = np.sin(2 * np.pi * phase * 2)          # two breaths per loop
        sway = np.sin(2 * np.pi * phase)
        return stand(hz=36.5 + 0.12 * b, hy=0.35 * sway, h_roll=0.6 * sway, s1_roll=-0.6 * sway,
                     s2_pitch=-1.2 * b, l_clav_up=1.2 * b, r_clav_up=1.2 * b, rz=-1.0 + 0.3 * b,
                     head_yaw=look * np.sin(2 * np.pi * phase) ** 3, head_pitch=1.5 * b), "rifle"

    return Clip("idle", sample_loop(n, make), priority=0, loop=True, fade=0.25)


# -- airborne ------------------------------------------------------------------------------
def airborne(wiggle: float = 0.0) -> Controls:
    """In the air: knees drawn up, one leg ahead, shoulders raised for balance."""
    w = wiggle
    return stand(hz=38.0, h_pitch=4.0, s1_pitch=4.0, l_ax=4.0 + 1.5 * w, l_az=9.0 + 1.0 * w, l_pitch=12.0,
                 r_ax=-3.0 - 1.5 * w, r_az=7.0 - 1.0 * w, r_pitch=22.0, r_toe=8.0, rz=1.0 + 0.5 * w,
                 l_clav_up=4.0 + 2.0 * w, r_clav_up=4.0 + 2.0 * w)


def crouch(depth: float) -> Controls:
    return stand(hz=36.5 - depth, h_pitch=2.0 * depth, s1_pitch=1.2 * depth, neck_pitch=-1.5 * depth,
                 rz=-1.0 - 0.3 * depth, l_knee_out=14.0, r_knee_out=14.0)


def jump_clip() -> Clip:
    ball = lambda x: ankle_about("ball", x + BALL[0], 30.0)
    la, ra = ball(STAND["l_ax"]), ball(STAND["r_ax"])
    extend = stand(hz=39.5, h_pitch=2.0, s1_pitch=2.0, l_ax=la[0], l_az=la[1], l_pitch=30.0, l_toe=30.0,
                   r_ax=ra[0], r_az=ra[1], r_pitch=30.0, r_toe=30.0, l_clav_up=6.0, r_clav_up=6.0)
    keys = [(0.0, stand()), (0.2, crouch(6.5)), (0.32, extend), (0.5, airborne())]
    return Clip("jump", sample_once(0.5, lambda t: (keyed(keys, t), "rifle")), priority=1, loop=False, fade=0.1)


def fall_clip() -> Clip:
    def make(phase: float) -> tuple[Controls, str]:
        return airborne(np.sin(2 * np.pi * phase)), "rifle"
    return Clip("fall", sample_loop(24, make), priority=1, loop=True, fade=0.15)


def land_clip() -> Clip:
    touch = stand(hz=37.0, h_pitch=4.0, s1_pitch=4.0, l_ax=STAND["l_ax"] + 1.0, r_ax=STAND["r_ax"] - 1.0)
    keys = [(0.0, airborne()), (0.07, touch), (0.2, crouch(7.0)), (0.5, stand())]
    return Clip("land", sample_once(0.5, lambda t: (keyed(keys, t), "rifle")), priority=1, loop=False, fade=0.05)


# -- upper-body actions ----------------------------------------------------------------------
def fire_clip() -> Clip:
    def make(t: float) -> tuple[Controls, str]:
        k = pulse(t, 0.04)
        a = dict(aim())
        a.update(rx=a["rx"] - 1.6 * k, rz=a["rz"] + 0.4 * k, w_pitch=a["w_pitch"] - 5.0 * k,
                 s2_pitch=a["s2_pitch"] - 2.0 * k, r_clav_fwd=a["r_clav_fwd"] - 3.0 * k,
                 head_pitch=a["head_pitch"] - 1.5 * k)
        return a, "rifle"
    return Clip("fire", sample_once(0.4, make), root="spine_2", priority=3, loop=False, fade=0.1,
                prioritized=["spine_2/**"])


def reload_clip() -> Clip:
    low = upper()
    tilt = dict(rx=8.0, ry=-1.0, rz=1.5, w_yaw=32.0, w_pitch=-8.0, w_roll=28.0, head_pitch=16.0, neck_pitch=6.0,
                neck_yaw=14.0)
    keys = [
        (0.0, low),
        (0.35, upper(**tilt, lm=0.6)),
        (0.5, upper(**tilt, lm=1.0)),
        (0.85, upper(**tilt, lh=1.0, lhx=5.0, lhy=7.5, lhz=-13.0)),
        (1.15, upper(**tilt, lh=1.0, lhx=3.0, lhy=7.0, lhz=-10.0)),
        (1.45, upper(**tilt, lm=1.0)),
        (1.55, upper(**{**tilt, "rz": 2.3}, lm=1.0)),
        (1.85, upper(**tilt)),
        (2.2, low),
    ]
    return Clip("reload", sample_once(2.2, lambda t: (keyed(keys, t), "rifle")), root="spine_2", priority=3,
                loop=False, fade=0.2, prioritized=["spine_2/**"])


def aim_clip() -> Clip:
    def make(phase: float) -> tuple[Controls, str]:
        a = dict(aim())
        a.update(w_yaw=a["w_yaw"] + 0.8 * np.sin(2 * np.pi * phase),
                 w_pitch=a["w_pitch"] + 0.5 * np.sin(4 * np.pi * phase),
                 s2_pitch=a["s2_pitch"] + 0.6 * np.sin(4 * np.pi * phase))
        return a, "rifle"
    return Clip("aim", sample_loop(60, make), root="spine_2", priority=2, loop=True, fade=0.2,
                prioritized=["spine_2/**"])


# -- reactions ---------------------------------------------------------------------------------
def hit_clip() -> Clip:
    def make(t: float) -> tuple[Controls, str]:
        k = pulse(t, 0.07)
        c = stand()
        for key in ("hz", "hx", "hy", "h_yaw", "h_pitch", "h_roll"):
            c[key] = NEUTRAL[key]
        c.update(s1_pitch=-9.0 * k, s1_yaw=7.0 * k, s2_pitch=-7.0 * k, neck_pitch=-6.0 * k,
                 head_pitch=-12.0 * k, head_roll=6.0 * k, rz=c["rz"] + 2.0 * k, w_pitch=c["w_pitch"] - 12.0 * k,
                 l_clav_up=6.0 * k, r_clav_up=8.0 * k)
        return c, "rifle"
    return Clip("hit", sample_once(0.5, make), root="spine_1", priority=4, loop=False, fade=0.08,
                prioritized=["spine_1/**"])


def die_clip() -> Clip:
    arms = dict(l_fwd=25.0, l_out=10.0, l_elbow=70.0, r_fwd=20.0, r_out=12.0, r_elbow=70.0)
    start = controls(**{**STAND, **arms, "carry_pitch": 25.0, "carry_yaw": 15.0})
    keys = [
        (0.0, start),
        (0.15, controls(**{**STAND, **arms, "s1_pitch": -12.0, "s2_pitch": -8.0, "head_pitch": -18.0,
                           "l_fwd": 40.0, "l_out": 25.0, "r_out": 22.0, "r_fwd": 30.0,
                           "carry_pitch": 0.0, "carry_yaw": 10.0})),
        (0.45, controls(**{**STAND, "hz": 29.0, "hx": -2.0, "h_pitch": -10.0, "s1_pitch": 6.0, "s2_pitch": 4.0,
                           "head_pitch": 10.0, "l_fwd": 20.0, "l_out": 30.0, "l_elbow": 40.0, "r_fwd": 15.0,
                           "r_out": 25.0, "r_elbow": 45.0, "l_knee_out": 18.0, "r_knee_out": 14.0,
                           "carry_pitch": 40.0, "carry_yaw": 20.0})),
        (0.9, controls(**{**STAND, "hz": 15.0, "hx": -9.0, "h_pitch": -55.0, "s1_pitch": -6.0, "head_pitch": 8.0,
                          "l_ax": 6.0, "r_ax": 4.0, "l_ay": 6.0, "r_ay": -6.5, "l_pitch": -25.0, "r_pitch": -20.0,
                          "l_fwd": 30.0, "l_out": 45.0, "l_elbow": 30.0, "r_fwd": 25.0, "r_out": 40.0,
                          "r_elbow": 30.0, "l_knee_out": 25.0, "r_knee_out": 20.0,
                          "carry_pitch": 70.0, "carry_yaw": 25.0})),
        (1.15, controls(**{**STAND, "hz": 5.0, "hx": -14.0, "h_pitch": -88.0, "h_yaw": -4.0, "s1_pitch": 2.0,
                           "neck_pitch": -12.0, "head_yaw": 25.0, "l_ax": 16.0, "r_ax": 14.0, "l_ay": 8.0,
                           "r_ay": -7.0, "l_az": 3.5, "r_az": 3.5, "l_pitch": -70.0, "r_pitch": -60.0,
                           "l_fwd": 10.0, "l_out": 55.0, "l_elbow": 25.0, "r_fwd": 5.0, "r_out": 50.0,
                           "r_elbow": 20.0, "l_knee_out": 30.0, "r_knee_out": 25.0,
                           "carry_pitch": 86.0, "carry_yaw": 25.0})),
    ]
    settle = dict(keys[-1][1])
    bounce = dict(settle, hz=7.0, h_pitch=-84.0, neck_pitch=-4.0)
    keys += [(1.3, bounce), (1.6, settle)]
    return Clip("die", sample_once(1.6, lambda t: (keyed(keys, t), "carry")), priority=4, loop=False, fade=0.1,
                prioritized=["hips/**"], ground=True)


def soldier_clips() -> list[Clip]:
    return [idle_clip(look=10.0), walk_clip(), run_clip(), walk_clip("walk_backward", backward=True),
            jump_clip(), fall_clip(), land_clip(), fire_clip(), reload_clip(), hit_clip(), die_clip()]


def guard_clips() -> list[Clip]:
    return [idle_clip(look=25.0), patrol_clip(), aim_clip(), fire_clip(), hit_clip(), die_clip()]
