"""Remote execution: a build's bake jobs on the workers of a dask.distributed cluster.

``sweetwater-assets build SRC -o OUT --scheduler tcp://HOST:PORT`` hands each job that
is not up to date (or in the cache) to :class:`DaskExecutor`. Workers share no file
system with the client: each input's bytes go to the cluster once, as a task keyed by
their sha256 (``sweetwater-input-<sha>``), and each job is a task
(:func:`tools.asset_compiler.portable.bake_portable`) that takes those bytes and its
settings and returns the pack's bytes. Nothing in a task depends on where it runs, so
when a worker dies mid-job the scheduler runs the job (and any input it held) again on
another one, from the same arguments, and the bytes are the same. The client alone
writes OUT, atomically, as it does for a local build, after checking each result's hash
and that it came from the client's own toolchain (code and library versions).

Only this module imports dask and distributed; a local build never imports it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from distributed import Client, Future, wait
from distributed.scheduler import KilledWorker

from game.errors import SweetwaterError
from tools.asset_compiler.build import JobResult, write_output
from tools.asset_compiler.jobs import BuildJob
from tools.asset_compiler.portable import PortableJob, bake_portable, portable_job, toolchain_fingerprint, with_digests

BAKE_PREFIX = "sweetwater-bake-"
INPUT_PREFIX = "sweetwater-input-"


class SchedulerUnreachable(SweetwaterError):
    """The scheduler did not answer within the connect timeout (one line, exit 1)."""


@dataclass
class ClusterStatus:
    """Where a remote build stands: jobs done, waiting (on the scheduler or in a worker's queue),
    and running on each worker (at most its threads)."""

    total: int
    done: int
    queued: int
    running: dict[str, int]

    def line(self) -> str:
        if self.running:
            workers = ", ".join(f"{_short(w)} {n}" for w, n in sorted(self.running.items()))
        else:
            workers = "no workers"
        return f"{self.done}/{self.total} done, {self.queued} queued, running: {workers}"


def _short(address: str) -> str:
    return address.split("://", 1)[-1]


def _blob(data: bytes) -> bytes:
    """An input's bytes as a task: the scheduler keeps the task, so a lost copy is made again."""
    return data


class DaskExecutor:
    """Bakes on a dask.distributed cluster; see the module docstring.

    ``address``: the scheduler (``tcp://host:8786``), or ``client``: a connected
    :class:`distributed.Client` (tests, the bench: a LocalCluster). ``status`` is called
    about every ``poll`` seconds with a :class:`ClusterStatus`. When the cluster has no
    worker for ``no_workers_timeout`` seconds the jobs still waiting fail.
    """

    def __init__(
        self,
        address: str | None = None,
        *,
        client: Client | None = None,
        connect_timeout: float = 10.0,
        status: Callable[[ClusterStatus], None] | None = None,
        poll: float = 0.5,
        no_workers_timeout: float = 120.0,
    ) -> None:
        if (address is None) == (client is None):
            raise ValueError("give the scheduler's address or a client, not both")
        self.address = address or ""
        self.client = client
        self._own_client = client is None
        self.connect_timeout = connect_timeout
        self.status = status
        self.poll = poll
        self.no_workers_timeout = no_workers_timeout

    def __enter__(self) -> DaskExecutor:
        self.connect()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def connect(self) -> Client:
        """Connect to the scheduler once; SchedulerUnreachable (one line) when it does not answer."""
        if self.client is not None:
            return self.client
        try:
            self.client = Client(self.address, timeout=self.connect_timeout, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise SchedulerUnreachable(
                f"{self.address}: can't reach the dask scheduler ({reason}); "
                "start one (docs/distributed-builds.md) or build here with --fallback-local"
            ) from None
        return self.client

    def close(self) -> None:
        if self._own_client and self.client is not None:
            self.client.close()
            self.client = None

    def bake(
        self,
        todo: list[BuildJob],
        src_root: Path,
        out_root: Path,
        progress: Callable[[JobResult], None] | None,
    ) -> list[JobResult]:
        if not todo:
            return []
        client = self.connect()
        results: list[JobResult] = []
        blobs: dict[str, Future[bytes]] = {}
        pending: dict[Future[Any], BuildJob] = {}
        started = time.perf_counter()

        def finish(result: JobResult) -> None:
            results.append(result)
            if progress:
                progress(result)

        try:
            for job in todo:
                spec, paths = portable_job(job, Path(src_root))
                digests = []
                for path in paths:
                    try:
                        data = path.read_bytes()
                    except OSError as exc:  # gone since discovery: the local bake would say so too
                        finish(JobResult(job, "failed", error=f"{path}: cannot read: {exc.strerror or exc}"))
                        break
                    digest = hashlib.sha256(data).hexdigest()
                    digests.append(digest)
                    if digest not in blobs:
                        blobs[digest] = client.submit(_blob, data, key=f"{INPUT_PREFIX}{digest}")
                if len(digests) != len(paths):
                    continue
                spec = with_digests(spec, digests)
                future = client.submit(bake_portable, spec, *(blobs[d] for d in digests), key=_task_key(spec))
                pending[future] = job
            fingerprint = toolchain_fingerprint()
            total, last_worker_seen = len(pending), time.monotonic()
            while pending:
                try:
                    with client.as_current():  # wait() asks for the current client; ours is not the default
                        done, _ = wait(list(pending), timeout=self.poll, return_when="FIRST_COMPLETED")
                except TimeoutError:
                    done = set()
                for future in done:
                    job = pending.pop(future)
                    finish(self._collect(future, job, Path(out_root), fingerprint, started))
                    future.release()
                running = self._running(client, pending)
                if running:
                    last_worker_seen = time.monotonic()
                elif pending and time.monotonic() - last_worker_seen > self.no_workers_timeout:
                    for future, job in pending.items():
                        finish(JobResult(job, "failed", error=f"{job.output}: no dask worker took it in time"))
                        future.cancel()
                    pending.clear()
                if self.status:
                    busy = sum(running.values())
                    self.status(ClusterStatus(total, total - len(pending), max(0, len(pending) - busy), running))
        finally:
            for future in list(pending) + list(blobs.values()):
                future.release()
        return results

    @staticmethod
    def _running(client: Client, pending: dict[Future[Any], BuildJob]) -> dict[str, int]:
        """Jobs of this build running on each worker: those the scheduler handed it, up to its
        threads (the scheduler hands a worker more than it runs; the rest wait there, queued)."""
        keys = {f.key for f in pending}
        try:
            processing = client.processing()
            threads = client.nthreads()
        except Exception:  # noqa: BLE001 - progress is best effort; the results decide
            return {}
        return {
            worker: min(sum(1 for k in tasks if k in keys), int(threads.get(worker, 1)))
            for worker, tasks in processing.items()
        }

    def _collect(
        self, future: Future[Any], job: BuildJob, out_root: Path, fingerprint: str, started: float
    ) -> JobResult:
        seconds = time.perf_counter() - started
        try:
            outcome: Any = future.result()
        except KilledWorker as exc:
            return JobResult(job, "failed", error=f"{job.output}: the workers that ran it died ({exc})")
        except Exception as exc:  # noqa: BLE001 - a remote failure of any kind fails this job only
            line = f"{type(exc).__name__}: {exc}".splitlines()[0]
            return JobResult(job, "failed", error=f"{job.output}: remote bake failed: {line}", seconds=seconds)
        if outcome.fingerprint != fingerprint:
            return JobResult(
                job,
                "failed",
                error=f"{job.output}: worker on {outcome.host} runs other compiler code or library versions "
                f"(toolchain {outcome.fingerprint} here {fingerprint}); install the same version on every worker",
            )
        if outcome.data is None:
            return JobResult(job, "failed", error=outcome.error, warnings=outcome.warnings, seconds=outcome.seconds)
        if hashlib.sha256(outcome.data).hexdigest() != outcome.sha256:
            return JobResult(job, "failed", error=f"{job.output}: the pack came back damaged (sha256 mismatch)")
        from tools.asset_compiler.state import content_hash

        result = JobResult(
            job,
            "built",
            sha256=outcome.sha256,
            size=len(outcome.data),
            warnings=outcome.warnings,
            seconds=outcome.seconds,
            xxh3=content_hash(outcome.data),
        )
        return write_output(result, outcome.data, out_root)  # the client alone writes OUT, inside it only


def _task_key(spec: PortableJob) -> str:
    """A key that names the computation (its spec, inputs by hash): equal keys, equal results."""
    text = json.dumps([dataclasses.asdict(spec), toolchain_fingerprint()], sort_keys=True, default=str)
    return BAKE_PREFIX + hashlib.sha256(text.encode()).hexdigest()[:40]
