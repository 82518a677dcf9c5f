import numpy as np
import pytest

from game.render import primitives
from game.render.camera import Camera
from game.render.context import RenderTarget
from game.render.debug import DebugLines
from game.render.lights import DirectionalLight, PointLight, SpotLight

pytestmark = pytest.mark.gl


def test_line_builders_count_segments():
    box = primitives.box()
    lines = DebugLines()
    lines.wireframe(box["positions"], box["triangles"])
    assert len(lines) == 30  # 6 faces x (4 edges + 1 diagonal), unshared vertices
    lines = DebugLines()
    lines.normals(box["positions"], box["normals"], 0.1)
    assert len(lines) == 24
    pts, cols = lines.arrays()
    assert np.allclose(pts[1] - pts[0], box["normals"][0] * 0.1) and cols.shape == (48, 4)
    lines = DebugLines()
    mats = np.tile(np.eye(4, dtype=np.float32), (3, 1, 1))
    lines.skeleton(mats, np.array([-1, 0, 1]))
    assert len(lines) == 2 + 3 * 3  # bones + joint axes
    lines = DebugLines()
    lines.grid_2d(np.array([[1, 0, 0], [0, 0, 1]]), cell=0.5)
    assert len(lines) == (4 + 3) + 2 * 2
    lines = DebugLines()
    lines.segments_2d([[[0, 0], [1, 0]]])
    lines.circles_2d([[0, 0]], [0.5], segments=8)
    lines.polygons_2d([[[0, 0], [1, 0], [0, 1]]])
    lines.light_gizmos([DirectionalLight(), PointLight(), SpotLight()])
    assert len(lines) == 1 + 8 + 3 + (1 + 3 + 48 + 4 + 16)


def test_debug_lines_draw(ctx, renderer):
    lines = DebugLines()
    lines.depth_test = False
    lines.add([[-1, 0, 0]], [[1, 0, 0]], (1, 0, 1))
    target = RenderTarget(ctx, (32, 32))
    stats = renderer.render(
        target, Camera(position=(0, 0, 3), target=(0, 0, 0)), [], [], debug=lines, clear_colour=(0, 0, 0, 1)
    )
    image = target.read()
    assert stats.draw_calls == 2
    assert image[15:17, 4:28, 0].max() == 255 and image[15:17, 4:28, 1].max() == 0
    assert image[:10].max(axis=(0, 1))[:3].tolist() == [0, 0, 0]


def test_skeleton_colours_per_joint():
    mats = np.tile(np.eye(4, dtype=np.float32), (3, 1, 1))
    mats[:, 1, 3] = [0, 1, 2]
    lines = DebugLines()
    lines.skeleton(mats, np.array([-1, 0, 1]), colour=np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1]]), axes=False)
    pts, cols = lines.arrays()
    assert len(lines) == 2 and cols[0].tolist() == [0, 1, 0, 1] and cols[2].tolist() == [0, 0, 1, 1]
    with pytest.raises(ValueError, match="2 given for 3 joints"):
        lines.skeleton(mats, np.array([-1, 0, 1]), colour=np.ones((2, 3)))
