"""Level importer: a glTF 2.0 level folder -> one level pack.

``assets_src/levels/<name>/`` holds one .gltf (+ .bin) or .glb as Blender exports it,
or one .blend that the bake exports through Blender (:mod:`tools.asset_compiler.level.blend`).
The pack has the geometry (cleaned, with tangents, merged by material into batches),
materials that name their texture packs, lights, cameras, entities and the collision
of the play plane z = 0. glTF is already Y up in metres, the game's frame, so no axis
change is applied. docs/levels.md describes the authoring rules and the pack.

Discovery stays import-light (no trimesh or pymeshlab) so that a no-op build is quick;
the bake itself lives in :mod:`tools.asset_compiler.level.bake`.
"""

from __future__ import annotations

from pathlib import Path

from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.jobs import BakeResult, BuildJob
from tools.asset_compiler.level import gltf as level_gltf

KIND = "level"
LEVEL_SUFFIXES = (".gltf", ".glb", ".blend")
WELD_DISTANCE = 1e-4  # metres; vertices closer than this are the same point
DEFAULT_SETTINGS = {"weld": WELD_DISTANCE, "cell": 0.5, "plane_z": 0.0}


def level_file(folder: Path) -> Path:
    """The one glTF file of a level folder."""
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in LEVEL_SUFFIXES)
    if len(files) != 1:
        found = ", ".join(p.name for p in files) or "none"
        raise SourceError(folder, None, f"a level folder needs exactly one .gltf, .glb or .blend (found {found})")
    return files[0]


def discover(src_root: Path) -> list[BuildJob]:
    """One job per folder under levels/; inputs are the glTF, its buffers and textures."""
    root = Path(src_root) / "levels"
    jobs = []
    if not root.is_dir():
        return jobs
    for folder in sorted(p for p in root.iterdir() if p.is_dir()):
        gltf = level_file(folder)
        inputs = [gltf]
        try:
            # a .blend is its own input: what it uses is known only to Blender, at bake time
            doc = None if gltf.suffix.lower() == ".blend" else level_gltf.read_gltf(gltf)
        except SourceError:
            doc = None  # bake() reports it with the real message
        if doc is not None:
            inputs += [p for p in level_gltf.buffer_files(gltf, doc) if p.is_file()]
            for index in sorted(level_gltf.image_usages(doc)):
                image = level_gltf.image_file(gltf, doc, index)
                if image is not None and image.is_file():
                    inputs.append(image)
        unique = sorted(set(inputs), key=lambda p: (p != gltf, str(p)))
        jobs.append(BuildJob(KIND, folder.name, f"levels/{folder.name}.swpak", tuple(unique), dict(DEFAULT_SETTINGS)))
    return jobs


def bake(job: BuildJob, warnings: BuildWarnings) -> BakeResult:
    from tools.asset_compiler.level.bake import bake_job

    return bake_job(job, warnings)


def bake_file(path: Path, warnings: BuildWarnings, name: str | None = None, settings: dict | None = None) -> BakeResult:
    """Bake one glTF level file, anywhere (see level_pack.bake_file)."""
    from tools.asset_compiler.level import bake as level_pack

    return level_pack.bake_file(path, warnings, name, settings)
