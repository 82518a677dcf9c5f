"""The preview's shadow fit and its drawing (headless EGL)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tools.anim_blender.viewport import KEY_LIGHT_DIRECTION, Viewport, shadow_bounds

SOLDIER = Path(__file__).resolve().parents[3] / "assets_src" / "models" / "soldier"


def test_shadow_bounds_hold_the_model_its_joints_and_its_shadow_on_the_floor():
    bounds = np.array([[-0.2, 0.0, -0.3], [0.6, 1.8, 0.3]])
    joints = np.array([[0.0, 0.9, 0.0], [1.5, 1.0, 0.0]])  # a joint reaching out of the box
    box = shadow_bounds(bounds, joints, KEY_LIGHT_DIRECTION, 0.0)
    lo, hi = box
    assert np.all(lo <= bounds[0]) and np.all(hi >= bounds[1])
    assert np.all(lo <= joints.min(axis=0)) and np.all(hi >= joints.max(axis=0))
    d = np.asarray(KEY_LIGHT_DIRECTION, float)
    for corner in ([-0.2, 1.8, -0.3], [0.6, 1.8, 0.3], [1.5, 1.0, 0.0]):
        shadow = np.asarray(corner) + d * (corner[1] / -d[1])  # where it lands on y = 0
        assert np.all(shadow >= lo - 1e-9) and np.all(shadow <= hi + 1e-9), (corner, shadow)
    # far tighter than the old fit (the model's box grown by two radii each way)
    assert (hi - lo)[[0, 2]].prod() < 0.5 * (0.8 + 4 * 1.0) * (0.6 + 4 * 1.0)


@pytest.fixture(scope="module")
def soldier_mix():
    moderngl = pytest.importorskip("moderngl")
    from game.anim.model import load_model
    from game.assets.pack import encode_pack, load_pack_bytes
    from tools.anim_blender.document import AnimDocument
    from tools.anim_blender.mix import Mix

    try:
        ctx = moderngl.create_standalone_context(backend="egl")
    except Exception as exc:  # no EGL here: the GUI test covers the window path
        pytest.skip(f"no headless GL: {exc}")
    doc = AnimDocument.open(SOLDIER)
    model = load_model(load_pack_bytes(encode_pack(doc.meta, doc.arrays), name="soldier"))
    mix = Mix(model, doc.settings)
    for name in ("run", "fire"):
        mix.set_active(name, True)
    return ctx, model, mix


def test_each_new_pose_is_drawn_once_and_shows_the_model(soldier_mix):
    ctx, model, mix = soldier_mix
    viewport = Viewport((128, 128))
    viewport.ctx = ctx
    viewport.set_model(model)
    assert viewport.render(mix) is True
    first = viewport.image()
    assert viewport.render(mix) is None  # nothing changed: no work
    assert viewport.renders == 1
    mix.advance(0.05)
    assert viewport.render(mix) is True
    second = viewport.image()
    assert viewport.renders == 2
    assert not np.array_equal(first, second), "the pose moves between frames"
    distinct = np.abs(second[..., :3].astype(int) - second[0, 0, :3].astype(int)).max(axis=2) > 30
    assert distinct.mean() > 0.05, "the model and the floor fill part of the frame"


def test_split_floor_looks_like_a_floor_that_receives_everywhere(soldier_mix):
    ctx, model, mix = soldier_mix
    viewport = Viewport((160, 160))
    viewport.ctx = ctx
    viewport.set_model(model)
    mix.advance(0.1)
    viewport.render(mix)  # makes the floor
    images = []
    for everywhere in (False, True):  # the split, then shadow lookups on the whole floor
        viewport._floor.unshadowed.receive_shadows = everywhere
        viewport._drawn_key = None
        assert viewport.render(mix)
        images.append(viewport.image().astype(int))
    diff = np.abs(images[0] - images[1]).max(axis=2)
    assert diff.max() <= 2, "no seam and no shadow lost outside the shadow's cell"
