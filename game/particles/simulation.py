"""The particle simulation: one shared pool for every live emitter, fixed step.

All particles of all effects live in one structure of arrays; emitter instances
live in another. A step does a constant number of numpy calls whatever the number
of emitters: emission, spawning, forces, collisions and deaths are each one
vectorized pass (per shape type or force kind at most, never per emitter or per
particle). Random values come from a counter-based hash (game.particles.rng), so
the same effect and seed give the same particles bit for bit, and replaying from
step 0 (or from a snapshot) reproduces any time exactly.

Where the numba kernels are loaded (game.particles.jit) the spawn, the forces and the
motion are each one kernel pass instead (game.particles.kernels): the same integer
results (which particles exist, their serials and ages), positions and velocities equal
to float32 rounding. ``kernels=None`` keeps a system on numpy.
"""

from __future__ import annotations

from types import ModuleType
from typing import Literal

import numpy as np

from game.particles import forces, jit, output, rng
from game.particles.columns import Columns
from game.particles.compiled import CompiledEffect, EmitterSpec
from game.particles.curves import LUT_SIZE
from game.particles.output import RenderBatch
from game.particles.shapes import sample_shapes, spread_directions
from game.particles.templates import TRIGGER_IDS, TemplateTable

DEFAULT_DT = 1.0 / 60.0
KernelChoice = ModuleType | None | Literal["auto", "ready"]
NEVER = np.iinfo(np.int64).max // 4
_L = LUT_SIZE
_STREAMS = 13  # random values per new particle (see _spawn)
_BOUNCE_EVENT_SPEED = 0.1  # slower contacts (resting particles) fire no collision events

PARTICLE_COLUMNS = {
    "pos": ((3,), "f4"),
    "vel": ((3,), "f4"),
    "age": ((), "f4"),
    "life": ((), "f4"),
    "inv_life": ((), "f4"),
    "size0": ((), "f4"),
    "rot": ((), "f4"),
    "spin": ((), "f4"),
    "color0": ((4,), "f4"),
    "tmpl": ((), "i4"),
    "inst": ((), "i4"),
    "lut": ((), "i4"),
    # the exact drag step per axis (see templates.drag_coefficients), stored per particle as
    # (N, 3) rows so the update is plain elementwise work with no broadcasting
    "decay3": ((3,), "f4"),
    "phi3": ((3,), "f4"),
    "dpos": ((3,), "f4"),
    "dvel": ((3,), "f4"),
    "fps": ((), "f4"),
    "frame0": ((), "f4"),
    "nframes": ((), "f4"),
    "serial": ((), "u4"),
    "seed": ((), "u4"),
}
INSTANCE_COLUMNS = {
    "tmpl": ((), "i8"),
    "origin": ((3,), "f8"),
    "start": ((), "i8"),
    "stop": ((), "i8"),
    "serial": ((), "i8"),
    "seed": ((), "u4"),
    "live": ((), "i8"),
    "handle": ((), "i8"),
    "active": ((), "u1"),
}


class _Slots:
    """Emitter instances in reusable slots (particles refer to them by slot number)."""

    def __init__(self, capacity: int = 64) -> None:
        self.capacity = capacity
        self.n = 0  # slots ever used (high-water mark)
        self.data = {k: np.zeros((capacity, *t), d) for k, (t, d) in INSTANCE_COLUMNS.items()}

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name][: self.n]

    def allocate(self, count: int) -> np.ndarray:
        """Slot numbers for ``count`` new instances: the lowest free ones, then new ones."""
        free = np.flatnonzero(self.data["active"][: self.n] == 0)[:count]
        extra = count - len(free)
        if self.n + extra > self.capacity:
            new = max(self.n + extra, self.capacity * 2)
            for k, old in self.data.items():
                grown = np.zeros((new, *old.shape[1:]), old.dtype)
                grown[: self.n] = old[: self.n]
                self.data[k] = grown
            self.capacity = new
        slots = np.concatenate([free, np.arange(self.n, self.n + extra)]).astype(np.int64)
        self.n += extra
        return slots

    def snapshot(self) -> dict[str, np.ndarray]:
        return {k: v[: self.n].copy() for k, v in self.data.items()}

    def restore(self, snap: dict[str, np.ndarray]) -> None:
        n = len(snap["tmpl"])
        self.data = {k: np.zeros((max(n, 16), *t), d) for k, (t, d) in INSTANCE_COLUMNS.items()}
        self.capacity = max(n, 16)
        for k in self.data:
            self.data[k][:n] = snap[k]
        self.n = n


class ParticleSystem:
    """Every playing effect's particles in one pool, advanced in fixed steps."""

    def __init__(self, dt: float = DEFAULT_DT, capacity: int = 1024, kernels: KernelChoice = "auto") -> None:
        """kernels: "auto" (game.particles.jit.kernels(): loads them on the first step
        unless background loading is preferred), "ready" (the kernels once some thread has
        loaded them, numpy until then: never waits), None (numpy always) or the module."""
        self.dt = float(dt)
        self.kernels = kernels
        self.step_index = 0
        self.particles = Columns(PARTICLE_COLUMNS, capacity)
        self.instances = _Slots()
        self._specs: list[EmitterSpec] = []
        self._children: list[list[tuple[str, int]]] = []
        self._offsets: dict[int, int] = {}
        self._effects: dict[int, CompiledEffect] = {}
        self._texture_images: list[np.ndarray | None] = []
        self._local_ids = np.zeros(0, np.uint32)
        self.table = TemplateTable([], [], self.dt)
        self._roots: dict[int, np.ndarray] = {}  # handle -> root slots
        self._next_handle = 1
        self._scratch = np.zeros((capacity, 3), np.float32)
        self._output = output.OutputBuffers()

    # ------------------------------------------------------------------ effects
    def register(self, compiled: CompiledEffect) -> int:
        """Add an effect's emitters as templates (once); returns its first template id."""
        key = id(compiled)
        if key in self._offsets:
            return self._offsets[key]
        base = len(self._specs)
        self._specs.extend(compiled.specs)
        self._children.extend([[(t, base + c) for t, c in s.children] for s in compiled.specs])
        self._offsets[key] = base
        # seeds mix in an emitter's index within its own effect, never its global template id,
        # so what else is registered or playing cannot change an effect's particles
        self._local_ids = np.concatenate([self._local_ids, np.arange(len(compiled.specs), dtype=np.uint32)])
        self._texture_images.extend(compiled.textures.get(s.emitter.render.texture or "") for s in compiled.specs)
        self._effects[key] = compiled
        self.table = TemplateTable(self._specs, self._children, self.dt)
        self._flags()
        return base

    def _flags(self) -> None:
        t = self.table
        self._any_collision = bool(t.collide.any())
        self._any_turbulence = bool((t.turb_strength > 0).any())
        self._any_vortex = bool((t.vortex_strength != 0).any())
        self._any_speed_curve = bool(t.has_speed_curve.any())
        self._any_spin_curve = bool(t.has_spin_curve.any())
        self._any_local = bool(t.local.any())
        self._any_flipbook = bool((t.frames > 1).any())
        self._any_children = {k: bool(v.any()) for k, v in t.has_children.items()}
        # the template arrays the spawn kernel reads, in its order
        self._spawn_tables = tuple(
            np.ascontiguousarray(a)
            for a in (
                t.shape, t.radius, t.angle, t.box, t.length, t.surface, t.frame, t.spread,
                t.speed_lo, t.speed_hi, t.life_lo, t.life_hi, t.size_lo, t.size_hi, t.rot_lo, t.rot_hi,
                t.spin_lo, t.spin_hi, t.color_lo, t.color_hi, t.local, t.frames, t.fps_mode, t.fps,
                t.random_start, t.decay, t.phi, t.psi, t.accel,
            )
        )  # fmt: skip

        # and those the emission kernel reads
        self._emit_tables = tuple(
            np.ascontiguousarray(a)
            for a in (
                t.delay, t.looping, t.duration, t.max_particles, t.rate_cum, t.rate_per_loop,
                t.burst_start, t.burst_time, t.burst_interval, t.burst_per_loop, t.burst_count,
            )
        )  # fmt: skip

    def _kernels(self) -> ModuleType | None:
        if self.kernels == "auto":
            return jit.kernels()
        if self.kernels == "ready":
            return jit.kernels(wait=False)
        return self.kernels

    def play(
        self, compiled: CompiledEffect, position: tuple[float, float, float] = (0.0, 0.0, 0.0), seed: int = 0
    ) -> int:
        """Start an effect at a position; returns a handle for move/stop."""
        base = self.register(compiled)
        roots = [base + i for i in compiled.roots]
        handle = self._next_handle
        self._next_handle += 1
        tmpl = np.array(roots, np.int64)
        seeds = rng.combine(self.table.seed[tmpl], np.uint32(seed & 0xFFFFFFFF) ^ self._local_ids[tmpl])
        slots = self._add_instances(
            tmpl, np.tile(np.asarray(position, np.float64), (len(roots), 1)), seeds, handle, self.step_index
        )
        self._roots[handle] = slots
        prewarm = [
            k for k, t in enumerate(roots) if self.table.specs[t].emitter.emission.prewarm and self.table.looping[t]
        ]
        if prewarm:
            self._prewarm(slots[prewarm])
        return handle

    def move(self, handle: int, position: tuple[float, float, float]) -> None:
        """Move an effect's emitters (world-space particles stay, local ones follow)."""
        slots = self._roots.get(handle)
        if slots is not None:
            self.instances.data["origin"][slots] = position

    def stop(self, handle: int) -> None:
        """Stop emitting; live particles finish their lives."""
        slots = self._roots.pop(handle, None)
        if slots is not None:
            stop = self.instances.data["stop"]
            stop[slots] = np.minimum(stop[slots], self.step_index)

    def clear(self) -> None:
        """Remove every particle and instance (templates stay registered)."""
        self.particles.n = 0
        self.instances = _Slots()
        self._roots.clear()

    @property
    def count(self) -> int:
        return self.particles.n

    @property
    def time(self) -> float:
        return self.step_index * self.dt

    def _add_instances(
        self, tmpl: np.ndarray, origin: np.ndarray, seed: np.ndarray, handle: int | np.ndarray, start: int
    ) -> np.ndarray:
        slots = self.instances.allocate(len(tmpl))
        d = self.instances.data
        d["tmpl"][slots] = tmpl
        d["origin"][slots] = origin
        d["start"][slots] = start
        d["stop"][slots] = NEVER
        d["serial"][slots] = 0
        d["seed"][slots] = seed
        d["live"][slots] = 0
        d["handle"][slots] = handle
        d["active"][slots] = 1
        return slots

    def _prewarm(self, slots: np.ndarray) -> None:
        """Run these instances alone for one loop so they start full, then adopt the result."""
        warm = ParticleSystem(self.dt, 256, self.kernels)
        warm._specs, warm._children = self._specs, self._children
        warm._texture_images = self._texture_images
        warm._local_ids = self._local_ids
        warm.table = self.table
        warm._flags()
        d = self.instances.data
        tm = d["tmpl"][slots]
        steps = int(np.ceil((self.table.duration[tm] + self.table.delay[tm]).max() / self.dt))
        wslots = warm._add_instances(tm, d["origin"][slots], d["seed"][slots], 0, 0)
        for _ in range(steps):
            warm.step()
        # the slots were copied in order: map warm slots to ours, child instances get new slots
        wd = warm.instances.data
        mapping = np.full(warm.instances.n, -1, np.int64)
        mapping[wslots] = slots
        extra = np.flatnonzero((mapping < 0) & (wd["active"][: warm.instances.n] == 1))
        if len(extra):
            mapping[extra] = self._add_instances(
                wd["tmpl"][extra], wd["origin"][extra], wd["seed"][extra], d["handle"][slots[0]], 0
            )
        live = np.flatnonzero(mapping >= 0)
        for k in ("serial", "live", "stop"):
            d[k][mapping[live]] = wd[k][live]
        d["start"][mapping[live]] = self.step_index - steps + wd["start"][live]
        stop_set = wd["stop"][live] < NEVER
        d["stop"][mapping[live][stop_set]] += self.step_index - steps
        wp = warm.particles
        values = {k: wp[k] for k in PARTICLE_COLUMNS}
        values["inst"] = mapping[wp["inst"]].astype(np.int32)
        self.particles.append(values, wp.n)

    # ------------------------------------------------------------------ stepping
    def step(self, steps: int = 1) -> None:
        for _ in range(steps):
            self._emit()
            self._integrate()
            self._kill()
            self._retire()
            self.step_index += 1

    def _emitted(self, tm: np.ndarray, te: np.ndarray, inst: np.ndarray) -> np.ndarray:
        """Particles an instance has emitted by emitter time ``te`` (rate + bursts), int64."""
        t = self.table
        dur = t.duration[tm]
        loops = np.where(t.looping[tm], np.floor(te / dur), 0.0)
        x = np.minimum(te - loops * dur, dur)
        pos = x / dur * (_L - 1)
        i = np.minimum(pos.astype(np.int64), _L - 2)
        f = pos - i
        cum = t.rate_cum[tm, i] * (1.0 - f) + t.rate_cum[tm, i + 1] * f
        total = np.floor(loops * t.rate_per_loop[tm] + cum + 1e-6).astype(np.int64)
        nb = t.burst_start[tm + 1] - t.burst_start[tm]
        pairs = int(nb.sum())
        if pairs:
            owner = np.repeat(np.arange(len(tm)), nb)
            first = np.cumsum(nb) - nb
            row = t.burst_start[tm][owner] + (np.arange(pairs) - first[owner])
            per = t.burst_per_loop[row]
            fired = np.ceil((x[owner] - t.burst_time[row]) / t.burst_interval[row])
            fired = np.clip(np.where(x[owner] > t.burst_time[row], fired, 0), 0, per).astype(np.int64)
            fired += loops[owner].astype(np.int64) * per
            total += np.bincount(owner, weights=fired * t.burst_count[row], minlength=len(tm)).astype(np.int64)
        return total

    def _emit(self) -> None:
        inst = self.instances
        k = self._kernels()
        if k is not None:
            d = inst.data
            slots = (d["tmpl"], d["start"], d["stop"], d["live"], d["active"], inst.n)
            act, tm, count = k.emit_counts(self.step_index, self.dt, NEVER, slots, self._emit_tables)
            total = int(count.sum())
            if total:
                self._spawn(act, tm, count, total)
            return
        act = np.flatnonzero(inst["active"] == 1)
        if not len(act):
            return
        d, t, dt = inst.data, self.table, self.dt
        tm = d["tmpl"][act]
        since = (self.step_index - d["start"][act]).astype(np.float64)
        stop_t = np.where(d["stop"][act] >= NEVER, np.inf, (d["stop"][act] - d["start"][act]) * dt - t.delay[tm])
        end_t = np.minimum(np.where(t.looping[tm], np.inf, t.duration[tm]), stop_t)
        te0 = np.clip(since * dt - t.delay[tm], 0.0, end_t)
        te1 = np.clip((since + 1.0) * dt - t.delay[tm], 0.0, end_t)
        moving = te1 > te0
        if not moving.any():
            return
        act, tm, te0, te1 = act[moving], tm[moving], te0[moving], te1[moving]
        count = self._emitted(tm, te1, act) - self._emitted(tm, te0, act)
        count = np.clip(np.minimum(count, t.max_particles[tm] - d["live"][act]), 0, None)
        total = int(count.sum())
        if total:
            self._spawn(act, tm, count, total)

    def _spawn(self, act: np.ndarray, tm: np.ndarray, count: np.ndarray, total: int) -> None:
        d, t = self.instances.data, self.table
        k = self._kernels()
        if k is not None:
            p = self.particles
            n0 = p.n
            p.reserve(n0 + total)
            columns = tuple(p.data[name] for name in PARTICLE_COLUMNS)
            k.spawn(act, tm, count, n0, (d["serial"], d["live"], d["seed"], d["origin"]), self._spawn_tables, columns)
            p.n = n0 + total
            if self._any_children[TRIGGER_IDS["birth"]]:
                new = slice(n0, n0 + total)
                slot, tmpl = p["inst"][new], p["tmpl"][new]
                world = self._world(p["pos"][new], slot, tmpl)
                self._fire(TRIGGER_IDS["birth"], tmpl, world, p["seed"][new], p["serial"][new], d["handle"][slot])
            return
        owner = np.repeat(np.arange(len(act)), count)
        slot = act[owner]
        tmpl = tm[owner]
        first = np.cumsum(count) - count
        serial = (d["serial"][slot] + (np.arange(total) - first[owner])).astype(np.uint32)
        d["serial"][act] += count
        d["live"][act] += count
        seed = d["seed"][slot]
        u = rng.uniforms(seed, serial, _STREAMS)

        def lerp(lo: np.ndarray, hi: np.ndarray, k: int) -> np.ndarray:
            return lo[tmpl] + (hi[tmpl] - lo[tmpl]) * u[:, k]

        offset, direction = sample_shapes(
            t.shape[tmpl], t.radius[tmpl], t.angle[tmpl], t.box[tmpl], t.length[tmpl], t.surface[tmpl], u[:, 0:4]
        )
        frame = t.frame[tmpl]
        offset = np.einsum("nij,nj->ni", frame, offset)
        direction = np.einsum("nij,nj->ni", frame, direction)
        spread = t.spread[tmpl]
        if (spread > 0).any():
            direction = spread_directions(direction.astype(np.float32), spread, u[:, 4], u[:, 5])
        speed = lerp(t.speed_lo, t.speed_hi, 6)
        life = lerp(t.life_lo, t.life_hi, 7)
        local = t.local[tmpl]
        origin = d["origin"][slot].astype(np.float32)
        pos = np.where(local[:, None], offset, offset + origin).astype(np.float32)
        frames = t.frames[tmpl]
        fps = np.where(t.fps_mode[tmpl], t.fps[tmpl], frames / life)
        frame0 = np.where(t.random_start[tmpl], np.floor(u[:, 12] * frames), 0.0)
        values = {
            "pos": pos,
            "vel": (direction * speed[:, None]).astype(np.float32),
            "age": 0.0,
            "life": life,
            "inv_life": 1.0 / life,
            "size0": lerp(t.size_lo, t.size_hi, 8),
            "rot": lerp(t.rot_lo, t.rot_hi, 9),
            "spin": lerp(t.spin_lo, t.spin_hi, 10),
            "color0": t.color_lo[tmpl] + (t.color_hi[tmpl] - t.color_lo[tmpl]) * u[:, 11:12],
            "tmpl": tmpl,
            "inst": slot,
            "lut": tmpl * _L,
            "decay3": t.decay[tmpl][:, None],
            "phi3": t.phi[tmpl][:, None],
            "dpos": t.accel[tmpl] * t.psi[tmpl][:, None],
            "dvel": t.accel[tmpl] * t.phi[tmpl][:, None],
            "fps": fps,
            "frame0": frame0,
            "nframes": frames,
            "serial": serial,
            "seed": seed,
        }
        self.particles.append(values, total)
        if self._any_children[TRIGGER_IDS["birth"]]:
            self._fire(TRIGGER_IDS["birth"], tmpl, self._world(pos, slot, tmpl), seed, serial, d["handle"][slot])

    def _world(self, pos: np.ndarray, slot: np.ndarray, tmpl: np.ndarray) -> np.ndarray:
        if not self._any_local:
            return pos
        local = self.table.local[tmpl]
        return np.where(local[:, None], pos + self.instances.data["origin"][slot].astype(np.float32), pos)

    def _fire(
        self,
        trigger: int,
        parent_tmpl: np.ndarray,
        world_pos: np.ndarray,
        seed: np.ndarray,
        serial: np.ndarray,
        handle: np.ndarray,
    ) -> None:
        """Start the sub-emitters of ``trigger`` at each event's position."""
        t = self.table
        has = np.flatnonzero(t.has_children[trigger][parent_tmpl])
        if not len(has):
            return
        pt = parent_tmpl[has]
        starts, ends = t.child_start[trigger][pt], t.child_start[trigger][pt + 1]
        nk = ends - starts
        owner = np.repeat(has, nk)
        k = np.arange(int(nk.sum())) - np.repeat(np.cumsum(nk) - nk, nk)
        child = t.child_tmpl[trigger][np.repeat(starts, nk) + k]
        child_seed = rng.combine(
            rng.combine(seed[owner], serial[owner]), (self._local_ids[child] << np.uint32(2)) + np.uint32(trigger)
        )
        self._add_instances(child, world_pos[owner].astype(np.float64), child_seed, handle[owner], self.step_index + 1)

    def _integrate(self) -> None:
        p, t, dt = self.particles, self.table, np.float32(self.dt)
        n = p.n
        if not n:
            return
        if self._scratch.shape[0] < n:
            self._scratch = np.zeros((p.capacity, 3), np.float32)
        pos, vel, age = p["pos"], p["vel"], p["age"]
        k = self._kernels()
        if k is None:
            age += dt
            if self._any_turbulence or self._any_vortex or t.attractors:
                self._extra_forces(pos, vel, p["tmpl"], p["inst"])
        else:
            if self._any_turbulence or self._any_vortex:
                k.forces(
                    pos, vel, age, p["tmpl"], p["inst"], dt,
                    self._any_turbulence, t.turb_strength * dt, t.turb_frequency, self._turbulence_phase(),
                    self._any_vortex, t.vortex_strength, t.vortex_axis, t.vortex_center, t.local,
                    self.instances.data["origin"],
                )  # fmt: skip
            else:
                age += dt
            if t.attractors:
                self._attractors(pos, vel, p["tmpl"], p["inst"])
        collide = np.flatnonzero(t.collide[p["tmpl"]]) if self._any_collision else None
        z_before = None
        if collide is not None:
            z_before = pos[:, 2].copy() if len(collide) == n else pos[collide, 2]
        if k is not None:
            k.motion(
                pos, vel, p["rot"], p["spin"], p["phi3"], p["dpos"], p["decay3"], p["dvel"], age, p["inv_life"],
                p["lut"], t.lut_speed, t.lut_spin, dt, self._any_speed_curve, self._any_spin_curve,
            )  # fmt: skip
        else:
            self._motion(self._scratch[:n])
        if collide is not None and len(collide):
            assert z_before is not None  # set above whenever collide is
            self._collide(collide, z_before)

    def _motion(self, tmp: np.ndarray) -> None:
        """The closed-form drag step in numpy: positions, velocities, rotations."""
        p, t, dt = self.particles, self.table, np.float32(self.dt)
        pos, vel = p["pos"], p["vel"]
        phi3, dpos = p["phi3"], p["dpos"]
        if self._any_speed_curve:
            mult = t.lut_speed[self._lut_index()][:, None]
            np.multiply(vel, phi3, out=tmp)
            tmp += dpos
            tmp *= mult
            pos += tmp
        else:
            np.multiply(vel, phi3, out=tmp)
            pos += tmp
            pos += dpos
        vel *= p["decay3"]
        vel += p["dvel"]
        if self._any_spin_curve:
            p["rot"][:] += p["spin"] * (dt * t.lut_spin[self._lut_index()])
        else:
            p["rot"][:] += p["spin"] * dt

    def _lut_index(self) -> np.ndarray:
        return output.lut_index(self.particles)

    def _turbulence_phase(self) -> np.ndarray:
        """(templates, 6) float32 phases of the curl noise potential at this step."""
        t = self.table
        phase = (np.float32(self.time) * t.turb_scroll)[:, None] * np.array([1.0, 0.7, 1.3, 0.9, 1.1, 0.8], np.float32)
        phase += (np.arange(len(phase)).astype(np.float32) * np.float32(2.17))[:, None]
        return phase

    def _extra_forces(self, pos: np.ndarray, vel: np.ndarray, tmpl: np.ndarray, inst: np.ndarray) -> None:
        t, dt = self.table, np.float32(self.dt)
        if self._any_turbulence:
            sel = np.flatnonzero(t.turb_strength[tmpl] > 0)
            if len(sel):
                ts = tmpl[sel]
                # the phases and scales depend on the template alone: computed once per
                # template and gathered (the same float32 operations, row for row)
                phase = self._turbulence_phase()
                acc = forces.curl_noise(pos[sel], t.turb_frequency[ts], np.take(phase, ts, axis=0))
                acc *= np.take(t.turb_strength * dt, ts)[:, None]
                vel[sel] += acc
        if self._any_vortex:
            sel = np.flatnonzero(t.vortex_strength[tmpl] != 0)
            if len(sel):
                ts = tmpl[sel]
                origin = self.instances.data["origin"][inst[sel]].astype(np.float32)
                center = np.where(t.local[ts][:, None], 0.0, origin) + t.vortex_center[ts]
                vel[sel] += forces.vortex_accel(pos[sel], t.vortex_axis[ts], center, t.vortex_strength[ts]) * dt
        self._attractors(pos, vel, tmpl, inst)

    def _attractors(self, pos: np.ndarray, vel: np.ndarray, tmpl: np.ndarray, inst: np.ndarray) -> None:
        t, dt = self.table, np.float32(self.dt)
        for tm, position, strength, radius in t.attractors:
            sel = np.flatnonzero(tmpl == tm)
            if len(sel):
                center = (
                    position
                    if t.local[tm]
                    else (self.instances.data["origin"][inst[sel]].astype(np.float32) + position)
                )
                vel[sel] += forces.attractor_accel(pos[sel], center, float(strength), float(radius)) * dt

    def _collide(self, sel: np.ndarray, z_before: np.ndarray) -> None:
        """Bounce, slide or kill the ``sel`` rows that went below their floor or through
        the play plane this step. The test reads two columns; only rows that hit are
        gathered (when every row collides, the columns are read as views: gathering
        whole (N, 3) rows costs numpy far more than the arithmetic)."""
        p, t = self.particles, self.table
        pos, vel = p["pos"], p["vel"]
        every = len(sel) == p.n
        ts = p["tmpl"] if every else p["tmpl"][sel]
        single = len(t.floor_y) == 1  # one template: its parameters as scalars
        param = (lambda a: a[0]) if single else (lambda a: a[ts])
        y = pos[:, 1] if every else pos[sel, 1]
        z = pos[:, 2] if every else pos[sel, 2]
        floor, plane = param(t.floor_y), param(t.plane_z)
        below = param(t.col_floor) & (y < floor)
        crossed = param(t.col_plane) & ((z_before - plane) * (z - plane) < 0)
        h = np.flatnonzero(below | crossed)
        if not len(h):
            return
        rows = h if every else sel[h]
        below, crossed, ts = below[h], crossed[h], ts[h]
        at = (lambda a: a[0]) if single else (lambda a: a[ts])
        floor, plane = at(t.floor_y), at(t.plane_z)
        q, v = pos[rows], vel[rows]
        normal_speed = np.where(below, np.abs(v[:, 1]), np.abs(v[:, 2]))
        kill = np.broadcast_to(at(t.kill_on_hit), below.shape)
        bounce = np.broadcast_to(at(t.bounce), below.shape)
        keep = np.broadcast_to(at(t.keep_tangent), below.shape)
        floor = np.broadcast_to(floor, below.shape)
        plane = np.broadcast_to(plane, below.shape)
        fb = below & ~kill
        q[fb, 1] = 2 * floor[fb] - q[fb, 1]
        v[fb, 1] = -v[fb, 1] * bounce[fb]
        v[fb, 0] *= keep[fb]
        v[fb, 2] *= keep[fb]
        pc = crossed & ~kill
        q[pc, 2] = 2 * plane[pc] - q[pc, 2]
        v[pc, 2] = -v[pc, 2] * bounce[pc]
        v[pc, 0] *= keep[pc]
        v[pc, 1] *= keep[pc]
        pos[rows], vel[rows] = q, v
        if kill.any():
            p["age"][rows[kill]] = p["life"][rows[kill]]
        trig = TRIGGER_IDS["collision"]
        if self._any_children[trig]:
            ev = rows[normal_speed > _BOUNCE_EVENT_SPEED]
            if len(ev):
                slot = p["inst"][ev]
                self._fire(
                    trig,
                    p["tmpl"][ev],
                    self._world(pos[ev], slot, p["tmpl"][ev]),
                    p["seed"][ev],
                    p["serial"][ev],
                    self.instances.data["handle"][slot],
                )

    def _kill(self) -> None:
        p = self.particles
        if not p.n:
            return
        dead = np.flatnonzero(p["age"] >= p["life"])
        if not len(dead):
            return
        slot = p["inst"][dead]
        live = self.instances.data["live"]
        live[: self.instances.n] -= np.bincount(slot, minlength=self.instances.n)
        trig = TRIGGER_IDS["death"]
        if self._any_children[trig]:
            tm = p["tmpl"][dead]
            self._fire(
                trig,
                tm,
                self._world(p["pos"][dead], slot, tm),
                p["seed"][dead],
                p["serial"][dead],
                self.instances.data["handle"][slot],
            )
        p.remove(dead)

    def _retire(self) -> None:
        inst = self.instances
        act = np.flatnonzero(inst["active"] == 1)
        if not len(act):
            return
        d, t, dt = inst.data, self.table, self.dt
        tm = d["tmpl"][act]
        since = (self.step_index + 1 - d["start"][act]) * dt - t.delay[tm]
        stop_t = np.where(d["stop"][act] >= NEVER, np.inf, (d["stop"][act] - d["start"][act]) * dt - t.delay[tm])
        end_t = np.minimum(np.where(t.looping[tm], np.inf, t.duration[tm]), stop_t)
        done = (since >= end_t) & (d["live"][act] <= 0)
        if done.any():
            d["active"][act[done]] = 0

    @property
    def active_instances(self) -> int:
        return int((self.instances["active"] == 1).sum())

    # ------------------------------------------------------------------ state
    def snapshot(self) -> dict:
        """Everything that changes while stepping (templates are shared, not copied)."""
        return {
            "step": self.step_index,
            "particles": self.particles.snapshot(),
            "instances": self.instances.snapshot(),
            "roots": {h: s.copy() for h, s in self._roots.items()},
            "next_handle": self._next_handle,
        }

    def restore(self, snap: dict) -> None:
        self.step_index = snap["step"]
        self.particles.restore(snap["particles"])
        self.instances.restore(snap["instances"])
        self._roots = {h: s.copy() for h, s in snap["roots"].items()}
        self._next_handle = snap["next_handle"]

    # ------------------------------------------------------------------ output
    def render_arrays(self) -> dict[str, np.ndarray]:
        """World positions, sizes, rotations, colours and frames of every live particle."""
        return output.render_arrays(self)

    def render_batches(self, camera_position: tuple[float, float, float] | None = None) -> list[RenderBatch]:
        """One batch per emitter with live particles, each sorted by its sort mode."""
        return output.render_batches(self, camera_position)
