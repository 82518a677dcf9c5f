"""The emission shape drawn over the preview, with handles that resize it.

Geometry is in the shape's own frame (+Y its axis, as game/particles/shapes.py samples
it), turned onto ``start.direction`` and projected with the preview camera. Each handle
edits one field: dragging it moves the value along the handle's axis as seen on screen
(radius, box size per axis, edge length, cone angle), so what the artist drags is
exactly the outline the particles start from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from game.particles.effect import Emitter
from game.particles.shapes import rotation_from_y

SEGMENTS = 48
CONE_LENGTH = 0.6  # metres of the cone's rim lines
HANDLE_PICK_PX = 9.0


@dataclass(eq=False)
class Handle:
    """A draggable point: ``field`` (an emitter field, with ``index`` into a vector) set
    from the mouse by ``kind``: ``axis`` (distance along ``axis`` x ``factor``) or ``angle``."""

    field: str
    point: np.ndarray  # shape frame
    kind: str = "axis"
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)
    factor: float = 1.0
    index: int | None = None

    @property
    def key(self) -> tuple:
        """What it edits: the same handle from one frame's outline to the next."""
        return (self.field, self.index, self.kind)


def _circle(radius: float, plane: str, arc: tuple[float, float] = (0.0, 2 * math.pi)) -> np.ndarray:
    a = np.linspace(arc[0], arc[1], SEGMENTS + 1)
    c, s = np.cos(a) * radius, np.sin(a) * radius
    zero = np.zeros_like(a)
    return {"xz": np.stack([c, zero, s], 1), "xy": np.stack([c, s, zero], 1), "yz": np.stack([zero, c, s], 1)}[plane]


def outline(emitter: Emitter) -> tuple[list[np.ndarray], list[Handle]]:
    """(polylines, handles) of the emitter's shape, in its frame."""
    sh = emitter.shape
    r = sh.radius
    lines: list[np.ndarray] = []
    handles: list[Handle] = []
    if sh.type == "sphere":
        lines = [_circle(r, "xz"), _circle(r, "xy"), _circle(r, "yz")]
        handles = [Handle("shape.radius", np.array([r, 0.0, 0.0]))]
    elif sh.type == "hemisphere":
        lines = [_circle(r, "xz"), _circle(r, "xy", (0.0, math.pi)), _circle(r, "yz", (-math.pi / 2, math.pi / 2))]
        handles = [Handle("shape.radius", np.array([r, 0.0, 0.0]))]
    elif sh.type == "circle":
        lines = [_circle(r, "xz")]
        handles = [Handle("shape.radius", np.array([r, 0.0, 0.0]))]
    elif sh.type == "cone":
        lines = [_circle(r, "xz")]
        a = math.radians(sh.angle)
        tip = np.zeros(3)  # the first line's end (k == 0 below)
        for k in range(4):
            phi = k * math.pi / 2
            ring = np.array([math.cos(phi), 0.0, math.sin(phi)])
            base = ring * r
            end = base + CONE_LENGTH * (ring * math.sin(a) + np.array([0.0, math.cos(a), 0.0]))
            lines.append(np.stack([base, end]))
            if k == 0:
                tip = end
        top = r + CONE_LENGTH * math.sin(a)
        lines.append(_circle(top, "xz") + np.array([0.0, CONE_LENGTH * math.cos(a), 0.0]))
        handles = [Handle("shape.radius", np.array([r, 0.0, 0.0])), Handle("shape.angle", tip, kind="angle")]
    elif sh.type == "box":
        sx, sy, sz = (0.5 * v for v in sh.size)
        corners = np.array([[x, y, z] for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)])
        for i in range(8):
            for j in range(i + 1, 8):
                if bin(i ^ j).count("1") == 1:
                    lines.append(corners[[i, j]])
        handles = [
            Handle("shape.size", np.array([sx, 0.0, 0.0]), axis=(1.0, 0.0, 0.0), factor=2.0, index=0),
            Handle("shape.size", np.array([0.0, sy, 0.0]), axis=(0.0, 1.0, 0.0), factor=2.0, index=1),
            Handle("shape.size", np.array([0.0, 0.0, sz]), axis=(0.0, 0.0, 1.0), factor=2.0, index=2),
        ]
    elif sh.type == "edge":
        half = 0.5 * sh.length
        lines = [np.array([[-half, 0.0, 0.0], [half, 0.0, 0.0]])]
        handles = [Handle("shape.length", np.array([half, 0.0, 0.0]), factor=2.0)]
    else:  # point: a small cross
        d = 0.06
        lines = [
            np.array([[-d, 0, 0], [d, 0, 0]]),
            np.array([[0, -d, 0], [0, d, 0]]),
            np.array([[0, 0, -d], [0, 0, d]]),
        ]
    return lines, handles


class Projector:
    """World -> widget pixels for a view-projection matrix and a widget size; the shape
    frame is turned onto the emitter's start direction at ``origin``."""

    def __init__(self, view_proj: np.ndarray, size: tuple[int, int], direction, origin=(0.0, 0.0, 0.0)) -> None:
        self.view_proj, self.size = view_proj, size
        self.rotation = rotation_from_y(tuple(direction))
        self.origin = np.asarray(origin, np.float64)

    def world(self, local: np.ndarray) -> np.ndarray:
        return np.asarray(local, np.float64) @ self.rotation.T + self.origin

    def screen(self, local: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(pixels (N, 2), in front (N,)) of shape-frame points."""
        w = self.world(np.atleast_2d(local))
        clip = np.c_[w, np.ones(len(w))] @ self.view_proj.T
        front = clip[:, 3] > 1e-6
        ndc = clip[:, :2] / np.where(front, clip[:, 3], 1.0)[:, None]
        px = np.c_[(ndc[:, 0] * 0.5 + 0.5) * self.size[0], (0.5 - ndc[:, 1] * 0.5) * self.size[1]]
        return px, front


def drag_value(handle: Handle, projector: Projector, mouse: tuple[float, float], emitter: Emitter) -> float:
    """The field value that puts ``handle`` under the mouse (pixels in the widget)."""
    m = np.asarray(mouse, np.float64)
    if handle.kind == "angle":
        r = emitter.shape.radius
        base = np.array([r, 0.0, 0.0])
        pts, _ = projector.screen(np.stack([base, base + [1.0, 0.0, 0.0], base + [0.0, 1.0, 0.0]]))
        ex, ey = pts[1] - pts[0], pts[2] - pts[0]
        basis = np.stack([ex, ey], 1)
        try:
            u, v = np.linalg.solve(basis, m - pts[0])
        except np.linalg.LinAlgError:
            return emitter.shape.angle
        return float(min(90.0, max(0.0, math.degrees(math.atan2(u, max(v, 1e-6))))))
    axis = np.asarray(handle.axis, np.float64)
    pts, _ = projector.screen(np.stack([np.zeros(3), axis]))
    along = pts[1] - pts[0]
    length2 = float(along @ along)
    if length2 < 1e-6:
        return float(np.dot(handle.point, axis) * handle.factor)
    t = float((m - pts[0]) @ along) / length2
    return max(0.0, t) * handle.factor


def pick(handles: list[Handle], projector: Projector, mouse: tuple[float, float]) -> Handle | None:
    """The handle under the mouse (within HANDLE_PICK_PX), nearest first."""
    if not handles:
        return None
    pts, front = projector.screen(np.stack([h.point for h in handles]))
    d = np.hypot(*(pts - np.asarray(mouse, np.float64)).T)
    d[~front] = np.inf
    i = int(np.argmin(d))
    return handles[i] if d[i] <= HANDLE_PICK_PX else None
