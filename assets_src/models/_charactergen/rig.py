"""The control rig: turns a flat dict of pose controls into model-space joint transforms.

Controls are plain floats (inches, degrees) so clips can blend poses with a lerp.
Legs are placed by two-bone IK from ankle targets; arms either hold the rifle (IK to
the grip and the foregrip, the rifle placed in the chest's frame) or swing freely
(forward kinematics). Joint positions always come from forward kinematics over the
bind offsets, so bone lengths never change.
"""
from __future__ import annotations

import numpy as np

from .mathutil import (IDENTITY, X, Y, Z, qaxis, qconj, qeuler, qmul, qrot, qslerp,
                       rotation_between_frames, unit)
from .skeleton import Skeleton

# the right hand grips the pistol grip with the hand pitched 45 degrees forward of the rifle
R_GRIP = qaxis(-Y, 45.0)
# the left hand cups the handguard from the left, fingers pointing right and down
R_LEFT = qaxis(X, -63.4)
LEFT_WRIST_ON_RIFLE = np.array([7.0, 3.0, -0.8])
# where the left hand takes the magazine (reload), in the rifle's frame
LEFT_WRIST_ON_MAGAZINE = np.array([2.4, 2.6, -3.6])

NEUTRAL: dict[str, float] = {
    "hx": 0.0, "hy": 0.0, "hz": 37.0, "h_yaw": 0.0, "h_pitch": 0.0, "h_roll": 0.0,
    "s1_pitch": 0.0, "s1_yaw": 0.0, "s1_roll": 0.0, "s2_pitch": 0.0, "s2_yaw": 0.0, "s2_roll": 0.0,
    "neck_pitch": 0.0, "neck_yaw": 0.0, "head_pitch": 0.0, "head_yaw": 0.0, "head_roll": 0.0,
    "l_clav_up": 0.0, "r_clav_up": 0.0, "l_clav_fwd": 0.0, "r_clav_fwd": 0.0,
    # ankle targets (model space), foot pitch (toe down +), toe bend (toe up +), knee pole out
    "l_ax": 0.0, "l_ay": 4.3, "l_az": 3.5, "l_pitch": 0.0, "l_toe": 0.0, "l_knee_out": 8.0,
    "r_ax": 0.0, "r_ay": -4.3, "r_az": 3.5, "r_pitch": 0.0, "r_toe": 0.0, "r_knee_out": 8.0,
    # rifle in the chest (spine_2) frame: position of the weapon joint, w_yaw, w_pitch (muzzle down +), w_roll
    "rx": 12.0, "ry": -3.0, "rz": -3.0, "w_yaw": 20.0, "w_pitch": 25.0, "w_roll": 0.0,
    # left hand: on the foregrip, or lh = 1 at (lhx, lhy, lhz) in the chest frame, or lm = 1 on the magazine
    "lh": 0.0, "lhx": 6.0, "lhy": 6.0, "lhz": -8.0, "lm": 0.0,
    # free (FK) arms: swing forward, out, elbow flex; rifle pitch when carried one-handed
    "l_fwd": 0.0, "l_out": 6.0, "l_elbow": 15.0, "r_fwd": 0.0, "r_out": 6.0, "r_elbow": 15.0,
    "carry_pitch": 10.0, "carry_yaw": 0.0,
}


class Rig:
    """Evaluates pose controls for one skeleton."""

    def __init__(self, sk: Skeleton, scale: float) -> None:
        self.sk = sk
        self.scale = scale
        self.weapon_offset = sk.offset("weapon")

    def pose(self, c: dict[str, float], arms: str) -> tuple[np.ndarray, np.ndarray]:
        """Model-space (Q, P) per joint. arms: 'rifle' (two hands), 'carry' (right hand), 'free'."""
        sk, s = self.sk, self.scale
        J = len(sk.names)
        self.Q = np.tile(IDENTITY, (J, 1))
        self.P = np.zeros((J, 3))
        self._set("hips", qeuler(c["h_yaw"], c["h_pitch"], c["h_roll"]),
                  np.array([c["hx"], c["hy"], c["hz"]]) * s, root=True)
        self._local("spine_1", qeuler(c["s1_yaw"], c["s1_pitch"], c["s1_roll"]))
        self._local("spine_2", qeuler(c["s2_yaw"], c["s2_pitch"], c["s2_roll"]))
        self._local("neck", qeuler(c["neck_yaw"], c["neck_pitch"], 0.0))
        self._local("head", qeuler(c["head_yaw"], c["head_pitch"], c["head_roll"]))
        self._local("l_shoulder", qmul(qaxis(-Z, c["l_clav_fwd"]), qaxis(X, c["l_clav_up"])))
        self._local("r_shoulder", qmul(qaxis(Z, c["r_clav_fwd"]), qaxis(-X, c["r_clav_up"])))
        if arms == "rifle":
            self._rifle_arms(c)
        else:
            self._fk_arm("l", c)
            if arms == "carry":
                self._carry_arm(c)
            else:
                self._fk_arm("r", c)
                self._local("weapon", qconj(R_GRIP))
        for side in ("l", "r"):
            self._leg(side, c)
        return self.Q, self.P

    # -- helpers -------------------------------------------------------------
    def _set(self, name: str, q: np.ndarray, pos: np.ndarray | None = None, root: bool = False) -> None:
        """Set a joint's model rotation; its position follows from the parent (FK)."""
        j = self.sk.index(name)
        self.Q[j] = q / np.linalg.norm(q)
        if root:
            self.P[j] = pos
        else:
            p = self.sk.parents[j]
            self.P[j] = self.P[p] + qrot(self.Q[p], self.sk.offset(name))

    def _local(self, name: str, q_local: np.ndarray) -> None:
        p = self.sk.parents[self.sk.index(name)]
        self._set(name, qmul(self.Q[p], q_local))

    def _chest(self) -> tuple[np.ndarray, np.ndarray]:
        j = self.sk.index("spine_2")
        return self.Q[j], self.P[j]

    def _two_bone(self, upper: str, lower: str, end: str, target: np.ndarray, pole: np.ndarray,
                  hinge0: np.ndarray) -> None:
        """Place upper/lower so that `end` reaches target (clamped), bending toward pole."""
        sk = self.sk
        a = np.linalg.norm(sk.offset(lower))
        b = np.linalg.norm(sk.offset(end))
        self._set(upper, self.Q[sk.parents[sk.index(upper)]])   # position only, for now
        root = self.P[sk.index(upper)]
        u = target - root
        dist = float(np.clip(np.linalg.norm(u), abs(a - b) + 1e-3, (a + b) * 0.9995))
        u = unit(u)
        w = pole - np.dot(pole, u) * u
        w = unit(w)
        cos_a = (a * a + dist * dist - b * b) / (2 * a * dist)
        sin_a = np.sqrt(max(0.0, 1 - cos_a * cos_a))
        mid = root + a * (cos_a * u + sin_a * w)
        hinge = -unit(np.cross(u, w))
        self._set(upper, rotation_between_frames(sk.offset(lower), hinge0, mid - root, hinge))
        self._set(lower, rotation_between_frames(sk.offset(end), hinge0, root + dist * u - mid, hinge))

    def _rifle_pose(self, c: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
        qc, pc = self._chest()
        qw = qmul(qc, qeuler(c["w_yaw"], c["w_pitch"], c["w_roll"]))
        pw = pc + qrot(qc, np.array([c["rx"], c["ry"], c["rz"]]) * self.scale)
        return qw, pw

    def _rifle_arms(self, c: dict[str, float]) -> None:
        qc, _ = self._chest()
        qw, pw = self._rifle_pose(c)
        q_hand = qmul(qw, R_GRIP)
        wrist = pw - qrot(q_hand, self.weapon_offset)
        self._two_bone("r_upper_arm", "r_lower_arm", "r_hand", wrist,
                       qrot(qc, np.array([-0.35, -0.55, -1.0])), -Y)
        self._set("r_hand", q_hand)
        self._set("weapon", qw)
        grip = pw + qrot(qw, LEFT_WRIST_ON_RIFLE * self.scale)
        mag = pw + qrot(qw, LEFT_WRIST_ON_MAGAZINE * self.scale)
        q_rifle_hand = qmul(qw, R_LEFT)
        free = self._chest()[1] + qrot(qc, np.array([c["lhx"], c["lhy"], c["lhz"]]) * self.scale)
        t_free = float(np.clip(c["lh"], 0.0, 1.0))
        t_mag = float(np.clip(c["lm"], 0.0, 1.0 - t_free))
        on_rifle = grip + (mag - grip) * (t_mag / max(1e-9, 1.0 - t_free)) if t_free < 1 else grip
        target = on_rifle + (free - on_rifle) * t_free
        self._two_bone("l_upper_arm", "l_lower_arm", "l_hand", target,
                       qrot(qc, np.array([-0.35, 0.55, -1.0])), -Y)
        lower_q = self.Q[self.sk.index("l_lower_arm")]
        self._set("l_hand", qslerp(q_rifle_hand, qmul(lower_q, qaxis(-Y, 20.0)), t_free))

    def _fk_arm(self, side: str, c: dict[str, float]) -> None:
        out_axis = X if side == "l" else -X
        self._local(f"{side}_upper_arm", qmul(qaxis(-Y, c[f"{side}_fwd"]), qaxis(out_axis, c[f"{side}_out"])))
        self._local(f"{side}_lower_arm", qaxis(-Y, c[f"{side}_elbow"]))
        self._local(f"{side}_hand", qaxis(-Y, 0.3 * c[f"{side}_elbow"]))

    def _carry_arm(self, c: dict[str, float]) -> None:
        """Right arm carrying the rifle at the hip, muzzle forward and a little down."""
        self._fk_arm("r", c)
        hips_q = self.Q[self.sk.index("hips")]
        qw = qmul(hips_q, qeuler(c["carry_yaw"], c["carry_pitch"], 0.0))
        self._set("r_hand", qmul(qw, R_GRIP))
        self._set("weapon", qw)

    def _leg(self, side: str, c: dict[str, float]) -> None:
        sk, s = self.sk, self.scale
        hips_q = self.Q[sk.index("hips")]
        yaw_only = qaxis(Z, c["h_yaw"])
        out = 1.0 if side == "l" else -1.0
        pole = qrot(yaw_only, qrot(qaxis(Z, out * c[f"{side}_knee_out"]), X))
        # keep the pole in front of the knee even when the pelvis pitches
        pole = unit(pole + 0.3 * qrot(hips_q, X))
        target = np.array([c[f"{side}_ax"], c[f"{side}_ay"], c[f"{side}_az"]]) * s
        self._two_bone(f"{side}_thigh", f"{side}_shin", f"{side}_foot", target, pole, Y)
        foot_q = qmul(yaw_only, qaxis(Y, c[f"{side}_pitch"]))
        self._set(f"{side}_foot", foot_q)
        self._local(f"{side}_toe", qaxis(-Y, c[f"{side}_toe"]))


def to_local(sk: Skeleton, Q: np.ndarray, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Parent-relative (positions, quaternions) from model-space joint transforms."""
    lp = np.zeros_like(P)
    lq = np.zeros_like(Q)
    for j, p in enumerate(sk.parents):
        if p < 0:
            lp[j], lq[j] = P[j], Q[j]
        else:
            inv = qconj(Q[p])
            lp[j] = qrot(inv, P[j] - P[p])
            lq[j] = qmul(inv, Q[j])
    return lp, lq
