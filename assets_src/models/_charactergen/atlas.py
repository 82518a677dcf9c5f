"""Texture atlases: where each body part lives in its texture, and how it is painted.

Rectangles are (u0, v0, u1, v1) with the origin at the image's top-left. For limb and
torso sweeps u wraps around the part (u = 0 at the back, 0.25 left side, 0.5 front,
0.75 right side) and v runs from the part's top (or start) to its end. Painting makes
a colour and a height per texel; the normal map is derived from the height
(OpenGL convention: green points up the image).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

BODY = {
    "torso": (0.0, 0.0, 0.5, 0.3125),
    "leg_l": (0.5, 0.0, 0.75, 0.40625),
    "leg_r": (0.75, 0.0, 1.0, 0.40625),
    "arm_l": (0.0, 0.3125, 0.1875, 0.5625),
    "arm_r": (0.1875, 0.3125, 0.375, 0.5625),
    "hand": (0.375, 0.3125, 0.5, 0.4375),
    "boot": (0.5, 0.40625, 0.75, 0.53125),
}
HEAD = {
    "face": (0.0, 0.0, 1.0, 0.5),
    "neck": (0.0, 0.5, 0.25, 0.625),
    "helmet": (0.0, 0.625, 0.75, 1.0),
    "visor": (0.75, 0.5, 1.0, 0.75),
}
WEAPON = {
    "metal": (0.0, 0.0, 0.5, 0.5),
    "polymer": (0.5, 0.0, 1.0, 0.5),
    "magazine": (0.0, 0.5, 0.5, 1.0),
    "detail": (0.5, 0.5, 1.0, 1.0),
}


@dataclass(frozen=True)
class Palette:
    cloth: tuple[float, float, float]
    armour: tuple[float, float, float]
    belt: tuple[float, float, float]
    boot: tuple[float, float, float]
    glove: tuple[float, float, float]
    skin: tuple[float, float, float]
    hair: tuple[float, float, float]
    helmet: tuple[float, float, float]
    visor: tuple[float, float, float]
    metal: tuple[float, float, float]
    polymer: tuple[float, float, float]


SOLDIER = Palette(cloth=(0.30, 0.36, 0.20), armour=(0.55, 0.47, 0.32), belt=(0.17, 0.15, 0.11),
                  boot=(0.22, 0.16, 0.11), glove=(0.13, 0.13, 0.12), skin=(0.80, 0.61, 0.48),
                  hair=(0.20, 0.14, 0.09), helmet=(0.30, 0.36, 0.20), visor=(0.1, 0.1, 0.1),
                  metal=(0.20, 0.21, 0.22), polymer=(0.12, 0.12, 0.11))
GUARD = Palette(cloth=(0.14, 0.18, 0.28), armour=(0.40, 0.43, 0.48), belt=(0.08, 0.08, 0.09),
                boot=(0.07, 0.07, 0.08), glove=(0.17, 0.18, 0.20), skin=(0.70, 0.54, 0.44),
                hair=(0.12, 0.10, 0.08), helmet=(0.27, 0.31, 0.37), visor=(0.04, 0.07, 0.12),
                metal=(0.17, 0.18, 0.19), polymer=(0.10, 0.10, 0.11))


class Canvas:
    """A float RGB image plus a height field, painted rectangle by rectangle."""

    def __init__(self, size: int, seed: int) -> None:
        self.size = size
        self.rgb = np.zeros((size, size, 3))
        self.height = np.zeros((size, size))
        self.rng = np.random.default_rng(seed)

    def region(self, rect) -> tuple[slice, slice, np.ndarray, np.ndarray]:
        """Pixel slices of a rectangle and the (s, t) coordinates (0..1) of its texel centres."""
        u0, v0, u1, v1 = rect
        x0, x1 = int(round(u0 * self.size)), int(round(u1 * self.size))
        y0, y1 = int(round(v0 * self.size)), int(round(v1 * self.size))
        s = (np.arange(x0, x1) + 0.5 - x0) / (x1 - x0)
        t = (np.arange(y0, y1) + 0.5 - y0) / (y1 - y0)
        ss, tt = np.meshgrid(s, t)
        return slice(y0, y1), slice(x0, x1), ss, tt

    def fabric(self, rect, colour, weave: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """Fill with woven cloth: colour noise plus a fine twill in the height."""
        ys, xs, ss, tt = self.region(rect)
        shape = ss.shape
        noise = self.rng.normal(0.0, 1.0, shape)
        blotch = _blur(self.rng.normal(0.0, 1.0, shape), 6)
        py, px = np.mgrid[0:shape[0], 0:shape[1]]
        twill = np.sin((px + py) * 1.6) * 0.5 + 0.5
        shade = 1.0 + 0.05 * noise + 0.35 * blotch + 0.06 * (twill - 0.5) * weave
        self.rgb[ys, xs] = np.asarray(colour) * shade[..., None]
        self.height[ys, xs] = 0.12 * twill * weave + 0.03 * noise
        return ss, tt

    def paint(self, rect, mask: np.ndarray, colour, raise_by: float = 0.0, noise: float = 0.04) -> None:
        """Paint `colour` where mask (0..1, over the rectangle) is set; bevelled raise in height."""
        ys, xs, _, _ = self.region(rect)
        m = mask[..., None]
        grain = 1.0 + noise * self.rng.normal(0.0, 1.0, mask.shape)
        self.rgb[ys, xs] = self.rgb[ys, xs] * (1 - m) + np.asarray(colour) * grain[..., None] * m
        if raise_by:
            self.height[ys, xs] += raise_by * _blur(mask, 1.5)

    def line(self, rect, mask: np.ndarray, darken: float, depth: float) -> None:
        """Seams and stitches: darken and groove."""
        ys, xs, _, _ = self.region(rect)
        self.rgb[ys, xs] *= (1 - darken * mask)[..., None]
        self.height[ys, xs] -= depth * mask

    def images(self, bump: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
        """8-bit colour and tangent-space normal map, OpenGL convention (red = +u, green = up
        the image), the same as game.render.textures.normal_map_from_height."""
        colour = np.clip(self.rgb, 0, 1)
        h = self.height
        du = np.zeros_like(h)
        dv = np.zeros_like(h)
        du[:, 1:-1] = (h[:, 2:] - h[:, :-2]) * 0.5
        dv[1:-1, :] = (h[2:, :] - h[:-2, :]) * 0.5
        n = np.stack([-du * bump, dv * bump, np.ones_like(h)], axis=-1)   # rows run down the image
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        to8 = lambda a: np.round(a * 255).astype(np.uint8)
        return to8(colour), to8(n * 0.5 + 0.5)


def _blur(a: np.ndarray, radius: float) -> np.ndarray:
    """Separable box-ish blur (three passes) with edge clamping."""
    r = max(1, int(radius))
    out = a.astype(float)
    for axis in (0, 1):
        for _ in range(3):
            pad = [(0, 0), (0, 0)]
            pad[axis] = (r, r)
            p = np.pad(out, pad, mode="edge")
            c = np.cumsum(p, axis=axis)
            c = np.concatenate([np.zeros_like(np.take(c, [0], axis=axis)), c], axis=axis)
            n = out.shape[axis]
            out = (np.take(c, np.arange(2 * r + 1, 2 * r + 1 + n), axis=axis)
                   - np.take(c, np.arange(0, n), axis=axis)) / (2 * r + 1)
    return out


def _band(x: np.ndarray, lo: float, hi: float, soft: float = 0.004) -> np.ndarray:
    return np.clip((x - lo) / soft + 0.5, 0, 1) * np.clip((hi - x) / soft + 0.5, 0, 1)


def _near(x: np.ndarray, value: float, width: float) -> np.ndarray:
    return np.clip(1 - np.abs(x - value) / width, 0, 1)


def _wrap(s: np.ndarray, centre: float) -> np.ndarray:
    """Around-the-part distance from `centre` (both in 0..1 turns)."""
    d = np.abs(s - centre)
    return np.minimum(d, 1 - d)


def paint_body(p: Palette, guard: bool, size: int = 512) -> tuple[np.ndarray, np.ndarray]:
    c = Canvas(size, seed=11 if guard else 7)
    c.fabric((0, 0, 1, 1), p.cloth)
    # torso: armour vest front and back, belt with pouches, shoulder straps, collar
    r = BODY["torso"]
    ss, tt = c.fabric(r, p.cloth)
    front = _band(_wrap(ss, 0.5), -1, 0.17) * _band(tt, 0.08, 0.62)
    back = _band(_wrap(ss, 0.0), -1, 0.16) * _band(tt, 0.08, 0.58)
    vest = np.maximum(front, back)
    c.paint(r, vest, p.armour, raise_by=1.2)
    if guard:   # segmented plates on the guard's vest
        c.line(r, vest * (_near(tt, 0.3, 0.01) + _near(tt, 0.46, 0.01)), 0.5, 0.6)
        c.paint(r, _band(_wrap(ss, 0.5), -1, 0.06) * _band(tt, 0.12, 0.27), np.asarray(p.armour) * 1.15, 0.5)
    else:       # pouches on the soldier's vest front
        for centre in (0.43, 0.5, 0.57):
            c.paint(r, _band(_wrap(ss, centre), -1, 0.025) * _band(tt, 0.42, 0.58),
                    np.asarray(p.armour) * 0.85, raise_by=0.8)
    inner = np.maximum(_band(_wrap(ss, 0.5), -1, 0.16) * _band(tt, 0.09, 0.61),
                       _band(_wrap(ss, 0.0), -1, 0.15) * _band(tt, 0.09, 0.57))
    c.line(r, np.clip(vest - inner, 0, 1), 0.35, 0.8)   # stitched rim around the plates
    strap = (_band(_wrap(ss, 0.36), -1, 0.018) + _band(_wrap(ss, 0.64), -1, 0.018)
             + _band(_wrap(ss, 0.86), -1, 0.018) + _band(_wrap(ss, 0.14), -1, 0.018)) * _band(tt, 0.0, 0.2)
    c.paint(r, np.clip(strap, 0, 1), p.belt, raise_by=0.6)
    c.paint(r, _band(tt, 0.72, 0.8), p.belt, raise_by=0.9)
    c.paint(r, _band(_wrap(ss, 0.5), -1, 0.02) * _band(tt, 0.72, 0.8), (0.55, 0.52, 0.45), raise_by=0.3)
    for centre in (0.3, 0.7, 0.15, 0.85):
        c.paint(r, _band(_wrap(ss, centre), -1, 0.04) * _band(tt, 0.7, 0.86), np.asarray(p.belt) * 1.5, 0.9)
    c.line(r, _near(tt, 0.935, 0.01), 0.3, 0.4)
    # legs: seams, cargo pockets, knee pads, boot cuffs
    for side in ("l", "r"):
        r = BODY["leg_" + side]
        ss, tt = c.fabric(r, p.cloth)
        c.line(r, _near(_wrap(ss, 0.25), 0, 0.01) + _near(_wrap(ss, 0.75), 0, 0.01), 0.3, 0.4)
        pocket_s = 0.25 if side == "l" else 0.75
        c.paint(r, _band(_wrap(ss, pocket_s), -1, 0.1) * _band(tt, 0.26, 0.42), np.asarray(p.cloth) * 0.9, 0.7)
        c.line(r, _band(_wrap(ss, pocket_s), -1, 0.1) * _near(tt, 0.3, 0.006), 0.4, 0.5)
        c.paint(r, _band(_wrap(ss, 0.5), -1, 0.15) * _band(tt, 0.52, 0.66), p.armour, raise_by=1.3)
        c.paint(r, _band(tt, 0.8, 1.01), p.boot, raise_by=0.5)
        c.line(r, _near(tt, 0.8, 0.008), 0.5, 0.5)
        if guard:
            c.paint(r, _band(_wrap(ss, 0.5), -1, 0.13) * _band(tt, 0.67, 0.79), p.armour, raise_by=1.0)
    # arms: sleeves, elbow pads, shoulder patch, glove cuffs
    for side in ("l", "r"):
        r = BODY["arm_" + side]
        ss, tt = c.fabric(r, p.cloth)
        c.paint(r, _band(_wrap(ss, 0.0), -1, 0.16) * _band(tt, 0.5, 0.62), p.armour, raise_by=1.0)
        patch_s = 0.25 if side == "l" else 0.75
        c.paint(r, _band(_wrap(ss, patch_s), -1, 0.08) * _band(tt, 0.08, 0.2),
                (0.6, 0.15, 0.1) if not guard else (0.7, 0.7, 0.72), raise_by=0.3)
        if guard:
            c.paint(r, _band(tt, 0.0, 0.22), p.armour, raise_by=1.1)
        c.paint(r, _band(tt, 0.9, 1.01), p.glove, raise_by=0.4)
    r = BODY["hand"]
    ss, tt = c.fabric(r, p.glove, weave=0.3)
    c.line(r, _near(tt, 0.55, 0.02) + _near(tt, 0.75, 0.02), 0.25, 0.4)
    r = BODY["boot"]
    ss, tt = c.fabric(r, p.boot, weave=0.2)
    c.paint(r, _band(_wrap(ss, 0.5), -1, 0.2), (0.05, 0.05, 0.05), raise_by=-0.5)
    c.line(r, (_near(ss, 0.25, 0.01) + _near(ss, 0.75, 0.01)) * _band(tt, 0.1, 0.6), 0.4, 0.3)
    c.line(r, _near(tt, 0.3, 0.01) * _band(_wrap(ss, 0.0), -1, 0.2), 0.5, 0.4)
    return c.images()


def paint_head(p: Palette, guard: bool, size: int = 256) -> tuple[np.ndarray, np.ndarray]:
    c = Canvas(size, seed=23 if guard else 19)
    c.fabric((0, 0, 1, 1), p.skin, weave=0.0)
    r = HEAD["face"]
    ys, xs, ss, tt = c.region(r)
    c.paint(r, np.ones_like(ss), p.skin, noise=0.02)
    front = _wrap(ss, 0.5)
    hairline = 0.27 + 0.3 * np.clip((front - 0.1) / 0.3, 0, 1)   # low at the back, high at the brow
    hair = _band(tt, -1, hairline, soft=0.02)
    c.paint(r, hair, p.hair, raise_by=0.3, noise=0.15)
    for centre in (0.45, 0.55):   # eyes under brows
        c.paint(r, _band(_wrap(ss, centre), -1, 0.022) * _band(tt, 0.455, 0.5), (0.95, 0.95, 0.92), -0.3)
        c.paint(r, _band(_wrap(ss, centre), -1, 0.009) * _band(tt, 0.46, 0.5), (0.15, 0.12, 0.1), -0.3)
        c.paint(r, _band(_wrap(ss, centre), -1, 0.03) * _band(tt, 0.41, 0.435), p.hair, 0.3)
    c.paint(r, _band(front, -1, 0.012) * _band(tt, 0.5, 0.66), np.asarray(p.skin) * 0.88, raise_by=1.5)
    c.paint(r, _band(front, -1, 0.03) * _band(tt, 0.74, 0.77), np.asarray(p.skin) * 0.6, raise_by=-0.4)
    c.paint(r, _band(_wrap(ss, 0.25), -1, 0.02) * _band(tt, 0.42, 0.6), np.asarray(p.skin) * 0.9, 0.8)
    c.paint(r, _band(_wrap(ss, 0.75), -1, 0.02) * _band(tt, 0.42, 0.6), np.asarray(p.skin) * 0.9, 0.8)
    c.paint(HEAD["neck"], np.ones(c.region(HEAD["neck"])[2].shape), p.skin, noise=0.03)
    r = HEAD["helmet"]
    ss, tt = c.fabric(r, p.helmet, weave=0.1)
    c.line(r, _near(tt, 0.85, 0.02), 0.4, 0.8)
    c.paint(r, _band(_wrap(ss, 0.5), -1, 0.04) * _band(tt, 0.1, 0.55), np.asarray(p.helmet) * 0.8, 0.6)
    c.line(r, _near(_wrap(ss, 0.0), 0, 0.01) * _band(tt, 0.2, 0.8), 0.3, 0.4)
    r = HEAD["visor"]
    ys, xs, ss, tt = c.region(r)
    c.paint(r, np.ones_like(ss), p.visor, noise=0.02)
    c.paint(r, _band(_wrap(ss, 0.5), -1, 0.06), np.asarray(p.visor) + 0.25, noise=0.02)
    return c.images()


def paint_weapon(p: Palette, size: int = 256) -> tuple[np.ndarray, np.ndarray]:
    c = Canvas(size, seed=31)
    for key, colour in (("metal", p.metal), ("polymer", p.polymer), ("magazine", p.metal),
                        ("detail", (0.08, 0.08, 0.08))):
        r = WEAPON[key]
        ss, tt = c.fabric(r, colour, weave=0.0)
        edge = np.clip(1 - np.minimum.reduce([ss, 1 - ss, tt, 1 - tt]) / 0.04, 0, 1)
        c.paint(r, edge, np.asarray(colour) * 1.6, raise_by=-0.3, noise=0.05)
        if key == "polymer":
            c.line(r, (np.sin(tt * 60) > 0.7) * _band(ss, 0.3, 0.7), 0.3, 0.4)
        if key == "magazine":
            c.line(r, (np.sin(ss * 40) > 0.8) * _band(tt, 0.2, 0.8), 0.3, 0.5)
    return c.images()
