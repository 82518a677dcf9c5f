"""Per-emitter parameters as arrays indexed by template id, for vectorized stepping.

Every emitter of every registered effect is one template. The simulation gathers
from these arrays with template ids instead of looping over emitters; the
lookup tables of all templates are stacked so one gather serves them all.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from game.particles.compiled import EmitterSpec
from game.particles.curves import LUT_SIZE
from game.particles.effect import BLENDS, SORTS
from game.particles.shapes import SHAPE_IDS, rotation_from_y

TRIGGER_IDS = {"birth": 0, "death": 1, "collision": 2}


def drag_coefficients(drag: float, dt: float) -> tuple[float, float, float]:
    """(decay, phi, psi) for the exact step of dv/dt = a - k v over dt.

    v' = v * decay + a * phi;  p' = p + v * phi + a * psi. Exact for constant
    gravity (a parabola) and drag (exponential decay) with any step size.
    """
    k = float(drag)
    if k * dt < 1e-6:
        return 1.0 - k * dt, dt - 0.5 * k * dt * dt, 0.5 * dt * dt - k * dt**3 / 6.0
    decay = math.exp(-k * dt)
    phi = (1.0 - decay) / k
    return decay, phi, (dt - phi) / k


def cumulative_rate(rate: np.ndarray, duration: float) -> np.ndarray:
    """Particles emitted from loop start to each sample time (trapezoids, float64)."""
    rate = rate.astype(np.float64)
    step = duration / (len(rate) - 1)
    out = np.zeros(len(rate), np.float64)
    out[1:] = np.cumsum((rate[1:] + rate[:-1]) * (0.5 * step))
    return out


class TemplateTable:
    """Arrays over templates; rebuilt (rarely) when an effect is registered."""

    def __init__(self, specs: list[EmitterSpec], children: list[list[tuple[str, int]]], dt: float) -> None:
        n = len(specs)
        self.count = n
        self.specs = specs
        em = [s.emitter for s in specs]

        def f32(values: ArrayLike) -> np.ndarray:
            return np.asarray(values, dtype=np.float32)

        def f64(values: ArrayLike) -> np.ndarray:
            return np.asarray(values, dtype=np.float64)

        self.duration = f64([e.emission.duration for e in em])
        self.looping = np.array([e.emission.looping for e in em], bool)
        self.delay = f64([e.emission.start_delay for e in em])
        self.max_particles = np.array([e.emission.max_particles for e in em], np.int64)
        self.max_lifetime = f64([e.start.lifetime.max for e in em])
        self.seed = np.array([e.seed for e in em], np.uint32)
        L = LUT_SIZE
        self.rate_cum = (
            np.stack([cumulative_rate(s.luts["rate"], e.emission.duration) for s, e in zip(specs, em, strict=False)])
            if n
            else np.zeros((0, L))
        )
        self.rate_per_loop = self.rate_cum[:, -1].copy() if n else np.zeros(0)
        # bursts, flattened: one row per burst definition
        rows = [(t, b.time, b.count, b.repeat, b.interval) for t, e in enumerate(em) for b in e.emission.bursts]
        arr = np.array(rows, np.float64).reshape(-1, 5)
        self.burst_tmpl = arr[:, 0].astype(np.int64)
        self.burst_time, self.burst_count = arr[:, 1], arr[:, 2].astype(np.int64)
        self.burst_repeat, self.burst_interval = arr[:, 3].astype(np.int64), arr[:, 4]
        # fires per loop: only times inside the duration count
        room = np.ceil((self.duration[self.burst_tmpl] - self.burst_time) / self.burst_interval)
        self.burst_per_loop = np.minimum(self.burst_repeat, np.maximum(room, 0)).astype(np.int64)
        starts = np.zeros(n + 1, np.int64)
        np.add.at(starts, self.burst_tmpl + 1, 1)
        self.burst_start = np.cumsum(starts)
        # shape and start values
        self.shape = np.array([SHAPE_IDS[e.shape.type] for e in em], np.int8)
        self.radius = f32([e.shape.radius for e in em])
        self.angle = f32([e.shape.angle for e in em])
        self.box = f32([e.shape.size for e in em]).reshape(n, 3)
        self.length = f32([e.shape.length for e in em])
        self.surface = np.array([e.shape.emit_from == "surface" for e in em], bool)
        self.frame = f32([rotation_from_y(e.start.direction) for e in em]).reshape(n, 3, 3)
        self.spread = f32([math.radians(e.start.spread) for e in em])
        st = [e.start for e in em]
        self.life_lo, self.life_hi = f32([s.lifetime.min for s in st]), f32([s.lifetime.max for s in st])
        self.speed_lo, self.speed_hi = f32([s.speed.min for s in st]), f32([s.speed.max for s in st])
        self.size_lo, self.size_hi = f32([s.size.min for s in st]), f32([s.size.max for s in st])
        self.rot_lo = f32([math.radians(s.rotation.min) for s in st])
        self.rot_hi = f32([math.radians(s.rotation.max) for s in st])
        self.spin_lo = f32([math.radians(s.angular_velocity.min) for s in st])
        self.spin_hi = f32([math.radians(s.angular_velocity.max) for s in st])
        self.color_lo = f32([s.color.min for s in st]).reshape(n, 4)
        self.color_hi = f32([s.color.max for s in st]).reshape(n, 4)
        # forces: closed-form part (gravity, drag, wind) as constants per template
        fo = [e.forces for e in em]
        coeffs = np.array([drag_coefficients(f.drag, dt) for f in fo], np.float32).reshape(n, 3)
        self.decay, self.phi, self.psi = coeffs[:, 0].copy(), coeffs[:, 1].copy(), coeffs[:, 2].copy()
        self.accel = f32([np.add(f.gravity, np.multiply(f.drag, f.wind)) for f in fo]).reshape(n, 3)
        self.turb_strength = f32([f.turbulence.strength for f in fo])
        self.turb_frequency = f32([f.turbulence.frequency for f in fo])
        self.turb_scroll = f32([f.turbulence.scroll for f in fo])
        self.vortex_strength = f32([f.vortex.strength for f in fo])
        self.vortex_axis = f32([np.divide(f.vortex.axis, np.linalg.norm(f.vortex.axis)) for f in fo]).reshape(n, 3)
        self.vortex_center = f32([f.vortex.center for f in fo]).reshape(n, 3)
        self.attractors = [
            (t, np.asarray(a.position, np.float32), np.float32(a.strength), np.float32(a.radius))
            for t, f in enumerate(fo)
            for a in f.attractors
            if a.strength != 0.0
        ]
        # over lifetime: stacked tables, row offset = template * LUT_SIZE
        self.lut_color = (
            np.concatenate([np.zeros((0, 4))] + [s.luts["color"] for s in specs]).astype(np.float32).reshape(-1, 4)
        )
        # one 16-byte item per RGBA entry: a 1-D take is much faster than a 2-D gather
        self.lut_color_packed = np.ascontiguousarray(self.lut_color).view(np.complex128).ravel()
        self.lut_size = np.concatenate([np.zeros(0)] + [s.luts["size"] for s in specs]).astype(np.float32)
        self.lut_speed = np.concatenate([np.zeros(0)] + [s.luts["speed"] for s in specs]).astype(np.float32)
        self.lut_spin = np.concatenate([np.zeros(0)] + [s.luts["rotation_speed"] for s in specs]).astype(np.float32)
        self.has_speed_curve = np.array([not np.all(s.luts["speed"] == 1.0) for s in specs], bool)
        self.has_spin_curve = np.array([not np.all(s.luts["rotation_speed"] == 1.0) for s in specs], bool)
        # flipbook and render
        self.frames = f32([e.flipbook.frames for e in em])
        self.fps_mode = np.array([e.flipbook.mode == "fps" for e in em], bool)
        self.fps = f32([e.flipbook.fps for e in em])
        self.random_start = np.array([e.flipbook.random_start for e in em], bool)
        self.local = np.array([e.render.space == "local" for e in em], bool)
        self.blend = np.array([BLENDS.index(e.render.blend) for e in em], np.int8)
        self.sort = np.array([SORTS.index(e.render.sort) for e in em], np.int8)
        # collision
        co = [e.collision for e in em]
        self.collide = np.array([c.enabled for c in co], bool)
        self.col_plane = np.array([c.enabled and c.play_plane for c in co], bool)
        self.col_floor = np.array([c.enabled and c.floor for c in co], bool)
        self.plane_z = f32([c.plane_z for c in co])
        self.floor_y = f32([c.floor_height for c in co])
        self.bounce = f32([c.bounce for c in co])
        self.keep_tangent = f32([1.0 - c.friction for c in co])
        self.kill_on_hit = np.array([c.kill for c in co], bool)
        # sub-emitters: per trigger, CSR lists of child templates
        self.child_start: dict[int, np.ndarray] = {}
        self.child_tmpl: dict[int, np.ndarray] = {}
        self.has_children: dict[int, np.ndarray] = {}
        for trig, tid in TRIGGER_IDS.items():
            lists = [[c for t, c in kids if t == trig] for kids in children]
            counts = np.array([len(x) for x in lists], np.int64)
            self.child_start[tid] = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
            self.child_tmpl[tid] = np.array([c for x in lists for c in x], np.int64)
            self.has_children[tid] = counts > 0
