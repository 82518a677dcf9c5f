"""Build jobs and the one registry of asset kinds: how each kind plugs into the build.

Each kind is a subpackage ``tools/asset_compiler/<kind>/`` with two modules:

    discover.py  discover(src_root: Path) -> list[BuildJob]
                 every output this kind makes from the sources under ``src_root``;
    bake.py      bake(job: BuildJob, warnings: BuildWarnings) -> tuple[dict, dict[str, np.ndarray]]
                 the pack's metadata and arrays (laid out by ``game.assets.<kind>``);
                 raise SourceError for bad input.

``discover.py`` stays import-light (no numpy, trimesh, ... at its top): discovery runs on
every build, and a no-op build must stay fast. Neither module imports the other; what
both need (settings, suffixes) lives in a third, light module. Adding a kind is one
folder and one line in :data:`IMPORTERS` (docs/compiler.md).

The builder hashes each job's inputs (file contents), settings and the compiler
version; an unchanged hash means the output is up to date and is not rewritten.
"""

from __future__ import annotations

import importlib
import os
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.sources import SourceFolder


@dataclass(frozen=True)
class BuildJob:
    """One output pack and everything that determines its bytes."""

    kind: str  # the key of its kind in IMPORTERS
    name: str  # asset name, e.g. "soldier"
    output: str  # POSIX path relative to the output root
    inputs: tuple[Path, ...]  # source files whose contents the output depends on
    settings: dict[str, Any] = field(default_factory=dict, hash=False, compare=False)


BakeResult = tuple[dict[str, Any], dict[str, Any]]  # (meta, {section name: ndarray})

# kind -> its package, holding discover.py and bake.py
IMPORTERS: dict[str, str] = {
    "level": "tools.asset_compiler.level",
    "model": "tools.asset_compiler.model",
    "particle": "tools.asset_compiler.particle",
    "sound": "tools.asset_compiler.sound",
    "texture": "tools.asset_compiler.texture",
}


def register_importer(kind: str, package: str) -> None:
    """Add a kind whose package holds ``discover.py`` and ``bake.py`` (later kinds, tests)."""
    IMPORTERS[kind] = package


def discover_kind(kind: str, src_root: Path) -> list[BuildJob]:
    """The jobs of one kind; a discoverer may make jobs of its own kind only."""
    jobs: list[BuildJob] = importlib.import_module(f"{IMPORTERS[kind]}.discover").discover(src_root)
    strays = sorted({job.kind for job in jobs} - {kind})
    if strays:
        raise ValueError(f"the {kind} discoverer made jobs of kind {strays[0]!r}")
    return jobs


def bake_job(job: BuildJob, warnings: BuildWarnings, package: str | None = None) -> BakeResult:
    """Bake one job with its kind's ``bake`` (imported on first use: workers pay for what they bake).

    ``package``: the kind's package when it is not this process's registry entry (a remote
    worker bakes kinds the client registered). The result is checked by the reader the game
    has for its kind (tools/asset_compiler/validate.py), in memory, before anything is
    written: a source that bakes to a pack the game would refuse fails here, with one line,
    and its old pack stays; on a remote worker too.
    """
    result: BakeResult = importlib.import_module(f"{package or IMPORTERS[job.kind]}.bake").bake(job, warnings)
    from tools.asset_compiler.validate import check_baked

    check_baked(job.inputs[0] if job.inputs else job.name, *result)
    return result


@dataclass
class BakedBytes:
    """One job baked to its pack's bytes, or its one-line error; both with the warnings."""

    data: bytes | None
    error: str = ""
    warnings: list[str] = field(default_factory=list)


def bake_bytes(job: BuildJob, package: str | None = None) -> BakedBytes:
    """Bake one job to the bytes of its pack, writing nothing: the one bake entry of a local
    worker process and of a remote one (tools/asset_compiler/portable.py), so both report
    bad input, unreadable sources and importer bugs alike, in one line."""
    from game.assets.pack import encode_pack

    warnings = BuildWarnings()
    source = job.inputs[0] if job.inputs else job.name
    try:
        meta, arrays = bake_job(job, warnings, package)
        return BakedBytes(encode_pack(meta, arrays, source=source), warnings=warnings.lines)
    except SourceError as exc:
        return BakedBytes(None, str(exc), warnings.lines)
    except OSError as exc:  # a source that cannot be read: one line naming it
        where = exc.filename if exc.filename is not None else source
        return BakedBytes(None, f"{where}: cannot read: {exc.strerror or exc}", warnings.lines)
    except Exception as exc:  # an importer bug: report it, with a traceback under --debug
        detail = traceback.format_exc() if os.environ.get("SWEETWATER_DEBUG") else ""
        return BakedBytes(
            None, f"{source}: internal error: {type(exc).__name__}: {exc}\n{detail}".rstrip(), warnings.lines
        )


def discover_all(src_root: Path) -> list[BuildJob]:
    """Every job of every registered kind, in a stable order.

    Every input must be a regular file that resolves (symlinks followed) inside
    ``src_root``: a source tree from a mod may hold a link to any file on the machine, or a
    FIFO that would block the build, and the build reads only its own sources
    (docs/limits.md). Two sources making one output are refused too.
    """
    jobs: list[BuildJob] = []
    for kind in sorted(IMPORTERS):
        jobs.extend(discover_kind(kind, src_root))
    folder = SourceFolder(src_root)
    for job in jobs:
        for path in job.inputs:
            problem = folder.problem(path)
            if problem:
                raise SourceError(path, None, problem)
    seen: dict[str, BuildJob] = {}
    for job in sorted(jobs, key=lambda job: (job.output, str(job.inputs[:1]))):
        if job.output in seen:
            first = seen[job.output].inputs[0] if seen[job.output].inputs else seen[job.output].name
            raise SourceError(job.inputs[0] if job.inputs else job.name, None, f"makes {job.output}, as {first} does")
        seen[job.output] = job
    return sorted(jobs, key=lambda job: job.output)
