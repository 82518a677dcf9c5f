"""Cameras and the matrix helpers every pass uses (column-vector convention, v' = M @ v)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def normalize(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


def look_at(eye, target, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """World -> view matrix looking from eye at target (view space looks down -Z)."""
    eye = np.asarray(eye, np.float64)
    f = normalize(np.asarray(target, np.float64) - eye)
    up = np.asarray(up, np.float64)
    if abs(np.dot(f, normalize(up))) > 0.999:
        up = np.array([0.0, 0.0, 1.0]) if abs(f[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    s = normalize(np.cross(f, up))
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    f = 1.0 / math.tan(math.radians(fov_y_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = f / aspect, f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def orthographic(left, right, bottom, top, near, far) -> np.ndarray:
    m = np.eye(4)
    m[0, 0] = 2.0 / (right - left)
    m[1, 1] = 2.0 / (top - bottom)
    m[2, 2] = -2.0 / (far - near)
    m[:3, 3] = [-(right + left) / (right - left), -(top + bottom) / (top - bottom),
                -(far + near) / (far - near)]
    return m


def gl_matrix(m: np.ndarray) -> bytes:
    """A 4x4 matrix as the column-major float32 bytes GLSL mat4 uniforms expect."""
    return np.ascontiguousarray(np.asarray(m, np.float32).T).tobytes()


@dataclass
class Camera:
    """A perspective look-at camera; aspect is usually set from the render target."""
    position: tuple[float, float, float] = (0.0, 1.5, 5.0)
    target: tuple[float, float, float] = (0.0, 1.0, 0.0)
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov_y: float = 50.0
    near: float = 0.1
    far: float = 100.0
    aspect: float = 16 / 9

    def view(self) -> np.ndarray:
        return look_at(self.position, self.target, self.up)

    def projection(self) -> np.ndarray:
        return perspective(self.fov_y, self.aspect, self.near, self.far)

    def view_proj(self) -> np.ndarray:
        return self.projection() @ self.view()

    def frustum_corners(self, near: float | None = None, far: float | None = None) -> np.ndarray:
        """The 8 world-space corners of the view frustum between near and far (metres)."""
        near = self.near if near is None else near
        far = self.far if far is None else far
        inv_view = np.linalg.inv(self.view())
        t = math.tan(math.radians(self.fov_y) / 2.0)
        pts = []
        for d in (near, far):
            for sy in (-1, 1):
                for sx in (-1, 1):
                    pts.append([sx * t * self.aspect * d, sy * t * d, -d, 1.0])
        return (inv_view @ np.array(pts).T).T[:, :3]
