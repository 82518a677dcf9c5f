"""The preview's orbit camera: yaw and pitch about a target, a distance, panning.

Framed from the model's bind bounds when a model opens; plain maths, no GL.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from game.render.camera import Camera

FOV = 35.0


@dataclass
class OrbitCamera:
    yaw: float = 55.0  # degrees about +Y: 0 puts the eye on +Z, 90 on +X (the front)
    pitch: float = 15.0  # degrees above the horizon
    distance: float = 4.0
    target: tuple[float, float, float] = (0.0, 1.0, 0.0)
    home: tuple | None = None

    @classmethod
    def framing(cls, bounds: np.ndarray) -> OrbitCamera:
        """A three-quarter view from the model's front (+X) that fits its bounds."""
        lo, hi = np.asarray(bounds, np.float64)
        centre = (lo + hi) / 2
        radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)
        distance = radius / math.sin(math.radians(FOV) / 2) * 1.1
        cam = cls(
            yaw=55.0, pitch=15.0, distance=distance, target=(float(centre[0]), float(centre[1]), float(centre[2]))
        )
        cam.home = (cam.yaw, cam.pitch, cam.distance, cam.target)
        return cam

    def reset(self) -> None:
        if self.home is not None:
            self.yaw, self.pitch, self.distance, self.target = self.home

    def eye(self) -> tuple[float, float, float]:
        from game.render.camera import orbit_eye

        return orbit_eye(self.target, self.yaw, self.pitch, self.distance)

    def orbit(self, dx_pixels: float, dy_pixels: float) -> None:
        self.yaw = (self.yaw - dx_pixels * 0.4 + 180.0) % 360.0 - 180.0
        self.pitch = max(-85.0, min(85.0, self.pitch + dy_pixels * 0.3))

    def pan(self, dx_pixels: float, dy_pixels: float, viewport_height: int) -> None:
        """Move the target in the view plane, so the point under the mouse follows it."""
        per_pixel = 2 * self.distance * math.tan(math.radians(FOV) / 2) / max(viewport_height, 1)
        yaw, pitch = math.radians(self.yaw), math.radians(self.pitch)
        right = np.array([math.cos(yaw), 0.0, -math.sin(yaw)])
        forward = -np.array([math.cos(pitch) * math.sin(yaw), math.sin(pitch), math.cos(pitch) * math.cos(yaw)])
        up = np.cross(right, forward)
        move = (-dx_pixels * right + dy_pixels * up) * per_pixel
        x, y, z = (float(a + b) for a, b in zip(self.target, move, strict=False))
        self.target = (x, y, z)

    def zoom(self, steps: float) -> None:
        self.distance = max(0.05, min(500.0, self.distance * (0.9**steps)))

    def camera(self, aspect: float) -> Camera:
        return Camera(
            position=self.eye(),
            target=self.target,
            fov_y=FOV,
            near=max(self.distance * 0.02, 1e-3),
            far=self.distance * 20,
            aspect=aspect,
        )
