"""Level discovery: ``levels/<name>/`` (one glTF 2.0 file, its buffers and images) -> one job.

``assets_src/levels/<name>/`` holds one .gltf (+ .bin) or .glb as Blender exports it,
or one .blend that the bake exports through Blender (:mod:`tools.asset_compiler.level.blend`).
The pack has the geometry (cleaned, with tangents, merged by material into batches),
materials that name their texture packs, lights, cameras, entities and the collision
of the play plane z = 0 (docs/levels.md). Import-light (no numpy, trimesh or pymeshlab
at import; the glTF is parsed only when it changed, :mod:`tools.asset_compiler.level.references`)
so that a no-op build is quick; the bake is :mod:`tools.asset_compiler.level.bake`.
"""

from __future__ import annotations

from pathlib import Path

from game.assets.fileio import PACK_SUFFIX
from tools.asset_compiler.errors import SourceError
from tools.asset_compiler.jobs import BuildJob
from tools.asset_compiler.level.references import gltf_references
from tools.asset_compiler.level.settings import DEFAULT_SETTINGS
from tools.asset_compiler.sources import IMAGE_SUFFIXES, LEVEL_SUFFIXES

KIND = "level"


def level_file(folder: Path) -> Path:
    """The one scene file (.gltf, .glb or .blend) of a level folder."""
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in LEVEL_SUFFIXES)
    if len(files) != 1:
        found = ", ".join(p.name for p in files) or "none"
        raise SourceError(folder, None, f"a level folder needs exactly one .gltf, .glb or .blend (found {found})")
    return files[0]


def blend_images(src_root: Path, folder: Path) -> list[Path]:
    """The images a .blend level may use: every one under textures/ and in its own folder.

    Which of them it uses is known only to Blender, at bake time, and the pack names a
    texture only when its file is there; so all are inputs. A build machine that has only
    the job's inputs (a dask worker, docs/distributed-builds.md) then bakes the same bytes,
    and a texture added or removed rebuilds the level and changes its shared-cache key."""
    found: list[Path] = []
    for top in (Path(src_root) / "textures", folder):
        if top.is_dir():
            found += [p for p in top.rglob("*") if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file()]
    return found


def discover(src_root: Path) -> list[BuildJob]:
    """One job per folder under levels/; inputs are the glTF, its buffers and textures."""
    root = Path(src_root) / "levels"
    jobs: list[BuildJob] = []
    if not root.is_dir():
        return jobs
    for folder in sorted(p for p in root.iterdir() if p.is_dir()):
        gltf = level_file(folder)
        inputs = [gltf]
        if gltf.suffix.lower() == ".blend":
            # what a .blend uses is known only to Blender, at bake time: the images beside it
            inputs += blend_images(src_root, folder)
        else:
            references = gltf_references(gltf)
            if references is not None:  # None: bake() reports the bad file with the real message
                inputs += [p for p in references.buffers if p.is_file()]
                inputs += [image for image, _ in references.images if image.is_file()]
        unique = sorted(set(inputs), key=lambda p: (p != gltf, str(p)))
        output = f"levels/{folder.name}{PACK_SUFFIX}"
        jobs.append(BuildJob(KIND, folder.name, output, tuple(unique), dict(DEFAULT_SETTINGS)))
    return jobs
