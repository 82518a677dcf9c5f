"""The shipped .blend levels play like the levels generate_levels.py describes: the same
geometry, collision, entities and lights (to float precision) after the bake."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from tools.asset_compiler.errors import BuildWarnings
from tools.asset_compiler.level import bake as level_bake
from tools.asset_compiler.level import discover as level_discover
from tools.asset_compiler.level.bake import bake_file

REPO = Path(__file__).resolve().parents[3]


def _close(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) or isinstance(b, float):
        return abs(a - b) <= 1e-5 * max(1.0, abs(a))
    return a == b


@pytest.mark.parametrize("name", ["cellblock", "hangar"])
def test_blend_level_bakes_like_the_generated_gltf(tmp_path: Path, name: str) -> None:
    if importlib.util.find_spec("bpy") is None:  # never imported here: bpy runs in its own process
        pytest.skip("Blender's bpy module is not installed (the 'blender' extra)")
    spec = importlib.util.spec_from_file_location("generate_levels", REPO / "assets_src" / "generate_levels.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    getattr(gen, name)().write(tmp_path / "levels" / name)
    (tmp_path / "textures").symlink_to(REPO / "assets_src" / "textures")
    ref, ref_arrays = bake_file(tmp_path / "levels" / name / f"{name}.gltf", BuildWarnings(), check_level=True)
    job = next(j for j in level_discover.discover(REPO / "assets_src") if j.name == name)
    meta, arrays = level_bake.bake(job, BuildWarnings())
    assert meta["stats"] == ref["stats"] and meta["textures"] == ref["textures"]
    assert meta["materials"] == ref["materials"]
    assert meta["collision"] == ref["collision"]
    assert np.array_equal(arrays["collision.grid"], ref_arrays["collision.grid"])
    segments = np.sort(arrays["collision.segments"].reshape(-1, 4), axis=0)
    assert np.abs(segments - np.sort(ref_arrays["collision.segments"].reshape(-1, 4), axis=0)).max() < 1e-5
    assert _close(sorted(meta["entities"], key=lambda e: e["name"]), sorted(ref["entities"], key=lambda e: e["name"]))
    assert _close(meta["lights"], ref["lights"])
    cameras = {c["name"] for c in meta["cameras"]}
    assert cameras == {c["name"] for c in ref["cameras"]} | {"GameplayCamera"}
    assert _close(meta["bounds"], ref["bounds"])
