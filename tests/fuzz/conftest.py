"""Fixtures of the fuzz suite: good packs of every kind, baked once per session."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from game.assets.pack import open_pack
from tests.conftest import REPO

SHIPPED_LEVELS = ["cellblock", "hangar"]

# a few packs of each kind the build makes from assets_src, and two real third-party models
SHIPPED = [
    "levels/cellblock.swpak",
    "models/guard.swpak",
    "textures/crate.swpak",
    "textures/crate_h.swpak",
    "particles/explosion.swpak",
    "particles/sparks.swpak",
    "sounds/jump.swpak",
    "sounds/music_loop.swpak",
]


class Samples(dict):
    """name -> (metadata, arrays); a short repr, for hypothesis' reports of failing cases."""

    def __repr__(self) -> str:
        return f"<{len(self)} good packs: {', '.join(sorted(self))}>"


@pytest.fixture(scope="session", autouse=True)
def _kernels_loaded() -> None:
    """The numba kernels loaded (compiled, on a machine with an empty cache) before any
    case runs: a case's time limit is for the reader and the simulation, not the JIT."""
    from game.anim import jit as anim_jit
    from game.particles import jit as particle_jit

    anim_jit.kernels(wait=True)
    particle_jit.kernels(wait=True)


@pytest.fixture(scope="session")
def good_packs(built_assets: Path, real_packs: dict[str, Path]) -> Samples:
    """name -> (metadata, arrays) of good packs, copied out of their files."""
    paths = {name: built_assets / name for name in SHIPPED}
    paths.update({f"real/{name}": real_packs[name] for name in ("simplecube", "bob")})
    out = Samples()
    for name, path in paths.items():
        with open_pack(path) as pack:
            out[name] = (pack.meta, {key: np.array(pack[key]) for key in pack})
    return out


@pytest.fixture(scope="session")
def shipped_gltf(tmp_path_factory) -> list[Path]:
    """The shipped levels (.blend) exported once through the build's Blender worker, as a
    source tree of their own (levels/<name>/<name>.gltf and textures/), images relative."""
    from tools.asset_compiler.level.blend import BlendWorkerError, close_worker, export_timeout, worker

    root = tmp_path_factory.mktemp("shipped_gltf")
    shutil.copytree(REPO / "assets_src" / "textures", root / "textures")
    out = []
    try:
        for name in SHIPPED_LEVELS:
            gltf = root / "levels" / name / f"{name}.gltf"
            gltf.parent.mkdir(parents=True)
            blend = REPO / "assets_src" / "levels" / name / f"{name}.blend"
            answer = worker().export(blend.resolve(), gltf, export_timeout())
            if "error" in answer or not gltf.is_file():
                continue
            doc = json.loads(gltf.read_text())
            for image in doc.get("images", []):
                uri = image.get("uri", "")
                if uri and not uri.startswith("data:"):
                    image["uri"] = f"../../textures/{Path(uri).name}"
            gltf.write_text(json.dumps(doc))
            out.append(gltf)
    except BlendWorkerError:
        pass  # no Blender here: the Khronos and Blender-exported samples still run
    finally:
        close_worker()
    return out
