"""The particles hook: camera-facing sprites drawn from plain numpy arrays, as instanced
quads or, when small and in view, as point sprites (:func:`point_sprite_rows`).

The simulation (game/particles/) hands over one :class:`ParticleBatch` per emitter or
per blend mode each frame::

    ParticleBatch(
        positions,            # (N, 3) float, world metres
        sizes,                # (N,)   float, quad edge length in metres
        colours,              # (N, 4) float, LINEAR RGBA (premultiplied when blend="premultiplied")
        rotations=None,       # (N,)   float radians about the view axis, default 0
        frames=None,          # (N,)   float flipbook frame (floor, wraps), default 0
        blend="alpha",        # "additive" | "alpha" | "premultiplied"
        texture=None,         # moderngl.Texture (RGBA, sRGB colour map) or None: soft round dot
        flipbook=(1, 1),      # (columns, rows) of the sprite sheet, frame 0 top-left, row-major
        soft_distance=0.25,   # metres over which particles fade in front of scene geometry; 0 = hard
        packer=None,          # optional: its own pack_instances + point_sprite_rows (one numba pass)
    )

``Renderer.render(..., particles=[batch, ...])`` draws them after opaque geometry:
additive batches first, then alpha / premultiplied batches sorted back to front
(each batch's particles sorted by view depth). Particles hidden by scene geometry are
discarded and those close to it fade (soft depth), reading the scene depth texture.

Low-resolution particles (``Renderer(..., particle_scale=0.5)``): on a software
rasterizer the particle pass is fill-bound (big overlapping quads), so it can be drawn
into a smaller off-screen target and laid over the full-resolution frame:

1. the scene depth is reduced to the low-res size, keeping the nearest depth of each
   block (``particles_depth_down.frag``);
2. every batch is drawn exactly as at full size (same shaders, same order, same soft
   fade, tested against the reduced depth) into an RGBA16F target cleared to (0,0,0,0).
   The fragment shader already outputs premultiplied colour for every mode, so the target
   accumulates premultiplied colour in rgb and coverage in alpha: alpha and premultiplied
   batches blend (ONE, ONE_MINUS_SRC_ALPHA), which composes "over" and grows coverage
   (a + A(1-a)); additive ones blend (ONE, ONE) with alpha 0, adding light and leaving
   coverage alone;
3. one full-screen pass lays the target over the frame: frame' = C + (1 - A) frame, the
   same result as drawing every batch straight onto the frame, because each blend step is
   the affine map d -> s + (1 - s.a) d and composing those maps over a transparent start
   gives (C, A). The Renderer fuses this into the sRGB resolve (``particles_resolve.frag``,
   no extra blended pass into the RGBA16F frame); with ``resolve=False`` it is a blended
   pass of its own (``particles_composite.frag``, (ONE, ONE_MINUS_SRC_ALPHA)). Upsampling
   is nearest-depth (``common/particles_upsample.glsl``): bilinear where the 2x2 low-res
   texels saw this pixel's depth, the nearest-depth texel alone across silhouettes, so
   there are no halos at geometry edges.

On llvmpipe this helps fill-bound effects (big overlapping sprites: smoke, fire, 2-4x
less particle time); many tiny sprites are bound by per-sprite costs (vertices, setup,
partly covered 4x4 blocks), which the resolution barely changes, and look slightly
softer at half resolution. The composite is scissored to the sprites' rectangle.

``particle_scale=1.0`` (the default) draws straight into the frame, as before.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import moderngl
import numpy as np

from game.render.camera import Camera, gl_matrix
from game.render.shaders import uniform
from game.render.uniforms import set_uniform

BLEND_MODES = {"additive": 0, "alpha": 1, "premultiplied": 2}
_FLOATS = 10  # centre 3, size 1, rotation 1, colour 4, frame 1
MIN_SCALE = 0.25
DEPTH_TOLERANCE = 0.05  # composite: relative view-depth gap still counted as the same surface
MAX_POINT_PIXELS = 48.0  # sprites up to this many pixels across may be drawn as points


def check_scale(scale: float) -> float:
    """The particle resolution scale as a float in [MIN_SCALE, 1]; ValueError otherwise."""
    value = float(scale)
    if not MIN_SCALE <= value <= 1.0:
        raise ValueError(f"particle_scale must be between {MIN_SCALE} and 1.0, got {scale!r}")
    return value


def low_res_size(size: tuple[int, int], scale: float) -> tuple[int, int]:
    """The low-res particle target's size for a frame of ``size`` (never below 1 pixel)."""
    return max(1, round(size[0] * scale)), max(1, round(size[1] * scale))


class LowResTarget:
    """The off-screen particle target: premultiplied colour + coverage, and reduced depth."""

    def __init__(self, ctx: moderngl.Context, size: tuple[int, int]) -> None:
        self.size = size
        self.colour = ctx.texture(size, 4, dtype="f2")
        self.colour.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self.colour.repeat_x = self.colour.repeat_y = False
        self.depth = ctx.texture(size, 2, dtype="f4")  # window depth, linear depth
        self.depth.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.colour_fbo = ctx.framebuffer([self.colour])
        self.depth_fbo = ctx.framebuffer([self.depth])

    def release(self) -> None:
        for obj in (self.colour_fbo, self.depth_fbo, self.colour, self.depth):
            obj.release()


@dataclass(eq=False)
class ParticleBatch:
    positions: np.ndarray
    sizes: np.ndarray
    colours: np.ndarray
    rotations: np.ndarray | None = None
    frames: np.ndarray | None = None
    blend: str = "alpha"
    texture: moderngl.Texture | None = None
    flipbook: tuple[int, int] = (1, 1)
    soft_distance: float = 0.25
    # optional: does pack_instances + point_sprite_rows itself, (batch, view, view_proj,
    # projection, height) -> (rows, as points); the particle simulation's one-pass kernel
    packer: Callable[[ParticleBatch, np.ndarray, np.ndarray, np.ndarray, int], tuple[np.ndarray, np.ndarray]] | None = (
        None
    )

    def __post_init__(self) -> None:
        if self.blend not in BLEND_MODES:
            raise ValueError(f"particle blend {self.blend!r}: expected one of {', '.join(BLEND_MODES)}")
        n = len(self.positions)
        if np.shape(self.positions) != (n, 3) or np.shape(self.sizes) != (n,) or np.shape(self.colours) != (n, 4):
            raise ValueError(
                f"particle arrays must be positions (N,3), sizes (N,), colours (N,4); got "
                f"{np.shape(self.positions)}, {np.shape(self.sizes)}, {np.shape(self.colours)}"
            )

    def __len__(self) -> int:
        return len(self.positions)


def pack_instances(batch: ParticleBatch, view: np.ndarray) -> np.ndarray:
    """(N, 10) float32 instance data, sorted back to front unless blending is additive."""
    n = len(batch)
    data = np.empty((n, _FLOATS), np.float32)
    data[:, 0:3] = batch.positions
    data[:, 3] = batch.sizes
    data[:, 4] = 0.0 if batch.rotations is None else batch.rotations
    data[:, 5:9] = batch.colours
    data[:, 9] = 0.0 if batch.frames is None else batch.frames
    if batch.blend != "additive" and n > 1:
        depth = data[:, 0:3] @ view[2, :3].astype(np.float32)  # view z (more negative = farther)
        lo, hi = float(depth.min()), float(depth.max())
        # 16-bit depth keys: numpy radix-sorts them (stable, linear time), far first
        keys = ((depth - lo) * (65535.0 / max(hi - lo, 1e-12))).astype(np.uint16)
        data = np.take(data, np.argsort(keys, kind="stable"), axis=0)  # take: 4x faster than data[order]
    return data


def point_sprite_rows(data: np.ndarray, view_proj: np.ndarray, projection: np.ndarray, height: int) -> np.ndarray:
    """Which particles (rows of :func:`pack_instances`) may be drawn as point sprites:
    those whose centre is inside the view volume (GL drops a point whose centre leaves
    it, even when its square still overlaps the view) and whose rotated square is at
    most MAX_POINT_PIXELS across. Small sprites are where points pay: a software
    rasterizer's cost there is per vertex and per primitive, not per pixel."""
    m = np.asarray(view_proj, np.float32)
    p = data[:, 0:3]
    w = p @ m[3, :3] + m[3, 3]
    inside = w > 0
    for axis in range(3):  # one clip coordinate at a time: few temporaries
        inside &= np.abs(p @ m[axis, :3] + m[axis, 3]) <= w
    pixels = data[:, 3] * (float(projection[1, 1]) * 0.5 * height) / np.maximum(w, 1e-6)
    rotation = data[:, 4]
    if rotation.any():  # the rotated square's bound, |cos| + |sin| in [1, sqrt 2]: needed
        # only where it can decide (the rest pass or fail whatever their rotation)
        band = np.flatnonzero(inside & (pixels <= MAX_POINT_PIXELS) & (pixels * np.float32(1.415) > MAX_POINT_PIXELS))
        if len(band):
            r = rotation[band]
            pixels[band] *= np.abs(np.cos(r)) + np.abs(np.sin(r))
    return inside & (pixels <= MAX_POINT_PIXELS)


def screen_rect(
    batches: list[ParticleBatch], camera: Camera, size: tuple[int, int], margin: int = 4
) -> tuple[int, int, int, int] | None:
    """(x, y, width, height) in pixels, GL's bottom-left origin, holding every sprite of
    the batches plus ``margin`` pixels; None when a particle is at or behind the camera
    plane (the whole frame, then); (0, 0, 0, 0) when none is in view. The composite pass
    only needs this rectangle: elsewhere the low-res buffer holds nothing."""
    projection = camera.projection()
    m = np.asarray(projection @ camera.view(), np.float64)
    sx, sy = float(projection[0, 0]), float(projection[1, 1])
    lo, hi = np.array([np.inf, np.inf]), np.array([-np.inf, -np.inf])
    for batch in batches:
        p = np.asarray(batch.positions, np.float64)
        clip = p @ m[:, :3].T + m[:, 3]
        w = clip[:, 3]
        if np.any(w <= 1e-6):
            return None
        half = np.asarray(batch.sizes, np.float64) * (0.5 * 2**0.5) / w  # rotated sprite's bound
        for axis, scale in enumerate((sx, sy)):  # a column at a time: (N, 2).min(axis=0) is 10x slower
            ndc, reach = clip[:, axis] / w, half * scale
            lo[axis] = min(lo[axis], float((ndc - reach).min()))
            hi[axis] = max(hi[axis], float((ndc + reach).max()))
    w_px, h_px = size
    x0 = int(np.clip(np.floor((lo[0] + 1) * 0.5 * w_px) - margin, 0, w_px))
    y0 = int(np.clip(np.floor((lo[1] + 1) * 0.5 * h_px) - margin, 0, h_px))
    x1 = int(np.clip(np.ceil((hi[0] + 1) * 0.5 * w_px) + margin, 0, w_px))
    y1 = int(np.clip(np.ceil((hi[1] + 1) * 0.5 * h_px) + margin, 0, h_px))
    return (x0, y0, max(x1 - x0, 0), max(y1 - y0, 0))


class ParticleRenderer:
    """Draws ParticleBatches into a RenderTarget's colour-only framebuffer, at full or
    reduced resolution (see the module docstring)."""

    def __init__(self, ctx: moderngl.Context, library) -> None:
        self.ctx = ctx
        self.library = library
        self.buffer = ctx.buffer(reserve=_FLOATS * 4 * 1024, dynamic=True)
        self._vaos: dict[tuple, moderngl.VertexArray] = {}
        self._low: LowResTarget | None = None
        self._pending: tuple | None = None  # (target, camera) of a low-res pass not yet composited

    def _program(self, batch: ParticleBatch, points: bool = False, linear_depth: bool = False) -> moderngl.Program:
        """The particle program specialized for this batch's texture, softness and blend,
        as quads or point sprites (compile-time switches: llvmpipe would run every side
        of a uniform branch)."""
        defines = {"BLEND_MODE": BLEND_MODES[batch.blend]}
        if points:
            defines["POINT_SPRITES"] = 1
        if linear_depth:
            defines["LINEAR_SCENE_DEPTH"] = 1
        if batch.texture is not None:
            defines["TEXTURED"] = 1
        if batch.soft_distance > 0:
            defines["SOFT"] = 1
        return self.library.program("particles.vert", "particles.frag", defines=defines)

    def _vertex_array(self, prog: moderngl.Program, points: bool = False) -> moderngl.VertexArray:
        """The particle buffer as per-instance (quads) or per-vertex (points) attributes."""
        key = (prog.glo, self.buffer.glo, getattr(self.library, "reloads", 0), points)
        vao = self._vaos.get(key)
        if vao is None:
            if len(self._vaos) > 16:  # stale ones (old buffers, reloaded shaders)
                for old in self._vaos.values():
                    old.release()
                self._vaos.clear()
            vao = self._vaos[key] = self.ctx.vertex_array(
                prog,
                [
                    (
                        self.buffer,
                        "3f 1f 1f 4f 1f" if points else "3f 1f 1f 4f 1f/i",
                        "in_center",
                        "in_size",
                        "in_rotation",
                        "in_colour",
                        "in_frame",
                    )
                ],
                skip_errors=True,
            )
        return vao

    def _low_target(self, size: tuple[int, int]) -> LowResTarget:
        if self._low is None or self._low.size != size:
            if self._low is not None:
                self._low.release()
            self._low = LowResTarget(self.ctx, size)
        return self._low

    def draw(
        self, target, camera: Camera, batches: list[ParticleBatch], scale: float = 1.0, composite: bool = True
    ) -> tuple[int, int, float]:
        """Draw all batches (at ``scale`` of the target's resolution, then composited);
        returns (draw calls, particles, seconds spent inside draw calls).

        composite=False leaves a low-res result pending for :meth:`resolve_pending`, which
        composites it inside the sRGB resolve (one full-screen pass instead of two)."""
        scale = check_scale(scale)
        self._pending = None
        batches = [b for b in batches if len(b)]
        if not batches:
            return 0, 0, 0.0
        size = low_res_size(target.size, scale)
        prepared = self._prepare(batches, camera, size)
        if size == tuple(target.size):
            return self._draw_batches(
                target.colour_only_fbo, target.depth, target.size, camera, prepared, linear_depth=False
            )
        rect = screen_rect(batches, camera, target.size)
        low = self._low_target(size)
        td = time.thread_time()
        self._reduce_depth(target, low, camera)
        low.colour_fbo.use()
        low.colour_fbo.clear(0.0, 0.0, 0.0, 0.0)
        driver = time.thread_time() - td
        calls, total, pass_driver = self._draw_batches(
            low.colour_fbo, low.depth, size, camera, prepared, linear_depth=True
        )
        driver += pass_driver
        if not composite:
            self._pending = (target, camera, rect)
            return calls + 1, total, driver
        td = time.thread_time()
        self._composite(target, low, camera, rect)
        driver += time.thread_time() - td
        return calls + 2, total, driver

    def _composite(
        self, target, low: LowResTarget, camera: Camera, rect: tuple[int, int, int, int] | None = None
    ) -> None:
        """Lay the low-res particles over the target's colour: a blended full-screen pass,
        scissored to ``rect`` (see :func:`screen_rect`) when given."""
        if rect is not None and (rect[2] == 0 or rect[3] == 0):
            return  # no particle in view
        prog = self.library.program("fullscreen.vert", "particles_composite.frag")
        target.colour_only_fbo.use()
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = (moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
        self.ctx.scissor = rect
        self._upsample(prog, target, low, camera)
        self.ctx.scissor = None
        self.ctx.disable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.DEFAULT_BLENDING  # type: ignore[assignment]  # stub says int; it is the pair

    def composite_pending(self, target) -> bool:
        """Composite a low-res pass left pending for ``target`` into its colour (the
        deferred form of draw's composite); False when none is pending."""
        if self._pending is None or self._pending[0] is not target:
            return False
        _, camera, rect = self._pending
        self._pending = None
        assert self._low is not None  # the pending pass drew into it
        self._composite(target, self._low, camera, rect)
        return True

    def resolve_pending(self, target, exposure: float = 1.0) -> bool:
        """Resolve ``target`` to sRGB with the pending low-res particles laid over it;
        False (nothing done) when no low-res result is pending for this target."""
        if self._pending is None or self._pending[0] is not target:
            return False
        camera = self._pending[1]
        self._pending = None
        assert self._low is not None  # the pending pass drew into it
        prog = self.library.program("fullscreen.vert", "particles_resolve.frag")
        target.output_fbo.use()
        target.colour.use(4)
        prog["u_colour"].value = 4
        prog["u_exposure"].value = float(exposure)
        self._upsample(prog, target, self._low, camera)
        return True

    def _reduce_depth(self, target, low: LowResTarget, camera: Camera) -> None:
        from game.render.fullscreen import draw_fullscreen

        prog = self.library.program("fullscreen.vert", "particles_depth_down.frag")
        low.depth_fbo.use()
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)
        target.depth.use(5)
        prog["u_depth"].value = 5
        prog["u_ratio"].value = (target.size[0] / low.size[0], target.size[1] / low.size[1])
        prog["u_near_far"].value = (camera.near, camera.far)
        draw_fullscreen(self.ctx, prog)

    def _upsample(self, prog: moderngl.Program, target, low: LowResTarget, camera: Camera) -> None:
        """One full-screen pass of ``prog`` (a shader including particles_upsample.glsl)."""
        from game.render.fullscreen import draw_fullscreen

        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        low.colour.use(5)
        low.depth.use(6)
        target.depth.use(7)
        uniform(prog, "u_particles").value = 5
        uniform(prog, "u_low_depth").value = 6
        uniform(prog, "u_scene_depth").value = 7
        uniform(prog, "u_near_far").value = (camera.near, camera.far)
        uniform(prog, "u_depth_tolerance").value = DEPTH_TOLERANCE
        draw_fullscreen(self.ctx, prog)

    def _prepare(
        self, batches: list[ParticleBatch], camera: Camera, size: tuple[int, int]
    ) -> list[tuple[ParticleBatch, list[tuple[np.ndarray, bool]]]]:
        """The numpy half of the particle pass, done before anything waits on the GPU (so
        llvmpipe rasterizes the scene meanwhile): batches in drawing order, each with its
        packed rows split into (rows, as points) draws."""
        view = camera.view()
        order = [b for b in batches if b.blend == "additive"]
        rest = [b for b in batches if b.blend != "additive"]
        centres = [np.asarray(b.positions, np.float64).mean(axis=0) @ view[2, :3] for b in rest]
        order += [rest[i] for i in np.argsort(centres, kind="stable")]
        projection = camera.projection()
        view_proj = projection @ view
        prepared = []
        for batch in order:
            if batch.packer is not None:
                data, rows = batch.packer(batch, view, view_proj, projection, size[1])
            else:
                data = pack_instances(batch, view)
                rows = point_sprite_rows(data, view_proj, projection, size[1])
            if batch.blend == "additive":  # order-free: points where they may, quads elsewhere
                parts = [(data[~rows], False), (data[rows], True)] if rows.any() else [(data, False)]
            else:  # sorted: one kind, or the order would break
                parts = [(data, bool(rows.all()))]
            prepared.append((batch, [(np.ascontiguousarray(part), points) for part, points in parts if len(part)]))
        return prepared

    def _draw_batches(
        self,
        fbo: moderngl.Framebuffer,
        scene_depth: moderngl.Texture,
        size: tuple[int, int],
        camera: Camera,
        prepared: list,
        linear_depth: bool,
    ) -> tuple[int, int, float]:
        """The particle pass proper, into ``fbo`` (colour only), tested against ``scene_depth``
        (window depth in r; linear_depth: the reduced low-res depth, view depth in g)."""
        ctx = self.ctx
        td = time.thread_time()
        fbo.use()  # a framebuffer switch: llvmpipe flushes queued work here
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.enable(moderngl.BLEND)
        view_matrix, proj_matrix = gl_matrix(camera.view()), gl_matrix(camera.projection())
        scene_depth.use(5)
        calls = total = 0
        driver = time.thread_time() - td
        current = None
        additive, over = (moderngl.ONE, moderngl.ONE), (moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
        blend_now = None
        for batch, parts in prepared:
            for part, points in parts:
                td = time.thread_time()
                if part.nbytes > self.buffer.size:
                    self.buffer.orphan(max(part.nbytes, self.buffer.size * 2))
                self.buffer.write(part)
                driver += time.thread_time() - td
                prog = self._program(batch, points, linear_depth)
                if prog is not current:
                    current = prog
                    uniform(prog, "u_view").write(view_matrix)
                    uniform(prog, "u_proj").write(proj_matrix)
                    # the rest through set_uniform: only values that changed reach GL
                    # (membership tests on a Program walk all its members)
                    set_uniform(prog, "u_near_far", (camera.near, camera.far))
                    set_uniform(prog, "u_scene_depth", 5)
                    set_uniform(prog, "u_texture", 6)
                    set_uniform(prog, "u_viewport_height", float(size[1]))
                vao = self._vertex_array(prog, points)
                blend = additive if batch.blend == "additive" else over
                if blend is not blend_now:
                    ctx.blend_func = blend_now = blend
                set_uniform(prog, "u_soft_distance", float(batch.soft_distance))
                set_uniform(prog, "u_flipbook", (int(batch.flipbook[0]), int(batch.flipbook[1])))
                if batch.texture is not None:
                    batch.texture.use(6)
                td = time.thread_time()
                if points:
                    ctx.enable(moderngl.PROGRAM_POINT_SIZE)
                    vao.render(moderngl.POINTS, vertices=len(part))
                    ctx.disable(moderngl.PROGRAM_POINT_SIZE)
                else:
                    vao.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=len(part))
                driver += time.thread_time() - td
                calls += 1
            total += len(batch)
        ctx.disable(moderngl.BLEND)
        ctx.blend_func = moderngl.DEFAULT_BLENDING  # type: ignore[assignment]  # stub says int; it is the pair
        return calls, total, driver
