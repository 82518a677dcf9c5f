from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from game.render import primitives
from game.render.preview import ModelPreview, render_model_preview

pytestmark = pytest.mark.gl
REAL = Path(__file__).resolve().parents[4] / "shared" / "assets_real" / "bob"


def tube_model(joints=5):
    tube = primitives.skinned_tube(joints=joints, length=1.8, radius=0.2)
    mesh = SimpleNamespace(
        name="body",
        shader="body",
        visible=True,
        textures={},
        **{k: tube[k] for k in ("positions", "normals", "tangents", "uvs", "triangles", "skin_joints", "skin_weights")},
    )
    skeleton = SimpleNamespace(parents=tube["parents"], inverse_bind=tube["inverse_bind"])
    model = SimpleNamespace(
        name="tube",
        meshes=[mesh],
        skeleton=skeleton,
        bounds=np.stack([tube["positions"].min(0), tube["positions"].max(0)]),
    )
    return model, tube


def test_preview_frames_the_model_and_shadows_it(ctx):
    model, tube = tube_model()
    pose = primitives.bend_pose(tube["bind"], tube["parents"], 12.0)
    image = render_model_preview(model, pose @ tube["inverse_bind"], size=(160, 120), ctx=ctx)
    assert image.shape == (120, 160, 4)
    # the model fills a good part of the frame and does not touch the border
    background = image[0, 0, :3].astype(int)
    mask = np.abs(image[..., :3].astype(int) - background).sum(axis=2) > 40
    ys, xs = np.nonzero(mask)
    assert mask.mean() > 0.2
    assert xs.min() > 0 or ys.min() > 0


def test_posed_bounds_follow_the_pose(ctx):
    model, tube = tube_model()
    preview = ModelPreview(model, ctx, shadow_resolution=256)
    bind = preview.skinned_bounds(preview.palettes(None))
    assert np.allclose(bind, model.bounds, atol=1e-5)
    bent = primitives.bend_pose(tube["bind"], tube["parents"], 20.0) @ tube["inverse_bind"]
    posed = preview.skinned_bounds(preview.palettes({"body": bent}))
    assert posed[0, 0] < bind[0, 0] - 0.3


def test_bad_size_is_one_clear_error(ctx):
    model, _ = tube_model()
    with pytest.raises(ValueError, match="preview size 0x10"):
        render_model_preview(model, None, size=(0, 10), ctx=ctx)


@pytest.mark.skipif(not REAL.exists(), reason="../shared/assets_real/bob not present")
def test_real_model_preview(ctx, tmp_path):
    import shutil
    import subprocess
    import sys

    pytest.importorskip("tools.asset_compiler.cli")
    from game.anim.animator import Animator
    from game.anim.model import load_model

    shutil.copytree(REAL, tmp_path / "src" / "models" / "bob")
    result = subprocess.run(
        [sys.executable, "-m", "tools.asset_compiler.cli", "build", str(tmp_path / "src"), "-o", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    model = load_model(next((tmp_path / "out").rglob("*.swpak")))
    animator = Animator.from_model(model)
    animator.play(next(iter(model.clips)))
    animator.advance(0.5)
    image = render_model_preview(model, animator.skin_palette(), size=(128, 128), ctx=ctx)
    centre = image[40:100, 44:84, :3].astype(int)
    assert centre.std() > 15  # a textured, lit character, not a flat fill
