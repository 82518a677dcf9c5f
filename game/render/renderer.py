"""The renderer facade: camera + draw items + lights -> a shadowed, lit frame, with stats.

One call per frame::

    stats = renderer.render(target, camera, items, lights, ambient=(0.05, 0.05, 0.06),
                            scene_bounds=None, particles=[...], debug=lines)

Items sharing a mesh and material are drawn as one instanced call (skinned ones too:
each instance carries its own palette base into one shared palette texture). One item
may also carry many instances at once, (N, 4, 4) transforms and (N, J, 4, 4) palettes,
so a crowd of characters costs a few items instead of one per character and mesh; a
palette array shared by several items (a character's meshes) is uploaded once. Groups are
sorted by shader variant, then material, so state changes stay few. Shadow-casting
lights (directional ``shadow=True``, spot ``shadow=True``; four at most) are rendered
first into a depth atlas. ``FrameStats`` says what the frame cost.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import cast

import moderngl
import numpy as np

from game.render.camera import Camera, gl_matrix
from game.render.debug import DebugLines, DebugRenderer
from game.render.gpu_skinning import shader_library
from game.render.lights import MAX_SHADOWS, DirectionalLight, Light, SpotLight, pack_lights
from game.render.materials import Material
from game.render.meshes import GpuMesh
from game.render.palette import PaletteTexture
from game.render.particles import ParticleBatch, ParticleRenderer, check_scale
from game.render.shaders import ShaderLibrary, uniform
from game.render.shadows import ShadowAtlas, fit_directional, spot_frustum
from game.render.textures import default_textures
from game.render.uniforms import set_uniform

UNIT_BASE, UNIT_NORMAL, UNIT_PALETTE, UNIT_SHADOW = 0, 1, 2, 3
SHADOW_FILTERS = {"pcf3x3": {}, "pcf2x2": {"SHADOW_SINGLE_TAP": None}}
_IDENTITY = np.eye(4, dtype=np.float32)


@dataclass(eq=False)
class DrawItem:
    """One thing to draw: a mesh, its material, a model transform, a palette when skinned.

    Instanced: ``transform`` (N, 4, 4) draws the mesh N times, and a skinned one then
    takes ``palette`` (N, J, 4, 4), one palette per instance."""

    mesh: GpuMesh
    material: Material
    transform: np.ndarray = field(default_factory=lambda: _IDENTITY)
    palette: np.ndarray | None = None  # (J, 4, 4) model @ inverse_bind, for skinned meshes
    cast_shadow: bool = True


@dataclass
class FrameStats:
    """What one frame cost.

    cpu_ms: wall time of ``render`` (no GPU wait, but including driver work done inside
    GL calls: llvmpipe shades vertices on the calling thread). thread_ms: CPU time of the
    calling thread over the same span (immune to other threads taking the cores);
    driver_ms: the thread's CPU time inside GL calls that do work (draws, clears,
    uploads); python_ms = thread_ms - driver_ms, the submission cost in Python itself."""

    draw_calls: int = 0
    shadow_draw_calls: int = 0
    triangles: int = 0
    instances: int = 0
    particles: int = 0
    shadow_maps: int = 0
    cpu_ms: float = 0.0
    thread_ms: float = 0.0
    driver_ms: float = 0.0
    python_ms: float = 0.0


@dataclass(eq=False)
class _Group:
    mesh: GpuMesh
    material: Material
    cast_shadow: bool
    transforms: list = field(default_factory=list)  # (4, 4) or (N, 4, 4) arrays, one per item
    bases: list = field(default_factory=list)  # per item, each instance's first palette joint
    instanced: bool = False  # some item holds (N, 4, 4) transforms
    count: int = 0  # instances in all


class Renderer:
    """Owns the GPU state shared across frames: programs, palette, shadow atlas, caches."""

    def __init__(
        self,
        ctx: moderngl.Context,
        library: ShaderLibrary | None = None,
        shadow_resolution: int = 1024,
        particle_scale: float = 1.0,
        shadow_filter: str = "pcf3x3",
    ) -> None:
        """particle_scale < 1 draws particles off-screen at that fraction of the frame's
        resolution and composites them (game/render/particles.py); 1.0 draws them directly.
        shadow_filter: "pcf3x3" (9 bilinear-compare taps, the default) or "pcf2x2" (one
        bilinear-compare tap: the hardware's 2x2 PCF, for previews on slow rasterizers)."""
        if shadow_filter not in SHADOW_FILTERS:
            raise ValueError(f"shadow_filter must be one of {sorted(SHADOW_FILTERS)}, not {shadow_filter!r}")
        self.shadow_defines = SHADOW_FILTERS[shadow_filter]
        self._shadowed = True  # this frame has a shadowed light (picks lit programs)
        self.ctx = ctx
        self._particle_scale = check_scale(particle_scale)
        self.library = library if library is not None else shader_library(ctx)
        self.palette = PaletteTexture(ctx)
        self.atlas = ShadowAtlas(ctx, shadow_resolution)
        self.lights_ubo = ctx.buffer(reserve=len(pack_lights([], (0, 0, 0), {}, [])), dynamic=True)
        self.particles = ParticleRenderer(ctx, self.library)
        self.debug = DebugRenderer(ctx, self.library)
        self.defaults = default_textures(ctx)
        self.polygon_offset = (1.5, 2.0)  # slope-scaled caster bias (factor, units)
        self._instance_buffers: dict[tuple, moderngl.Buffer] = {}
        self._vaos: dict[tuple, list] = {}  # key -> [mesh, vao, last frame used]
        self._programs: dict[tuple, moderngl.Program] = {}
        self._frame = 0
        self._reloads_seen = self.library.reloads
        self.last_stats = FrameStats()
        self._driver = 0.0

    @property
    def particle_scale(self) -> float:
        """Fraction of the frame's resolution particles are drawn at (0.25..1; may change per frame)."""
        return self._particle_scale

    @particle_scale.setter
    def particle_scale(self, value: float) -> None:
        self._particle_scale = check_scale(value)

    # -- development -------------------------------------------------------------
    def hot_reload(self) -> list[str]:
        """Recompile edited shaders (old ones kept on error); returns error lines."""
        errors = self.library.reload_changed()
        self._check_reloads()
        return errors

    def _check_reloads(self) -> None:
        if self.library.reloads != self._reloads_seen:
            for entry in self._vaos.values():
                entry[1].release()
            self._vaos.clear()
            self._programs.clear()
            self._reloads_seen = self.library.reloads

    # -- programs and vertex arrays ------------------------------------------------
    def _program(self, material: Material, mesh: GpuMesh, depth_only: bool) -> moderngl.Program:
        shadowed = depth_only or (self._shadowed and material.receive_shadows)
        cutout = material.alpha_cutoff > 0.0
        key = (material.shader, mesh.influences, depth_only, material.matte and not depth_only, shadowed, cutout)
        prog = self._programs.get(key)
        if prog is None:
            prog = self._programs[key] = self._load_program(material, mesh, depth_only, shadowed)
        return prog

    def _load_program(
        self, material: Material, mesh: GpuMesh, depth_only: bool, shadowed: bool = True
    ) -> moderngl.Program:
        defines = {"SKINNED": None, "INFLUENCES": mesh.influences} if mesh.skinned else {}
        defines.update(self.shadow_defines)
        if not shadowed:
            defines["NO_SHADOWS"] = None  # no shadowed light this frame: no lookups compiled in
        if material.matte and not depth_only:
            defines["MATTE"] = None
        if material.alpha_cutoff > 0.0:
            # compiled in only where used: a discard anywhere in a shader turns off the
            # rasterizer's early depth test, so hidden pixels (and shadow texels) get shaded
            defines["ALPHA_TEST"] = None
        frag = "depth.frag" if depth_only else f"{material.shader}.frag"
        prog = self.library.program(f"{material.shader}.vert", frag, defines=defines)
        # texture units and the light block binding never change: set them once
        for name, unit in (
            ("u_base_texture", UNIT_BASE),
            ("u_normal_texture", UNIT_NORMAL),
            ("u_palette", UNIT_PALETTE),
            ("u_shadow_atlas", UNIT_SHADOW),
        ):
            set_uniform(prog, name, unit)
        if "Lights" in prog:
            cast(moderngl.UniformBlock, prog["Lights"]).binding = 0
        return prog

    def _vao(self, prog: moderngl.Program, mesh: GpuMesh, instances: moderngl.Buffer) -> moderngl.VertexArray:
        key = (prog.glo, id(mesh), instances.glo)
        entry = self._vaos.get(key)
        if entry is not None and entry[0] is mesh:
            entry[2] = self._frame
            return entry[1]
        if entry is not None:  # an id reused by a new mesh: the old VAO is stale
            entry[1].release()
        content = [(buf, fmt, *attrs) for buf, fmt, attrs in mesh.streams]
        content.append(
            (instances, "4f 4f 4f 4f 1f/i", "in_model0", "in_model1", "in_model2", "in_model3", "in_palette_base")
        )
        vao = self.ctx.vertex_array(prog, content, mesh.index_buffer, index_element_size=4, skip_errors=True)
        self._vaos[key] = [mesh, vao, self._frame]
        return vao

    def finish_particles(self, target) -> None:
        """Composite the particles that ``render(..., defer_particles=True)`` left pending."""
        hdr = getattr(target, "hdr", True)
        if not hdr:
            target.begin()
        self.particles.composite_pending(target)
        if not hdr:
            target.end()

    def _purge(self, max_age: int = 300) -> None:
        """Release VAOs not drawn for max_age frames (meshes the game dropped)."""
        old = [k for k, e in self._vaos.items() if self._frame - e[2] > max_age]
        for k in old:
            self._vaos.pop(k)[1].release()

    def _instances(self, key: tuple, data: np.ndarray) -> moderngl.Buffer:
        buf = self._instance_buffers.get(key)
        if buf is None or buf.size < data.nbytes:
            if buf is not None:
                stale = [k for k in self._vaos if k[2] == buf.glo]
                for k in stale:
                    self._vaos.pop(k)[1].release()
                buf.release()
            buf = self.ctx.buffer(reserve=max(data.nbytes, 68 * 4), dynamic=True)
            self._instance_buffers[key] = buf
        td = time.thread_time()
        buf.write(data)
        self._driver += time.thread_time() - td
        return buf

    # -- the frame -----------------------------------------------------------------
    def render(
        self,
        target,
        camera: Camera,
        items: list[DrawItem],
        lights: Sequence[Light],
        ambient: tuple[float, float, float] = (0.04, 0.04, 0.05),
        scene_bounds: np.ndarray | None = None,
        particles: Sequence[ParticleBatch] = (),
        debug: DebugLines | None = None,
        clear_colour: tuple[float, float, float, float] = (0.02, 0.02, 0.03, 1.0),
        exposure: float = 1.0,
        wireframe: bool = False,
        resolve: bool = True,
        defer_particles: bool = False,
    ) -> FrameStats:
        """Draw one frame into target (a RenderTarget) and resolve it to sRGB.

        defer_particles (sRGB targets): leave a low-res particle pass uncomposited, so
        the caller can do other work while it rasterizes, then :meth:`finish_particles`
        (compositing right away makes this thread wait for the particle pass)."""
        t0 = time.perf_counter()
        c0 = time.thread_time()
        self._driver = 0.0  # seconds inside GL calls that do real work (clears, uploads, draws)
        self._check_reloads()
        self._frame += 1
        if self._frame % 300 == 0:
            self._purge()
        ctx = self.ctx
        stats = FrameStats()
        camera.aspect = target.size[0] / target.size[1]
        groups = self._build_groups(items)

        # shadows
        slot_of: dict[int, int] = {}
        shadow_data: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        for i, light in enumerate(lights):
            if len(shadow_data) >= MAX_SHADOWS or not getattr(light, "shadow", False):
                continue
            slot = len(shadow_data)
            res = self.atlas.slot_size
            if isinstance(light, DirectionalLight):
                vp, texel = fit_directional(light.direction, camera, scene_bounds, light.shadow_distance, res)
                params = np.array([texel, 0.0, 0.0, 0.0], np.float32)
            else:
                assert isinstance(light, SpotLight)  # point lights have no shadow field
                vp, texel = spot_frustum(light.position, light.direction, light.outer_angle, light.range, res)
                params = np.array([texel, 1.0, 0.0, 0.0], np.float32)
            params[2] = 1.0 / (2 * res)  # one texel of the slot, in atlas uv
            slot_of[i] = slot
            shadow_data.append((self.atlas.atlas_matrix(slot, vp), self.atlas.slot_rect(slot), params, vp))
        if shadow_data:
            stats.shadow_draw_calls, stats.driver_ms = self._shadow_pass(groups, [d[3] for d in shadow_data])
            stats.shadow_maps = len(shadow_data)
        ubo = pack_lights(lights, ambient, slot_of, [d[:3] for d in shadow_data])
        self._shadowed = bool(shadow_data)
        td = time.thread_time()
        self.lights_ubo.write(ubo)

        # opaque pass
        # binding a new framebuffer / a just-rendered texture makes llvmpipe flush queued
        # work on this thread: counted as driver time
        hdr = getattr(target, "hdr", True)
        if not hdr:
            target.begin()  # an sRGB target: every write below is encoded
        target.scene_fbo.use()
        target.scene_fbo.clear(*clear_colour, depth=1.0)
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.disable(moderngl.BLEND)
        ctx.wireframe = wireframe
        view_proj = gl_matrix(camera.view_proj())
        camera_position = tuple(float(x) for x in camera.position)
        self.lights_ubo.bind_to_uniform_block(0)
        self.atlas.texture.use(UNIT_SHADOW)
        if self.palette.texture is not None:
            self.palette.texture.use(UNIT_PALETTE)
        self._driver += time.thread_time() - td
        current_prog = current_material = None
        driver = 0.0
        for g in groups:
            prog = self._program(g.material, g.mesh, depth_only=False)
            if prog is not current_prog:
                current_prog = prog
                current_material = None
                uniform(prog, "u_view_proj").write(view_proj)
                set_uniform(prog, "u_camera_position", camera_position)
            if g.material is not current_material:
                current_material = m = g.material
                (m.base_texture or self.defaults["white"]).use(UNIT_BASE)
                (m.normal_texture or self.defaults["flat_normal"]).use(UNIT_NORMAL)
                set_uniform(prog, "u_base_colour", tuple(float(x) for x in m.base_colour))
                set_uniform(prog, "u_normal_strength", float(m.normal_strength))
                set_uniform(prog, "u_specular", float(m.specular))
                set_uniform(prog, "u_shininess", float(m.shininess))
                set_uniform(prog, "u_alpha_cutoff", float(m.alpha_cutoff))
                if m.double_sided:
                    ctx.disable(moderngl.CULL_FACE)
                else:
                    ctx.enable(moderngl.CULL_FACE)
            n = g.count
            vao = self._vao(prog, g.mesh, self._instance_buffers[("i", id(g.mesh), id(g.material), g.cast_shadow)])
            td = time.thread_time()
            vao.render(moderngl.TRIANGLES, vertices=g.mesh.triangle_count * 3, instances=n)
            driver += time.thread_time() - td
            stats.draw_calls += 1
            stats.instances += n
            stats.triangles += g.mesh.triangle_count * n
        ctx.wireframe = False
        ctx.disable(moderngl.CULL_FACE)

        if debug is not None and len(debug):
            td = time.thread_time()
            stats.draw_calls += self.debug.draw(target, camera, debug)
            driver += time.thread_time() - td  # mostly numpy + one draw: counted as driver
        if particles:
            calls, count, particle_driver = self.particles.draw(
                target,
                camera,
                list(particles),
                scale=self.particle_scale,
                composite=not (resolve and hdr) and not defer_particles,
            )
            driver += particle_driver
            stats.draw_calls += calls
            stats.particles = count
        if not hdr:
            target.end()
        elif resolve:
            td = time.thread_time()
            if not (particles and self.particles.resolve_pending(target, exposure)):
                target.resolve(self.library, exposure)  # low-res particles composite inside theirs
            driver += time.thread_time() - td
            stats.draw_calls += 1
        stats.cpu_ms = (time.perf_counter() - t0) * 1000.0
        stats.thread_ms = (time.thread_time() - c0) * 1000.0
        stats.driver_ms += (driver + self._driver) * 1000.0
        stats.python_ms = max(stats.thread_ms - stats.driver_ms, 0.0)
        self.last_stats = stats
        return stats

    def _build_groups(self, items: list[DrawItem]) -> list[_Group]:
        groups: dict[tuple, _Group] = {}
        palettes: list[np.ndarray] = []
        first_joint: dict[int, int] = {}  # id(palette array) -> its first joint in this frame's upload
        next_base = 0
        for item in items:
            mesh = item.mesh
            if mesh.triangle_count == 0:
                continue  # empty meshes (real packs have them) draw nothing
            key = ("i", id(mesh), id(item.material), item.cast_shadow)
            g = groups.get(key)
            if g is None:
                g = groups[key] = _Group(mesh, item.material, item.cast_shadow)
            transform = item.transform
            instanced = transform.ndim == 3
            count = len(transform) if instanced else 1
            g.transforms.append(transform)
            g.instanced = g.instanced or instanced
            if not mesh.skinned:
                g.bases.extend([0] * count)
                continue
            palette = item.palette
            if palette is None:
                raise ValueError(f"draw item for skinned mesh {mesh.name!r} has no palette")
            joints = palette.shape[-3]
            if (palette.ndim == 4) != instanced or (instanced and len(palette) != count):
                raise ValueError(
                    f"draw item for {mesh.name!r}: {count} transform(s) but palette of shape {palette.shape}"
                )
            base = first_joint.get(id(palette))
            if base is None:
                base = first_joint[id(palette)] = next_base
                palettes.append(palette.reshape(-1, 4, 4))
                next_base += count * joints
            g.bases.extend(range(base, base + count * joints, joints))
        if palettes:
            data = np.concatenate(palettes) if len(palettes) > 1 else palettes[0]
            td = time.thread_time()
            self.palette.upload(data)
            self._driver += time.thread_time() - td
        for key, g in groups.items():
            transforms = g.transforms
            if len(transforms) == 1:
                matrices = transforms[0].reshape(-1, 4, 4)
            elif g.instanced:
                matrices = np.concatenate([t.reshape(-1, 4, 4) for t in transforms])
            else:
                matrices = np.asarray(transforms, np.float32)
            n = len(matrices)
            data = np.empty((n, 17), np.float32)
            data[:, :16] = matrices.transpose(0, 2, 1).reshape(n, 16)
            data[:, 16] = g.bases
            g.count = n
            self._instances(key, data)
        return sorted(groups.values(), key=lambda g: (g.material.shader, g.mesh.influences, id(g.material)))

    def _shadow_pass(self, groups: list[_Group], view_projs: list[np.ndarray]) -> tuple[int, float]:
        """Render casters into each slot; returns (draw calls, ms spent inside draw calls)."""
        ctx = self.ctx
        td = time.thread_time()
        self.atlas.fbo.use()
        for slot in range(len(view_projs)):  # only the slots in use: lookups stay inside their slot
            self.atlas.fbo.clear(depth=1.0, viewport=self.atlas.slot_viewport(slot))
        self._driver += time.thread_time() - td
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.disable(moderngl.CULL_FACE | moderngl.BLEND)
        ctx.polygon_offset = self.polygon_offset
        if self.palette.texture is not None:
            self.palette.texture.use(UNIT_PALETTE)
        calls = 0
        driver = 0.0
        casters = [g for g in groups if g.cast_shadow]
        for slot, vp in enumerate(view_projs):
            self.atlas.fbo.viewport = self.atlas.slot_viewport(slot)
            matrix = gl_matrix(vp)
            current_prog = None
            cutoff = None
            for g in casters:
                prog = self._program(g.material, g.mesh, depth_only=True)
                if prog is not current_prog:
                    current_prog = prog
                    uniform(prog, "u_view_proj").write(matrix)
                    cutoff = None
                m = g.material
                if m.alpha_cutoff > 0.0:
                    (m.base_texture or self.defaults["white"]).use(UNIT_BASE)
                    set_uniform(prog, "u_base_colour", tuple(float(x) for x in m.base_colour))
                if m.alpha_cutoff != cutoff:
                    cutoff = m.alpha_cutoff
                    set_uniform(prog, "u_alpha_cutoff", float(cutoff))
                vao = self._vao(prog, g.mesh, self._instance_buffers[("i", id(g.mesh), id(g.material), g.cast_shadow)])
                td = time.thread_time()
                vao.render(moderngl.TRIANGLES, vertices=g.mesh.triangle_count * 3, instances=g.count)
                driver += time.thread_time() - td
                calls += 1
        ctx.polygon_offset = (0.0, 0.0)
        self.atlas.fbo.viewport = (0, 0) + self.atlas.texture.size
        return calls, driver * 1000.0
