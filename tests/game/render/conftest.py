"""GL fixtures: one headless EGL context for the whole run, skipped cleanly without one.

Golden images live in tests/game/render/golden/. Regenerate them after an intended
change with:  SWEETWATER_UPDATE_GOLDENS=1 .venv/bin/pytest tests/game/render -q
(then open the PNGs and check them by eye before committing).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

GOLDEN_DIR = Path(__file__).parent / "golden"
UPDATE = os.environ.get("SWEETWATER_UPDATE_GOLDENS") == "1"


@pytest.fixture(scope="session")
def ctx():
    try:
        from game.render.context import RenderUnavailable, create_headless_context

        return create_headless_context()
    except (ImportError, RenderUnavailable) as exc:
        pytest.skip(f"no headless OpenGL context (EGL): {exc}")


@pytest.fixture(scope="session")
def renderer(ctx):
    from game.render.renderer import Renderer

    return Renderer(ctx, shadow_resolution=512)


def compare_golden(
    image: np.ndarray, name: str, mean_tol: float = 1.0, max_tol: int = 48, max_frac: float = 0.002
) -> None:
    """Assert image matches golden/NAME.png: mean |diff| <= mean_tol (0-255 scale), and at most
    max_frac of the pixels differ by more than max_tol (rasterizer edge differences)."""
    from game.render.context import load_png, save_png

    path = GOLDEN_DIR / f"{name}.png"
    if UPDATE or not path.exists():
        if not UPDATE:
            pytest.fail(f"golden {path} missing: run with SWEETWATER_UPDATE_GOLDENS=1 to create it")
        save_png(image, path)
        return
    golden = load_png(path)
    assert golden.shape == image.shape, f"{name}: size {image.shape} != golden {golden.shape}"
    diff = np.abs(golden.astype(np.int16) - image.astype(np.int16))
    mean = float(diff.mean())
    over = float((diff.max(axis=2) > max_tol).mean())
    if mean > mean_tol or over > max_frac:
        out = Path(os.environ.get("SWEETWATER_GOLDEN_FAILS", "/tmp")) / f"{name}.actual.png"
        save_png(image, out)
        pytest.fail(
            f"{name}: mean diff {mean:.3f} (tol {mean_tol}), {over:.4%} pixels over "
            f"{max_tol} (tol {max_frac:.2%}); actual image written to {out}"
        )


def upload(ctx, arrays: dict):
    from game.render.meshes import upload_arrays

    return upload_arrays(
        ctx,
        arrays["positions"],
        arrays["normals"],
        arrays["triangles"],
        tangents=arrays.get("tangents"),
        uvs=arrays.get("uvs"),
        skin_joints=arrays.get("skin_joints"),
        skin_weights=arrays.get("skin_weights"),
    )


def translate(x: float, y: float, z: float) -> np.ndarray:
    m = np.eye(4, dtype=np.float32)
    m[:3, 3] = (x, y, z)
    return m
