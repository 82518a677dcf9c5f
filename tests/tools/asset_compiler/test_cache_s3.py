"""The shared cache on S3: a real S3-compatible server (moto's server mode, over HTTP on
loopback) started for this module, reached through s3fs like a studio's bucket."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("s3fs")
pytest.importorskip("moto.server")

from tests.tools.asset_compiler.distributed_sources import md5_models, tree  # noqa: E402
from tools.asset_compiler import build as build_module  # noqa: E402
from tools.asset_compiler.build import build  # noqa: E402
from tools.asset_compiler.cache import LAYOUT, BuildCache  # noqa: E402

REPO = Path(__file__).resolve().parents[3]
BUCKET = "team-cache"
CREDENTIALS = {"key": "testing", "secret": "testing", "client_kwargs": {"region_name": "us-east-1"}}


@pytest.fixture(scope="module")
def s3_endpoint():
    from moto.server import ThreadedMotoServer

    server = ThreadedMotoServer(ip_address="127.0.0.1", port=0, verbose=False)
    server.start()
    host, port = server.get_host_and_port()
    endpoint = f"http://{host}:{port}"
    import boto3

    s3 = boto3.client(
        "s3",
        endpoint_url=endpoint,
        aws_access_key_id="testing",
        aws_secret_access_key="testing",
        region_name="us-east-1",
    )
    s3.create_bucket(Bucket=BUCKET)
    yield endpoint
    server.stop()


def _options(endpoint: str) -> dict:
    return {"endpoint_url": endpoint, **CREDENTIALS}


def test_a_cache_on_s3_serves_a_fresh_checkout(s3_endpoint: str, tmp_path: Path, monkeypatch) -> None:
    url = f"s3://{BUCKET}/ci"
    src = md5_models(tmp_path / "src")
    first = build(src, tmp_path / "out1", shared_cache=BuildCache(url, _options(s3_endpoint)))
    assert first.count("built") == 2
    baked: list[str] = []
    real = build_module.run_job

    def counted(job, out, durable=True):
        baked.append(job.output)
        return real(job, out, durable=durable)

    monkeypatch.setattr(build_module, "run_job", counted)
    cache = BuildCache(url, _options(s3_endpoint))
    second = build(tmp_path / "src", tmp_path / "out2", shared_cache=cache)
    assert baked == [] and second.from_cache == 2 and cache.hits == 2
    assert tree(tmp_path / "out2") == tree(tmp_path / "out1")
    # a damaged object is refused, rebuilt and put back whole
    import s3fs

    fs = s3fs.S3FileSystem(endpoint_url=s3_endpoint, **CREDENTIALS)
    (entry,) = [p for p in fs.find(f"{BUCKET}/ci/{LAYOUT}") if "/model/" in p][:1]
    good = fs.cat_file(entry)
    fs.pipe_file(entry, good[: len(good) - 10])
    lines: list[str] = []
    third = build(src, tmp_path / "out3", shared_cache=BuildCache(url, _options(s3_endpoint), warn=lines.append))
    assert third.from_cache == 1 and third.count("built") == 1 and any("refused" in line for line in lines)
    assert fs.cat_file(entry) == good


def test_cache_stats_on_s3_from_the_command_line(s3_endpoint: str, tmp_path: Path) -> None:
    url = f"s3://{BUCKET}/stats"
    build(md5_models(tmp_path / "src"), tmp_path / "out", shared_cache=BuildCache(url, _options(s3_endpoint)))
    options = [f"--cache-option=endpoint_url={s3_endpoint}", "--cache-option=key=testing"]
    options += ["--cache-option=secret=testing", "--cache-option=client_kwargs.region_name=us-east-1"]
    done = subprocess.run(
        [sys.executable, "-m", "tools.asset_compiler.cli", "cache", "stats", url, "--json", *options],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    stats = json.loads(done.stdout)
    assert stats["entries"] == 2 and stats["by_kind"]["model"]["entries"] == 2 and stats["newest"] > 0
    pruned = BuildCache(url, _options(s3_endpoint)).prune(0)
    assert pruned.removed == 2 and BuildCache(url, _options(s3_endpoint)).stats().entries == 0


def test_an_unreachable_s3_cache_degrades_to_a_local_build(tmp_path: Path) -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        closed = f"http://127.0.0.1:{s.getsockname()[1]}"
    lines: list[str] = []
    cache = BuildCache(f"s3://{BUCKET}/x", _options(closed), warn=lines.append)
    started = time.monotonic()
    report = build(md5_models(tmp_path / "src"), tmp_path / "out", shared_cache=cache)
    assert report.ok and report.count("built") == 2
    assert len(lines) == 1 and "building without it" in lines[0]
    assert time.monotonic() - started < 60
