"""The build: discover jobs, skip the up-to-date ones, bake the rest (in parallel).

A job's key is a hash of the compiler version, its kind, name and settings, and the
names and contents of its inputs. File contents are hashed once and remembered by
(size, mtime) in the cache, so a no-op rebuild reads only directory entries and stats.
Outputs are written atomically by the worker that bakes them; the manifest
(``OUT/manifest.json``) lists every output with its hash, deterministically.

Two seams let a build grow past one machine: an *executor* bakes the jobs
(:class:`LocalExecutor`, this machine's processes, or
:class:`tools.asset_compiler.remote.DaskExecutor`, a dask.distributed cluster), and an
optional shared *cache* (:class:`tools.asset_compiler.cache.BuildCache`) is asked for
each job before it is baked and given each pack after (docs/distributed-builds.md).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
import traceback
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from tools.asset_compiler import COMPILER_VERSION
from tools.asset_compiler.errors import SourceError
from tools.asset_compiler.jobs import BuildJob, bake_bytes, discover_all

if TYPE_CHECKING:
    from tools.asset_compiler.cache import BuildCache

CACHE_NAME = ".sweetwater-cache.json"
MANIFEST_NAME = "manifest.json"


@dataclass
class JobResult:
    job: BuildJob
    status: str  # "built", "from-cache", "up-to-date", "failed", "would-build"
    sha256: str = ""
    size: int = 0
    error: str = ""
    warnings: list[str] = field(default_factory=list)
    seconds: float = 0.0


@dataclass
class BuildReport:
    results: list[JobResult]
    seconds: float
    removed: list[str] = field(default_factory=list)

    def count(self, status: str) -> int:
        return sum(1 for r in self.results if r.status == status)

    @property
    def ok(self) -> bool:
        return self.count("failed") == 0

    @property
    def from_cache(self) -> int:
        """Outputs copied from the shared cache instead of baked."""
        return self.count("from-cache")

    def counts(self) -> dict[str, Any]:
        """The figures CI reads (``build --json``)."""
        return {
            "built": self.count("built"),
            "from_cache": self.from_cache,
            "up_to_date": self.count("up-to-date"),
            "would_build": self.count("would-build"),
            "failed": self.count("failed"),
            "removed": len(self.removed),
            "seconds": round(self.seconds, 3),
        }

    def summary(self) -> str:
        parts = [f"{self.count('built')} built"]
        if self.from_cache:
            parts.append(f"{self.from_cache} from cache")
        parts.append(f"{self.count('up-to-date')} up to date")
        if self.count("would-build"):
            parts.append(f"{self.count('would-build')} would build")
        if self.removed:
            parts.append(f"{len(self.removed)} stale removed")
        parts.append(f"{self.count('failed')} failed")
        return ", ".join(parts) + f" in {self.seconds:.2f} s"


class FileHashes:
    """Content hashes of source files, reused while (size, mtime_ns) stay the same."""

    def __init__(self, known: dict[str, list[Any]]) -> None:
        self.known = known
        self.seen: dict[str, list[Any]] = {}

    def digest(self, path: Path) -> str:
        key = str(path)
        st = path.stat()
        entry = self.known.get(key)
        if entry and entry[0] == st.st_size and entry[1] == st.st_mtime_ns:
            self.seen[key] = entry
            return str(entry[2])  # the cached sha256 hex digest
        sha = hashlib.sha256(path.read_bytes()).hexdigest()
        self.seen[key] = [st.st_size, st.st_mtime_ns, sha]
        return sha


def job_key(job: BuildJob, src_root: Path, hashes: FileHashes) -> str:
    """The hash that decides whether a job's output is up to date."""
    digest = hashlib.sha256()
    settings = {k: _relative(v, src_root) for k, v in job.settings.items()}
    digest.update(json.dumps([COMPILER_VERSION, job.kind, job.name, job.output, settings], sort_keys=True).encode())
    for path in job.inputs:
        digest.update(_relative(str(path), src_root).encode() + b"\0")
        digest.update(hashes.digest(Path(path)).encode())
    return digest.hexdigest()


def _relative(value: Any, root: Path) -> Any:
    if isinstance(value, str):
        try:
            return Path(value).resolve().relative_to(root.resolve()).as_posix()
        except ValueError:
            return value
    return value


def run_job(job: BuildJob, out_root: str) -> JobResult:
    """Bake one job and write its pack (runs in a worker process)."""
    started = time.perf_counter()
    from game.assets.pack import atomic_write_bytes

    baked = bake_bytes(job)
    if baked.data is None:
        return JobResult(
            job, "failed", error=baked.error, warnings=baked.warnings, seconds=time.perf_counter() - started
        )
    try:
        atomic_write_bytes(Path(out_root) / job.output, baked.data)
    except Exception as exc:
        detail = traceback.format_exc() if os.environ.get("SWEETWATER_DEBUG") else ""
        return JobResult(
            job,
            "failed",
            error=f"{job.inputs[0] if job.inputs else job.name}: "
            f"internal error: {type(exc).__name__}: {exc}\n{detail}".rstrip(),
            warnings=baked.warnings,
            seconds=time.perf_counter() - started,
        )
    return JobResult(
        job,
        "built",
        sha256=hashlib.sha256(baked.data).hexdigest(),
        size=len(baked.data),
        warnings=baked.warnings,
        seconds=time.perf_counter() - started,
    )


def _load_json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        return data if isinstance(data, dict) else {}
    except (OSError, ValueError):
        return {}


def build(
    src_root: str | os.PathLike[str],
    out_root: str | os.PathLike[str],
    jobs: int = 1,
    force: bool = False,
    dry_run: bool = False,
    progress: Callable[[JobResult], None] | None = None,
    discovered: list[BuildJob] | None = None,
    executor: Executor | None = None,
    shared_cache: BuildCache | None = None,
) -> BuildReport:
    """Build everything under ``src_root`` into ``out_root``; see the module docstring.

    ``discovered``: the jobs of ``discover_all(src_root)`` when the caller has them already
    (the CLI counts them for its progress bar), so a build discovers once. ``executor``:
    who bakes (default: ``LocalExecutor(jobs)``). ``shared_cache``: a cache to read before
    baking and fill after (``--force`` bakes anyway, and refreshes the entries).
    """
    started = time.perf_counter()
    src_root, out_root = Path(src_root), Path(out_root)
    if not src_root.is_dir():
        raise SourceError(src_root, None, "source folder does not exist")
    cache = _load_json(out_root / CACHE_NAME)
    hashes = FileHashes(cache.get("files", {}))
    previous: dict[str, dict[str, Any]] = cache.get("outputs", {})
    all_jobs = discover_all(src_root) if discovered is None else discovered

    results: list[JobResult] = []
    todo: list[tuple[BuildJob, str]] = []
    outputs: dict[str, dict[str, Any]] = {}
    for job in all_jobs:
        key = job_key(job, src_root, hashes)
        before = previous.get(job.output)
        target = out_root / job.output
        fresh = (
            not force
            and before is not None
            and before.get("key") == key
            and target.is_file()
            and target.stat().st_size == before.get("size")
        )
        if fresh and before is not None:  # fresh implies before; said again for the type checker
            outputs[job.output] = before
            results.append(JobResult(job, "up-to-date", sha256=before["sha256"], size=before["size"]))
        elif dry_run:
            results.append(JobResult(job, "would-build"))
        else:
            todo.append((job, key))

    keys = dict((job.output, key) for job, key in todo)
    if shared_cache is not None:
        todo = _from_cache(todo, src_root, out_root, shared_cache, force, results, progress)
    baker = executor if executor is not None else LocalExecutor(jobs)
    for result in baker.bake([job for job, _ in todo], src_root, out_root, progress):
        results.append(result)
        if shared_cache is not None and result.status == "built":
            job = result.job
            shared_cache.store(job, keys[job.output], out_root / job.output, result.sha256, result.warnings, src_root)
    for result in results:
        if result.status in ("built", "from-cache"):
            job = result.job
            outputs[job.output] = {
                "key": keys[job.output],
                "sha256": result.sha256,
                "size": result.size,
                "kind": job.kind,
            }
    removed = []
    if not dry_run:
        live = {job.output for job in all_jobs}
        for stale in sorted(set(previous) - live):
            path = out_root / stale
            if path.is_file():
                path.unlink()
                removed.append(stale)
        # failed jobs keep their old output out of the manifest and the cache
        failed = {r.job.output for r in results if r.status == "failed"}
        for output in failed:
            outputs.pop(output, None)
        _write_state(out_root, outputs, hashes, all_jobs, src_root)
    results.sort(key=lambda r: r.job.output)
    return BuildReport(results, time.perf_counter() - started, removed)


def _from_cache(
    todo: list[tuple[BuildJob, str]],
    src_root: Path,
    out_root: Path,
    cache: BuildCache,
    force: bool,
    results: list[JobResult],
    progress: Callable[[JobResult], None] | None,
) -> list[tuple[BuildJob, str]]:
    """Copy the jobs the cache holds (verified) into OUT; the rest still have to be baked."""
    found = set()
    for job, hit in cache.restore(todo, src_root, out_root, read=not force):
        result = JobResult(job, "from-cache", sha256=hit.sha256, size=hit.size, warnings=hit.warnings)
        results.append(result)
        found.add(job.output)
        if progress:
            progress(result)
    return [(job, key) for job, key in todo if job.output not in found]


class Executor(Protocol):
    """Who bakes a build's jobs: each result comes back (to ``progress`` too) once its pack is in OUT."""

    def bake(
        self,
        todo: list[BuildJob],
        src_root: Path,
        out_root: Path,
        progress: Callable[[JobResult], None] | None,
    ) -> list[JobResult]: ...


@dataclass
class LocalExecutor:
    """This machine's processes (``-j``): each worker writes its own pack."""

    jobs: int = 1

    def bake(
        self,
        todo: list[BuildJob],
        src_root: Path,
        out_root: Path,
        progress: Callable[[JobResult], None] | None,
    ) -> list[JobResult]:
        return _bake_all(todo, out_root, self.jobs, progress)


def _bake_all(
    todo: list[BuildJob], out_root: Path, jobs: int, progress: Callable[[JobResult], None] | None
) -> list[JobResult]:
    if not todo:
        return []
    out = []
    if jobs <= 1 or len(todo) == 1:
        for job in todo:
            result = run_job(job, str(out_root))
            out.append(result)
            if progress:
                progress(result)
        return out
    with ProcessPoolExecutor(max_workers=min(jobs, len(todo))) as pool:
        futures = [pool.submit(run_job, job, str(out_root)) for job in todo]
        for future in as_completed(futures):
            result = future.result()
            out.append(result)
            if progress:
                progress(result)
    return out


def _write_state(
    out_root: Path, outputs: dict[str, dict[str, Any]], hashes: FileHashes, all_jobs: list[BuildJob], src_root: Path
) -> None:
    out_root.mkdir(parents=True, exist_ok=True)
    by_output = {job.output: job for job in all_jobs}
    manifest = {
        "compiler": COMPILER_VERSION,
        "outputs": {
            name: {
                "sha256": info["sha256"],
                "size": info["size"],
                "kind": info["kind"],
                "inputs": [_relative(str(p), src_root) for p in by_output[name].inputs],
            }
            for name, info in sorted(outputs.items())
            if name in by_output
        },
    }
    _write_json_if_changed(out_root / MANIFEST_NAME, manifest)
    _write_json_if_changed(out_root / CACHE_NAME, {"outputs": outputs, "files": hashes.seen})


def _write_json_if_changed(path: Path, data: dict[str, Any]) -> None:
    """A no-op build writes nothing: rewrite state files only when they change."""
    text = json.dumps(data, sort_keys=True, indent=1) + "\n"
    try:
        if path.read_text(encoding="utf-8") == text:
            return
    except OSError:
        pass
    from game.assets.pack import atomic_write_bytes

    atomic_write_bytes(path, text.encode("utf-8"))


def check_determinism(src_root: str | os.PathLike[str], jobs: int = 1) -> list[str]:
    """Build twice from scratch (the second with the other parallelism) and compare
    every output byte for byte; returns one line per difference (empty: deterministic)."""
    import tempfile

    differences = []
    with tempfile.TemporaryDirectory() as first, tempfile.TemporaryDirectory() as second:
        reports = [build(src_root, first, jobs=jobs), build(src_root, second, jobs=1 if jobs > 1 else 2)]
        for report in reports:
            differences += [r.error for r in report.results if r.status == "failed"]
        if differences:
            return differences
        names = sorted(
            {
                p.relative_to(root).as_posix()
                for root in (Path(first), Path(second))
                for p in root.rglob("*")
                if p.is_file() and p.name != CACHE_NAME
            }
        )
        for name in names:
            a, b = Path(first) / name, Path(second) / name
            if not a.exists() or not b.exists():
                differences.append(f"{name}: made by only one of the two builds")
            elif a.read_bytes() != b.read_bytes():
                differences.append(f"{name}: the two builds differ")
    return differences
