"""The preview's floor: a checker ground split so that only the part the model's shadow
can reach pays for shadow lookups.

The floor is one 4x4 grid of vertices (3x3 cells) rebuilt each frame around the key
light's shadow box: the centre cell receives shadows, the eight cells around it are drawn
with a ``receive_shadows=False`` copy of the material (llvmpipe runs shadow lookups for
every pixel of a receiver, in light or not). Both draws share the vertices, so the seam
is watertight, and the checker's uvs come from world position, so it runs on unbroken.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

CHECKER_REPEATS = 4.0  # texture repeats across the floor (the texture has 4x4 squares)


def grid_triangles(cells: list[tuple[int, int]]) -> np.ndarray:
    """Two CCW (seen from +y) triangles per (column, row) cell of a 4x4 vertex grid."""
    tris = []
    for cx, cz in cells:
        a, b = cz * 4 + cx, cz * 4 + cx + 1
        c, d = a + 4, b + 4
        tris += [(a, c, b), (b, c, d)]
    return np.array(tris, np.uint32)


INNER = grid_triangles([(1, 1)])
OUTER = grid_triangles([(x, z) for z in range(3) for x in range(3) if (x, z) != (1, 1)])


def grid_lines(lo: float, hi: float, box_lo: float, box_hi: float) -> np.ndarray:
    """The four grid coordinates along one axis: floor edge, box edges clamped, floor edge."""
    a = min(max(box_lo, lo), hi)
    b = min(max(box_hi, a), hi)
    return np.array([lo, a, b, hi], np.float64)


class SplitFloor:
    def __init__(self, ctx, material) -> None:
        from game.render.meshes import upload_arrays

        self.material = material
        self.unshadowed = replace(material, receive_shadows=False)
        zeros = np.zeros((16, 3), np.float32)
        normals = np.tile(np.array([0, 1, 0], np.float32), (16, 1))
        tangents = np.tile(np.array([1, 0, 0, 1], np.float32), (16, 1))
        self.inner = upload_arrays(
            ctx, zeros, normals, INNER, tangents=tangents, uvs=np.zeros((16, 2), np.float32), name="floor_inner"
        )
        self.outer = upload_arrays(
            ctx, zeros, normals, OUTER, tangents=tangents, uvs=np.zeros((16, 2), np.float32), name="floor_outer"
        )
        for buffer, _, _ in self.outer.streams:
            buffer.release()
        self.outer.streams = self.inner.streams  # one vertex set: the seam is shared exactly

    def items(self, centre_xz, half_width: float, floor_y: float, shadow_box: np.ndarray | None):
        """DrawItems of the floor (a square of ``2 * half_width`` around ``centre_xz`` at
        height ``floor_y``), the cell under ``shadow_box`` ((2, 3), or None: no shadow)
        receiving shadows."""
        from game.render.renderer import DrawItem

        cx, cz = float(centre_xz[0]), float(centre_xz[1])
        x0, x1, z0, z1 = cx - half_width, cx + half_width, cz - half_width, cz + half_width
        if shadow_box is None:
            xs, zs = grid_lines(x0, x1, x0, x0), grid_lines(z0, z1, z0, z0)  # empty centre
        else:
            xs = grid_lines(x0, x1, float(shadow_box[0][0]), float(shadow_box[1][0]))
            zs = grid_lines(z0, z1, float(shadow_box[0][2]), float(shadow_box[1][2]))
        gx, gz = np.meshgrid(xs, zs)  # row-major: index = row * 4 + column
        positions = np.column_stack([gx.ravel(), np.full(16, floor_y), gz.ravel()]).astype(np.float32)
        period = 2 * half_width / CHECKER_REPEATS
        uvs = np.column_stack([(gx.ravel() - x0) / period, (gz.ravel() - z0) / period]).astype(np.float32)
        self.inner.streams[0][0].write(positions.tobytes())
        self.inner.streams[3][0].write(uvs.tobytes())
        items = [DrawItem(self.outer, self.unshadowed, cast_shadow=False)]
        if shadow_box is not None:
            items.append(DrawItem(self.inner, self.material, cast_shadow=False))
        return items
