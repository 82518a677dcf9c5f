"""The preview floor's split: the grid tiles the floor exactly, the shadow cell is the box."""

import numpy as np

from tools.anim_blender.floor import INNER, OUTER, grid_lines


def _areas(triangles, xs, zs):
    gx, gz = np.meshgrid(xs, zs)
    p = np.column_stack([gx.ravel(), np.zeros(16), gz.ravel()])
    a, b, c = p[triangles[:, 0]], p[triangles[:, 1]], p[triangles[:, 2]]
    normal_y = np.cross(b - a, c - a)[:, 1]
    return normal_y / 2


def test_cells_tile_the_floor_once_facing_up():
    xs, zs = grid_lines(-2, 2, -0.5, 1.0), grid_lines(-2, 2, -1.0, 0.3)
    inner, outer = _areas(INNER, xs, zs), _areas(OUTER, xs, zs)
    assert np.all(inner >= 0) and np.all(outer >= 0)  # CCW from above: front faces up
    assert np.isclose(inner.sum(), 1.5 * 1.3)  # the shadow box's cell
    assert np.isclose(inner.sum() + outer.sum(), 16.0)  # together: the whole floor
    assert len(set(map(tuple, np.sort(np.vstack([INNER, OUTER]), axis=1)))) == 18


def test_box_edges_clamp_to_the_floor():
    assert list(grid_lines(-1, 1, -3, 0.5)) == [-1, -1, 0.5, 1]
    assert list(grid_lines(-1, 1, 2, 3)) == [-1, 1, 1, 1]  # box beside the floor: empty cell
