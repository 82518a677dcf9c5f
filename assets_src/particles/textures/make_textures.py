"""Generates the particle sprite textures beside this script (deterministic).

    python assets_src/particles/textures/make_textures.py

puff.png        64x64    soft round puff (smoke, steam, dust)
glow.png        32x32    bright core with a soft halo (sparks, embers, flashes)
smoke_sheet.png 128x128  2x2 flipbook of lumpy smoke puffs (random start frame)
flame_sheet.png 256x256  4x4 flipbook of a flame tongue flickering over its life
White RGB with the shape in alpha: the effect's colours tint them.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image

HERE = Path(__file__).resolve().parent


def _grid(n: int) -> tuple[np.ndarray, np.ndarray]:
    c = (np.arange(n) + 0.5) / n * 2.0 - 1.0
    return np.meshgrid(c, c)  # x right, y down (image rows)


def _value_noise(n: int, cells: int, rng: np.random.Generator) -> np.ndarray:
    """Smooth tileable-enough noise in [0, 1]: bicubic-interpolated random lattice."""
    lattice = rng.random((cells + 1, cells + 1))
    img = Image.fromarray((lattice * 255).astype(np.uint8)).resize((n, n), Image.BICUBIC)
    return np.asarray(img, np.float64) / 255.0


def _fbm(n: int, rng: np.random.Generator, octaves: int = 4) -> np.ndarray:
    total, amp, norm = np.zeros((n, n)), 1.0, 0.0
    for o in range(octaves):
        total += amp * _value_noise(n, 3 * 2**o, rng)
        norm += amp
        amp *= 0.5
    return total / norm


def _rgba(alpha: np.ndarray) -> np.ndarray:
    a = (np.clip(alpha, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    out = np.full(alpha.shape + (4,), 255, np.uint8)
    out[..., 3] = a
    return out


def puff(n: int = 64) -> np.ndarray:
    x, y = _grid(n)
    r = np.sqrt(x * x + y * y)
    return _rgba(np.clip(1.0 - r, 0.0, 1.0) ** 1.6)


def glow(n: int = 32) -> np.ndarray:
    x, y = _grid(n)
    r = np.sqrt(x * x + y * y)
    core = np.exp(-((r / 0.22) ** 2))
    halo = np.clip(1.0 - r, 0.0, 1.0) ** 2 * 0.45
    return _rgba(core + halo)


def smoke_sheet(cell: int = 64, rng: np.random.Generator | None = None) -> np.ndarray:
    rng = rng or np.random.default_rng(11)
    x, y = _grid(cell)
    r = np.sqrt(x * x + y * y)
    sheet = np.zeros((2 * cell, 2 * cell, 4), np.uint8)
    for k in range(4):
        noise = _fbm(cell, rng)
        body = np.clip(1.0 - r * (0.85 + 0.5 * noise), 0.0, 1.0) ** 1.3
        alpha = body * (0.55 + 0.45 * noise)
        row, col = divmod(k, 2)
        sheet[row * cell : (row + 1) * cell, col * cell : (col + 1) * cell] = _rgba(alpha)
    return sheet


def flame_sheet(cell: int = 64, rng: np.random.Generator | None = None) -> np.ndarray:
    """A tongue of flame, wide at the bottom, licking upwards and thinning out over 16 frames."""
    rng = rng or np.random.default_rng(7)
    x, y = _grid(cell)  # y = -1 top, +1 bottom
    noise_big = _fbm(cell * 2, rng, 5)
    sheet = np.zeros((4 * cell, 4 * cell, 4), np.uint8)
    for k in range(16):
        phase = k / 16.0
        off = int(phase * cell)  # scroll the noise upwards: the flame flickers and rises
        noise = noise_big[off : off + cell, (k * 7) % cell : (k * 7) % cell + cell]
        height = 1.0 - 0.35 * phase  # the tongue shrinks as the particle ages
        v = (1.0 - y) * 0.5  # 0 bottom .. 1 top
        width = 0.7 * (1.0 - v / height).clip(0, 1) ** 0.7 * np.clip(v / 0.25, 0.35, 1.0) ** 0.5 + 1e-3
        wobble = (noise - 0.5) * 0.6 * v
        shape = 1.0 - np.abs(x + wobble) / width
        alpha = np.clip(shape, 0, 1) ** 0.8 * np.clip(1.3 - np.abs(y + 0.1) * 0.9, 0, 1)
        alpha *= 0.6 + 0.8 * noise
        alpha *= (1.0 - phase * 0.5) * np.clip(v / 0.12, 0, 1)
        row, col = divmod(k, 4)
        sheet[row * cell : (row + 1) * cell, col * cell : (col + 1) * cell] = _rgba(alpha)
    return sheet


def main(out_dir: Path = HERE) -> list[Path]:
    written = []
    for name, image in (
        ("puff", puff()),
        ("glow", glow()),
        ("smoke_sheet", smoke_sheet()),
        ("flame_sheet", flame_sheet()),
    ):
        path = out_dir / f"{name}.png"
        Image.fromarray(image, "RGBA").save(path, optimize=False)
        written.append(path)
    return written


if __name__ == "__main__":
    for p in main(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE):
        print(p)
