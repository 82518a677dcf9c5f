"""The characters' meshes: body, head (with the guard's helmet and visor) and rifle.

Everything is modelled for the 70-inch soldier skeleton and scaled with it. Limbs are
ring sweeps along the bind-pose bones with enough rings at elbows and knees to bend
smoothly; weights follow the joint chains with 50/50 blends at each joint.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import MeshData, Ring, add_box, add_tube, box_corners, chain_weights
from .mathutil import X, Y, Z, unit
from .skeleton import Skeleton
from . import atlas


@dataclass(frozen=True)
class Build:
    """Per-character shape switches."""

    name: str
    scale: float
    bulk: float          # torso girth multiplier (armour)
    helmet: bool


def densify(profile: list[tuple[float, ...]]) -> list[tuple[float, ...]]:
    """Insert a linearly interpolated section between each pair (smoother bends and silhouettes)."""
    out = []
    for a, b in zip(profile, profile[1:]):
        out.append(a)
        out.append(tuple(0.5 * (x + y) for x, y in zip(a, b)))
    return out + [profile[-1]]


def _vertical_axes(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Section axes for a limb: theta = 0 at the back (-X), theta = 90 to the side."""
    d = unit(direction)
    a1 = -X - np.dot(-X, d) * d
    a1 = unit(a1)
    return a1, np.cross(d, a1)


def _torso(mesh: MeshData, sk: Skeleton, b: Build) -> None:
    j = sk.index
    chain = [j("hips"), j("spine_1"), j("spine_2"), j("neck")]
    knots = [float(sk.bind[c][2]) for c in chain]
    knots[0] = -1e9
    # z, depth (x), width (y), forward offset
    profile = [(33.0, 4.6, 7.0, 0.0), (35.0, 5.0, 7.4, 0.0), (38.0, 5.0, 7.2, 0.2), (41.0, 4.7, 6.6, 0.3),
               (44.0, 5.0, 7.0, 0.4), (47.0, 5.6, 7.8, 0.6), (50.0, 6.0, 8.4, 0.7), (53.0, 5.8, 8.8, 0.5),
               (55.5, 5.0, 8.7, 0.2), (57.0, 3.6, 5.6, 0.0), (58.2, 2.3, 2.6, 0.0)]
    top, bottom = profile[-1][0], profile[0][0]
    rings = []
    for z, rx, ry, cx in densify(profile):
        def weights(pos, z=z):
            w = chain_weights(z, knots, chain, 2.5)
            side = pos[1] / 8.8
            if z >= 51.0 and abs(side) > 0.45:
                amount = 0.45 * min(1.0, (z - 51.0) / 4.5) * min(1.0, (abs(side) - 0.45) / 0.45)
                w = [(jj, ww * (1 - amount)) for jj, ww in w]
                w.append((j("l_shoulder") if side > 0 else j("r_shoulder"), amount))
            return w
        bulk = b.bulk if 40.0 <= z <= 56.0 else 1.0 + (b.bulk - 1.0) * 0.5
        rings.append(Ring(np.array([cx, 0.0, z]), -X, Y, rx * bulk, ry * bulk,
                          (top - z) / (top - bottom), weights))
    add_tube(mesh, rings, 24, atlas.BODY["torso"], exponent=2.6)


def _limb(mesh: MeshData, sk: Skeleton, chain_names: list[str], path_names: list[str],
          profile: list[tuple[float, float, float, float]], rect, blend: float, around: int = 14) -> None:
    """A tube along the bind bones path_names; profile = (distance along path, r_back, r_side, forward)."""
    pts = [sk.bind[sk.index(n)] for n in path_names]
    seg = [np.linalg.norm(pts[i + 1] - pts[i]) for i in range(len(pts) - 1)]
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    chain = [sk.index(n) for n in chain_names]
    knots = [-1e9] + [float(c) for c in cum]   # chain[0] owns everything above the path start
    knots = knots[:len(chain)]
    rings = []
    total = profile[-1][0] - profile[0][0]
    for s, r_back, r_side, fwd in densify(profile):
        k = int(min(max(np.searchsorted(cum, s, side="right") - 1, 0), len(seg) - 1))
        d = unit(pts[k + 1] - pts[k])
        centre = pts[k] + d * (s - cum[k]) + X * fwd
        a1, a2 = _vertical_axes(d)
        rings.append(Ring(centre, a1, a2, r_back, r_side, (s - profile[0][0]) / total,
                          chain_weights(s, knots, chain, blend)))
    add_tube(mesh, rings, around, rect, exponent=2.3)


def _leg(mesh: MeshData, sk: Skeleton, side: str) -> None:
    p = side + "_"
    profile = [(-4.0, 3.9, 3.9, 0.0), (-1.0, 4.2, 4.0, 0.2), (3.0, 4.0, 3.8, 0.3), (7.0, 3.6, 3.4, 0.3),
               (11.0, 3.1, 3.0, 0.3), (14.0, 2.8, 2.7, 0.4), (16.0, 2.7, 2.6, 0.5), (18.0, 2.7, 2.6, 0.3),
               (21.0, 3.0, 2.6, -0.3), (25.0, 2.7, 2.45, -0.1), (28.0, 2.5, 2.35, 0.0),
               (30.5, 2.3, 2.2, 0.3), (31.8, 2.1, 2.0, 0.4)]
    _limb(mesh, sk, ["hips", p + "thigh", p + "shin", p + "foot"],
          [p + "thigh", p + "shin", p + "foot"], profile, atlas.BODY["leg_" + side], blend=3.0)
    # the boot: a rounded box swept heel to toe, flat sole on z = 0
    y = float(sk.bind[sk.index(p + "foot")][1])
    foot, toe = sk.index(p + "foot"), sk.index(p + "toe")
    ball = float(sk.bind[toe][0])
    sections = [(-3.0, 2.6, 1.9), (-1.6, 2.9, 2.1), (0.6, 2.6, 2.2), (2.6, 1.95, 2.2),
                (4.4, 1.45, 2.2), (6.4, 1.2, 2.1), (8.4, 1.0, 1.7)]
    rings = []
    for x, half_h, half_w in sections:
        w = chain_weights(x, [-1e9, ball], [foot, toe], 1.6)
        rings.append(Ring(np.array([x, y, half_h]), Z, Y, half_h, half_w, (x + 3.0) / 11.4, w))
    add_tube(mesh, rings, 12, atlas.BODY["boot"], exponent=3.0)


def _arm(mesh: MeshData, sk: Skeleton, side: str) -> None:
    p = side + "_"
    profile = [(-2.2, 2.6, 2.6, 0.0), (0.0, 2.95, 2.85, 0.0), (3.0, 2.75, 2.6, 0.0), (6.0, 2.5, 2.4, 0.0),
               (9.0, 2.3, 2.2, 0.0), (10.4, 2.15, 2.1, 0.0), (11.6, 2.1, 2.05, 0.0), (13.5, 2.15, 2.1, 0.0),
               (16.5, 2.0, 1.9, 0.0), (19.5, 1.7, 1.6, 0.0), (21.0, 1.5, 1.45, 0.0)]
    _limb(mesh, sk, [p + "shoulder", p + "upper_arm", p + "lower_arm", p + "hand"],
          [p + "upper_arm", p + "lower_arm", p + "hand"], profile, atlas.BODY["arm_" + side], blend=2.2)
    # the gloved hand: a flat rounded box hanging from the wrist, palm facing the thigh
    wrist = sk.bind[sk.index(p + "hand")]
    d = unit(sk.bind[sk.index(p + "hand")] - sk.bind[sk.index(p + "lower_arm")])
    hand, lower = sk.index(p + "hand"), sk.index(p + "lower_arm")
    rings = []
    for s, half_wide, half_thick in [(-0.4, 1.45, 1.0), (1.2, 1.75, 0.95), (3.5, 1.8, 0.85),
                                     (5.5, 1.55, 0.75), (6.9, 1.05, 0.55)]:
        w = [(hand, 1.0)] if s > 0.8 else [(hand, 0.6), (lower, 0.4)]
        a2 = unit(np.cross(d, X))
        rings.append(Ring(wrist + d * s, X, a2, half_wide, half_thick, (s + 0.4) / 7.3, w))
    add_tube(mesh, rings, 10, atlas.BODY["hand"], exponent=3.5)


def body_mesh(sk: Skeleton, b: Build) -> MeshData:
    mesh = MeshData("body", f"{b.name}_body")
    _torso(mesh, sk, b)
    for side in ("l", "r"):
        _leg(mesh, sk, side)
        _arm(mesh, sk, side)
    return _scaled(mesh, b.scale)


def head_mesh(sk: Skeleton, b: Build) -> MeshData:
    mesh = MeshData("head", f"{b.name}_head")
    neck, head = sk.index("neck"), sk.index("head")
    rings = [Ring(np.array([0.2, 0.0, z]), -X, Y, r, r * 0.95, (z - 56.0) / 6.0,
                  chain_weights(z, [-1e9, 61.0], [neck, head], 1.5))
             for z, r in [(56.0, 2.5), (58.0, 2.3), (60.0, 2.25), (62.0, 2.2)]]
    add_tube(mesh, rings, 10, atlas.HEAD["neck"])
    profile = [(59.6, 2.3, 2.2, 0.9), (60.5, 3.0, 2.9, 1.2), (62.0, 3.7, 3.3, 0.9), (64.0, 4.0, 3.5, 0.6),
               (66.0, 4.1, 3.6, 0.4), (68.0, 3.8, 3.4, 0.2), (69.5, 2.9, 2.7, 0.1), (70.4, 1.6, 1.5, 0.1)]
    rings = [Ring(np.array([cx, 0.0, z]), -X, Y, rx, ry, (70.4 - z) / 10.8, [(head, 1.0)])
             for z, rx, ry, cx in densify(profile)]
    add_tube(mesh, rings, 20, atlas.HEAD["face"], exponent=2.2)
    if b.helmet:
        shell = [(63.9, 4.75, 4.25, 0.35), (65.5, 4.85, 4.35, 0.35), (67.5, 4.6, 4.1, 0.3),
                 (69.5, 3.9, 3.5, 0.2), (71.0, 2.5, 2.3, 0.15), (71.6, 1.0, 0.9, 0.1)]
        rings = [Ring(np.array([cx, 0.0, z]), -X, Y, rx, ry, (71.6 - z) / 7.7, [(head, 1.0)])
                 for z, rx, ry, cx in shell]
        add_tube(mesh, rings, 20, atlas.HEAD["helmet"], exponent=2.2)
        # the visor: a curved slab across the face, swept from right to left
        rings = []
        for y in np.linspace(-3.3, 3.3, 7):
            x = 4.35 - 0.09 * y * y
            rings.append(Ring(np.array([x, y, 64.3]), Z, X, 1.45, 0.35, (y + 3.3) / 6.6, [(head, 1.0)]))
        add_tube(mesh, rings, 8, atlas.HEAD["visor"], exponent=3.0)
    return _scaled(mesh, b.scale)


def weapon_mesh(sk: Skeleton, b: Build) -> MeshData:
    """A compact rifle in the weapon joint's frame: X along the barrel, origin on the bore."""
    mesh = MeshData("weapon", f"{b.name}_weapon")
    w = [(sk.index("weapon"), 1.0)]
    origin = sk.bind[sk.index("weapon")]
    metal, polymer, mag, detail = (atlas.WEAPON[k] for k in ("metal", "polymer", "magazine", "detail"))
    boxes = [
        (box_corners(-4.5, 6.0, 0.8, 0.8, -1.6, 1.1, -1.6, 1.1), metal),         # receiver
        (box_corners(-3.0, 2.5, 0.45, 0.45, 1.1, 2.0, 1.1, 2.0), detail),        # optic rail
        (box_corners(-1.6, 1.2, 0.6, 0.6, 2.0, 3.1, 2.0, 3.1), detail),          # optic
        (box_corners(6.0, 13.0, 1.0, 0.95, -1.4, 0.9, -1.3, 0.85), polymer),     # handguard
        (box_corners(11.2, 11.9, 0.25, 0.25, 0.85, 2.0, 0.85, 2.0), metal),      # front sight
        (box_corners(-10.0, -4.5, 0.75, 0.75, -3.4, 0.8, -1.4, 0.9), polymer),   # stock
        (box_corners(1.8, 3.6, 0.6, 0.6, -6.2, -1.6, -6.2, -1.6), mag),          # magazine
    ]
    for corners, rect in boxes:
        add_box(mesh, corners + origin, rect, w)
    grip = box_corners(-1.9, -0.3, 0.65, 0.65, -4.6, -1.6, -4.6, -1.6)
    grip[[0, 1, 2, 3], 0] -= 1.0            # rake the grip's bottom backwards
    add_box(mesh, grip + origin, polymer, w)
    for x0, x1, r in ((13.0, 21.0, 0.42), (21.0, 23.0, 0.62)):
        rings = [Ring(origin + X * x, Y, Z, r, r, (x - 13.0) / 10.0, w) for x in (x0, x1)]
        add_tube(mesh, rings, 8, metal)
    return _scaled(mesh, b.scale)


def _scaled(mesh: MeshData, scale: float) -> MeshData:
    mesh.positions = [p * scale for p in mesh.positions]
    return mesh
