"""Small MD5 texts for tests, and a random-model generator with a known answer."""

from __future__ import annotations

import numpy as np

from game.anim.quat import qmul, qnormalize, qrot

MESH = """MD5Version 10
commandline "test"

numJoints 2
numMeshes 1

joints {
\t"root"\t-1 ( 0 0 0 ) ( 0 0 0 )\t\t// the root
\t"tip bone"\t0 ( 0 0 10 ) ( 0 0 0 )
}

mesh {
\tshader "skin"
\tnumverts 3
\tvert 0 ( 0 0 ) 0 1
\tvert 1 ( 1 0 ) 1 2
\tvert 2 ( 0 1 ) 3 1

\tnumtris 1
\ttri 0 0 1 2

\tnumweights 4
\tweight 0 0 1.0 ( 1 0 0 )
\tweight 1 0 0.5 ( 0 1 0 )
\tweight 2 1 0.5 ( 0 1 -10 )
\tweight 3 1 1.0 ( 0 0 1 )
}
"""

ANIM = """MD5Version 10
commandline ""

numFrames 2
numJoints 2
frameRate 24
numAnimatedComponents 4

hierarchy {
\t"root"\t-1 0 0
\t"tip bone"\t0 57 0\t// Tx Qx Qy Qz
}

bounds {
\t( -1 -1 -1 ) ( 1 1 11 )
\t( -1 -1 -1 ) ( 1 1 11 )
}

baseframe {
\t( 0 0 0 ) ( 0 0 0 )
\t( 0 0 10 ) ( 0 0 0 )
}

frame 0 {
\t0 0 0 0
}

frame 1 {
\t2 0.3826834 0 0
}
"""


def line_of(text: str, needle: str) -> int:
    """1-based line holding ``needle`` (the first one)."""
    for number, line in enumerate(text.splitlines(), 1):
        if needle in line:
            return number
    raise AssertionError(f"{needle!r} not in text")


def _fmt(values) -> str:
    return " ".join(f"{v:.10f}" for v in values)


def random_model(seed: int, joints: int = 6, verts: int = 20, frames: int = 4):
    """A random skeleton, mesh and animation as MD5 text, with the answers worked out
    independently (per-vertex loops, no shared code with the compiler).

    Returns (mesh_text, anim_text, expected) where expected holds bind-pose vertex
    positions and per-frame vertex positions in the MD5 frame.
    """
    rng = np.random.default_rng(seed)
    parents = [-1] + [int(rng.integers(0, j)) for j in range(1, joints)]

    def rand_quat(n):
        q = qnormalize(rng.normal(size=(n, 4)))
        return np.where(q[:, 3:4] > 0, -q, q)  # MD5 stores w <= 0

    local_pos = rng.normal(scale=5.0, size=(frames, joints, 3))
    local_quat = np.stack([rand_quat(joints) for _ in range(frames)])
    bind_local_pos = rng.normal(scale=5.0, size=(joints, 3))
    bind_local_quat = rand_quat(joints)

    def to_model(lp, lq):
        mp, mq = np.zeros((joints, 3)), np.zeros((joints, 4))
        for j in range(joints):
            p = parents[j]
            if p < 0:
                mp[j], mq[j] = lp[j], lq[j]
            else:
                mp[j] = mp[p] + qrot(mq[p], lp[j])
                mq[j] = qmul(mq[p], lq[j])
        return mp, mq

    bind_pos, bind_quat = to_model(bind_local_pos, bind_local_quat)
    bind_quat = np.where(bind_quat[:, 3:4] > 0, -bind_quat, bind_quat)
    counts = rng.integers(1, 5, size=verts)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    weights = []
    for v in range(verts):
        bias = rng.random(counts[v]) + 0.1
        bias /= bias.sum()
        for k in range(counts[v]):
            weights.append((int(rng.integers(0, joints)), float(bias[k]), rng.normal(scale=3.0, size=3)))
    tris = [(v, (v + 1) % verts, (v + 2) % verts) for v in range(verts - 2)]

    def skin(mp, mq):
        out = np.zeros((verts, 3))
        for v in range(verts):
            for w in range(starts[v], starts[v] + counts[v]):
                j, b, wp = weights[w]
                out[v] += b * (mp[j] + qrot(mq[j], wp))
        return out

    lines = ["MD5Version 10", 'commandline ""', "", f"numJoints {joints}", "numMeshes 1", "", "joints {"]
    for j in range(joints):
        lines.append(f'\t"j{j}" {parents[j]} ( {_fmt(bind_pos[j])} ) ( {_fmt(bind_quat[j, :3])} )')
    lines += ["}", "", "mesh {", '\tshader "random"', f"\tnumverts {verts}"]
    for v in range(verts):
        lines.append(f"\tvert {v} ( {rng.random():.4f} {rng.random():.4f} ) {starts[v]} {counts[v]}")
    lines.append(f"\tnumtris {len(tris)}")
    lines += [f"\ttri {t} {a} {b} {c}" for t, (a, b, c) in enumerate(tris)]
    lines.append(f"\tnumweights {len(weights)}")
    for w, (j, b, wp) in enumerate(weights):
        lines.append(f"\tweight {w} {j} {b:.10f} ( {_fmt(wp)} )")
    lines += ["}", ""]
    mesh_text = "\n".join(lines)

    # anim: every joint fully animated except joint 1 (if any) which animates Tx and Qz only
    flags = [63] * joints
    if joints > 1:
        flags[1] = 1 | 32
    comps = sum(bin(f).count("1") for f in flags)
    base_pos = bind_local_pos
    base_quat = bind_local_quat
    alines = [
        "MD5Version 10",
        'commandline ""',
        "",
        f"numFrames {frames}",
        f"numJoints {joints}",
        "frameRate 24",
        f"numAnimatedComponents {comps}",
        "",
        "hierarchy {",
    ]
    start = 0
    for j in range(joints):
        alines.append(f'\t"j{j}" {parents[j]} {flags[j]} {start}')
        start += bin(flags[j]).count("1")
    alines += ["}", "", "bounds {"] + ["\t( -1 -1 -1 ) ( 1 1 1 )"] * frames + ["}", "", "baseframe {"]
    for j in range(joints):
        alines.append(f"\t( {_fmt(base_pos[j])} ) ( {_fmt(base_quat[j, :3])} )")
    alines.append("}")
    expected_frames = []
    frame_locals = []
    for f in range(frames):
        lp, lq = local_pos[f].copy(), local_quat[f].copy()
        if joints > 1:  # unflagged components come from the baseframe
            lp[1, 1:] = base_pos[1, 1:]
            x, y = base_quat[1, 0], base_quat[1, 1]
            z = np.sign(lq[1, 2]) * 0.8 * np.sqrt(max(0.0, 1 - x * x - y * y))
            xyz = np.array([x, y, z])
            lq[1] = np.concatenate([xyz, [-np.sqrt(max(0.0, 1 - xyz @ xyz))]])
        comps_f = []
        for j in range(joints):
            values = list(lp[j]) + list(lq[j, :3])
            comps_f += [values[b] for b in range(6) if flags[j] >> b & 1]
        alines += ["", f"frame {f} {{", "\t" + _fmt(comps_f), "}"]
        mp, mq = to_model(lp, lq)
        expected_frames.append(skin(mp, mq))
        frame_locals.append((lp, lq))

    def between(f0: int, alpha: float) -> np.ndarray:
        """Vertices at frame f0 + alpha: lerp / scalar shortest-path slerp per joint."""
        (p0, q0), (p1, q1) = frame_locals[f0], frame_locals[f0 + 1]
        lp = p0 + alpha * (p1 - p0)
        lq = np.zeros_like(q0)
        for j in range(joints):
            a, b = q0[j], q1[j].copy()
            d = float(a @ b)
            if d < 0:
                b, d = -b, -d
            theta = np.arccos(min(1.0, d))
            if theta < 1e-6:
                lq[j] = a
            else:
                lq[j] = (np.sin((1 - alpha) * theta) * a + np.sin(alpha * theta) * b) / np.sin(theta)
        return skin(*to_model(lp, lq))

    anim_text = "\n".join(alines) + "\n"
    expected = {
        "bind": skin(bind_pos, bind_quat),
        "frames": np.stack(expected_frames),
        "between": between,
        "local_pos": local_pos,
        "local_quat": local_quat,
    }
    return mesh_text, anim_text, expected
