"""Build jobs and the importer registry: how each asset kind plugs into the build.

An importer module (``tools/asset_compiler/<kind>.py`` or similar) provides:

    discover(src_root: Path) -> list[BuildJob]
        every output this kind makes from the sources under ``src_root``;
    bake(job: BuildJob, warnings: BuildWarnings) -> tuple[dict, dict[str, np.ndarray]]
        the pack's metadata and arrays; raise SourceError for bad input.

Keep an importer module's top level import-light (no numpy, trimesh, ...): discovery
runs on every build, and a no-op build must stay fast. Import heavy things in bake().

The builder hashes each job's inputs (file contents), settings and the compiler
version; an unchanged hash means the output is up to date and is not rewritten.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tools.asset_compiler.errors import BuildWarnings


@dataclass(frozen=True)
class BuildJob:
    """One output pack and everything that determines its bytes."""

    kind: str  # importer name in IMPORTERS
    name: str  # asset name, e.g. "soldier"
    output: str  # POSIX path relative to the output root
    inputs: tuple[Path, ...]  # source files whose contents the output depends on
    settings: dict[str, Any] = field(default_factory=dict, hash=False, compare=False)


BakeResult = tuple[dict[str, Any], dict[str, Any]]  # (meta, {section name: ndarray})

# kind -> module path; each module has discover() and bake()
IMPORTERS: dict[str, str] = {
    "model": "tools.asset_compiler.model.discover",
    "texture": "tools.asset_compiler.texture.discover",
    "level": "tools.asset_compiler.level.discover",
    "particle": "tools.asset_compiler.particle.bake",
    "sound": "tools.asset_compiler.sound.bake",
}


def register_importer(kind: str, module: str) -> None:
    """Add an importer module (used by later asset kinds and by tests)."""
    IMPORTERS[kind] = module


def importer(kind: str) -> Any:
    return importlib.import_module(IMPORTERS[kind])


def discover_all(src_root: Path) -> list[BuildJob]:
    """Every job of every registered kind, in a stable order."""
    jobs: list[BuildJob] = []
    for kind in sorted(IMPORTERS):
        module = importer(kind)
        jobs.extend(module.discover(src_root))
    outputs = [job.output for job in jobs]
    duplicates = {o for o in outputs if outputs.count(o) > 1}
    if duplicates:
        raise ValueError(f"two sources make the same output: {sorted(duplicates)}")
    return sorted(jobs, key=lambda job: job.output)


BakeFn = Callable[[BuildJob, BuildWarnings], BakeResult]
