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
from llvmlite import ir
from numba import njit, prange, types
from numba.core import cgutils
from numba.extending import intrinsic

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


# The skinning kernel blends each vertex's palette rows (12 floats: a 3x4 matrix by
# columns) in SIMD registers, 4 vertices at a time (an 8- and a 4-float multiply-add per
# weight where scalar code does 12), and stores the blended matrices transposed: one row
# of BLOCK floats per matrix entry. The positions, normals and tangents of the block's
# vertices are then loops over contiguous rows, which LLVM vectorizes across vertices
# (8 per AVX2 register; flat slices indexed by the block's own counter, so it can bound
# every access). numba turns LLVM's SLP vectorizer off (a miscompilation, numba #8705),
# so the per-row blend is LLVM vector code written out in the intrinsic below. 100k
# vertices x 4 weights, one core, in the same process: 70-80 M v/s with tangents, 120-133
# without, where the scalar per-vertex kernel before gave 35-39 and 48-54
# (docs/anim-kernels.md).

BLOCK = 64  # vertices per block: 12 rows of 64 floats (3 KB) stay in L1
LANES = 4  # vertices blended together (the 4x4 transposes)
_CONTRACT = ("contract",)  # the blend's multiply-adds may fuse (FMA), nothing else
# fastmath without "afn"/"arcp": the vectorized normalization keeps sqrt and a division
# (no reciprocal square root estimate), so the vector loop and its scalar remainder round
# alike and a vertex's result never depends on where a block or a parallel chunk ends
EXACT_ROOT = {"nnan", "ninf", "nsz", "contract"}


def _splat(builder, value, width):
    vec = ir.VectorType(value.type, width)
    first = builder.insert_element(ir.Constant(vec, ir.Undefined), value, ir.Constant(ir.IntType(32), 0))
    return builder.shuffle_vector(first, first, ir.Constant(ir.VectorType(ir.IntType(32), width), [0] * width))


def _shuffle(builder, a, b, mask):
    return builder.shuffle_vector(a, b, ir.Constant(ir.VectorType(ir.IntType(32), len(mask)), mask))


def _transpose4(builder, rows):
    """Four vectors of 4 (or 8) floats: the 4x4 transpose of each 4-float half
    (unpacklo/hi then movlh/hl, as _MM_TRANSPOSE4_PS)."""
    width = rows[0].type.count

    def mask(base):  # base indexes 0-3 in the first vector, 4-7 in the second
        return [m + h if m < 4 else width + m - 4 + h for h in range(0, width, 4) for m in base]

    lo, hi = mask([0, 4, 1, 5]), mask([2, 6, 3, 7])
    ml, mh = mask([0, 1, 4, 5]), mask([2, 3, 6, 7])
    r0, r1, r2, r3 = rows
    t0, t1 = _shuffle(builder, r0, r1, lo), _shuffle(builder, r0, r1, hi)
    t2, t3 = _shuffle(builder, r2, r3, lo), _shuffle(builder, r2, r3, hi)
    return [
        _shuffle(builder, t0, t2, ml),
        _shuffle(builder, t0, t2, mh),
        _shuffle(builder, t1, t3, ml),
        _shuffle(builder, t1, t3, mh),
    ]


@intrinsic
def _blend4(typingctx, start, joint, weight, table, v, blk, i):
    """Vertices v..v+3: sum over their weights of weight * table[joint] (12 floats),
    stored transposed: blk[c * BLOCK + i + lane] = entry c of vertex v + lane.

    ``joint`` and ``weight`` either (V, K), every vertex K slots (zero weights pad),
    one loop over k for the 4 vertices; or flat (W,) with ``start`` (V + 1,) the CSR
    offsets, one loop per vertex. Rows v..v+3 must exist (the layouts are padded)."""
    arrays = (start, joint, weight, table, blk)
    if not all(isinstance(a, types.Array) and a.layout == "C" for a in arrays):
        return None  # the codegen reads C-contiguous rows
    floats = weight.dtype == table.dtype == blk.dtype == types.float32
    if not (floats and isinstance(joint.dtype, types.Integer) and start.dtype == types.int64 and table.ndim == 2):
        return None
    if not v == i == types.int64:  # vertex and block offsets: 64-bit indices
        return None
    sig = types.void(start, joint, weight, table, v, blk, i)
    dense = joint.ndim == 2

    def codegen(context, builder, sig, args):
        sa, ja, wa, ta = (
            context.make_array(t)(context, builder, a) for t, a in zip(sig.args[:4], args[:4], strict=True)
        )
        ba = context.make_array(sig.args[5])(context, builder, args[5])
        v, i = args[4], args[6]
        i64, f32 = ir.IntType(64), ir.FloatType()
        v8, v4 = ir.VectorType(f32, 8), ir.VectorType(f32, 4)
        row_len = cgutils.unpack_tuple(builder, ta.shape, 2)[1]
        jdtype = sig.args[1].dtype

        def at(ptr, index):
            return builder.gep(ptr, [index], inbounds=True)

        def weight_term(w):
            """weight[w] * table[joint[w]] as 8 + 4 floats."""
            j = builder.load(at(ja.data, w))
            j = builder.sext(j, i64) if jdtype.signed else builder.zext(j, i64)
            b = builder.load(at(wa.data, w))
            row = at(ta.data, builder.mul(j, row_len))
            t_lo = builder.load(builder.bitcast(row, v8.as_pointer()), align=4)
            t_hi = builder.load(builder.bitcast(at(row, ir.Constant(i64, 8)), v4.as_pointer()), align=4)
            return builder.fmul(_splat(builder, b, 8), t_lo, flags=_CONTRACT), builder.fmul(
                _splat(builder, b, 4), t_hi, flags=_CONTRACT
            )

        def loop(first, end, lanes):
            """Accumulate weight_term over [first[l], end[l]) for each lane l in one
            loop (all lanes the same trip count >= 1 when dense) or lane by lane."""
            zero8, zero4 = ir.Constant(v8, None), ir.Constant(v4, None)
            entry = builder.block
            body = builder.append_basic_block("blend.body")
            done = builder.append_basic_block("blend.done")
            builder.cbranch(builder.icmp_signed("<", first[0], end[0]), body, done)
            builder.position_at_end(body)
            w = builder.phi(i64)
            w.add_incoming(first[0], entry)
            accs = []
            for _ in range(lanes):
                lo, hi = builder.phi(v8), builder.phi(v4)
                lo.add_incoming(zero8, entry)
                hi.add_incoming(zero4, entry)
                accs.append((lo, hi))
            new = []
            for lane, (lo, hi) in enumerate(accs):
                offset = builder.sub(first[lane], first[0])
                t_lo, t_hi = weight_term(builder.add(w, offset))
                new.append((builder.fadd(lo, t_lo, flags=_CONTRACT), builder.fadd(hi, t_hi, flags=_CONTRACT)))
            w_next = builder.add(w, ir.Constant(i64, 1))
            tail = builder.block
            w.add_incoming(w_next, tail)
            for (lo, hi), (n_lo, n_hi) in zip(accs, new, strict=True):
                lo.add_incoming(n_lo, tail)
                hi.add_incoming(n_hi, tail)
            builder.cbranch(builder.icmp_signed("<", w_next, end[0]), body, done)
            builder.position_at_end(done)
            out = []
            for n_lo, n_hi in new:
                lo, hi = builder.phi(v8), builder.phi(v4)
                lo.add_incoming(zero8, entry)
                lo.add_incoming(n_lo, tail)
                hi.add_incoming(zero4, entry)
                hi.add_incoming(n_hi, tail)
                out.append((lo, hi))
            return out

        if dense:
            count = cgutils.unpack_tuple(builder, ja.shape, 2)[1]
            firsts = [builder.mul(builder.add(v, ir.Constant(i64, lane)), count) for lane in range(LANES)]
            rows = loop(firsts, [builder.add(firsts[0], count)], LANES)
        else:
            bounds = [builder.load(at(sa.data, builder.add(v, ir.Constant(i64, lane)))) for lane in range(LANES + 1)]
            rows = [loop([bounds[lane]], [bounds[lane + 1]], 1)[0] for lane in range(LANES)]
        cols_lo = _transpose4(builder, [lo for lo, _ in rows])  # entries c (first half) and c + 4
        cols_hi = _transpose4(builder, [hi for _, hi in rows])  # entries 8 + c

        def store(vec4, c):
            ptr = at(ba.data, builder.add(ir.Constant(i64, c * BLOCK), i))
            builder.store(vec4, builder.bitcast(ptr, v4.as_pointer()), align=4)

        for c in range(4):
            store(_shuffle(builder, cols_lo[c], cols_lo[c], [0, 1, 2, 3]), c)
            store(_shuffle(builder, cols_lo[c], cols_lo[c], [4, 5, 6, 7]), c + 4)
            store(cols_hi[c], c + 8)
        return context.get_dummy_value()

    return sig, codegen


@njit(cache=True, inline="always", error_model="numpy", fastmath=EXACT_ROOT)
def _rotated(blk, i, x, y, z):
    """Vertex i's blended rotation times (x, y, z), renormalized (zero stays zero)."""
    a = blk[i] * x + blk[3 * BLOCK + i] * y + blk[6 * BLOCK + i] * z
    b = blk[BLOCK + i] * x + blk[4 * BLOCK + i] * y + blk[7 * BLOCK + i] * z
    c = blk[2 * BLOCK + i] * x + blk[5 * BLOCK + i] * y + blk[8 * BLOCK + i] * z
    length2 = a * a + b * b + c * c
    inv = F1 / math.sqrt(length2) if length2 > F0 else F1
    return a * inv, b * inv, c * inv


@njit(cache=True, inline="always", error_model="numpy", fastmath=EXACT_ROOT)
def _normals(blk, n, nrm, o_nrm):
    """The block's n normals (flat slices, indexed by the block's own counter: LLVM
    then bounds every access and vectorizes across vertices)."""
    for i in range(n):
        o_nrm[3 * i], o_nrm[3 * i + 1], o_nrm[3 * i + 2] = _rotated(blk, i, nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2])


@njit(cache=True, inline="always", error_model="numpy", fastmath=EXACT_ROOT)
def _normals_tangents(blk, n, nrm, o_nrm, tan, o_tan):
    """:func:`_normals` and the tangents (w copied) in one loop: the block's rotation
    rows read once (about 5% faster than two loops)."""
    for i in range(n):
        o_nrm[3 * i], o_nrm[3 * i + 1], o_nrm[3 * i + 2] = _rotated(blk, i, nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2])
        o_tan[4 * i], o_tan[4 * i + 1], o_tan[4 * i + 2] = _rotated(blk, i, tan[4 * i], tan[4 * i + 1], tan[4 * i + 2])
        o_tan[4 * i + 3] = tan[4 * i + 3]


@njit(cache=True, inline="always", error_model="numpy", fastmath=EXACT_ROOT)
def _skin_range(first, stop, start, joint, weight, table, positions, normals, tangents, out_pos, out_nrm, out_tan):
    """Vertices [first, stop) (first a multiple of LANES) by the GPU's formula
    (shaders/common/skinning.glsl) with every weight: the weight-blended palette times
    the bind position; its rotation part times the bind normal and tangent,
    renormalized."""
    blk = np.empty(12 * BLOCK, np.float32)
    pos, nrm, tan = positions.reshape(-1), normals.reshape(-1), tangents.reshape(-1)
    o_pos, o_nrm, o_tan = out_pos.reshape(-1), out_nrm.reshape(-1), out_tan.reshape(-1)
    for v0 in range(first, stop, BLOCK):
        n = min(BLOCK, stop - v0)
        for i in range(0, n, LANES):
            _blend4(start, joint, weight, table, v0 + i, blk, i)  # type: ignore[call-arg]  # numba adds typingctx
        src, dst = pos[3 * v0 : 3 * (v0 + n)], o_pos[3 * v0 : 3 * (v0 + n)]
        for i in range(n):
            x, y, z = src[3 * i], src[3 * i + 1], src[3 * i + 2]
            dst[3 * i] = blk[i] * x + blk[3 * BLOCK + i] * y + blk[6 * BLOCK + i] * z + blk[9 * BLOCK + i]
            dst[3 * i + 1] = blk[BLOCK + i] * x + blk[4 * BLOCK + i] * y + blk[7 * BLOCK + i] * z + blk[10 * BLOCK + i]
            dst[3 * i + 2] = (
                blk[2 * BLOCK + i] * x + blk[5 * BLOCK + i] * y + blk[8 * BLOCK + i] * z + blk[11 * BLOCK + i]
            )
        normals_in, normals_out = nrm[3 * v0 : 3 * (v0 + n)], o_nrm[3 * v0 : 3 * (v0 + n)]
        if tan.shape[0] > 0:
            _normals_tangents(blk, n, normals_in, normals_out, tan[4 * v0 : 4 * (v0 + n)], o_tan[4 * v0 : 4 * (v0 + n)])
        else:
            _normals(blk, n, normals_in, normals_out)


@njit(cache=True, error_model="numpy", fastmath=EXACT_ROOT)
def skin(start, joint, weight, table, positions, normals, tangents, out_pos, out_nrm, out_tan):
    """Positions, normals and tangents of every vertex, one thread. ``joint`` and
    ``weight`` dense (V', K) or CSR (W,) with ``start`` (V' + 1,), V' >= V rounded up to
    LANES (see :func:`_blend4`); ``tangents`` and ``out_tan`` (0, 4) when there are none."""
    _skin_range(
        0, positions.shape[0], start, joint, weight, table, positions, normals, tangents, out_pos, out_nrm, out_tan
    )


@njit(cache=True, parallel=True, error_model="numpy", fastmath=EXACT_ROOT)
def skin_parallel(start, joint, weight, table, positions, normals, tangents, out_pos, out_nrm, out_tan, chunk):
    """:func:`skin` in chunks of vertices spread over the cores (``chunk`` rounded up to
    a multiple of LANES: each chunk starts a group of 4)."""
    count = positions.shape[0]
    chunk = (max(chunk, 1) + LANES - 1) // LANES * LANES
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
