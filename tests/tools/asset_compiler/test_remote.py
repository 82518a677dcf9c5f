"""Builds on a real dask.distributed cluster: a LocalCluster of two worker processes on
loopback, one for the whole module (tools/asset_compiler/remote.py)."""

from __future__ import annotations

import logging
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")

from tests.tools.asset_compiler.distributed_sources import make_sources, tree  # noqa: E402
from tests.tools.asset_compiler.model.md5_samples import ANIM, MESH  # noqa: E402
from tools.asset_compiler import jobs, remote  # noqa: E402
from tools.asset_compiler.build import build  # noqa: E402
from tools.asset_compiler.remote import ClusterStatus, DaskExecutor  # noqa: E402

REPO = Path(__file__).resolve().parents[3]
BLOCKING = "tests.tools.asset_compiler.blocking_kind"
ON_THE_CLUSTER = pytest.mark.xdist_group("dask-cluster")  # one xdist worker: the cluster starts once


@pytest.fixture(scope="module")
def cluster():
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=":0",
            silence_logs=logging.CRITICAL,
        ) as local,
        Client(local, set_as_default=False) as client,
    ):
        yield local, client


def _models(root: Path, names: tuple[str, ...] = ("alpha", "beta")) -> Path:
    for name in names:
        folder = root / "models" / name
        folder.mkdir(parents=True)
        (folder / f"{name}.md5mesh").write_text(MESH)
        (folder / "wave.md5anim").write_text(ANIM)
    return root


def _cli(*args: object) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "tools.asset_compiler.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        timeout=300,
    )


@ON_THE_CLUSTER
def test_a_remote_build_equals_a_local_one(cluster, tmp_path: Path) -> None:
    _, client = cluster
    src = make_sources(tmp_path / "src")
    local = build(src, tmp_path / "local")
    seen: list[ClusterStatus] = []
    executor = DaskExecutor(client=client, status=seen.append, poll=0.1)
    remote_report = build(src, tmp_path / "remote", executor=executor)
    assert remote_report.ok, [r.error for r in remote_report.results if r.error]
    assert remote_report.count("built") == local.count("built") == len(local.results) >= 20
    assert tree(tmp_path / "remote") == tree(tmp_path / "local")  # every pack and the manifest, byte for byte
    assert [r.warnings for r in remote_report.results] == [r.warnings for r in local.results]
    # progress: jobs done / queued / running on each of the two workers
    assert seen[-1].done == seen[-1].total == len(local.results)
    assert any(sum(s.running.values()) for s in seen)
    assert all(n <= 1 for s in seen for n in s.running.values())  # running, not handed over: one thread each
    assert all(s.queued + sum(s.running.values()) == s.total - s.done for s in seen)
    assert set().union(*(s.running for s in seen)) <= set(client.scheduler_info()["workers"])
    assert "done" in seen[0].line() and "queued" in seen[0].line()
    # and a rebuild is a no-op, without asking the cluster for anything
    again = build(src, tmp_path / "remote", executor=executor)
    assert again.count("up-to-date") == len(local.results) and again.count("built") == 0


@ON_THE_CLUSTER
def test_a_worker_killed_mid_job_has_it_rerun_elsewhere(cluster, tmp_path: Path, monkeypatch) -> None:
    _, client = cluster
    src = _models(tmp_path / "src")
    (src / "blockers").mkdir()
    (src / "blockers" / "slow.txt").write_text('{"version": 1, "emitters": [{}]}')  # its first worker dies
    rendezvous = tmp_path / "rendezvous"
    rendezvous.mkdir()
    monkeypatch.setitem(jobs.IMPORTERS, "blocking", BLOCKING)
    monkeypatch.setenv("SWEETWATER_TEST_RENDEZVOUS", str(rendezvous))
    killed: list[int] = []

    def kill_the_worker_running_it() -> None:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            started = sorted(rendezvous.glob("started-*"))
            if started:
                pid = int(started[0].read_text())
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
                break
            time.sleep(0.05)
        (rendezvous / "release").write_text("go")

    killer = threading.Thread(target=kill_the_worker_running_it)
    killer.start()
    report = build(src, tmp_path / "remote", executor=DaskExecutor(client=client, poll=0.1))
    killer.join()
    assert killed, "the blocking job never started"
    assert report.ok, [r.error for r in report.results if r.error]
    pids = {int(p.read_text()) for p in rendezvous.glob("started-*")}
    assert len(pids) >= 2 and killed[0] in pids  # it ran again, in another process
    local = build(src, tmp_path / "local")  # the release file is there: no wait
    assert local.ok
    assert tree(tmp_path / "remote") == tree(tmp_path / "local")


@ON_THE_CLUSTER
def test_bad_input_fails_as_it_does_locally(cluster, tmp_path: Path) -> None:
    _, client = cluster
    src = _models(tmp_path / "src")
    bad = src / "models" / "beta" / "beta.md5mesh"
    bad.write_text(MESH.replace("numJoints", "numJoint", 1))
    local = build(src, tmp_path / "local")
    remote_report = build(src, tmp_path / "remote", executor=DaskExecutor(client=client, poll=0.1))
    assert [(r.status, r.error) for r in remote_report.results] == [(r.status, r.error) for r in local.results]
    failed = [r.error for r in remote_report.results if r.status == "failed"]
    assert len(failed) == 1 and failed[0].startswith(f"{bad}:")  # the client's path, not the worker's
    assert tree(tmp_path / "remote") == tree(tmp_path / "local")


@ON_THE_CLUSTER
def test_a_worker_running_other_code_is_refused(cluster, tmp_path: Path, monkeypatch) -> None:
    _, client = cluster
    src = _models(tmp_path / "src", ("alpha",))
    monkeypatch.setattr(remote, "toolchain_fingerprint", lambda: "0" * 32)  # as if the client were another version
    report = build(src, tmp_path / "out", executor=DaskExecutor(client=client, poll=0.1))
    (result,) = report.results
    assert result.status == "failed" and "runs other compiler code" in result.error
    assert not (tmp_path / "out" / "models" / "alpha.swpak").exists()


@ON_THE_CLUSTER
def test_the_command_line_on_the_cluster(cluster, tmp_path: Path) -> None:
    local, _ = cluster
    src = _models(tmp_path / "src", ("alpha", "beta", "gamma"))
    done = _cli("build", src, "-o", tmp_path / "out", "--scheduler", local.scheduler_address, "-v", "--json")
    assert done.returncode == 0, done.stderr
    assert "3/3 done, 0 queued, running: " in done.stderr  # progress: done / queued / running per worker
    assert '"built": 3' in done.stdout.splitlines()[-1]
    assert (tmp_path / "out" / "models" / "gamma.swpak").is_file()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_unreachable_scheduler_is_one_line_and_exit_1(tmp_path: Path) -> None:
    src = _models(tmp_path / "src", ("alpha",))
    address = f"tcp://127.0.0.1:{_free_port()}"
    started = time.monotonic()
    failed = _cli("build", src, "-o", tmp_path / "out", "--scheduler", address, "--connect-timeout", "1")
    assert time.monotonic() - started < 60
    assert failed.returncode == 1
    lines = failed.stderr.strip().splitlines()
    assert len(lines) == 1 and address in lines[0] and "can't reach the dask scheduler" in lines[0]
    assert not (tmp_path / "out").exists()
    # only an explicit flag falls back to a local build
    fallback = _cli(
        "build", src, "-o", tmp_path / "out", "--scheduler", address, "--connect-timeout", "1", "--fallback-local"
    )
    assert fallback.returncode == 0, fallback.stderr
    assert "warning:" in fallback.stderr and "--fallback-local" in fallback.stderr
    assert (tmp_path / "out" / "models" / "alpha.swpak").is_file()


@pytest.mark.xdist_group("dask-cli")
def test_the_documented_dask_commands(tmp_path: Path) -> None:
    """docs/distributed-builds.md's `dask scheduler` and `dask worker` lines, on loopback."""
    dask = Path(sys.executable).with_name("dask")
    if not dask.is_file():
        pytest.skip("no dask command beside this Python")
    src = _models(tmp_path / "src", ("alpha", "beta", "gamma"))
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "env": env, "cwd": tmp_path}
    scheduler = subprocess.Popen(
        [dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], **quiet
    )
    worker = subprocess.Popen(
        [dask, "worker", address, "--nworkers", "2", "--nthreads", "1", "--no-dashboard"]
        + ["--local-directory", str(tmp_path / "dask-worker")],
        **quiet,
    )
    try:
        done = _cli(
            "build", src, "-o", tmp_path / "remote", "--scheduler", address, "--connect-timeout", "60", "--json"
        )
        assert done.returncode == 0, done.stderr
        assert '"built": 3' in done.stdout.splitlines()[-1]
    finally:
        for process in (worker, scheduler):
            process.terminate()
            try:
                process.wait(60)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
    assert build(src, tmp_path / "local").ok
    assert tree(tmp_path / "remote") == tree(tmp_path / "local")
