"""The build: discover jobs, skip the up-to-date ones, bake the rest (in parallel), write.

    job list  ->  up-to-date check  ->  execute  ->  write (stale removal, state, manifest)

A job's key is a hash of the compiler version, its kind, name and settings, and the
names and contents of its inputs. File contents are hashed once and remembered by their
stat in the state file (``OUT/.sweetwater-cache.json``, :mod:`tools.asset_compiler.state`),
so a no-op rebuild reads only directory entries and stats. An output is up to date when
its key is unchanged and the pack on disk is the one recorded (its stat, else its
content hash): a pack corrupted in place is rebuilt without ``--force``.

Outputs are written atomically by the worker that bakes them, only inside OUT
(:mod:`tools.asset_compiler.outroot`), and made durable together before the state
records them; the manifest (``OUT/manifest.json``) lists every output with its hash,
deterministically. A write that fails (a full disk) names the file; what was built
stays built, the rest is reported as not built, and old packs stay valid.

Two seams let a build grow past one machine: an *executor* bakes the jobs
(:class:`LocalExecutor`, this machine's processes, or
:class:`tools.asset_compiler.remote.DaskExecutor`, a dask.distributed cluster), and an
optional shared *cache* (:class:`tools.asset_compiler.cache.BuildCache`) is asked for
each job before it is baked and given each pack after (docs/distributed-builds.md).
Either way the client alone writes OUT, through :func:`write_output`.
"""

from __future__ import annotations

import errno
import hashlib
import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from tools.asset_compiler import COMPILER_VERSION
from tools.asset_compiler.errors import BuildError, SourceError
from tools.asset_compiler.jobs import BuildJob, bake_bytes, discover_all
from tools.asset_compiler.outroot import DISK_FULL, OutputRoot, Syncer
from tools.asset_compiler.scans import ScanMemo, remembering
from tools.asset_compiler.state import (
    CACHE_NAME,
    BuildState,
    FileHashes,
    content_hash,
    load_state,
    output_is_intact,
    output_stat,
    state_document,
)

__all__ = [
    "CACHE_NAME",
    "Executor",
    "LocalExecutor",
    "MANIFEST_NAME",
    "BuildReport",
    "FileHashes",
    "JobResult",
    "build",
    "discover_jobs",
    "job_key",
    "load_state",
    "run_job",
]

if TYPE_CHECKING:
    from tools.asset_compiler.cache import BuildCache

MANIFEST_NAME = "manifest.json"


@dataclass
class JobResult:
    job: BuildJob
    status: str  # "built", "from-cache", "up-to-date", "failed", "would-build", "skipped" (not tried: the disk is full)
    sha256: str = ""
    size: int = 0
    error: str = ""
    warnings: list[str] = field(default_factory=list)
    seconds: float = 0.0
    xxh3: str = ""  # the pack's content hash, checked by the next build
    stat: str | None = None  # the written pack's stat (state.output_stat)
    errno: int = 0  # the OSError that failed a write, if one did


@dataclass
class BuildReport:
    results: list[JobResult]
    seconds: float
    removed: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # one line each: what the build did about its output folder
    problems: list[str] = field(default_factory=list)  # one line each: what went wrong beside the jobs

    def count(self, status: str) -> int:
        return sum(1 for r in self.results if r.status == status)

    @property
    def ok(self) -> bool:
        return self.count("failed") == 0 and self.count("skipped") == 0 and not self.problems

    @property
    def from_cache(self) -> int:
        """Outputs copied from the shared cache instead of baked."""
        return self.count("from-cache")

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
        if self.count("skipped"):
            parts.append(f"{self.count('skipped')} not built")
        return ", ".join(parts) + f" in {self.seconds:.2f} s"

    def as_json(self) -> dict[str, Any]:
        """The figures a CI system reads (``build --json``)."""
        return {
            "ok": self.ok,
            "built": self.count("built"),
            "from_cache": self.from_cache,
            "up_to_date": self.count("up-to-date"),
            "would_build": self.count("would-build"),
            "failed": self.count("failed"),
            "not_built": self.count("skipped"),
            "removed": len(self.removed),
            "seconds": round(self.seconds, 3),
            "problems": list(self.problems),
        }


# ----------------------------------------------------------------------------- job keys


def job_key(job: BuildJob, src_root: Path, hashes: FileHashes) -> str:
    """The hash that decides whether a job's output is up to date."""
    return _key_and_names(job, _Relative(src_root), hashes)[0]


def _key_and_names(job: BuildJob, relative: _Relative, hashes: FileHashes) -> tuple[str, list[str]]:
    """(the job's key, its inputs' names relative to the source root, for the manifest)."""
    digest = hashlib.sha256()
    settings = {k: relative(v) for k, v in job.settings.items()}
    digest.update(json.dumps([COMPILER_VERSION, job.kind, job.name, job.output, settings], sort_keys=True).encode())
    names = []
    for path in job.inputs:
        name = os.fspath(path)
        names.append(relative(name))
        digest.update(names[-1].encode() + b"\0")
        digest.update(hashes.digest(name).encode())
    return digest.hexdigest(), names


class _Relative:
    """A path inside the source root as a POSIX path relative to it (other values unchanged).

    String work only, no ``resolve()``: it ran twice per input and was three quarters of
    a no-op build (a realpath and half a dozen lstat calls each).
    """

    def __init__(self, root: str | os.PathLike[str]) -> None:
        self.cwd = os.getcwd()
        self.base = os.path.normpath(os.path.join(self.cwd, root))
        self.prefix = self.base.rstrip(os.sep) + os.sep

    def __call__(self, value: Any) -> Any:
        if not isinstance(value, str):
            return value
        path = os.path.normpath(os.path.join(self.cwd, value))
        if path == self.base:
            return "."
        if path.startswith(self.prefix):
            return path[len(self.prefix) :].replace(os.sep, "/")
        return value


# ----------------------------------------------------------------------------- one job


def bake_to_bytes(job: BuildJob) -> tuple[JobResult, bytes | None]:
    """Bake one job into pack bytes (no file is written); a failed result has no bytes."""
    started = time.perf_counter()
    baked = bake_bytes(job)
    if baked.data is None:
        seconds = time.perf_counter() - started
        return JobResult(job, "failed", error=baked.error, warnings=baked.warnings, seconds=seconds), None
    data = baked.data
    result = JobResult(
        job,
        "built",
        sha256=hashlib.sha256(data).hexdigest(),
        size=len(data),
        warnings=baked.warnings,
        seconds=time.perf_counter() - started,
        xxh3=content_hash(data),
    )
    return result, data


def write_output(result: JobResult, data: bytes, out_root: str | os.PathLike[str], durable: bool = True) -> JobResult:
    """Write a baked pack into OUT atomically (never outside it); a failed write fails the job.

    The old pack stays as it was when the write fails, and the error names the file.
    """
    from game.assets.fileio import atomic_write_bytes

    root = OutputRoot(out_root)
    try:
        target = root.writable(result.job.output)
    except BuildError as exc:
        result.status, result.error = "failed", str(exc)
        return result
    started = time.perf_counter()
    try:
        atomic_write_bytes(target, data, durable=durable)
        st = os.lstat(target)
    except OSError as exc:
        result.status, result.errno = "failed", exc.errno or 0
        result.error = f"{target}: cannot write: {exc.strerror or exc}"
        return result
    result.stat = output_stat(st)
    result.seconds += time.perf_counter() - started
    return result


def run_job(job: BuildJob, out_root: str, durable: bool = True) -> JobResult:
    """Bake one job and write its pack (runs in a worker process).

    ``durable=False``: the caller makes the pack durable itself before it records it
    (the build does, for all its packs together).
    """
    result, data = bake_to_bytes(job)
    if data is None:
        return result
    return write_output(result, data, out_root, durable=durable)


# ----------------------------------------------------------------------------- the build


def discover_jobs(src_root: str | os.PathLike[str], state: BuildState) -> list[BuildJob]:
    """``discover_all(src_root)``, with the dependency scans that ``state`` remembers.

    The scans seen are kept in ``state.scans`` for the next state file.
    """
    memo = ScanMemo(state.scans, state.trusted_before_ns)
    with remembering(memo):
        jobs = discover_all(Path(src_root))
    state.scans = memo.seen
    return jobs


def build(
    src_root: str | os.PathLike[str],
    out_root: str | os.PathLike[str],
    jobs: int = 1,
    force: bool = False,
    dry_run: bool = False,
    progress: Callable[[JobResult], None] | None = None,
    discovered: list[BuildJob] | None = None,
    state: BuildState | None = None,
    executor: Executor | None = None,
    shared_cache: BuildCache | None = None,
) -> BuildReport:
    """Build everything under ``src_root`` into ``out_root``; see the module docstring.

    ``discovered``: the jobs of ``discover_jobs(src_root, state)`` when the caller has
    them already (the CLI counts them for its progress bar), so a build discovers once;
    ``state``: the :func:`load_state` they were discovered with. ``executor``: who bakes
    (default: ``LocalExecutor(jobs)``). ``shared_cache``: a cache to read before baking
    and fill after (``--force`` bakes anyway, and refreshes the entries).
    """
    started = time.perf_counter()
    src_root, out_root = Path(src_root), Path(out_root)
    if not src_root.is_dir():
        raise SourceError(src_root, None, "source folder does not exist")
    root = OutputRoot(out_root)
    plan = _Plan(src_root, root, executor or LocalExecutor(jobs), shared_cache, force, dry_run, progress)
    if dry_run:
        return _build_locked(plan, discovered, state, started)
    with root.locked():
        return _build_locked(plan, discovered, state, started)


@dataclass
class _Plan:
    """What a build was asked to do, and by whom."""

    src_root: Path
    root: OutputRoot
    executor: Executor
    shared_cache: BuildCache | None
    force: bool
    dry_run: bool
    progress: Callable[[JobResult], None] | None


def _build_locked(
    plan: _Plan, discovered: list[BuildJob] | None, state: BuildState | None, started: float
) -> BuildReport:
    src_root, root, dry_run = plan.src_root, plan.root, plan.dry_run
    out_root = root.path
    if state is None:
        state = load_state(out_root, COMPILER_VERSION)
    notes = [f"{state.problem}; rebuilding everything, removing nothing"] if state.problem else []
    all_jobs = discover_jobs(src_root, state) if discovered is None else discovered
    hashes = FileHashes(state.files, state.trusted_before_ns)
    previous = state.outputs
    if not dry_run:
        leftovers = root.remove_stale_temporaries([*previous, *(j.output for j in all_jobs), MANIFEST_NAME, CACHE_NAME])
        if leftovers:
            notes.append(f"{out_root}: removed {len(leftovers)} temporary file(s) a stopped build left")

    input_names: dict[str, list[str]] = {}
    results, todo, outputs = _check_up_to_date(
        all_jobs, src_root, out_root, hashes, previous, state, plan.force, dry_run, input_names
    )
    keys = {job.output: key for job, key in todo}
    cached: list[JobResult] = []
    if plan.shared_cache is not None and todo:
        todo = _from_cache(todo, plan, cached)
    executed = plan.executor.bake([job for job, _ in todo], src_root, out_root, plan.progress)
    if plan.shared_cache is not None:
        for result in executed:
            if result.status == "built":
                job = result.job
                plan.shared_cache.store(
                    job, keys[job.output], out_root / job.output, result.sha256, result.warnings, src_root
                )
    executed = cached + executed
    results += executed
    problems: list[str] = []
    removed: list[str] = []
    if not dry_run:
        for result in executed:
            if result.status in ("built", "from-cache"):
                outputs[result.job.output] = _output_entry(result, keys[result.job.output])
            elif result.job.output in previous:  # keep the old pack ours (for stale removal) but never fresh
                outputs[result.job.output] = {**previous[result.job.output], "key": ""}
        removed, kept = _remove_stale(root, previous, {job.output for job in all_jobs})
        notes += kept
        problems += _disk_full_summary(executed, out_root)
        problems += _write_state(out_root, outputs, hashes, input_names, state)
    results.sort(key=lambda r: r.job.output)
    return BuildReport(results, time.perf_counter() - started, removed, notes, problems)


def _from_cache(todo: list[tuple[BuildJob, str]], plan: _Plan, cached: list[JobResult]) -> list[tuple[BuildJob, str]]:
    """Copy the jobs the cache holds (verified) into OUT, their results into ``cached``;
    returns the jobs that still have to be baked."""
    assert plan.shared_cache is not None
    found = set()
    for job, hit in plan.shared_cache.restore(todo, plan.src_root, plan.root.path, read=not plan.force):
        result = JobResult(
            job, "from-cache", sha256=hit.sha256, size=hit.size, warnings=hit.warnings, xxh3=hit.xxh3, stat=hit.stat
        )
        cached.append(result)
        found.add(job.output)
        if plan.progress:
            plan.progress(result)
    return [(job, key) for job, key in todo if job.output not in found]


class Executor(Protocol):
    """Who bakes a build's jobs: each result comes back (to ``progress`` too) once its pack
    is in OUT, written by :func:`write_output` (inside OUT only, with its stat and hash)."""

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


def _check_up_to_date(
    all_jobs: list[BuildJob],
    src_root: Path,
    out_root: Path,
    hashes: FileHashes,
    previous: dict[str, dict[str, Any]],
    state: BuildState,
    force: bool,
    dry_run: bool,
    input_names: dict[str, list[str]],
) -> tuple[list[JobResult], list[tuple[BuildJob, str]], dict[str, dict[str, Any]]]:
    """(results of the up-to-date and would-build jobs, the jobs to bake with their keys,
    the state entries of the outputs that are kept); each job's input names (relative to
    the source root) go into ``input_names``."""
    results: list[JobResult] = []
    todo: list[tuple[BuildJob, str]] = []
    outputs: dict[str, dict[str, Any]] = {}
    relative = _Relative(src_root)
    for job in all_jobs:
        key, names = _key_and_names(job, relative, hashes)
        input_names[job.output] = names
        before = previous.get(job.output)
        fresh = False
        if not force and before is not None and before.get("key") == key:
            fresh, now = output_is_intact(out_root / job.output, before, state.trusted_before_ns)
            if fresh and now != before.get("stat"):
                before = {**before, "stat": now}  # touched, not changed: remember the new stat
        if fresh and before is not None:  # fresh implies before; said again for the type checker
            outputs[job.output] = before
            results.append(JobResult(job, "up-to-date", sha256=before["sha256"], size=before["size"]))
        elif dry_run:
            results.append(JobResult(job, "would-build"))
        else:
            todo.append((job, key))
    return results, todo, outputs


def _output_entry(result: JobResult, key: str) -> dict[str, Any]:
    return {
        "key": key,
        "sha256": result.sha256,
        "size": result.size,
        "kind": result.job.kind,
        "xxh3": result.xxh3,
        "stat": result.stat,
    }


def _bake_all(
    todo: list[BuildJob], out_root: Path, jobs: int, progress: Callable[[JobResult], None] | None
) -> list[JobResult]:
    """Bake and write every job; packs are made durable in the background as they arrive.

    After a write fails for lack of space, the jobs not yet started are not tried
    ("skipped"): each would fail the same way.
    """
    if not todo:
        return []
    out: list[JobResult] = []
    syncer = Syncer()
    disk_full = False

    def arrived(result: JobResult) -> None:
        nonlocal disk_full
        if result.status == "built":
            syncer.add(out_root / result.job.output)
        elif result.errno in DISK_FULL:
            disk_full = True
        out.append(result)
        if progress:
            progress(result)

    def skipped(job: BuildJob) -> None:
        out.append(JobResult(job, "skipped", error=f"{out_root / job.output}: not built: the disk is full"))
        if progress:
            progress(out[-1])

    try:
        if jobs <= 1 or len(todo) == 1:
            for job in todo:
                if disk_full:
                    skipped(job)
                else:
                    arrived(run_job(job, str(out_root), durable=False))
        else:
            from concurrent.futures import ProcessPoolExecutor, as_completed  # a no-op build needs neither

            with ProcessPoolExecutor(max_workers=min(jobs, len(todo))) as pool:
                futures = {pool.submit(run_job, job, str(out_root), False): job for job in todo}
                cancelled = False
                for future in as_completed(futures):
                    if future.cancelled():
                        continue
                    try:
                        arrived(future.result())
                    except Exception as exc:  # noqa: BLE001 - a worker that died (killed, out of memory)
                        job = futures[future]
                        where = job.inputs[0] if job.inputs else job.name
                        error = f"{where}: internal error: the bake process died: {exc}"
                        arrived(JobResult(job, "failed", error=error))
                    if disk_full and not cancelled:
                        cancelled = True
                        for other, job in futures.items():
                            if not other.done() and other.cancel():
                                skipped(job)
    finally:
        unsynced = syncer.finish()
    for result in out:
        failure = unsynced.get(os.fspath(out_root / result.job.output))
        if failure is not None and result.status == "built":  # written but not durable: not recorded as built
            result.status, result.errno = "failed", failure.errno or 0
            result.error = f"{out_root / result.job.output}: cannot write: {failure.strerror or failure}"
    return out


def _disk_full_summary(executed: list[JobResult], out_root: Path) -> list[str]:
    """One line saying what was built and what was not, when the disk filled up."""
    full = [r for r in executed if r.errno in DISK_FULL or r.status == "skipped"]
    if not full:
        return []
    built = sorted(r.job.output for r in executed if r.status == "built")
    missing = sorted(r.job.output for r in executed if r.status in ("failed", "skipped"))

    def listed(names: list[str]) -> str:
        return ", ".join(names[:8]) + (f" and {len(names) - 8} more" if len(names) > 8 else "")

    reason = os.strerror(next((r.errno for r in full if r.errno), errno.ENOSPC))
    return [
        f"{out_root}: {reason}: built {len(built)} ({listed(built) or 'none'}); "
        f"not built {len(missing)} ({listed(missing)}); the old packs of those are as they were"
    ]


def _remove_stale(root: OutputRoot, previous: dict[str, dict[str, Any]], live: set[str]) -> tuple[list[str], list[str]]:
    """Remove the packs the previous build made that no job makes now: only inside OUT.

    Returns (removed names, one note for each stale pack left alone and why).
    """
    removed, kept = [], []
    for stale in sorted(set(previous) - live):
        target, why = root.removable(stale)
        if target is None:
            if (root.path / stale).exists() or why.startswith("it resolves"):
                kept.append(f"{root.path / stale}: stale, not removed: {why}")
            continue
        try:
            target.unlink()
        except OSError as exc:
            kept.append(f"{target}: stale, not removed: {exc.strerror or exc}")
            continue
        removed.append(stale)
    return removed, kept


def _write_state(
    out_root: Path,
    outputs: dict[str, dict[str, Any]],
    hashes: FileHashes,
    input_names: dict[str, list[str]],
    state: BuildState,
) -> list[str]:
    """Write the manifest and the state file; a failed write is a problem line, not a crash.

    The state is written last: when it cannot be written, the old one stays, and the
    next build checks every pack it finds against it.
    """
    manifest = {
        "compiler": COMPILER_VERSION,
        "outputs": {
            name: {"sha256": info["sha256"], "size": info["size"], "kind": info["kind"], "inputs": input_names[name]}
            for name, info in sorted(outputs.items())
            if name in input_names and info.get("key")
        },
    }
    document = state_document(outputs, hashes.seen, state.scans, COMPILER_VERSION)
    problems = []
    for name, data, indent in ((MANIFEST_NAME, manifest, 1), (CACHE_NAME, document, None)):
        try:
            _write_json_if_changed(out_root / name, data, indent)
        except OSError as exc:
            problems.append(f"{out_root / name}: cannot write: {exc.strerror or exc} (the next build writes it again)")
    return problems


def _write_json_if_changed(path: Path, data: dict[str, Any], indent: int | None = 1) -> None:
    """A no-op build writes nothing: rewrite state files only when they change."""
    try:
        if json.loads(path.read_bytes()) == data:  # the C decoder: cheaper than encoding to compare
            return
    except (OSError, ValueError, RecursionError):
        pass
    separators = None if indent else (",", ":")
    text = json.dumps(data, sort_keys=True, indent=indent, separators=separators) + "\n"
    from game.assets.fileio import atomic_write_bytes

    path.parent.mkdir(parents=True, exist_ok=True)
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
