"""A bake job as bytes: what a machine that shares no file system with the client needs.

:func:`portable_job` turns a :class:`~tools.asset_compiler.jobs.BuildJob` (paths on the
client) into a :class:`PortableJob` (paths relative to the source tree, each input named
by the hash of its bytes). :func:`bake_portable` runs one anywhere: it lays the input
bytes out in a private temporary folder in the same relative layout, bakes there with
the job's kind, and returns the pack's bytes and the warnings or error, their paths
spelled as the client spells them. It reads nothing but its arguments and writes
nothing but its own temporary folder, so running it twice, or on another machine after
a worker died mid-job, gives the same bytes: a dask task may be retried freely.

:func:`toolchain_fingerprint` names the code and libraries that make the bytes, so that
the client can refuse a worker (or a cache entry) made by other code.

Import-light (the standard library only): the local build imports it through the
cache, and workers import it to bake.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

from tools.asset_compiler import COMPILER_VERSION
from tools.asset_compiler.jobs import IMPORTERS, BuildJob, bake_bytes

REPO = Path(__file__).resolve().parents[2]
# the code that decides a pack's bytes (bakes import game.assets, anim, particles, color; .blend
# levels export with the add-on's settings), less the compiler's modules that only drive the
# build, so editing those keeps a shared cache warm
FINGERPRINT_SOURCES = (
    "tools/asset_compiler",
    "tools/blender_addon",
    "game/assets",
    "game/anim",
    "game/particles",
    "game/errors.py",
    "game/color.py",
)
FINGERPRINT_SKIPPED = tuple(
    f"tools/asset_compiler/{name}.py" for name in ("build", "cache", "cli", "export", "farm_cli", "remote", "watch")
)
FINGERPRINT_LIBRARIES = (
    "numpy",
    "scipy",
    "pillow",
    "etcpak",
    "trimesh",
    "pymeshlab",
    "tomlkit",
    "xxhash",
    "bpy",  # .blend levels: Blender's glTF exporter
    "dracopy",  # Draco-compressed glTF
)


@dataclass(frozen=True)
class PortableJob:
    """One job with no client path in it: inputs relative to a mirrored root, by content hash."""

    kind: str
    package: str  # the kind's package (IMPORTERS[kind] on the client): kinds registered there bake too
    name: str
    output: str
    inputs: tuple[str, ...]  # POSIX paths relative to the mirrored root, in the job's order
    digests: tuple[str, ...]  # sha256 of each input's bytes, the same order
    settings: dict[str, Any]  # settings that are not paths, as they are
    path_settings: dict[str, str]  # setting -> POSIX path relative to the mirrored root
    src: str  # the source folder, relative to the mirrored root ("." when it is the root)
    client_src: str  # the source folder as the client names it (its messages start so)
    client_src_resolved: str
    client_root: str  # the mirrored root on the client, absolute (for inputs beside the source folder)
    client_root_resolved: str


@dataclass
class PortableResult:
    """What a remote bake returns: the pack's bytes (None on failure) and its report."""

    output: str
    data: bytes | None
    sha256: str = ""
    error: str = ""
    warnings: list[str] = field(default_factory=list)
    seconds: float = 0.0
    fingerprint: str = ""
    host: str = ""


def portable_job(job: BuildJob, src_root: Path) -> tuple[PortableJob, list[Path]]:
    """The job as a PortableJob, and the client files to read for its inputs (same order).

    Inputs beside the source folder (``../textures/x.png``) keep their place: the mirrored
    root is as many folders above the source folder as the deepest such input climbs.
    A setting that names an input, or a folder holding one, is rewritten on the worker.
    The digests are filled in by the caller, who reads the bytes (:func:`with_digests`).
    String work only (no resolving per input): the client prepares every job of a build.
    """
    src_abs = os.path.abspath(src_root)
    absolute = [os.path.abspath(p) for p in job.inputs]
    climb = max((_climb(a, src_abs) for a in absolute), default=0)
    root = src_abs
    for _ in range(climb):
        root = os.path.dirname(root)
    spelled = [str(p) for p in job.inputs]
    path_settings = {}
    for key, value in job.settings.items():
        if not isinstance(value, str) or not value:
            continue
        folder = value.rstrip("/") + "/"
        if value in spelled or any(s.startswith(folder) and ".." not in Path(s).parts for s in spelled):
            target = os.path.abspath(value)
            if _climb(target, root) == 0:
                path_settings[key] = _relative(target, root)
    spec = PortableJob(
        kind=job.kind,
        package=IMPORTERS[job.kind],
        name=job.name,
        output=job.output,
        inputs=tuple(_relative(a, root) for a in absolute),
        digests=(),
        settings={k: v for k, v in job.settings.items() if k not in path_settings},
        path_settings=path_settings,
        src=_relative(src_abs, root),
        client_src=str(src_root),
        client_src_resolved=_resolved(src_abs),
        client_root=root,
        client_root_resolved=_resolved(root),
    )
    return spec, [Path(p) for p in job.inputs]


def _climb(path: str, folder: str) -> int:
    """How many folders above ``folder`` one must go to hold ``path`` (both absolute, normalized)."""
    if path == folder or path.startswith(folder.rstrip(os.sep) + os.sep):
        return 0
    parts = Path(os.path.relpath(path, folder)).parts
    return next((i for i, part in enumerate(parts) if part != ".."), len(parts))


def _relative(path: str, root: str) -> str:
    """``path`` under ``root`` as a POSIX relative path ("." for the root itself)."""
    if path == root:
        return "."
    prefix = root.rstrip(os.sep) + os.sep
    rel = path[len(prefix) :] if path.startswith(prefix) else os.path.relpath(path, root)
    return Path(rel).as_posix() if os.sep != "/" else rel


@cache
def _resolved(path: str) -> str:
    return str(Path(path).resolve())


def with_digests(spec: PortableJob, digests: list[str]) -> PortableJob:
    """The spec naming its inputs' bytes (sha256 hex, one per input)."""
    from dataclasses import replace

    return replace(spec, digests=tuple(digests))


def bake_portable(spec: PortableJob, *blobs: bytes) -> PortableResult:
    """Bake one job from its input bytes (one blob per input, in order); see the module docstring.

    Pure: a worker that dies mid-way leaves only its own temporary folder behind, and the
    same call elsewhere gives the same result.
    """
    started = time.perf_counter()
    host = os.uname().nodename if hasattr(os, "uname") else ""
    if len(blobs) != len(spec.inputs):
        raise ValueError(f"{spec.output}: {len(spec.inputs)} inputs but {len(blobs)} blobs")
    for digest, blob in zip(spec.digests, blobs, strict=True):
        if hashlib.sha256(blob).hexdigest() != digest:  # damaged on the way: refuse, never bake it
            raise ValueError(f"{spec.output}: an input's bytes do not match their hash")
    tmp = Path(tempfile.mkdtemp(prefix="sweetwater-job-"))
    try:
        root = tmp / "root"
        for rel, blob in zip(spec.inputs, blobs, strict=True):
            path = root / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(blob)
        settings = dict(spec.settings)
        for key, rel in spec.path_settings.items():
            settings[key] = str(root / rel)
        job = BuildJob(spec.kind, spec.name, spec.output, tuple(root / rel for rel in spec.inputs), settings)
        baked = bake_bytes(job, spec.package)  # the client's registry: kinds it added bake too
        spell = _client_spelling(spec, root)
        data = baked.data
        return PortableResult(
            output=spec.output,
            data=data,
            sha256=hashlib.sha256(data).hexdigest() if data is not None else "",
            error=spell(baked.error),
            warnings=[spell(line) for line in baked.warnings],
            seconds=time.perf_counter() - started,
            fingerprint=toolchain_fingerprint(),
            host=host,
        )
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _client_spelling(spec: PortableJob, root: Path) -> Callable[[str], str]:
    """A function that rewrites this worker's temporary paths in a message as the client's."""
    src = root / spec.src if spec.src != "." else root
    src_prefix = "" if spec.client_src == "." else spec.client_src.rstrip("/") + "/"
    pairs: dict[str, str] = {}
    for worker, client in (  # the source folder's spellings first: they win when it is the root
        (f"{src}/", src_prefix),
        (str(src), spec.client_src),
        (f"{src.resolve()}/", spec.client_src_resolved + "/"),
        (str(src.resolve()), spec.client_src_resolved),
        (f"{root}/", spec.client_root.rstrip("/") + "/"),
        (str(root), spec.client_root),
        (f"{root.resolve()}/", spec.client_root_resolved.rstrip("/") + "/"),
        (str(root.resolve()), spec.client_root_resolved),
    ):
        pairs.setdefault(worker, client)
    pattern = re.compile("|".join(re.escape(k) for k in sorted(pairs, key=len, reverse=True)))
    return lambda text: pattern.sub(lambda m: pairs[m.group(0)], text) if text else text


@cache
def toolchain_fingerprint() -> str:
    """A hash of the compiler's code, the pack format and the libraries that shape the bytes.

    Two machines with the same fingerprint bake the same bytes from the same job; a
    remote result or a cache entry made under another fingerprint is never used.
    """
    from importlib import metadata

    digest = hashlib.sha256(f"sweetwater {COMPILER_VERSION}\0".encode())
    for name in FINGERPRINT_LIBRARIES:
        try:
            version = metadata.version(name)
        except metadata.PackageNotFoundError:
            version = "-"
        digest.update(f"{name}={version}\0".encode())
    for source in FINGERPRINT_SOURCES:
        base = REPO / source
        files = sorted(base.rglob("*.py")) if base.is_dir() else [base]
        for path in files:
            name = path.relative_to(REPO).as_posix()
            if "__pycache__" in path.parts or name in FINGERPRINT_SKIPPED:
                continue
            digest.update(name.encode() + b"\0")
            digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()[:32]
