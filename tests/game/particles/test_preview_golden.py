"""A headless render of each preset through game.render, checked against a golden image.

Regenerate after an intended change (then look at the PNGs before committing):
    SWEETWATER_UPDATE_GOLDENS=1 .venv/bin/pytest tests/game/particles/test_preview_golden.py -q
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from game.particles.compiled import load_compiled
from game.particles.player import EffectPlayer
from game.particles.preview import PreviewScene, preview_image

pytestmark = pytest.mark.gl

PRESETS = Path(__file__).resolve().parents[3] / "assets_src" / "particles"
GOLDEN = Path(__file__).parent / "golden"
UPDATE = os.environ.get("SWEETWATER_UPDATE_GOLDENS") == "1"
SIZE = (192, 144)
# (time shown, close-up camera) per preset
SHOTS = {
    "fire": (1.0, False),
    "smoke": (2.0, False),
    "sparks": (0.35, False),
    "muzzle_flash": (0.03, True),
    "explosion": (0.25, False),
    "bullet_impact": (0.08, True),
    "steam": (1.5, False),
}
WIDE = PreviewScene(size=SIZE)
CLOSE = PreviewScene(size=SIZE, eye=(0.0, 1.1, 1.2), target=(0.0, 1.0, 0.0))


@pytest.fixture(scope="module")
def ctx():
    try:
        from game.render.context import RenderUnavailable, create_headless_context

        return create_headless_context()
    except (ImportError, RenderUnavailable) as exc:
        pytest.skip(f"no headless OpenGL context (EGL): {exc}")


def render_preset(ctx, name: str) -> np.ndarray:
    time, close = SHOTS[name]
    position = (0.0, 1.0, 0.0) if close else (0.0, 0.0, 0.0)
    player = EffectPlayer(load_compiled(PRESETS / f"{name}.particle.json"), position=position)
    return preview_image(player, time, ctx, CLOSE if close else WIDE)


@pytest.mark.parametrize("name", list(SHOTS))
def test_preset_golden(ctx, name: str) -> None:
    image = render_preset(ctx, name)
    assert image.shape == (SIZE[1], SIZE[0], 4)
    empty = EffectPlayer(load_compiled(PRESETS / f"{name}.particle.json"))
    blank = (CLOSE if SHOTS[name][1] else WIDE).render(ctx, empty)  # time 0: no particles yet
    changed = np.abs(image[..., :3].astype(int) - blank[..., :3]).max(axis=2) > 24
    assert changed.sum() > 40, "the effect should be visible"
    path = GOLDEN / f"{name}.png"
    if UPDATE or not path.exists():
        GOLDEN.mkdir(exist_ok=True)
        Image.fromarray(image).save(path)
        if not UPDATE:
            pytest.skip(f"wrote missing golden {path.name}")
    golden = np.asarray(Image.open(path).convert("RGBA"))
    diff = np.abs(image.astype(int) - golden.astype(int))[..., :3]
    assert diff.mean() < 1.5 and (diff.max(axis=2) > 40).mean() < 0.01, f"{name} differs from its golden"
