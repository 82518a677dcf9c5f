"""Model discovery: ``models/<name>/`` (one .md5mesh, its .md5anims, an anim.toml) -> one job.

Import-light (no numpy) so that a no-op build is quick; the bake is
:mod:`tools.asset_compiler.model.bake`.
"""

from __future__ import annotations

from pathlib import Path

from game.assets.fileio import PACK_SUFFIX
from tools.asset_compiler.jobs import BuildJob
from tools.asset_compiler.sources import IMAGE_SUFFIXES

KIND = "model"


def discover(src_root: Path) -> list[BuildJob]:
    """One job per folder under ``src_root/models`` that holds an .md5mesh."""
    jobs: list[BuildJob] = []
    models = Path(src_root) / "models"
    if not models.is_dir():
        return jobs
    for folder in sorted(p for p in models.iterdir() if p.is_dir()):
        meshes = sorted(folder.glob("*.md5mesh"))
        if not meshes:
            continue
        inputs = meshes + sorted(folder.glob("*.md5anim")) + sorted(folder.glob("*.anim.toml"))
        inputs += sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
        jobs.append(
            BuildJob(
                kind=KIND,
                name=folder.name,
                output=f"models/{folder.name}{PACK_SUFFIX}",
                inputs=tuple(inputs),
                settings={"folder": str(folder)},
            )
        )
    return jobs
