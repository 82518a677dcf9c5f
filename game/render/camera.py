"""Cameras and the matrix helpers every pass uses (column-vector convention, v' = M @ v)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def normalize(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


def _cross(a, b) -> tuple[float, float, float]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _unit(v) -> tuple[float, float, float]:
    n = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return (v[0] / n, v[1] / n, v[2] / n) if n > 0 else (float(v[0]), float(v[1]), float(v[2]))


def look_at(eye, target, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """World -> view matrix looking from eye at target (view space looks down -Z).

    Plain float maths (no small-array numpy): it runs several times per frame."""
    ex, ey, ez = (float(x) for x in eye)
    f = _unit((float(target[0]) - ex, float(target[1]) - ey, float(target[2]) - ez))
    up = _unit(tuple(float(x) for x in up))
    if abs(f[0] * up[0] + f[1] * up[1] + f[2] * up[2]) > 0.999:
        up = (0.0, 0.0, 1.0) if abs(f[2]) < 0.9 else (1.0, 0.0, 0.0)
    s = _unit(_cross(f, up))
    u = _cross(s, f)
    return np.array(
        [
            [s[0], s[1], s[2], -(s[0] * ex + s[1] * ey + s[2] * ez)],
            [u[0], u[1], u[2], -(u[0] * ex + u[1] * ey + u[2] * ez)],
            [-f[0], -f[1], -f[2], f[0] * ex + f[1] * ey + f[2] * ez],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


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
    m[:3, 3] = [-(right + left) / (right - left), -(top + bottom) / (top - bottom), -(far + near) / (far - near)]
    return m


def orbit_eye(target, yaw_deg: float, pitch_deg: float, distance: float) -> tuple[float, float, float]:
    """Where an orbit camera sits: ``distance`` from ``target``, turned ``yaw_deg`` about +y
    (0: on +z) and raised ``pitch_deg``."""
    yaw, pitch = math.radians(yaw_deg), math.radians(pitch_deg)
    tx, ty, tz = target
    return (
        tx + distance * math.cos(pitch) * math.sin(yaw),
        ty + distance * math.sin(pitch),
        tz + distance * math.cos(pitch) * math.cos(yaw),
    )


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

    def __setattr__(self, name: str, value: object) -> None:
        # a frame asks for the same matrices several times (view, shadows, particles, culling):
        # they are kept until a field is assigned (fields are replaced, never changed in place)
        object.__setattr__(self, name, value)
        self.__dict__.pop("_matrices", None)

    def _cached(self) -> dict[str, np.ndarray]:
        matrices = self.__dict__.get("_matrices")
        if matrices is None:
            matrices = self.__dict__["_matrices"] = {}
        return matrices

    def view(self) -> np.ndarray:
        """World -> view (a fresh copy: callers may change it)."""
        m = self._cached()
        if "view" not in m:
            m["view"] = look_at(self.position, self.target, self.up)
        return m["view"].copy()

    def projection(self) -> np.ndarray:
        m = self._cached()
        if "projection" not in m:
            m["projection"] = perspective(self.fov_y, self.aspect, self.near, self.far)
        return m["projection"].copy()

    def view_proj(self) -> np.ndarray:
        m = self._cached()
        if "view_proj" not in m:
            m["view_proj"] = self.projection() @ self.view()
        return m["view_proj"].copy()

    def frustum_corners(self, near: float | None = None, far: float | None = None) -> np.ndarray:
        """The 8 world-space corners of the view frustum between near and far (metres)."""
        near = self.near if near is None else near
        far = self.far if far is None else far
        view = self.view()
        t = math.tan(math.radians(self.fov_y) / 2.0)
        pts = np.array(
            [[sx * t * self.aspect * d, sy * t * d, -d] for d in (near, far) for sy in (-1, 1) for sx in (-1, 1)]
        )
        # look_at's matrix is rigid: its inverse is the transposed rotation (no np.linalg.inv)
        return (pts - view[:3, 3]) @ view[:3, :3]


def frustum_planes(view_proj: np.ndarray) -> np.ndarray:
    """(6, 4) planes (nx, ny, nz, d) of a view frustum, normals inward and unit length:
    a point p is inside when n . p + d >= 0 for all six."""
    m = np.asarray(view_proj, np.float64)
    planes = np.array([m[3] + m[0], m[3] - m[0], m[3] + m[1], m[3] - m[1], m[3] + m[2], m[3] - m[2]])
    return planes / np.maximum(np.linalg.norm(planes[:, :3], axis=1, keepdims=True), 1e-12)


def sphere_in_frustum(planes: np.ndarray, centre, radius: float) -> bool:
    """Does the sphere meet the frustum (conservatively: near a corner it may say yes)?"""
    c = np.asarray(centre, np.float64)
    return bool(np.all(planes[:, :3] @ c + planes[:, 3] >= -float(radius)))


def spheres_in_frustum(planes: np.ndarray, centres, radius) -> np.ndarray:
    """:func:`sphere_in_frustum` for (N, 3) centres at once (``radius``: one for all, or
    (N,)), (N,) bools, bit for bit: a stacked matmul does each centre's product as the
    single one does (one (N, 3) @ (3, 6) product rounds differently)."""
    c = np.asarray(centres, np.float64).reshape(-1, 1, 3)
    reach = -np.asarray(radius, np.float64).reshape(-1, 1)
    return np.all(np.matmul(c, planes[:, :3].T)[:, 0, :] + planes[:, 3] >= reach, axis=1)
