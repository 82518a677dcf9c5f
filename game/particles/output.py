"""What the renderer needs from the pool: per-particle colours, sizes and frames from
the lookup tables, grouped into one sorted batch per emitter."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from game.particles.curves import LUT_SIZE
from game.particles.effect import BLENDS

if TYPE_CHECKING:
    from game.particles.columns import Columns
    from game.particles.simulation import ParticleSystem


def lut_index(p: Columns) -> np.ndarray:
    """Row of each particle in the stacked lookup tables (template row + normalized age)."""
    t = np.minimum(p["age"] * p["inv_life"], 1.0)
    return p["lut"] + (t * np.float32(LUT_SIZE - 1)).astype(np.int32)


@dataclass
class RenderBatch:
    """One emitter's particles, ready for the instanced sprite renderer."""

    template: int
    emitter: str
    positions: np.ndarray  # (N, 3) f4, world space
    sizes: np.ndarray  # (N,) f4
    rotations: np.ndarray  # (N,) f4, radians
    colors: np.ndarray  # (N, 4) f4, linear RGBA (straight alpha)
    frames: np.ndarray  # (N,) f4, flipbook frame index
    texture: str | None
    texture_image: np.ndarray | None  # (H, W, 4) uint8 when the effect carries it
    blend: str
    flipbook: tuple[int, int]  # (rows, cols)
    soft_fade: float


class OutputBuffers:
    """Reused output arrays: fresh multi-megabyte arrays every frame cost page faults
    that are slower than the arithmetic. Results are views, valid until the next call."""

    def __init__(self) -> None:
        self.capacity = 0

    def get(self, n: int) -> OutputBuffers:
        if n > self.capacity or not self.capacity:  # the first call allocates, even for no particles
            self.capacity = max(n, self.capacity * 2, 1024)
            self.index = np.empty(self.capacity, np.int32)
            self.t = np.empty(self.capacity, np.float32)
            self.colors = np.empty(self.capacity, np.complex128)  # one RGBA float32 entry each
            self.sizes = np.empty(self.capacity, np.float32)
            self.frames = np.zeros(self.capacity, np.float32)
        return self


def lut_index_into(p: Columns, buf: OutputBuffers) -> np.ndarray:
    n = p.n
    t, k = buf.t[:n], buf.index[:n]
    np.multiply(p["age"], p["inv_life"], out=t)
    np.minimum(t, np.float32(1.0), out=t)
    t *= np.float32(LUT_SIZE - 1)
    np.copyto(k, t, casting="unsafe")  # truncation, as astype(int32)
    k += p["lut"]
    return k


def render_arrays(system: ParticleSystem) -> dict[str, np.ndarray]:
    """World positions, sizes, rotations, colours and frames of every live particle.

    The arrays are views of reused buffers: use or copy them before the next call.
    """
    p, t = system.particles, system.table
    n = p.n
    buf = system._output.get(n)
    k = lut_index_into(p, buf)
    packed = buf.colors[:n]
    np.take(t.lut_color_packed, k, out=packed)
    colors = packed.view(np.float32).reshape(n, 4)
    colors *= p["color0"]
    sizes = buf.sizes[:n]
    np.take(t.lut_size, k, out=sizes)
    sizes *= p["size0"]
    frames = buf.frames[:n]
    if system._any_flipbook:
        np.multiply(p["age"], p["fps"], out=frames)
        frames += p["frame0"]
        np.floor(frames, out=frames)
        np.fmod(frames, p["nframes"], out=frames)
    else:
        frames[:] = 0.0
    pos = p["pos"]
    if system._any_local:
        pos = system._world(pos, p["inst"], p["tmpl"])
    return {
        "positions": pos,
        "sizes": sizes,
        "rotations": p["rot"],
        "colors": colors,
        "frames": frames,
        "templates": p["tmpl"],
        "ages": p["age"],
    }


def _sorted_chunk(
    chunk: np.ndarray, mode: int, arrays: dict[str, np.ndarray], camera_position: tuple[float, float, float] | None
) -> np.ndarray:
    """One emitter's particle indices (ascending) in its sort mode's drawing order."""
    if mode == 1 and camera_position is not None:
        d = np.take(arrays["positions"], chunk, axis=0) - np.asarray(camera_position, np.float32)
        d *= d
        key = -(d[:, 0] + d[:, 1] + d[:, 2])  # far to near; (d * d).sum(axis=1)'s sums, 3x faster
    elif mode == 2:
        key = -arrays["ages"][chunk]  # oldest drawn first
    elif mode == 3:
        key = arrays["ages"][chunk]  # youngest drawn first
    else:
        return chunk
    return chunk[np.argsort(key, kind="stable")]


# the pool columns render_rows reads, in its order
_RENDER_COLUMNS = (
    *("pos", "inst", "tmpl", "age", "inv_life", "lut"),
    *("color0", "size0", "rot", "fps", "frame0", "nframes"),
)


def render_batches(
    system: ParticleSystem, camera_position: tuple[float, float, float] | None = None
) -> list[RenderBatch]:
    """One batch per emitter with live particles, each sorted by its sort mode."""
    if not system.particles.n:
        return []
    k = system._kernels()
    if k is not None:  # colours, sizes, frames, the order and the gathers in one kernel pass
        p, t = system.particles, system.table
        has_camera = camera_position is not None
        camera = np.asarray(camera_position if has_camera else (0.0, 0.0, 0.0), np.float32)
        *arrays, starts = k.render_rows(
            tuple(p[name] for name in _RENDER_COLUMNS),
            (t.local, system.instances.data["origin"]),
            (t.count, t.sort, t.lut_color, t.lut_size),
            system._any_flipbook,
            camera,
            has_camera,
        )
        bounds = starts.tolist()
        spans = [(tm, bounds[tm], bounds[tm + 1]) for tm in range(t.count) if bounds[tm + 1] > bounds[tm]]
        return [_batch(system, tm, *(g[a:b] for g in arrays)) for tm, a, b in spans]
    arrays = system.render_arrays()
    tmpl, t = arrays["templates"], system.table
    # one radix sort by template (stable: index order within each), then each emitter's
    # own key sorted stably inside its chunk; the same order as a lexsort of
    # (template, key, index), at a third of its cost
    small = len(t.specs) <= 1 << 16  # 16-bit keys: numpy radix-sorts them
    order = np.argsort(tmpl.astype(np.uint16) if small else tmpl, kind="stable")
    cuts = np.flatnonzero(np.diff(tmpl[order])) + 1
    chunks = [
        _sorted_chunk(chunk, int(t.sort[tmpl[chunk[0]]]), arrays, camera_position) for chunk in np.split(order, cuts)
    ]
    return [
        _batch(
            system,
            int(tmpl[chunk[0]]),
            np.take(arrays["positions"], chunk, axis=0),
            np.take(arrays["sizes"], chunk),  # take: twice as fast as indexing
            np.take(arrays["rotations"], chunk),
            np.take(arrays["colors"], chunk, axis=0),
            np.take(arrays["frames"], chunk),
        )
        for chunk in chunks
    ]


def _batch(
    system: ParticleSystem,
    tm: int,
    positions: np.ndarray,
    sizes: np.ndarray,
    rotations: np.ndarray,
    colors: np.ndarray,
    frames: np.ndarray,
) -> RenderBatch:
    e = system.table.specs[tm].emitter
    return RenderBatch(
        tm,
        e.name,
        positions,
        sizes,
        rotations,
        colors,
        frames,
        e.render.texture,
        system._texture_images[tm],
        BLENDS[system.table.blend[tm]],
        (e.flipbook.rows, e.flipbook.cols),
        e.render.soft_fade,
    )
