"""Level and texture pipeline benchmarks (issue 6's targets), baselines in the same run.

- loading a shipped level pack (target <= 50 ms), against parsing its glTF source with
  trimesh (the baseline a game without packs would pay)
- texture mips (linear-light colour chain, renormalized normal chain) and block
  compression (BC1/BC3/BC5 with etcpak) in megapixels per second of source image,
  beside Pillow's own (gamma-wrong) resize chain as the baseline
- baking each shipped level (clean-up, tangents, batches, sections, grid)

    .venv/bin/python -m bench levels
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

from game.assets.level import load_level
from game.assets.pack import write_pack
from tools.asset_compiler.errors import BuildWarnings
from tools.asset_compiler.level import bake as level_bake
from tools.asset_compiler.level import discover as level_discover
from tools.asset_compiler.texture import bake as texture_bake
from tools.asset_compiler.texture import discover as texture_discover
from tools.asset_compiler.texture.encode import encode_level
from tools.asset_compiler.texture.mips import color_chain, height_to_normals, normal_chain

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / "assets_src"


def best_time(fn, repeats: int = 5) -> float:
    """Best seconds per call: the least noisy estimate on a shared machine."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def _pillow_chain(rgba: np.ndarray) -> None:
    image = Image.fromarray(rgba)
    while min(image.size) > 1:
        image = image.resize((max(1, image.size[0] // 2), max(1, image.size[1] // 2)), Image.BOX)


def run() -> dict:
    figures: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        for job in level_discover.discover(SRC):
            seconds = best_time(lambda job=job: level_bake.bake(job, BuildWarnings()), repeats=2)
            figures[f"bake level {job.name} (s)"] = round(seconds, 3)
            meta, arrays = level_bake.bake(job, BuildWarnings())
            pack = out / f"{job.name}.swpak"
            write_pack(pack, meta, arrays)

            def load(pack: Path = pack) -> None:
                level = load_level(pack)
                _ = [b.positions.shape for b in level.batches]
                level.close()

            load_ms = best_time(load, repeats=20) * 1000.0
            figures[f"load level {job.name} (ms, target <= 50)"] = round(load_ms, 3)
            from tools.asset_compiler.level import gltf as level_gltf
            from tools.asset_compiler.level.geometry import load_primitives

            gltf = job.inputs[0]
            parse_ms = (
                best_time(lambda gltf=gltf: load_primitives(gltf, level_gltf.read_gltf(gltf)), repeats=3) * 1000.0
            )
            figures[f"load level {job.name}: x faster than decoding its glTF"] = round(parse_ms / load_ms, 1)

    with Image.open(SRC / "textures" / "metal_plate.png") as im:
        base = np.asarray(im.convert("RGBA").resize((1024, 1024), Image.BICUBIC)).copy()
    megapixels = base.shape[0] * base.shape[1] / 1e6
    figures["texture size (px)"] = base.shape[0]
    t_colour = best_time(lambda: color_chain(base, srgb=True), repeats=3)
    figures["mips colour, linear light (MP/s)"] = round(megapixels / t_colour, 2)
    t_pillow = best_time(lambda: _pillow_chain(base), repeats=3)
    figures["mips colour, Pillow box resize baseline (MP/s)"] = round(megapixels / t_pillow, 2)
    height = base[..., 0].astype(np.float32) / 255.0
    normals = height_to_normals(height, 4.0)
    t_normal = best_time(lambda: normal_chain(normals), repeats=3)
    figures["mips normal, renormalized (MP/s)"] = round(megapixels / t_normal, 2)
    t_height = best_time(lambda: height_to_normals(height, 4.0), repeats=3)
    figures["height -> normal, Sobel (MP/s)"] = round(megapixels / t_height, 2)
    chain = color_chain(base, srgb=True)
    for fmt in ("bc1", "bc3", "bc5"):
        t = best_time(lambda fmt=fmt: [encode_level(level, fmt) for level in chain], repeats=3)
        figures[f"compress {fmt} all mips (MP/s)"] = round(megapixels / t, 2)
    job = next(j for j in texture_discover.discover(SRC) if j.name == "metal_plate")
    t = best_time(lambda: texture_bake.bake(job, BuildWarnings()), repeats=3)
    figures["bake metal_plate 256px, whole job (ms)"] = round(t * 1000.0, 2)
    return figures


if __name__ == "__main__":
    for key, value in run().items():
        print(f"{key:<58} {value:,.4g}" if isinstance(value, float) else f"{key:<58} {value}")
