"""Distributed builds and the shared cache (issue 16), each figure beside its baseline in one run.

For 1, 10, 100 and 300 models (copies of the soldier, each its own job):

- ``local_j2``: a clean local build with ``-j 2`` (the baseline: two processes);
- ``cluster``: the same build on a 2-worker ``distributed.LocalCluster`` (two worker
  processes on loopback, started and warmed once, before the timings);
- ``overhead_ms_per_job``: (cluster - local_j2) / jobs, the scheduling and transfer cost
  the cluster adds per job (negative: the warm workers save more than it costs);
- ``cluster_idle_ms_per_job``: (slots x cluster - the workers' bake seconds) / jobs, with
  slots = min(2, jobs): the time a worker slot spends per job not baking (scheduling,
  transfers, the client writing OUT), which does not depend on the local baseline;
- ``warm_cache``: a build into an empty OUT from a folder cache holding every pack;
- ``noop``: a no-op rebuild of an up-to-date OUT, what the warm-cache build is compared to;
- ``hash_inputs``: a dry run into an empty OUT (discovery and hashing every input), the part
  of the warm-cache build that comes before copying ``warm_cache_MB`` of packs;
- ``write_floor``: writing those packs into an empty folder as a build does (atomically,
  fsync'd, four threads as the cache does), with no cache: what any build into an empty
  OUT pays; ``warm_cache_own_s`` = warm_cache - hash_inputs - write_floor is the cache's
  own cost (reading and verifying the entries).

Set ``SWEETWATER_BENCH_MODELS=1,10`` for a quicker run.

    .venv/bin/python -m bench distributed
"""

from __future__ import annotations

import hashlib
import logging
import os
import shutil
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SOLDIER = REPO / "assets_src" / "models" / "soldier"
COUNTS = (1, 10, 100, 300)


def _counts() -> tuple[int, ...]:
    text = os.environ.get("SWEETWATER_BENCH_MODELS", "")
    return tuple(int(n) for n in text.split(",") if n.strip()) if text else COUNTS


def make_models(root: Path, count: int) -> Path:
    """``count`` copies of the soldier under ``root/models`` (hard links where the disk allows)."""
    for i in range(count):
        name = f"soldier_{i:03d}"
        folder = root / "models" / name
        folder.mkdir(parents=True)
        for path in SOLDIER.iterdir():
            target = folder / (f"{name}.anim.toml" if path.name == "soldier.anim.toml" else path.name)
            try:
                os.link(path, target)
            except OSError:
                shutil.copy2(path, target)
    return root


def fill_cache(src: Path, out: Path, cache) -> None:
    """File every pack of a finished build in the cache, as a build with --cache would have."""
    from tools.asset_compiler.build import FileHashes, job_key
    from tools.asset_compiler.jobs import discover_all

    hashes = FileHashes({})
    for job in discover_all(src):
        key = job_key(job, src, hashes)
        cache.note_inputs([(job, key)])
        data = (out / job.output).read_bytes()
        assert cache.store(job, key, out / job.output, hashlib.sha256(data).hexdigest(), [], src)


def write_floor(out: Path, target: Path) -> None:
    """Write every pack of ``out`` into ``target`` as a build writes them (the cache's four threads)."""
    from concurrent.futures import ThreadPoolExecutor

    from game.assets.fileio import atomic_write_bytes

    packs = sorted(out.rglob("*.swpak"))
    with ThreadPoolExecutor(max_workers=4) as pool:
        list(pool.map(lambda p: atomic_write_bytes(target / p.relative_to(out), p.read_bytes()), packs))


def _timed(fn) -> tuple[float, object]:
    start = time.perf_counter()
    value = fn()
    return time.perf_counter() - start, value


def run() -> dict:
    from distributed import Client, LocalCluster

    from tools.asset_compiler.build import build
    from tools.asset_compiler.cache import BuildCache
    from tools.asset_compiler.remote import DaskExecutor

    figures: dict = {}
    tmp = Path(tempfile.mkdtemp(prefix="bench-distributed-"))
    try:
        started = time.perf_counter()
        with (
            LocalCluster(
                n_workers=2,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=":0",
                silence_logs=logging.CRITICAL,
            ) as cluster,
            Client(cluster, set_as_default=False) as client,
        ):
            client.run(__import__, "tools.asset_compiler.model.bake")  # warm workers, as on a farm
            figures["cluster_start_s"] = round(time.perf_counter() - started, 2)
            executor = DaskExecutor(client=client, poll=0.05)
            for count in _counts():
                root = tmp / str(count)
                src = make_models(root / "src", count)
                t_local, local = _timed(lambda src=src, root=root: build(src, root / "local", jobs=2))
                t_cluster, remote = _timed(lambda src=src, root=root: build(src, root / "cluster", executor=executor))
                assert local.ok and remote.ok and local.count("built") == remote.count("built") == count
                manifest = "manifest.json"
                assert (root / "local" / manifest).read_bytes() == (root / "cluster" / manifest).read_bytes()
                cache = BuildCache(str(root / "cache"))
                fill_cache(src, root / "local", cache)
                t_warm, warm = _timed(
                    lambda src=src, root=root: build(src, root / "warm", shared_cache=BuildCache(str(root / "cache")))
                )
                assert warm.from_cache == count and warm.count("built") == 0
                t_noop, noop = _timed(lambda src=src, root=root: build(src, root / "local"))
                assert noop.count("up-to-date") == count
                # what a build into an empty OUT pays before any pack: discovery and every input's hash
                t_hash, _ = _timed(lambda src=src, root=root: build(src, root / "dry", dry_run=True))
                t_write, _ = _timed(lambda root=root: write_floor(root / "local", root / "floor"))
                idle = min(2, count) * t_cluster - sum(r.seconds for r in remote.results)  # slot-seconds
                figures[f"{count}_models_local_j2_s"] = round(t_local, 3)
                figures[f"{count}_models_cluster_s"] = round(t_cluster, 3)
                figures[f"{count}_models_overhead_ms_per_job"] = round(1000 * (t_cluster - t_local) / count, 1)
                figures[f"{count}_models_cluster_idle_ms_per_job"] = round(1000 * idle / count, 1)
                figures[f"{count}_models_warm_cache_s"] = round(t_warm, 3)
                figures[f"{count}_models_noop_s"] = round(t_noop, 3)
                figures[f"{count}_models_hash_inputs_s"] = round(t_hash, 3)
                figures[f"{count}_models_write_floor_s"] = round(t_write, 3)
                figures[f"{count}_models_warm_cache_own_s"] = round(t_warm - t_hash - t_write, 3)
                figures[f"{count}_models_warm_cache_MB"] = round(sum(r.size for r in warm.results) / 1e6, 1)
                figures[f"{count}_models_warm_cache_vs_noop"] = round(t_warm / t_noop, 2)
                shutil.rmtree(root, ignore_errors=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return figures
