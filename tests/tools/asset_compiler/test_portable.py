"""A job baked from bytes alone (tools/asset_compiler/portable.py), as a remote worker does:
the same pack bytes, warnings and errors as the local bake, and the client's paths in them."""

from __future__ import annotations

import hashlib
import os
import pickle
from pathlib import Path

import pytest

from tests.tools.asset_compiler.distributed_sources import make_sources
from tests.tools.asset_compiler.model.md5_samples import ANIM, MESH
from tools.asset_compiler import jobs
from tools.asset_compiler.jobs import BuildJob, bake_bytes, discover_all
from tools.asset_compiler.portable import bake_portable, portable_job, toolchain_fingerprint, with_digests


def _bake_from_bytes(job: BuildJob, src_root: Path):
    spec, paths = portable_job(job, src_root)
    blobs = [p.read_bytes() for p in paths]
    spec = with_digests(spec, [hashlib.sha256(b).hexdigest() for b in blobs])
    spec = pickle.loads(pickle.dumps(spec))  # what crosses the wire
    return spec, bake_portable(spec, *blobs)


@pytest.fixture(scope="module")
def sources(tmp_path_factory) -> Path:
    return make_sources(tmp_path_factory.mktemp("portable") / "src")


def test_every_kind_bakes_the_same_bytes_from_bytes(sources: Path) -> None:
    one_of_each = {job.kind: job for job in reversed(discover_all(sources))}
    assert sorted(one_of_each) == ["level", "model", "particle", "sound", "texture"]
    for job in one_of_each.values():
        spec, result = _bake_from_bytes(job, sources)
        assert str(sources) not in repr(spec.inputs) + repr(spec.path_settings)  # no client path to open
        local = bake_bytes(job)
        assert result.data == local.data, job.output
        assert result.warnings == local.warnings and result.error == local.error == ""
        assert result.fingerprint == toolchain_fingerprint()


def test_errors_name_the_clients_paths(tmp_path: Path, monkeypatch) -> None:
    for spelled in ("relative", "absolute", "dot"):
        root = tmp_path / spelled
        folder = root / "models" / "m"
        folder.mkdir(parents=True)
        (folder / "m.md5mesh").write_text(MESH.replace("numJoints", "numJoint", 1))
        (folder / "wave.md5anim").write_text(ANIM)
        monkeypatch.chdir(tmp_path if spelled != "dot" else root)
        src = {"relative": Path(spelled), "absolute": root, "dot": Path(".")}[spelled]
        (job,) = discover_all(src)
        _, result = _bake_from_bytes(job, src)
        local = bake_bytes(job)
        assert result.data is None and result.error == local.error != ""
        assert result.error.startswith(f"{job.inputs[0]}:")


def test_an_input_beside_the_source_folder_keeps_its_place(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setitem(jobs.IMPORTERS, "blocking", "tests.tools.asset_compiler.blocking_kind")
    outside = tmp_path / "shared" / "x.txt"
    outside.parent.mkdir()
    outside.write_text('{"version": 1, "emitters": [{}]}')  # from beside the source folder
    src = tmp_path / "project" / "src"
    src.mkdir(parents=True)
    job = BuildJob("blocking", "x", "blockers/x.swpak", (src / ".." / ".." / "shared" / "x.txt",), {"rendezvous": ""})
    spec, result = _bake_from_bytes(job, src)
    assert spec.inputs == ("shared/x.txt",) and spec.src == "project/src"
    assert result.data is not None and result.data == bake_bytes(job).data


def test_damaged_input_bytes_are_refused(sources: Path) -> None:
    job = next(j for j in discover_all(sources) if j.kind == "sound")
    spec, paths = portable_job(job, sources)
    blobs = [p.read_bytes() for p in paths]
    spec = with_digests(spec, [hashlib.sha256(b).hexdigest() for b in blobs])
    with pytest.raises(ValueError, match="do not match their hash"):
        bake_portable(spec, *[b[:-1] for b in blobs])


def test_the_fingerprint_follows_the_code_that_makes_the_bytes() -> None:
    first = toolchain_fingerprint()
    assert first == toolchain_fingerprint() and len(first) == 32
    # driving code (the CLI, the build, the cache, the executor) is not part of it
    from tools.asset_compiler import portable

    assert "tools/asset_compiler/cli.py" in portable.FINGERPRINT_SKIPPED
    assert os.path.isdir(portable.REPO / "tools" / "asset_compiler")
