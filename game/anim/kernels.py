"""numba kernels: fused sample + blend + local-to-model, and skinning with normals.

Imported only through :mod:`game.anim.jit`, which sets the cache folder first and
falls back to the numpy code when numba is missing. Each kernel gives the results of
the numpy functions it replaces (``blend.evaluate_batch``, ``CpuSkin.positions``) to
1e-6: the same float32 sampling and slerp formulas, in the same order per joint; the
hierarchy is composed as quaternion + translation in float64 (the numpy code
multiplies float32 matrices: the same transform, rounded less).

Why numba rather than restructured numpy: one character is about 200 small numpy calls
(per hierarchy level, per layer), so it can never come near 30 us; and slerp needs
acos and sin per joint, which numpy can only run as separate passes over memory.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

F0 = np.float32(0.0)
F1 = np.float32(1.0)


@njit(cache=True)
def frame_pair(time, rate, frames, loop):
    """``clip.frame_coords`` for one layer: (frame0, frame1, alpha as float32)."""
    last = frames - 1
    duration = last / rate
    looped = time % duration if duration > 0 else 0.0
    t = looped if loop else min(max(time, 0.0), duration)
    f = t * rate
    f0 = max(min(int(math.floor(f)), last), 0)
    f1 = min(f0 + 1, last)
    alpha = f - f0 if f1 > f0 else 0.0
    return f0, f1, np.float32(alpha)


# Taylor coefficients of sin and cos: on [0, pi/2] (slerp's t * theta on the shortest
# path) 9 and 10 terms are exact to 5e-14, below any float32 input's rounding.
SIN = tuple(float((-1) ** k / math.factorial(2 * k + 1)) for k in range(9))
COS = tuple(float((-1) ** k / math.factorial(2 * k)) for k in range(10))


@njit(cache=True, inline="always", error_model="numpy")
def sin_cos(x):
    """sin and cos of x in [0, pi/2] by polynomials: half the time of libm's sincos."""
    z = x * x
    s = SIN[8]
    for k in range(7, -1, -1):
        s = s * z + SIN[k]
    c = COS[9]
    for k in range(8, -1, -1):
        c = c * z + COS[k]
    return s * x, c


@njit(cache=True, inline="always", error_model="numpy")
def slerp_weights(theta, sin_theta, cos_theta, t):
    """slerp's weights (wa, wb) for angle theta: sin((1 - t) theta) / sin theta and
    sin(t theta) / sin theta, from one sin/cos pair of t theta; lerp's where sin theta
    < 1e-4 (``quat.slerp``'s rule)."""
    if sin_theta < 1e-4:
        return 1.0 - t, t
    st, ct = sin_cos(t * theta)
    wb = st / sin_theta
    return ct - cos_theta * wb, wb


@njit(cache=True, inline="always", error_model="numpy")
def slerp64(ax, ay, az, aw, bx, by, bz, bw, t):
    """``quat.slerp`` in float64: shortest path, lerp where sin(theta) < 1e-4."""
    dot = ax * bx + ay * by + az * bz + aw * bw
    cos_theta = min(abs(dot), 1.0)
    wa, wb = slerp_weights(math.acos(cos_theta), math.sqrt(1.0 - cos_theta * cos_theta), cos_theta, t)
    if dot < 0.0:
        wb = -wb
    return wa * ax + wb * bx, wa * ay + wb * by, wa * az + wb * bz, wa * aw + wb * bw


@njit(cache=True, inline="always", error_model="numpy")
def _key(tracks, pairs, row0, row1, a, local, j):
    """The local pose between two stacked key rows at alpha a, into local[j] (x, y, z,
    qx, qy, qz, qw). pairs[row0] holds the angle to the same joint's key one frame later
    (theta, sin, cos, sign), computed once per clip bank, so one sin/cos pair is left."""
    if a == 0.0:  # on a key: slerp gives the key itself
        for c in range(7):
            local[j, c] = tracks[row0, c]
        return
    for c in range(3):
        x0 = np.float64(tracks[row0, c])
        local[j, c] = x0 + a * (np.float64(tracks[row1, c]) - x0)
    wa, wb = slerp_weights(pairs[row0, 0], pairs[row0, 1], pairs[row0, 2], a)
    wb *= pairs[row0, 3]
    for c in range(3, 7):
        local[j, c] = wa * np.float64(tracks[row0, c]) + wb * np.float64(tracks[row1, c])


@njit(cache=True, error_model="numpy")
def _pose(n, tracks, pairs, offset, frames, rate, loops, mask, parents, layers, out, local, model, rows):
    """One character: every joint from its topmost fully-set layer, fading layers above
    blended in (``blend.sample_blended``), then composed to model space into out[n].
    Alphas and weights are rounded to float32 as the numpy code does, then all is float64.
    ``layers`` (N, L, 4): clip index, time, weight and loop (1, 0, or -1 for the clip's
    own flag) of each layer, bottom up. ``local``, ``model`` (J, 7) and ``rows`` (6, L)
    are scratch."""
    joints = parents.shape[0]
    count = layers.shape[1]
    for layer in range(count):
        c = int(layers[n, layer, 0])
        flag = layers[n, layer, 3]
        f0, f1, a = frame_pair(layers[n, layer, 1], rate[c], frames[c], loops[c] if flag < 0 else flag > 0)
        rows[0, layer] = (offset[c] + f0) * joints
        rows[1, layer] = (offset[c] + f1) * joints
        rows[2, layer] = np.float64(a)
        rows[3, layer] = np.float64(np.float32(layers[n, layer, 2]))
        rows[4, layer] = layers[n, layer, 2]
        rows[5, layer] = c
    for j in range(joints):
        top = 0
        for layer in range(count - 1, 0, -1):
            if rows[4, layer] >= 1.0 and mask[int(rows[5, layer]), j]:
                top = layer
                break
        _key(tracks, pairs, int(rows[0, top]) + j, int(rows[1, top]) + j, rows[2, top], local, j)
        for layer in range(top + 1, count):
            wt = rows[4, layer]
            if wt > 0.0 and wt < 1.0 and mask[int(rows[5, layer]), j]:
                _key(tracks, pairs, int(rows[0, layer]) + j, int(rows[1, layer]) + j, rows[2, layer], model, j)
                w = rows[3, layer]
                for c in range(3):
                    local[j, c] += w * (model[j, c] - local[j, c])
                qx, qy, qz, qw = slerp64(
                    local[j, 3],
                    local[j, 4],
                    local[j, 5],
                    local[j, 6],
                    model[j, 3],
                    model[j, 4],
                    model[j, 5],
                    model[j, 6],
                    w,
                )
                local[j, 3], local[j, 4], local[j, 5], local[j, 6] = qx, qy, qz, qw
    compose(parents, local, model, out, n)


@njit(cache=True, error_model="numpy")
def compose(parents, local, model, out, n):
    """Local (J, 7) poses to model-space matrices out[n] (J, 4, 4), parents before
    children: q = parent_q * local_q, p = parent_p + parent_q * local_p (float64).
    ``model`` (J, 7) is scratch."""
    for j in range(parents.shape[0]):
        lx, ly, lz = local[j, 0], local[j, 1], local[j, 2]
        qx, qy, qz, qw = local[j, 3], local[j, 4], local[j, 5], local[j, 6]
        p = parents[j]
        if p >= 0:
            ax, ay, az, aw = model[p, 3], model[p, 4], model[p, 5], model[p, 6]
            # rotate the local offset by the parent: v + w t + u x t, t = 2 u x v
            tx = 2.0 * (ay * lz - az * ly)
            ty = 2.0 * (az * lx - ax * lz)
            tz = 2.0 * (ax * ly - ay * lx)
            lx, ly, lz = (
                model[p, 0] + lx + aw * tx + (ay * tz - az * ty),
                model[p, 1] + ly + aw * ty + (az * tx - ax * tz),
                model[p, 2] + lz + aw * tz + (ax * ty - ay * tx),
            )
            qx, qy, qz, qw = (
                aw * qx + ax * qw + ay * qz - az * qy,
                aw * qy - ax * qz + ay * qw + az * qx,
                aw * qz + ax * qy - ay * qx + az * qw,
                aw * qw - ax * qx - ay * qy - az * qz,
            )
        model[j, 0], model[j, 1], model[j, 2] = lx, ly, lz
        model[j, 3], model[j, 4], model[j, 5], model[j, 6] = qx, qy, qz, qw
        xx, yy, zz = qx * qx, qy * qy, qz * qz
        xy, xz, yz, wx, wy, wz = qx * qy, qx * qz, qy * qz, qw * qx, qw * qy, qw * qz
        out[n, j, 0, 0] = 1.0 - 2.0 * (yy + zz)
        out[n, j, 0, 1] = 2.0 * (xy - wz)
        out[n, j, 0, 2] = 2.0 * (xz + wy)
        out[n, j, 0, 3] = lx
        out[n, j, 1, 0] = 2.0 * (xy + wz)
        out[n, j, 1, 1] = 1.0 - 2.0 * (xx + zz)
        out[n, j, 1, 2] = 2.0 * (yz - wx)
        out[n, j, 1, 3] = ly
        out[n, j, 2, 0] = 2.0 * (xz - wy)
        out[n, j, 2, 1] = 2.0 * (yz + wx)
        out[n, j, 2, 2] = 1.0 - 2.0 * (xx + yy)
        out[n, j, 2, 3] = lz
        out[n, j, 3, 0] = 0.0
        out[n, j, 3, 1] = 0.0
        out[n, j, 3, 2] = 0.0
        out[n, j, 3, 3] = 1.0


@njit(cache=True)
def evaluate(tracks, pairs, offset, frames, rate, loops, mask, parents, layers, out):
    """Sample + blend + compose N characters (layers (N, L, 4), see :func:`_pose`) into
    out (N, J, 4, 4), one thread."""
    joints = parents.shape[0]
    local = np.empty((joints, 7))
    model = np.empty((joints, 7))
    rows = np.empty((6, layers.shape[1]))
    for n in range(layers.shape[0]):
        _pose(n, tracks, pairs, offset, frames, rate, loops, mask, parents, layers, out, local, model, rows)


@njit(cache=True, parallel=True)
def evaluate_parallel(tracks, pairs, offset, frames, rate, loops, mask, parents, layers, out):
    """:func:`evaluate` with the characters spread over the cores."""
    joints = parents.shape[0]
    for n in prange(layers.shape[0]):
        local = np.empty((joints, 7))
        model = np.empty((joints, 7))
        rows = np.empty((6, layers.shape[1]))
        _pose(n, tracks, pairs, offset, frames, rate, loops, mask, parents, layers, out, local, model, rows)


@njit(cache=True, error_model="numpy")
def palettes(mats, inverse_bind, out):
    """Skinning palettes out[n, j] = mats[n, j] @ inverse_bind[j] (rigid 4x4 matrices:
    the last row of mats is 0 0 0 1)."""
    for n in range(mats.shape[0]):
        for j in range(mats.shape[1]):
            for r in range(3):
                for c in range(4):
                    out[n, j, r, c] = (
                        mats[n, j, r, 0] * inverse_bind[j, 0, c]
                        + mats[n, j, r, 1] * inverse_bind[j, 1, c]
                        + mats[n, j, r, 2] * inverse_bind[j, 2, c]
                        + mats[n, j, r, 3] * inverse_bind[j, 3, c]
                    )
            for c in range(4):
                out[n, j, 3, c] = inverse_bind[j, 3, c]


# -- skinning --------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def skin_positions(start, joint, homo, mats, out):
    """Exact MD5 skinning in float64, every weight: out[n, v] = sum_w M[n, joint_w] @ homo_w
    (homo = [bias * weight.pos, bias]), as ``CpuSkin``'s sparse product."""
    for n in range(mats.shape[0]):
        m = mats[n]
        for v in range(start.shape[0] - 1):
            px = py = pz = 0.0
            for w in range(start[v], start[v + 1]):
                j = joint[w]
                hx, hy, hz, hb = homo[w, 0], homo[w, 1], homo[w, 2], homo[w, 3]
                px += m[j, 0, 0] * hx + m[j, 0, 1] * hy + m[j, 0, 2] * hz + m[j, 0, 3] * hb
                py += m[j, 1, 0] * hx + m[j, 1, 1] * hy + m[j, 1, 2] * hz + m[j, 1, 3] * hb
                pz += m[j, 2, 0] * hx + m[j, 2, 1] * hy + m[j, 2, 2] * hz + m[j, 2, 3] * hb
            out[n, v, 0] = px
            out[n, v, 1] = py
            out[n, v, 2] = pz


@njit(cache=True, error_model="numpy")
def palette_table(mats, inverse_bind, table):
    """Per joint the 3x4 skinning palette (model @ inverse bind) by columns: table
    (J, 12) float32, the only per-joint data a weight reads."""
    for j in range(mats.shape[0]):
        for c in range(4):
            for r in range(3):
                table[j, 3 * c + r] = (
                    mats[j, r, 0] * inverse_bind[j, 0, c]
                    + mats[j, r, 1] * inverse_bind[j, 1, c]
                    + mats[j, r, 2] * inverse_bind[j, 2, c]
                    + mats[j, r, 3] * inverse_bind[j, 3, c]
                )


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def _rotate_unit(m0, m1, m2, m3, m4, m5, m6, m7, m8, x, y, z):
    """The 3x3 matrix (by columns) times (x, y, z), renormalized (zero stays zero)."""
    a = m0 * x + m3 * y + m6 * z
    b = m1 * x + m4 * y + m7 * z
    c = m2 * x + m5 * y + m8 * z
    length = math.sqrt(a * a + b * b + c * c)
    inv = F1 / length if length > F0 else F1
    return a * inv, b * inv, c * inv


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def _skin_range(first, stop, start, joint, weight, table, positions, normals, tangents, out_pos, out_nrm, out_tan):
    """Vertices [first, stop) by the GPU's formula (shaders/common/skinning.glsl) with
    every weight: the weight-blended palette times the bind position; its rotation part
    times the bind normal and tangent, renormalized."""
    has_tangents = tangents.shape[0] > 0
    one = np.uint64(1)
    for v in range(first, stop):
        m0 = m1 = m2 = m3 = m4 = m5 = m6 = m7 = m8 = m9 = m10 = m11 = F0
        # unsigned weight indices: no negative-index wraparound per load (about 15% faster)
        w, end = np.uint64(start[v]), np.uint64(start[v + 1])
        while w < end:
            j = joint[w]
            b = weight[w]
            m0 += b * table[j, 0]
            m1 += b * table[j, 1]
            m2 += b * table[j, 2]
            m3 += b * table[j, 3]
            m4 += b * table[j, 4]
            m5 += b * table[j, 5]
            m6 += b * table[j, 6]
            m7 += b * table[j, 7]
            m8 += b * table[j, 8]
            m9 += b * table[j, 9]
            m10 += b * table[j, 10]
            m11 += b * table[j, 11]
            w += one
        x, y, z = positions[v, 0], positions[v, 1], positions[v, 2]
        out_pos[v, 0] = m0 * x + m3 * y + m6 * z + m9
        out_pos[v, 1] = m1 * x + m4 * y + m7 * z + m10
        out_pos[v, 2] = m2 * x + m5 * y + m8 * z + m11
        x, y, z = _rotate_unit(m0, m1, m2, m3, m4, m5, m6, m7, m8, normals[v, 0], normals[v, 1], normals[v, 2])
        out_nrm[v, 0], out_nrm[v, 1], out_nrm[v, 2] = x, y, z
        if has_tangents:
            x, y, z = _rotate_unit(m0, m1, m2, m3, m4, m5, m6, m7, m8, tangents[v, 0], tangents[v, 1], tangents[v, 2])
            out_tan[v, 0], out_tan[v, 1], out_tan[v, 2] = x, y, z
            out_tan[v, 3] = tangents[v, 3]


@njit(cache=True, error_model="numpy", fastmath=True)
def skin(start, joint, weight, table, positions, normals, tangents, out_pos, out_nrm, out_tan):
    """Positions, normals and tangents of every vertex, one thread."""
    _skin_range(
        0, start.shape[0] - 1, start, joint, weight, table, positions, normals, tangents, out_pos, out_nrm, out_tan
    )


@njit(cache=True, parallel=True, error_model="numpy", fastmath=True)
def skin_parallel(start, joint, weight, table, positions, normals, tangents, out_pos, out_nrm, out_tan, chunk):
    """:func:`skin` in chunks of vertices spread over the cores."""
    count = start.shape[0] - 1
    for c in prange((count + chunk - 1) // chunk):
        first = c * chunk
        _skin_range(
            first,
            min(first + chunk, count),
            start,
            joint,
            weight,
            table,
            positions,
            normals,
            tangents,
            out_pos,
            out_nrm,
            out_tan,
        )
