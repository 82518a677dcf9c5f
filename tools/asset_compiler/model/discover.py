"""Model discovery: ``models/<name>/`` (one .md5mesh, its .md5anims, an anim.toml) -> one job.

Import-light (no numpy) so that a no-op build is quick; the bake is
:mod:`tools.asset_compiler.model.bake`.
"""

from __future__ import annotations

import os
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
    with os.scandir(models) as listing:
        names = sorted(entry.name for entry in listing if entry.is_dir())
    for name in names:
        folder = models / name
        with os.scandir(folder) as listing:  # one listing per folder: a no-op build of 300 models lists 300
            files = sorted(entry.name for entry in listing if entry.is_file())
        meshes = [folder / f for f in files if f.endswith(".md5mesh")]
        if not meshes:
            continue
        inputs = meshes + [folder / f for f in files if f.endswith(".md5anim")]
        inputs += [folder / f for f in files if f.endswith(".anim.toml")]
        inputs += [folder / f for f in files if os.path.splitext(f)[1].lower() in IMAGE_SUFFIXES]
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
