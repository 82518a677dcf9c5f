"""Make the procedural textures of Sweet Water's levels (deterministic; outputs committed).

    python assets_src/textures/generate_textures.py

Each material gets a colour map (sRGB) and a height map ``*_h`` that the texture bake
turns into a normal map. All maps tile (noise and features wrap at the edges).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image
from scipy.ndimage import gaussian_filter

SIZE = 256
HERE = Path(__file__).resolve().parent


def noise(seed: int, size: int = SIZE, octaves: tuple[float, ...] = (32, 16, 8, 4, 2)) -> np.ndarray:
    """Tileable smooth noise in [0, 1]: blurred white noise, summed over scales."""
    rng = np.random.RandomState(seed)
    total = np.zeros((size, size))
    weight = 0.0
    for i, sigma in enumerate(octaves):
        layer = gaussian_filter(rng.rand(size, size), sigma, mode="wrap")
        layer = (layer - layer.mean()) / (layer.std() + 1e-9)
        amplitude = 0.6**i
        total += layer * amplitude
        weight += amplitude
    total /= weight
    return np.clip(total * 0.25 + 0.5, 0.0, 1.0)


def grid(size: int = SIZE) -> tuple[np.ndarray, np.ndarray]:
    y, x = np.mgrid[0:size, 0:size].astype(np.float64)
    return x, y


def colour(base: tuple[float, float, float], shade: np.ndarray) -> np.ndarray:
    """RGB from a base colour (0..1 sRGB) modulated by a shade map around 1."""
    rgb = np.asarray(base)[None, None, :] * shade[..., None]
    return np.clip(rgb, 0.0, 1.0)


def save(name: str, data: np.ndarray) -> None:
    image = np.clip(np.rint(data * 255.0), 0, 255).astype(np.uint8)
    mode = "L" if image.ndim == 2 else "RGB"
    Image.fromarray(image, mode).save(HERE / f"{name}.png", optimize=False, compress_level=9)


def rivets(x: np.ndarray, y: np.ndarray, spacing: float, inset: float, radius: float) -> np.ndarray:
    """Domes near each plate corner: height 0..1."""
    px = np.mod(x, spacing)
    py = np.mod(y, spacing)
    out = np.zeros_like(x)
    for cx in (inset, spacing - inset):
        for cy in (inset, spacing - inset):
            d = np.hypot(px - cx, py - cy) / radius
            out = np.maximum(out, np.sqrt(np.clip(1.0 - d * d, 0.0, 1.0)))
    return out


def seams(x: np.ndarray, y: np.ndarray, spacing: float, width: float) -> np.ndarray:
    """1 inside plates, falling to 0 in the grooves between them."""
    dx = np.minimum(np.mod(x, spacing), spacing - np.mod(x, spacing))
    dy = np.minimum(np.mod(y, spacing), spacing - np.mod(y, spacing))
    d = np.minimum(dx, dy)
    return np.clip((d - width * 0.5) / width, 0.0, 1.0)


def metal_plate() -> None:
    x, y = grid()
    plates = seams(x, y, 128, 3.0)
    bumps = rivets(x, y, 128, 10, 4.0)
    brushed = gaussian_filter(np.random.RandomState(11).rand(SIZE, SIZE), (0.5, 12), mode="wrap")
    brushed = (brushed - brushed.mean()) / (brushed.std() + 1e-9)
    grime = noise(12)
    height = 0.55 * plates + 0.35 * bumps + 0.02 * brushed + 0.05 * grime
    shade = 0.8 + 0.25 * grime + 0.04 * brushed - 0.35 * (1 - plates) + 0.15 * bumps
    save("metal_plate", colour((0.52, 0.55, 0.58), shade))
    save("metal_plate_h", np.clip(height, 0, 1))


def grating() -> None:
    x, y = grid()
    period = 32.0
    bar_x = np.abs(np.mod(x, period) - period / 2) / (period / 2)  # 0 at the bar centre... 1 at edges
    bar_y = np.abs(np.mod(y, period) - period / 2) / (period / 2)
    bars = np.maximum(np.clip((bar_x - 0.72) / 0.2, 0, 1), np.clip((bar_y - 0.72) / 0.2, 0, 1))
    grime = noise(21)
    height = 0.15 + 0.8 * bars + 0.05 * grime
    shade = np.where(bars > 0.2, 0.9 + 0.2 * grime, 0.18 + 0.1 * grime)
    save("grating", colour((0.45, 0.47, 0.45), shade))
    save("grating_h", np.clip(height, 0, 1))


def concrete() -> None:
    fine = noise(31, octaves=(1.0, 2.0, 4.0))
    broad = noise(32)
    pits = (noise(33, octaves=(1.5,)) < 0.2).astype(float)
    height = 0.5 + 0.3 * (fine - 0.5) + 0.3 * (broad - 0.5) - 0.2 * pits
    shade = 0.85 + 0.25 * (broad - 0.5) + 0.15 * (fine - 0.5) - 0.15 * pits
    save("concrete", colour((0.55, 0.54, 0.52), shade))
    save("concrete_h", np.clip(height, 0, 1))


def warning_stripes() -> None:
    x, y = grid()
    phase = np.mod((x + y) / 64.0, 1.0)
    stripe = (phase < 0.5).astype(float)
    wear = noise(41, octaves=(2.0, 4.0, 8.0))
    worn = np.clip((wear - 0.62) * 6.0, 0.0, 1.0)  # paint chipped off to bare metal
    yellow = np.array([0.95, 0.72, 0.08])
    black = np.array([0.08, 0.08, 0.08])
    metal = np.array([0.5, 0.5, 0.52])
    rgb = np.where(stripe[..., None] > 0.5, yellow, black)
    rgb = rgb * (1 - worn[..., None]) + metal * worn[..., None]
    rgb *= (0.9 + 0.2 * noise(42))[..., None]
    save("warning_stripes", np.clip(rgb, 0, 1))
    save("warning_stripes_h", np.clip(0.6 - 0.25 * worn + 0.05 * wear, 0, 1))


def wall_panel() -> None:
    x, y = grid()
    panel = seams(x, y, 128, 4.0)
    vx = np.mod(x, 128)
    vy = np.mod(y, 128)
    in_vent = (vx > 32) & (vx < 96) & (vy > 70) & (vy < 106)
    slots = in_vent & (np.mod(vy, 8) < 4)
    grime = noise(51)
    height = 0.6 * panel - 0.4 * slots + 0.05 * grime
    shade = 0.85 + 0.25 * (grime - 0.5) - 0.4 * (1 - panel) - 0.5 * slots
    save("wall_panel", colour((0.34, 0.40, 0.46), shade))
    save("wall_panel_h", np.clip(height + 0.3, 0, 1))


def crate() -> None:
    x, y = grid()
    edge = np.minimum(np.minimum(x, SIZE - 1 - x), np.minimum(y, SIZE - 1 - y))
    frame = (edge < 24).astype(float)
    diagonal = (np.abs(x - y) < 14) | (np.abs(x + y - SIZE) < 14)
    frame = np.maximum(frame, diagonal.astype(float))
    grime = noise(61)
    height = 0.3 + 0.5 * gaussian_filter(frame, 1.5, mode="wrap") + 0.05 * grime
    shade = 0.85 + 0.2 * (grime - 0.5) + 0.15 * frame
    save("crate", colour((0.36, 0.40, 0.22), shade))
    save("crate_h", np.clip(height, 0, 1))


def hull() -> None:
    x, y = grid()
    plates = seams(x, y + 64 * (np.mod(x // 128, 2)), 128, 2.5)
    bumps = rivets(x, y + 64 * (np.mod(x // 128, 2)), 128, 8, 3.0)
    grime = noise(71)
    height = 0.5 * plates + 0.3 * bumps + 0.1 * grime
    shade = 0.8 + 0.3 * (grime - 0.5) - 0.3 * (1 - plates) + 0.1 * bumps
    save("hull", colour((0.62, 0.64, 0.70), shade))
    save("hull_h", np.clip(height, 0, 1))


def main() -> None:
    for make in (metal_plate, grating, concrete, warning_stripes, wall_panel, crate, hull):
        make()


if __name__ == "__main__":
    main()
