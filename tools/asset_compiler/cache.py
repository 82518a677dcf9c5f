"""The shared build cache: each job's pack stored under its key, on any fsspec file system.

A build with ``--cache URL`` (a folder on a shared disk, ``file://``, ``s3://``, or any
fsspec protocol) looks every job that is not up to date in OUT up by its cache key
before baking, and stores what it bakes. The cache key is the build's job key (the
compiler version, the kind, name, output and settings, the inputs' names and content
hashes) joined with :func:`~tools.asset_compiler.portable.toolchain_fingerprint`, so an
entry made by other compiler code or other library versions is never found.

An entry is one object, ``<root>/sweetwater-cache-v1/<kind>/<key[:2]>/<key>``::

    SWCACHE1\\n
    {"key": ..., "output": ..., "sha256": ..., "size": ..., "xxh3_128": ..., "warnings": [...]}\\n
    <the pack's bytes>

Entries are verified before use (the magic, the key, the size and the XXH3-128 of the
pack, which checks a warm cache's gigabytes many times faster than sha256; the sha256
beside it is what the manifest records): a corrupt or truncated one is refused with a
warning, rebuilt and replaced.
Writers never expose a partial entry: object stores (S3, GCS, Azure) put an object
atomically; every other file system gets a temporary name and a rename. Entries are
deterministic, so two writers of one key write the same bytes. A cache that can't be
reached gives one warning and the build goes on without it.

``sweetwater-assets cache stats|prune`` read and trim a cache (:meth:`BuildCache.stats`,
:meth:`BuildCache.prune`). fsspec is imported only when a cache is used.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import sys
import time
import uuid
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Any

import xxhash

from game.errors import SweetwaterError
from tools.asset_compiler.jobs import BuildJob
from tools.asset_compiler.portable import toolchain_fingerprint

LAYOUT = "sweetwater-cache-v1"
MAGIC = b"SWCACHE1\n"
MAX_HEADER = 1 << 20
TEMP_MARK = ".tmp-"
STALE_TEMP_SECONDS = 3600.0  # a temporary this old belongs to a writer that died
FETCH_BATCH = 16  # entries in memory at once
FETCH_THREADS = 4  # entries read, verified and written at once
OBJECT_STORES = {"s3", "s3a", "gs", "gcs", "abfs", "abfss", "az", "adl", "oss"}  # atomic puts
SRC_TOKEN = "\0src\0"  # the source folder in stored warnings, spelled again by the reader


class CacheError(SweetwaterError):
    """The cache can't be opened or read (``cache stats|prune``: one line, exit 1)."""


def cache_key(job_key: str) -> str:
    """The name of a job's entry: its job key under this toolchain."""
    return hashlib.sha256(f"{LAYOUT}\0{job_key}\0{toolchain_fingerprint()}".encode()).hexdigest()


@dataclass
class CacheHit:
    """A verified entry: the pack's bytes (let go once written), size and the warnings its bake gave."""

    data: bytes
    sha256: str
    warnings: list[str]
    size: int = 0
    xxh3: str = ""  # the pack's content hash and its stat in OUT, as the build's state records them
    stat: str | None = None


@dataclass
class CacheStats:
    url: str
    entries: int = 0
    bytes: int = 0
    by_kind: dict[str, dict[str, int]] = field(default_factory=dict)
    oldest: float | None = None
    newest: float | None = None
    temporaries: int = 0

    def as_dict(self) -> dict[str, Any]:
        return {
            "url": self.url,
            "entries": self.entries,
            "bytes": self.bytes,
            "by_kind": self.by_kind,
            "oldest": self.oldest,
            "newest": self.newest,
            "temporaries": self.temporaries,
        }


@dataclass
class PruneReport:
    removed: int = 0
    removed_bytes: int = 0
    kept: int = 0
    kept_bytes: int = 0
    temporaries: int = 0


def encode_entry(key: str, output: str, data: bytes, warnings: list[str]) -> bytes:
    header = {
        "key": key,
        "output": output,
        "sha256": hashlib.sha256(data).hexdigest(),
        "size": len(data),
        "xxh3_128": xxhash.xxh3_128_hexdigest(data),
        "warnings": warnings,
    }
    return MAGIC + json.dumps(header, sort_keys=True).encode() + b"\n" + data


def decode_entry(key: str, blob: bytes) -> CacheHit:
    """The entry's pack, verified; ValueError says why an entry is refused."""
    if not blob.startswith(MAGIC):
        raise ValueError("not a cache entry")
    end = blob.find(b"\n", len(MAGIC), len(MAGIC) + MAX_HEADER)
    if end < 0:
        raise ValueError("no header")
    try:
        header = json.loads(blob[len(MAGIC) : end])
    except ValueError:
        raise ValueError("a damaged header") from None
    if not isinstance(header, dict) or header.get("key") != key:
        raise ValueError("filed under another key")
    data = blob[end + 1 :]
    if len(data) != header.get("size"):
        raise ValueError(f"{len(data)} bytes where {header.get('size')} were stored (truncated?)")
    if xxhash.xxh3_128_hexdigest(data) != header.get("xxh3_128"):
        raise ValueError("its bytes do not match their hash")
    sha = header.get("sha256")
    if not isinstance(sha, str) or not re.fullmatch(r"[0-9a-f]{64}", sha):
        raise ValueError("a damaged header")
    warnings = header.get("warnings", [])
    if not isinstance(warnings, list) or not all(isinstance(w, str) for w in warnings):
        raise ValueError("a damaged header")
    return CacheHit(data, sha, warnings, len(data))


def parse_byte_size(text: str) -> int:
    """``500M``, ``2G``, ``1.5GiB``, ``10000``: bytes (K, M, G, T are powers of 1024)."""
    match = re.fullmatch(r"\s*(\d+(?:\.\d+)?)\s*([kmgt]?)(?:i?b)?\s*", text, re.IGNORECASE)
    if not match:
        raise ValueError(f"{text!r} is not a size (e.g. 500M, 20G)")
    number, unit = float(match.group(1)), match.group(2).lower()
    return int(number * 1024 ** " kmgt".index(unit or " "))


def format_bytes(size: float) -> str:
    """1536 -> "1.5 KiB": sizes for people."""
    for unit in ("bytes", "KiB", "MiB", "GiB"):
        if size < 1024:
            return f"{size:.0f} {unit}" if unit == "bytes" else f"{size:.1f} {unit}"
        size /= 1024
    return f"{size:.1f} TiB"


def _stderr(line: str) -> None:
    print(line, file=sys.stderr)


class BuildCache:
    """One cache URL; see the module docstring. Never raises during a build: problems are warnings."""

    def __init__(
        self, url: str, storage_options: dict[str, Any] | None = None, warn: Callable[[str], None] | None = None
    ) -> None:
        self.url = url
        self.storage_options = dict(storage_options or {})
        self.warn = warn or _stderr
        self.warnings: list[str] = []
        self.hits = self.misses = self.rejected = self.stored = 0
        self._fs: Any = None
        self._base = ""
        self._broken = False
        self._read_only = False
        self._stats: dict[str, list[tuple[int, int] | None]] = {}

    # -- opening ---------------------------------------------------------------------------

    def _say(self, line: str) -> None:
        self.warnings.append(line)
        self.warn(line)

    def _give_up(self, exc: BaseException) -> None:
        if not self._broken:
            self._broken = True
            reason = f"{type(exc).__name__}: {exc}".strip().splitlines()[0][:300]
            self._say(f"warning: cache {self.url} can't be used ({reason}); building without it")

    def open(self, strict: bool = False) -> bool:
        """Connect once; False (after one warning) when the cache can't be reached.
        ``strict``: raise CacheError instead (the cache commands)."""
        if self._fs is not None:
            return True
        if self._broken:
            return False
        try:
            try:
                import fsspec
            except ImportError as exc:
                raise ImportError(f"{exc}: pip install 'sweetwater[distributed]'") from None
            fs, root = fsspec.core.url_to_fs(self.url, **self.storage_options)
            base = f"{root.rstrip('/')}/{LAYOUT}" if root.strip("/") else LAYOUT
            if self._object_store(fs):
                probe = fs
                if "s3" in fs.protocol and "config_kwargs" not in self.storage_options:
                    # one quick try (botocore retries a dead endpoint for ~10 s); the real work keeps its retries
                    quick = {"connect_timeout": 5, "retries": {"max_attempts": 1}}
                    probe = fsspec.filesystem("s3", skip_instance_cache=True, config_kwargs=quick, **self._s3_options())
                probe.ls(root.split("/", 1)[0])  # the bucket answers (listing one level, not the cache)
            elif strict:  # the cache commands only read: a mistyped path is not made into a cache
                if not fs.isdir(base):
                    raise CacheError(f"{self.url}: no build cache there (no {LAYOUT}/ folder)")
            else:
                fs.makedirs(base, exist_ok=True)
        except CacheError:
            raise
        except Exception as exc:  # noqa: BLE001 - any backend's error means "not reachable"
            if strict:
                raise CacheError(f"{self.url}: can't open the cache ({type(exc).__name__}: {exc})") from None
            self._give_up(exc)
            return False
        self._fs, self._base = fs, base
        return True

    def _s3_options(self) -> dict[str, Any]:
        """The storage options with those fsspec's config (FSSPEC_S3_* variables) adds, for a probe."""
        from fsspec.config import conf

        return {**conf.get("s3", {}), **self.storage_options}

    @staticmethod
    def _object_store(fs: Any) -> bool:
        protocols = fs.protocol if isinstance(fs.protocol, (tuple, list)) else (fs.protocol,)
        return bool(OBJECT_STORES.intersection(protocols))

    def _path(self, kind: str, key: str) -> str:
        return f"{self._base}/{kind}/{key[:2]}/{key}"

    # -- a build ---------------------------------------------------------------------------

    def note_inputs(self, todo: list[tuple[BuildJob, str]]) -> None:
        """Remember each job's input stats before it bakes, so :meth:`store` can refuse to
        file an output under a key whose inputs changed while it baked."""
        for job, _ in todo:
            self._stats[job.output] = _input_stats(job)

    def restore(
        self, todo: list[tuple[BuildJob, str]], src_root: Path, out_root: Path, read: bool = True
    ) -> Iterator[tuple[BuildJob, CacheHit]]:
        """Copy each job whose entry is good into OUT (atomically) and yield it, its hit's
        bytes already written and let go; the jobs not yielded still have to be baked.

        Entries are read, verified and written by a few threads, a batch at a time: the
        hashing and the I/O release the GIL, an object store's latency overlaps, and
        memory stays bounded. ``read=False`` (``--force``): only :meth:`note_inputs`.
        """
        self.note_inputs(todo)
        if not read or not todo or not self.open():
            return iter(())
        return self._restore(todo, src_root, Path(out_root))

    def _restore(
        self, todo: list[tuple[BuildJob, str]], src_root: Path, out_root: Path
    ) -> Iterator[tuple[BuildJob, CacheHit]]:
        with ThreadPoolExecutor(max_workers=FETCH_THREADS) as pool:
            for start in range(0, len(todo), FETCH_BATCH):
                batch = todo[start : start + FETCH_BATCH]
                for job, outcome in zip(
                    [job for job, _ in batch],
                    pool.map(lambda item: self._copy(item[0], item[1], out_root), batch),
                    strict=True,
                ):
                    if outcome is None:
                        self.misses += 1
                    elif isinstance(outcome, ValueError):
                        self.rejected += 1
                        self._say(f"warning: cache entry for {job.output} refused ({outcome}); baking it again")
                    elif isinstance(outcome, BaseException):  # unreachable mid-build: go on without it
                        self._give_up(outcome)
                        return
                    else:
                        self.hits += 1
                        outcome.warnings = [_spell_src(line, src_root) for line in outcome.warnings]
                        yield job, outcome

    def _copy(self, job: BuildJob, key: str, out_root: Path) -> CacheHit | BaseException | None:
        """One entry: read, verify, write into OUT (runs in a thread). None: no entry;
        ValueError: a bad one; another exception: the cache failed."""
        from game.assets.fileio import atomic_write_bytes
        from tools.asset_compiler.errors import BuildError
        from tools.asset_compiler.outroot import OutputRoot
        from tools.asset_compiler.state import content_hash, output_stat

        ckey = cache_key(key)
        path = self._path(job.kind, ckey)
        try:
            blob = self._fs.cat_file(path)
        except FileNotFoundError:
            return None
        except Exception as exc:  # noqa: BLE001 - any backend's failure
            return exc
        try:
            hit = decode_entry(ckey, blob)
        except ValueError as exc:
            return exc
        del blob
        try:
            target = OutputRoot(out_root).writable(job.output)  # inside OUT only, as every write of a build
        except BuildError:
            return None  # baked instead: its own write refuses the name, with the reason
        atomic_write_bytes(target, hit.data)  # OUT's own errors (disk full) are the build's
        hit.xxh3, hit.stat = content_hash(hit.data), output_stat(os.lstat(target))
        hit.size, hit.data = len(hit.data), b""
        self._touch(path)
        return hit

    def _touch(self, path: str) -> None:
        """A hit on a local cache is used again: prune keeps what was used last."""
        if not self._object_store(self._fs):
            with contextlib.suppress(Exception):  # a read-only shared cache still serves hits
                self._fs.touch(path, truncate=False)

    def store(
        self, job: BuildJob, key: str, output_path: Path, sha256: str, warnings: list[str], src_root: Path
    ) -> bool:
        """File a freshly built output under its key; False when it is not stored (and why is warned)."""
        if self._broken or self._read_only or not self.open():
            return False
        before = self._stats.get(job.output)
        if before is None or before != _input_stats(job):
            self._say(f"warning: {job.output}: its sources changed while it was built; not cached")
            return False
        try:
            data = output_path.read_bytes()
        except OSError:
            return False
        if hashlib.sha256(data).hexdigest() != sha256:
            return False  # changed since the build wrote it: never file bytes under a key they don't match
        ckey = cache_key(key)
        entry = encode_entry(ckey, job.output, data, [_token_src(line, src_root) for line in warnings])
        path = self._path(job.kind, ckey)
        try:
            if self._object_store(self._fs):
                self._fs.pipe_file(path, entry)  # one PUT: the object appears whole or not at all
            else:
                self._fs.makedirs(path.rsplit("/", 1)[0], exist_ok=True)
                tmp = f"{path}{TEMP_MARK}{uuid.uuid4().hex}"
                self._fs.pipe_file(tmp, entry)
                try:
                    self._fs.mv(tmp, path)
                except Exception:
                    self._fs.rm(tmp)
                    raise
        except Exception as exc:  # noqa: BLE001 - a cache we can't write to still serves what it has
            self._read_only = True
            reason = f"{type(exc).__name__}: {exc}".strip().splitlines()[0][:300]
            self._say(f"warning: can't write to cache {self.url} ({reason}); using it read-only")
            return False
        self.stored += 1
        return True

    # -- managing ----------------------------------------------------------------------------

    def _listing(self) -> list[dict[str, Any]]:
        self.open(strict=True)
        try:
            self._fs.invalidate_cache()
            found = self._fs.find(self._base, detail=True)
        except FileNotFoundError:
            return []
        except Exception as exc:  # noqa: BLE001
            raise CacheError(f"{self.url}: can't list the cache ({type(exc).__name__}: {exc})") from None
        return [dict(info, name=name) for name, info in found.items() if info.get("type", "file") == "file"]

    def stats(self) -> CacheStats:
        """Entries and bytes, by kind, and the oldest and newest write."""
        stats = CacheStats(self.url)
        for info in self._listing():
            rel = info["name"][len(self._base) :].strip("/").split("/")
            if TEMP_MARK in rel[-1]:
                stats.temporaries += 1
                continue
            size, when = int(info.get("size") or 0), _mtime(info)
            kind = rel[0] if len(rel) == 3 else "?"
            entry = stats.by_kind.setdefault(kind, {"entries": 0, "bytes": 0})
            entry["entries"] += 1
            entry["bytes"] += size
            stats.entries += 1
            stats.bytes += size
            if when is not None:
                stats.oldest = when if stats.oldest is None else min(stats.oldest, when)
                stats.newest = when if stats.newest is None else max(stats.newest, when)
        return stats

    def prune(self, max_size: int, dry_run: bool = False) -> PruneReport:
        """Remove the least recently written (local caches: used) entries until at most
        ``max_size`` bytes remain, and writers' temporaries over an hour old."""
        report = PruneReport()
        entries, now = [], time.time()
        for info in self._listing():
            when = _mtime(info) or 0.0
            if TEMP_MARK in info["name"].rsplit("/", 1)[-1]:
                if now - when > STALE_TEMP_SECONDS:
                    report.temporaries += 1
                    if not dry_run:
                        self._fs.rm(info["name"])
                continue
            entries.append((when, info["name"], int(info.get("size") or 0)))
        total = sum(size for _, _, size in entries)
        doomed = []
        for _when, name, size in sorted(entries):
            if total <= max_size:
                break
            doomed.append(name)
            total -= size
            report.removed += 1
            report.removed_bytes += size
        if doomed and not dry_run:
            self._fs.rm(doomed)
        report.kept = len(entries) - report.removed
        report.kept_bytes = total
        return report


def _input_stats(job: BuildJob) -> list[tuple[int, int] | None]:
    out: list[tuple[int, int] | None] = []
    for path in job.inputs:
        try:
            st = os.stat(path)
            out.append((st.st_size, st.st_mtime_ns))
        except OSError:
            out.append(None)
    return out


def _mtime(info: dict[str, Any]) -> float | None:
    for name in ("mtime", "LastModified", "last_modified", "updated", "created"):
        value = info.get(name)
        if isinstance(value, (int, float)):
            return float(value)
        if isinstance(value, datetime):
            return value.timestamp()
        if isinstance(value, str):
            try:
                return datetime.fromisoformat(value.replace("Z", "+00:00")).timestamp()
            except ValueError:
                continue
    return None


def _token_src(line: str, src_root: Path) -> str:
    """A warning as stored: the source folder as a token, so another checkout reads its own."""
    for spelled in sorted({str(Path(src_root).resolve()), str(src_root)}, key=len, reverse=True):
        if spelled not in (".", ""):
            line = line.replace(spelled, SRC_TOKEN)
    return line


def _spell_src(line: str, src_root: Path) -> str:
    return line.replace(SRC_TOKEN, str(src_root))


def parse_storage_options(pairs: tuple[str, ...] | list[str]) -> dict[str, Any]:
    """``KEY=VALUE`` pairs (``--cache-option``); a VALUE that parses as JSON is taken as such,
    and dotted keys nest (``client_kwargs.region_name=eu-west-1``)."""
    options: dict[str, Any] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise ValueError(f"{pair!r} is not KEY=VALUE")
        try:
            parsed: Any = json.loads(value)
        except ValueError:
            parsed = value
        target = options
        *outer, last = key.split(".")
        for part in outer:
            target = target.setdefault(part, {})
        target[last] = parsed
    return options
