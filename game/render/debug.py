"""The debug view: coloured lines built from arrays with numpy, drawn in one call.

Build a :class:`DebugLines` each frame from what the game hands in, then pass it as
``Renderer.render(..., debug=lines)``::

    lines = DebugLines()
    lines.normals(positions, normals, length=0.05)          # vertex normals
    lines.skeleton(model_matrices, parents)                  # (J,4,4) joint matrices + parents
    lines.segments_2d(segments, plane_z=0.0)                 # (S,2,2) physics segments in the play plane
    lines.circles_2d(centres, radii, plane_z=0.0)            # (C,2), (C,)
    lines.polygons_2d([poly (P,2), ...], plane_z=0.0)
    lines.grid_2d(solid (rows, cols) bool, origin=(x, y), cell=0.5, plane_z=0.0)
    lines.light_gizmos(lights)                               # arrows, crosses, cones
    lines.wireframe(positions, triangles, transform=None)   # triangle edges
"""

from __future__ import annotations

import math

import moderngl
import numpy as np

from game.render.camera import Camera, gl_matrix
from game.render.lights import DirectionalLight, PointLight, SpotLight


def _colour(c, n: int) -> np.ndarray:
    c = np.asarray(c, np.float32)
    if c.ndim == 1:
        c = np.broadcast_to(np.concatenate([c, [1.0]])[:4] if len(c) == 3 else c, (n, 4))
    return c


class DebugLines:
    """An accumulating list of line segments (start, end, colour)."""

    def __init__(self) -> None:
        self._points: list[np.ndarray] = []  # (S, 2, 3)
        self._colours: list[np.ndarray] = []  # (S, 4)
        self.depth_test = True

    def add(self, starts: np.ndarray, ends: np.ndarray, colour=(1.0, 1.0, 1.0, 1.0)) -> None:
        s = np.asarray(starts, np.float32).reshape(-1, 3)
        e = np.asarray(ends, np.float32).reshape(-1, 3)
        if s.shape != e.shape:
            raise ValueError(f"debug lines: {len(s)} starts but {len(e)} ends")
        self._points.append(np.stack([s, e], axis=1))
        self._colours.append(np.array(_colour(colour, len(s)), np.float32))

    def normals(self, positions, normals, length: float = 0.05, colour=(0.2, 0.6, 1.0)) -> None:
        p = np.asarray(positions, np.float32)
        self.add(p, p + np.asarray(normals, np.float32) * length, colour)

    def skeleton(self, model_matrices, parents, colour=(1.0, 0.9, 0.1), axes: bool = True) -> None:
        """Bones parent -> child, plus small joint axes; colour: one RGB(A) or one per joint
        (J, 3|4), e.g. by which animation drives each joint (a bone takes its child's)."""
        m = np.asarray(model_matrices, np.float32)
        parents = np.asarray(parents)
        child = np.nonzero(parents >= 0)[0]
        heads = m[:, :3, 3]
        c = np.asarray(colour, np.float32)
        if c.ndim == 2:
            if len(c) != len(m):
                raise ValueError(f"skeleton colours: {len(c)} given for {len(m)} joints")
            if c.shape[1] == 3:
                c = np.hstack([c, np.ones((len(c), 1), np.float32)])
            self.add(heads[parents[child]], heads[child], c[child])
        else:
            self.add(heads[parents[child]], heads[child], c)
        if not axes:
            return
        frames = m[:, :3, :3].transpose(0, 2, 1) * 0.03  # small joint axes, rows = local X, Y, Z
        for i, rgb in enumerate(((1, 0.2, 0.2), (0.2, 1, 0.2), (0.3, 0.3, 1))):
            self.add(heads, heads + frames[:, i], rgb)

    def segments_2d(self, segments, plane_z: float = 0.0, colour=(0.1, 1.0, 0.3)) -> None:
        seg = np.asarray(segments, np.float32).reshape(-1, 2, 2)
        z = np.full((len(seg), 1), plane_z, np.float32)
        self.add(np.hstack([seg[:, 0], z]), np.hstack([seg[:, 1], z]), colour)

    def polygons_2d(self, polygons, plane_z: float = 0.0, colour=(0.1, 1.0, 0.3)) -> None:
        for poly in polygons:
            p = np.asarray(poly, np.float32).reshape(-1, 2)
            self.segments_2d(np.stack([p, np.roll(p, -1, axis=0)], axis=1), plane_z, colour)

    def circles_2d(self, centres, radii, plane_z: float = 0.0, colour=(0.1, 1.0, 0.3), segments: int = 24) -> None:
        c = np.asarray(centres, np.float32).reshape(-1, 2)
        r = np.broadcast_to(np.asarray(radii, np.float32), (len(c),))
        a = np.linspace(0, 2 * math.pi, segments + 1, dtype=np.float32)
        ring = np.stack([np.cos(a), np.sin(a)], axis=1)  # (S+1, 2)
        pts = c[:, None, :] + r[:, None, None] * ring[None]
        self.segments_2d(np.stack([pts[:, :-1], pts[:, 1:]], axis=2).reshape(-1, 2, 2), plane_z, colour)

    def grid_2d(
        self,
        solid,
        origin=(0.0, 0.0),
        cell: float = 1.0,
        plane_z: float = 0.0,
        colour=(0.6, 0.6, 0.6),
        solid_colour=(1.0, 0.3, 0.1),
    ) -> None:
        """Grid lines over (rows, cols) cells (row 0 at origin y, rising), solid cells crossed."""
        g = np.asarray(solid).astype(bool)
        rows, cols = g.shape
        ox, oy = origin
        xs = ox + np.arange(cols + 1) * cell
        ys = oy + np.arange(rows + 1) * cell
        v = np.stack([np.stack([xs, np.full_like(xs, ys[0])], 1), np.stack([xs, np.full_like(xs, ys[-1])], 1)], 1)
        h = np.stack([np.stack([np.full_like(ys, xs[0]), ys], 1), np.stack([np.full_like(ys, xs[-1]), ys], 1)], 1)
        self.segments_2d(np.concatenate([v, h]), plane_z, colour)
        r, c = np.nonzero(g)
        if len(r):
            x0, y0 = ox + c * cell, oy + r * cell
            d1 = np.stack([np.stack([x0, y0], 1), np.stack([x0 + cell, y0 + cell], 1)], 1)
            d2 = np.stack([np.stack([x0 + cell, y0], 1), np.stack([x0, y0 + cell], 1)], 1)
            self.segments_2d(np.concatenate([d1, d2]), plane_z, solid_colour)

    def light_gizmos(self, lights, size: float = 0.3) -> None:
        for light in lights:
            colour = tuple(np.clip(np.asarray(light.colour, np.float32), 0, 1))
            if isinstance(light, DirectionalLight):
                d = np.asarray(light.direction, np.float32)
                d /= max(float(np.linalg.norm(d)), 1e-9)
                start = -d * 3.0
                self.add(start, start + d * 1.0, colour)
            elif isinstance(light, PointLight):
                p = np.asarray(light.position, np.float32)
                axes = np.eye(3, dtype=np.float32) * size
                self.add(p - axes, p + axes, colour)
                self.circles_2d([p[:2]], [light.range], plane_z=float(p[2]), colour=colour, segments=48)
            elif isinstance(light, SpotLight):
                p = np.asarray(light.position, np.float32)
                d = np.asarray(light.direction, np.float32)
                d /= max(float(np.linalg.norm(d)), 1e-9)
                helper = np.array([0, 1, 0], np.float32) if abs(d[1]) < 0.9 else np.array([1, 0, 0], np.float32)
                u = np.cross(d, helper)
                u /= np.linalg.norm(u)
                w = np.cross(d, u)
                length = min(light.range, 2.0)
                rad = length * math.tan(math.radians(light.outer_angle))
                a = np.linspace(0, 2 * math.pi, 17, dtype=np.float32)
                rim = p + d * length + rad * (np.cos(a)[:, None] * u + np.sin(a)[:, None] * w)
                self.add(np.repeat(p[None], 4, 0), rim[[0, 4, 8, 12]], colour)
                self.add(rim[:-1], rim[1:], colour)

    def wireframe(self, positions, triangles, transform=None, colour=(0.9, 0.9, 0.9)) -> None:
        p = np.asarray(positions, np.float32)
        if transform is not None:
            t = np.asarray(transform, np.float32)
            p = p @ t[:3, :3].T + t[:3, 3]
        tri = np.asarray(triangles).reshape(-1, 3)
        edges = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
        edges = np.unique(np.sort(edges, axis=1), axis=0)
        self.add(p[edges[:, 0]], p[edges[:, 1]], colour)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """(S*2, 3) vertices and (S*2, 4) colours."""
        if not self._points:
            return np.zeros((0, 3), np.float32), np.zeros((0, 4), np.float32)
        pts = np.concatenate(self._points).reshape(-1, 3)
        cols = np.repeat(np.concatenate(self._colours), 2, axis=0)
        return pts, cols

    def __len__(self) -> int:
        return sum(len(p) for p in self._points)


class DebugRenderer:
    """Draws DebugLines into a render target's scene framebuffer."""

    def __init__(self, ctx: moderngl.Context, library) -> None:
        self.ctx = ctx
        self.library = library
        self.buffer = ctx.buffer(reserve=28 * 2 * 1024, dynamic=True)

    def draw(self, target, camera: Camera, lines: DebugLines) -> int:
        pts, cols = lines.arrays()
        if not len(pts):
            return 0
        data = np.hstack([pts, cols]).astype(np.float32)
        if data.nbytes > self.buffer.size:
            self.buffer.orphan(max(data.nbytes, self.buffer.size * 2))
        self.buffer.write(data)
        prog = self.library.program("debug_lines.vert", "debug_lines.frag")
        prog["u_view_proj"].write(gl_matrix(camera.view_proj()))
        vao = self.ctx.vertex_array(prog, [(self.buffer, "3f 4f", "in_position", "in_colour")])
        target.scene_fbo.use()
        ctx = self.ctx
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = (moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
        if lines.depth_test:
            ctx.enable(moderngl.DEPTH_TEST)
        else:
            ctx.disable(moderngl.DEPTH_TEST)
        vao.render(moderngl.LINES, vertices=len(pts))
        vao.release()
        ctx.disable(moderngl.BLEND)
        return 1
