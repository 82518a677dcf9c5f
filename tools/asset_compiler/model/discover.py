"""Model importer: ``models/<name>/`` (one .md5mesh, its .md5anims, an anim.toml) -> a pack.

Discovery stays import-light (no numpy) so that a no-op build is quick; the bake
itself lives in :mod:`tools.asset_compiler.model.bake`.
"""

from __future__ import annotations

from pathlib import Path

from tools.asset_compiler.errors import BuildWarnings
from tools.asset_compiler.jobs import BakeResult, BuildJob

TEXTURE_EXTS = (".png", ".tga", ".jpg", ".jpeg")


def discover(src_root: Path) -> list[BuildJob]:
    """One job per folder under ``src_root/models`` that holds an .md5mesh."""
    jobs = []
    models = Path(src_root) / "models"
    if not models.is_dir():
        return jobs
    for folder in sorted(p for p in models.iterdir() if p.is_dir()):
        meshes = sorted(folder.glob("*.md5mesh"))
        if not meshes:
            continue
        inputs = meshes + sorted(folder.glob("*.md5anim")) + sorted(folder.glob("*.anim.toml"))
        inputs += sorted(p for p in folder.iterdir() if p.suffix.lower() in TEXTURE_EXTS)
        jobs.append(
            BuildJob(
                kind="model",
                name=folder.name,
                output=f"models/{folder.name}.swpak",
                inputs=tuple(inputs),
                settings={"folder": str(folder)},
            )
        )
    return jobs


def bake(job: BuildJob, warnings: BuildWarnings) -> BakeResult:
    from tools.asset_compiler.model.bake import bake_folder

    return bake_folder(Path(job.settings["folder"]), warnings)
