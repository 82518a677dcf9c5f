"""numba kernels for the particle frame: emission counts, spawn, forces, motion, the
render batches and the renderer's sprite packing, each one pass.

Imported only through :mod:`game.particles.jit`, which sets the cache folder first and
falls back to the numpy code when numba is missing. Each kernel does the float32
operations of the numpy code it replaces (simulation.py, forces.py, shapes.py, rng.py,
output.py, game/render/particles.py) in the same order, particle by particle, so
results agree to float32 rounding (sin and cos against numpy's: tested to 1e-5 over
hundreds of steps); the integer parts (random hashes, emission counts, serials, ages,
sort orders) are exact, so the same particles live, die and draw in the same order.

Why numba: a step of ~5k particles from ~100 emitters is a few hundred small numpy
calls (the spawn alone ~120 on ~60 new particles, the curl noise 12 passes of sin and
cos, the render output ~60 gathers and sorts), so numpy's per-call cost, not the
arithmetic, was most of the time.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from game.particles.curves import LUT_SIZE

_U = np.uint64
_MASK = _U(0xFFFFFFFF)
_M1, _M2 = _U(0x7FEB352D), _U(0x846CA68B)
_GOLD, _MIX, _STREAM = _U(0x9E3779B1), _U(0x85EBCA77), _U(0x632BE5AB)
_S8, _S15, _S16 = _U(8), _U(15), _U(16)
_INV24 = np.float32(1.0 / 16777216.0)
_TWO_PI = np.float32(2.0 * np.pi)
_DEG = np.float32(np.pi / 180.0)
_R1, _R2, _R3 = np.float32(1.31), np.float32(1.17), np.float32(1.23)  # forces._RATIO
F0, F1, FH = np.float32(0.0), np.float32(1.0), np.float32(0.5)
_F2 = np.float32(2.0)
_TINY = np.float32(1e-6)
_LAST = np.float32(LUT_SIZE - 1)
_LUT = np.int32(LUT_SIZE)
_NINE = np.float32(0.9)
_AREA_MIN = np.float32(1e-30)


# sin and cos of a float32 by Cody-Waite reduction to [-pi/4, pi/4] and Taylor
# polynomials in float64 (errors below 1e-16 there): libm's sinf and cosf, called 12
# times per particle by the curl noise, were most of the force pass
_PIO2_HI = 1.57079632673412561417e00  # fdlibm's pio2_1: 33 bits, k * _PIO2_HI is exact
_PIO2_LO = 6.07710050650619224932e-11
_TWO_OVER_PI = 0.63661977236758134308
_S1, _S2, _S3, _S4, _S5, _S6, _S7 = (float((-1) ** k / math.factorial(2 * k + 1)) for k in range(1, 8))
_C1, _C2, _C3, _C4, _C5, _C6, _C7, _C8 = (float((-1) ** k / math.factorial(2 * k)) for k in range(1, 9))


@njit(cache=True, error_model="numpy")
def sincos(x, out_sin, out_cos):
    """sin and cos of each float32 in ``x`` (|x| below about 1e6), as float32: one
    branch-free loop, which LLVM vectorizes."""
    for i in range(len(x)):
        xd = np.float64(x[i])
        k = np.floor(xd * _TWO_OVER_PI + 0.5)
        r = (xd - k * _PIO2_HI) - k * _PIO2_LO
        z = r * r
        s = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * (_S6 + z * _S7))))))
        c = 1.0 + z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * (_C6 + z * (_C7 + z * _C8)))))))
        q = np.int64(k)
        odd = (q & 1) == 1
        sv = c if odd else s
        cv = s if odd else c
        out_sin[i] = np.float32(-sv if (q & 2) else sv)
        out_cos[i] = np.float32(-cv if ((q + 1) & 2) else cv)


@njit(cache=True, inline="always")
def _hash(x):
    """rng.hash_u32 (lowbias32) on a uint64 holding 32 bits."""
    x ^= x >> _S16
    x = (x * _M1) & _MASK
    x ^= x >> _S15
    x = (x * _M2) & _MASK
    x ^= x >> _S16
    return x


@njit(cache=True, inline="always")
def _combine(s, c):
    """rng.combine for one seed and counter (uint64 holding 32 bits each)."""
    return _hash((_hash(s ^ ((c * _GOLD) & _MASK)) + ((c * _MIX) & _MASK)) & _MASK)


@njit(cache=True)
def uniforms(seed, serial, streams):
    """rng.uniforms: (len(serial), streams) float32 (for the tests)."""
    n = len(serial)
    out = np.empty((n, streams), np.float32)
    for i in range(n):
        base = _combine(_U(seed[i]), _U(serial[i]))
        for k in range(streams):
            h = _hash(base ^ _hash(((_U(k) * _GOLD) & _MASK) + _STREAM & _MASK))
            out[i, k] = np.float32(h >> _S8) * _INV24
    return out


@njit(cache=True, error_model="numpy")
def forces(
    pos,
    vel,
    age,
    tmpl,
    inst,
    dt,
    turb,
    turb_sdt,
    turb_freq,
    phase,
    vortex,
    vx_strength,
    vx_axis,
    vx_center,
    local,
    origin,
):
    """age += dt, then turbulence (curl noise, forces.curl_noise) and vortex pushes on vel."""
    n = len(age)
    for i in range(n):
        age[i] += dt
    if turb:
        rows = np.empty(n, np.int64)
        count = 0
        for i in range(n):
            if turb_sdt[tmpl[i]] > F0:
                rows[count] = i
                count += 1
        # the six phase-shifted arguments of each row, then all their sines and cosines
        arg = np.empty(6 * count, np.float32)
        for j in range(count):
            i = rows[j]
            m = tmpl[i]
            f = turb_freq[m]
            x, y, z = pos[i, 0] * f, pos[i, 1] * f, pos[i, 2] * f
            p = phase[m]
            arg[6 * j] = y + p[0]
            arg[6 * j + 1] = _R1 * z + p[1]
            arg[6 * j + 2] = z + p[2]
            arg[6 * j + 3] = _R2 * x + p[3]
            arg[6 * j + 4] = x + p[4]
            arg[6 * j + 5] = _R3 * y + p[5]
        sn = np.empty_like(arg)
        cs = np.empty_like(arg)
        sincos(arg, sn, cs)
        for j in range(count):
            i = rows[j]
            k = turb_sdt[tmpl[i]]
            b = 6 * j
            vel[i, 0] += (sn[b + 4] * _R3 * cs[b + 5] - cs[b + 2] * sn[b + 3]) * k
            vel[i, 1] += (sn[b] * _R1 * cs[b + 1] - cs[b + 4] * sn[b + 5]) * k
            vel[i, 2] += (sn[b + 2] * _R2 * cs[b + 3] - cs[b] * sn[b + 1]) * k
    if vortex:
        for i in range(n):
            m = tmpl[i]
            if vx_strength[m] == F0:
                continue
            r0 = pos[i, 0] - (vx_center[m, 0] if local[m] else np.float32(origin[inst[i], 0]) + vx_center[m, 0])
            r1 = pos[i, 1] - (vx_center[m, 1] if local[m] else np.float32(origin[inst[i], 1]) + vx_center[m, 1])
            r2 = pos[i, 2] - (vx_center[m, 2] if local[m] else np.float32(origin[inst[i], 2]) + vx_center[m, 2])
            ax = vx_axis[m]
            t0 = ax[1] * r2 - ax[2] * r1
            t1 = ax[2] * r0 - ax[0] * r2
            t2 = ax[0] * r1 - ax[1] * r0
            norm = np.float32(math.sqrt(t0 * t0 + t1 * t1 + t2 * t2))
            scale = vx_strength[m] / max(norm, _TINY)
            vel[i, 0] += t0 * scale * dt
            vel[i, 1] += t1 * scale * dt
            vel[i, 2] += t2 * scale * dt


@njit(cache=True, error_model="numpy")
def motion(
    pos, vel, rot, spin, phi3, dpos, decay3, dvel, age, inv_life, lut, lut_speed, lut_spin, dt, speed, spin_curve
):
    """The closed-form drag step (simulation._integrate): pos, vel, then rotation."""
    for i in range(len(age)):
        k = 0
        if speed or spin_curve:
            t = min(age[i] * inv_life[i], F1)
            k = lut[i] + np.int32(t * _LAST)
        if speed:
            mult = lut_speed[k]
            for a in range(3):
                pos[i, a] += (vel[i, a] * phi3[i, a] + dpos[i, a]) * mult
        else:
            for a in range(3):
                pos[i, a] = pos[i, a] + vel[i, a] * phi3[i, a] + dpos[i, a]
        for a in range(3):
            vel[i, a] = vel[i, a] * decay3[i, a] + dvel[i, a]
        if spin_curve:
            rot[i] += spin[i] * (dt * lut_spin[k])
        else:
            rot[i] += spin[i] * dt


@njit(cache=True, inline="always")
def _stream(base, k):
    h = _hash(base ^ _hash(((_U(k) * _GOLD) & _MASK) + _STREAM & _MASK))
    return np.float32(h >> _S8) * _INV24


@njit(cache=True, error_model="numpy")
def _shape(kind, radius, angle, size, length, surface, u, out_offset, out_dir):
    """shapes.sample_shapes for one particle (shape frame)."""
    a, b, c = u[0], u[1], u[2]
    out_offset[:] = F0
    out_dir[0], out_dir[1], out_dir[2] = F0, F1, F0
    if kind == 1 or kind == 2:  # sphere, hemisphere
        y = _F2 * a - F1
        r = np.float32(math.sqrt(max(F0, F1 - y * y)))
        phi = _TWO_PI * b
        d0, d1, d2 = r * np.float32(math.cos(phi)), y, r * np.float32(math.sin(phi))
        if kind == 2:
            d1 = abs(d1)
        dist = radius if surface else radius * np.float32(np.cbrt(c))
        out_offset[0], out_offset[1], out_offset[2] = d0 * dist, d1 * dist, d2 * dist
        out_dir[0], out_dir[1], out_dir[2] = d0, d1, d2
    elif kind == 3 or kind == 5:  # cone, circle
        phi = _TWO_PI * b
        rho = F1 if surface else np.float32(math.sqrt(c))
        cp, sp = np.float32(math.cos(phi)), np.float32(math.sin(phi))
        rr = radius * rho
        out_offset[0], out_offset[2] = cp * rr, sp * rr
        if kind == 3:
            tilt = angle * _DEG * rho
            st = np.float32(math.sin(tilt))
            out_dir[0], out_dir[1], out_dir[2] = cp * st, np.float32(math.cos(tilt)), sp * st
        else:
            out_dir[0], out_dir[1], out_dir[2] = cp, F0, sp
    elif kind == 4:  # box
        p0, p1, p2 = (a - FH) * size[0], (b - FH) * size[1], (c - FH) * size[2]
        if surface:
            a0, a1, a2 = size[1] * size[2], size[0] * size[2], size[0] * size[1]
            c0 = a0
            c1 = c0 + a1
            c2 = c1 + a2
            w = u[3] * c2
            axis = min(int(w >= c0) + int(w >= c1) + int(w >= c2), 2)
            before = F0 if axis == 0 else (c0 if axis == 1 else c1)
            area = a0 if axis == 0 else (a1 if axis == 1 else a2)
            frac = (w - before) / max(area, _AREA_MIN)
            face = (-FH if frac < FH else FH) * size[axis]
            if axis == 0:
                p0 = face
            elif axis == 1:
                p1 = face
            else:
                p2 = face
        out_offset[0], out_offset[1], out_offset[2] = p0, p1, p2
    elif kind == 6:  # edge
        out_offset[0] = (a - FH) * length


@njit(cache=True, error_model="numpy")
def _spread(d, spread, u1, u2):
    """shapes.spread_directions for one unit direction, in place."""
    cos_a = F1 - u1 * (F1 - np.float32(math.cos(spread)))
    sin_a = np.float32(math.sqrt(max(F0, F1 - cos_a * cos_a)))
    phi = _TWO_PI * u2
    h0, h1 = (F1, F0) if abs(d[0]) < _NINE else (F0, F1)
    t0 = d[1] * F0 - d[2] * h1
    t1 = d[2] * h0 - d[0] * F0
    t2 = d[0] * h1 - d[1] * h0
    norm = np.float32(math.sqrt(t0 * t0 + t1 * t1 + t2 * t2))
    t0, t1, t2 = t0 / norm, t1 / norm, t2 / norm
    b0 = d[1] * t2 - d[2] * t1
    b1 = d[2] * t0 - d[0] * t2
    b2 = d[0] * t1 - d[1] * t0
    sc = sin_a * np.float32(math.cos(phi))
    ss = sin_a * np.float32(math.sin(phi))
    d0 = d[0] * cos_a + t0 * sc + b0 * ss
    d1 = d[1] * cos_a + t1 * sc + b1 * ss
    d2 = d[2] * cos_a + t2 * sc + b2 * ss
    d[0], d[1], d[2] = d0, d1, d2


@njit(cache=True, error_model="numpy")
def spawn(act, tm, count, n0, inst, tab, col):
    """simulation._spawn: ``count[o]`` new particles for active instance ``act[o]``
    (template ``tm[o]``), written as rows n0.. of the particle columns ``col`` (a tuple
    in PARTICLE_COLUMNS order); ``inst`` = (serial, live, seed, origin) of the
    instances, ``tab`` the template arrays (see simulation._spawn_tables)."""
    i_serial, i_live, i_seed, i_origin = inst
    (
        shape,
        radius,
        angle,
        box,
        length,
        surface,
        frame,
        spread,
        speed_lo,
        speed_hi,
        life_lo,
        life_hi,
        size_lo,
        size_hi,
        rot_lo,
        rot_hi,
        spin_lo,
        spin_hi,
        color_lo,
        color_hi,
        local,
        frames,
        fps_mode,
        fps,
        random_start,
        decay,
        phi,
        psi,
        accel,
    ) = tab
    (
        pos,
        vel,
        age,
        life,
        inv_life,
        size0,
        rot,
        spin,
        color0,
        ptmpl,
        pinst,
        plut,
        decay3,
        phi3,
        dpos,
        dvel,
        pfps,
        frame0,
        nframes,
        pserial,
        pseed,
    ) = col
    u = np.empty(13, np.float32)
    off = np.empty(3, np.float32)
    d = np.empty(3, np.float32)
    j = n0
    for o in range(len(act)):
        slot, m, c = act[o], tm[o], count[o]
        seed = i_seed[slot]
        first = i_serial[slot]
        for q in range(c):
            serial = _U(first + q) & _MASK
            base = _combine(_U(seed), serial)
            for k in range(13):
                u[k] = _stream(base, k)
            _shape(shape[m], radius[m], angle[m], box[m], length[m], surface[m], u, off, d)
            f = frame[m]
            o0 = f[0, 0] * off[0] + f[0, 1] * off[1] + f[0, 2] * off[2]
            o1 = f[1, 0] * off[0] + f[1, 1] * off[1] + f[1, 2] * off[2]
            o2 = f[2, 0] * off[0] + f[2, 1] * off[1] + f[2, 2] * off[2]
            e0 = f[0, 0] * d[0] + f[0, 1] * d[1] + f[0, 2] * d[2]
            e1 = f[1, 0] * d[0] + f[1, 1] * d[1] + f[1, 2] * d[2]
            e2 = f[2, 0] * d[0] + f[2, 1] * d[1] + f[2, 2] * d[2]
            d[0], d[1], d[2] = e0, e1, e2
            if spread[m] > F0:
                _spread(d, spread[m], u[4], u[5])
            speed = speed_lo[m] + (speed_hi[m] - speed_lo[m]) * u[6]
            lt = life_lo[m] + (life_hi[m] - life_lo[m]) * u[7]
            if local[m]:
                pos[j, 0], pos[j, 1], pos[j, 2] = o0, o1, o2
            else:
                pos[j, 0] = o0 + np.float32(i_origin[slot, 0])
                pos[j, 1] = o1 + np.float32(i_origin[slot, 1])
                pos[j, 2] = o2 + np.float32(i_origin[slot, 2])
            for a in range(3):
                vel[j, a] = d[a] * speed
                decay3[j, a] = decay[m]
                phi3[j, a] = phi[m]
                dpos[j, a] = accel[m, a] * psi[m]
                dvel[j, a] = accel[m, a] * phi[m]
            age[j] = F0
            life[j] = lt
            inv_life[j] = F1 / lt
            size0[j] = size_lo[m] + (size_hi[m] - size_lo[m]) * u[8]
            rot[j] = rot_lo[m] + (rot_hi[m] - rot_lo[m]) * u[9]
            spin[j] = spin_lo[m] + (spin_hi[m] - spin_lo[m]) * u[10]
            for a in range(4):
                color0[j, a] = color_lo[m, a] + (color_hi[m, a] - color_lo[m, a]) * u[11]
            ptmpl[j] = m
            pinst[j] = slot
            plut[j] = np.int32(m) * _LUT
            nf = frames[m]
            pfps[j] = fps[m] if fps_mode[m] else nf / lt
            frame0[j] = np.float32(math.floor(u[12] * nf)) if random_start[m] else F0
            nframes[j] = nf
            pserial[j] = serial
            pseed[j] = seed
            j += 1
        i_serial[slot] += c
        i_live[slot] += c


@njit(cache=True)
def _radix_order(keys, passes):
    """The stable ascending order of unsigned integer ``keys`` (the low ``8 * passes``
    bits): LSD radix sort, 8 bits a pass, so numpy's stable argsort's permutation."""
    n = len(keys)
    order = np.arange(n)
    other = np.empty(n, np.int64)
    counts = np.empty(257, np.int64)
    for p in range(passes):
        shift = np.uint64(8 * p)
        counts[:] = 0
        for i in range(n):
            counts[((np.uint64(keys[i]) >> shift) & np.uint64(255)) + 1] += 1
        for b in range(256):
            counts[b + 1] += counts[b]
        for j in range(n):
            i = order[j]
            bucket = (np.uint64(keys[i]) >> shift) & np.uint64(255)
            other[counts[bucket]] = i
            counts[bucket] += 1
        order, other = other, order
    return order


@njit(cache=True)
def _float_order(key):
    """numpy's stable argsort of float32 ``key`` (no NaNs; -0.0 equals 0.0): a radix sort
    of the IEEE bits turned into unsigned integers that sort as the floats do."""
    n = len(key)
    bits = np.empty(n, np.uint32)
    for i in range(n):
        v = key[i] + F0  # -0.0 becomes 0.0
        u = np.uint32(np.array([v]).view(np.uint32)[0])
        bits[i] = ~u if u & np.uint32(0x80000000) else u | np.uint32(0x80000000)
    return _radix_order(bits, 4)


@njit(cache=True, error_model="numpy")
def batch_order(tmpl, templates, sort, pos, age, camera, has_camera):
    """output.render_batches' order: pool rows grouped by template (stably), each group
    in its sort mode's order (stable: ties keep pool order), and each group's start
    (``templates + 1`` entries)."""
    n = len(tmpl)
    starts = np.zeros(templates + 1, np.int64)
    for i in range(n):
        starts[tmpl[i] + 1] += 1
    for t in range(templates):
        starts[t + 1] += starts[t]
    fill = starts[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        t = tmpl[i]
        order[fill[t]] = i
        fill[t] += 1
    for t in range(templates):
        a, b = starts[t], starts[t + 1]
        mode = sort[t]
        if b - a < 2 or not (mode == 2 or mode == 3 or (mode == 1 and has_camera)):
            continue
        key = np.empty(b - a, np.float32)
        for j in range(a, b):
            i = order[j]
            if mode == 1:
                d0, d1, d2 = pos[i, 0] - camera[0], pos[i, 1] - camera[1], pos[i, 2] - camera[2]
                key[j - a] = -(d0 * d0 + d1 * d1 + d2 * d2)
            elif mode == 2:
                key[j - a] = -age[i]
            else:
                key[j - a] = age[i]
        chunk = order[a:b][_float_order(key)]
        order[a:b] = chunk
    return order, starts


@njit(cache=True, error_model="numpy", inline="always")
def _emitted(m, te, duration, looping, rate_cum, rate_per_loop, b_start, b_time, b_interval, b_per_loop, b_count):
    """simulation._emitted for one instance of template ``m`` at emitter time ``te``."""
    last = rate_cum.shape[1] - 1
    dur = duration[m]
    loops = math.floor(te / dur) if looping[m] else 0.0
    x = min(te - loops * dur, dur)
    p = x / dur * last
    i = min(np.int64(p), last - 1)
    f = p - i
    cum = rate_cum[m, i] * (1.0 - f) + rate_cum[m, i + 1] * f
    total = np.int64(math.floor(loops * rate_per_loop[m] + cum + 1e-6))
    for row in range(b_start[m], b_start[m + 1]):
        per = b_per_loop[row]
        fired = 0.0
        if x > b_time[row]:
            fired = math.ceil((x - b_time[row]) / b_interval[row])
        fired = min(max(fired, 0.0), np.float64(per))
        total += (np.int64(fired) + np.int64(loops) * per) * b_count[row]
    return total


@njit(cache=True, error_model="numpy")
def emit_counts(step, dt, never, slots, table):
    """simulation._emit's counting: for each active instance, the particles it emits this
    step (rate and bursts, capped by max_particles); returns (slots, templates, counts)
    of those that emit any."""
    i_tmpl, i_start, i_stop, i_live, i_active, n = slots
    (
        delay,
        looping,
        duration,
        max_particles,
        rate_cum,
        rate_per_loop,
        b_start,
        b_time,
        b_interval,
        b_per_loop,
        b_count,
    ) = table
    act = np.empty(n, np.int64)
    tms = np.empty(n, np.int64)
    counts = np.empty(n, np.int64)
    out = 0
    for s in range(n):
        if i_active[s] != 1:
            continue
        m = i_tmpl[s]
        since = np.float64(step - i_start[s])
        stop_t = np.inf if i_stop[s] >= never else np.float64(i_stop[s] - i_start[s]) * dt - delay[m]
        end_t = min(np.inf if looping[m] else duration[m], stop_t)
        te0 = min(max(since * dt - delay[m], 0.0), end_t)
        te1 = min(max((since + 1.0) * dt - delay[m], 0.0), end_t)
        if not te1 > te0:
            continue
        c = _emitted(
            m, te1, duration, looping, rate_cum, rate_per_loop, b_start, b_time, b_interval, b_per_loop, b_count
        )
        c -= _emitted(
            m, te0, duration, looping, rate_cum, rate_per_loop, b_start, b_time, b_interval, b_per_loop, b_count
        )
        c = max(min(c, max_particles[m] - i_live[s]), 0)
        if c > 0:
            act[out], tms[out], counts[out] = s, m, c
            out += 1
    return act[:out], tms[:out], counts[:out]


@njit(cache=True, error_model="numpy")
def pack_sprites(positions, sizes, rotations, colours, frames, depth_sort, view_z, clip, pixel_scale, max_pixels):
    """game.render.particles.pack_instances + point_sprite_rows in one pass: (N, 10)
    float32 instance rows (far to near by 16-bit view-depth keys when ``depth_sort``,
    stable) and which of them may be point sprites. The same float32 formulas; sums
    of products may round differently from numpy's (a particle on a depth-key or
    frustum boundary may land on the other side)."""
    n = len(sizes)
    data = np.empty((n, 10), np.float32)
    for i in range(n):
        data[i, 0], data[i, 1], data[i, 2] = positions[i, 0], positions[i, 1], positions[i, 2]
        data[i, 3], data[i, 4] = sizes[i], rotations[i]
        data[i, 5], data[i, 6], data[i, 7], data[i, 8] = colours[i, 0], colours[i, 1], colours[i, 2], colours[i, 3]
        data[i, 9] = frames[i]
    if depth_sort and n > 1:
        depth = np.empty(n, np.float32)
        for i in range(n):
            depth[i] = data[i, 0] * view_z[0] + data[i, 1] * view_z[1] + data[i, 2] * view_z[2]
        lo, hi = np.float64(depth.min()), np.float64(depth.max())
        scale = 65535.0 / max(hi - lo, 1e-12)
        keys = np.empty(n, np.uint16)
        for i in range(n):
            keys[i] = np.uint16(np.float32(np.float32(depth[i] - np.float32(lo)) * np.float32(scale)))
        data = data[_radix_order(keys, 2)]
    points = np.empty(n, np.bool_)
    for i in range(n):
        x, y, z = data[i, 0], data[i, 1], data[i, 2]
        w = x * clip[3, 0] + y * clip[3, 1] + z * clip[3, 2] + clip[3, 3]
        inside = w > F0
        for a in range(3):
            inside = inside and abs(x * clip[a, 0] + y * clip[a, 1] + z * clip[a, 2] + clip[a, 3]) <= w
        pixels = data[i, 3] * pixel_scale / max(w, _TINY)
        r = data[i, 4]
        if r != F0:
            pixels *= abs(np.float32(math.cos(r))) + abs(np.float32(math.sin(r)))
        points[i] = inside and pixels <= max_pixels
    return data, points


@njit(cache=True, error_model="numpy")
def render_rows(particles, world, table, flipbook, camera, has_camera):
    """output.render_batches in one pass: each particle's colour, size and frame from the
    lookup tables (output.render_arrays' float32 formulas), world position, then every
    array gathered in batch_order's order; returns (positions, sizes, rotations, colours,
    frames, starts)."""
    pos, inst, tmpl, age, inv_life, lut, color0, size0, rot, fps, frame0, nframes = particles
    local, origin = world
    templates, sort, lut_color, lut_size = table
    n = len(age)
    wpos = np.empty((n, 3), np.float32)
    for i in range(n):
        for a in range(3):
            wpos[i, a] = pos[i, a] + np.float32(origin[inst[i], a]) if local[tmpl[i]] else pos[i, a]
    order, starts = batch_order(tmpl, templates, sort, wpos, age, camera, has_camera)
    positions = np.empty((n, 3), np.float32)
    sizes = np.empty(n, np.float32)
    rotations = np.empty(n, np.float32)
    colours = np.empty((n, 4), np.float32)
    frames = np.empty(n, np.float32)
    for j in range(n):
        i = order[j]
        t = min(age[i] * inv_life[i], F1) * _LAST
        k = np.int32(t) + lut[i]
        for a in range(3):
            positions[j, a] = wpos[i, a]
        for a in range(4):
            colours[j, a] = lut_color[k, a] * color0[i, a]
        sizes[j] = lut_size[k] * size0[i]
        rotations[j] = rot[i]
        if flipbook:
            frames[j] = np.fmod(np.floor(age[i] * fps[i] + frame0[i]), nframes[i])
        else:
            frames[j] = F0
    return positions, sizes, rotations, colours, frames, starts
