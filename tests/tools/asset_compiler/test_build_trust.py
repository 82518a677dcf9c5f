"""The build as a careful build engineer and a hostile mod author try it (issue 11, items 1, 2, 4-6):
it writes and removes only inside OUT, distrusts its own state file, catches packs corrupted in
place, cleans up after a killed build, and survives a full disk with the old packs valid."""

from __future__ import annotations

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from game.assets.pack import open_pack
from tests.tools.asset_compiler.model.md5_samples import ANIM, MESH
from tools.asset_compiler.build import CACHE_NAME, build

REPO = Path(__file__).resolve().parents[3]
EFFECT = {"version": 1, "name": "puff", "emitters": [{"name": "puff"}]}


def run(*args: object, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "tools.asset_compiler.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO), **(env or {})},
        timeout=300,
    )


def add_model(src: Path, name: str) -> None:
    folder = src / "models" / name
    folder.mkdir(parents=True)
    (folder / f"{name}.md5mesh").write_text(MESH)
    (folder / "wave.md5anim").write_text(ANIM)


@pytest.fixture()
def src(tmp_path: Path) -> Path:
    root = tmp_path / "src"
    for name in ("alpha", "beta"):
        add_model(root, name)
    return root


def state(out: Path) -> dict:
    return json.loads((out / CACHE_NAME).read_text())


def write_state(out: Path, data: object) -> None:
    (out / CACHE_NAME).write_text(json.dumps(data))


# ----------------------------------------------------------------------------- 1: only inside OUT


@pytest.mark.parametrize("name", ["../victim.swpak", "ABSOLUTE", "models/../../victim.swpak", "../victim"])
def test_a_state_file_naming_a_file_outside_out_deletes_nothing(src, tmp_path, name):
    out = tmp_path / "out"
    assert build(src, out).ok
    victim = tmp_path / ("victim.swpak" if name != "../victim" else "victim")
    victim.write_text("not yours")
    data = state(out)
    entry = dict(data["outputs"]["models/alpha.swpak"])
    data["outputs"][str(victim) if name == "ABSOLUTE" else name] = entry
    write_state(out, data)
    report = build(src, out)
    assert victim.read_text() == "not yours"
    assert report.ok and not report.removed
    assert any("rebuilding everything, removing nothing" in note for note in report.notes)
    assert report.count("built") == 2  # a damaged state means "rebuild"


def test_a_link_in_out_to_a_file_outside_is_never_followed_to_remove_it(src, tmp_path):
    out = tmp_path / "out"
    assert build(src, out).ok
    victim = tmp_path / "victim.swpak"
    victim.write_text("not yours")
    (out / "models" / "gone.swpak").symlink_to(victim)
    data = state(out)
    data["outputs"]["models/gone.swpak"] = dict(data["outputs"]["models/alpha.swpak"])
    write_state(out, data)  # a well-formed state: "gone" was ours and is stale now
    report = build(src, out)
    assert victim.read_text() == "not yours"
    assert "models/gone.swpak" not in report.removed
    assert any("gone.swpak: stale, not removed" in note and "outside" in note for note in report.notes)


def test_a_folder_in_out_linked_outside_is_not_written_through(src, tmp_path):
    out = tmp_path / "out"
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out.mkdir()
    (out / "models").symlink_to(elsewhere, target_is_directory=True)
    report = build(src, out)
    assert not report.ok
    assert list(elsewhere.iterdir()) == []
    errors = [r.error for r in report.results if r.status == "failed"]
    assert len(errors) == 2 and all("refusing to write outside the output folder" in e for e in errors)


@pytest.mark.parametrize(
    "damage",
    [
        b"\x00\xff garbage",
        b"[" * 10_000 + b"]" * 10_000,
        b'{"version": 2, "outputs": {"models/alpha.swpak": {"size": 1' + b"0" * 40 + b"}}}",
        b'{"version": 2, "outputs": {"models/alpha.swpak": "not an entry"}}',
        b'{"version": 2, "outputs": [], "files": {}}',
        b'{"version": 99}',
        b'{"version": 2, "files": {"x": ["1-2-3-4", "zz"]}}',
    ],
    ids=["bytes", "deep", "huge int", "wrong type", "outputs a list", "future version", "bad hash"],
)
def test_a_damaged_state_file_means_rebuild_never_delete(src, tmp_path, damage):
    out = tmp_path / "out"
    assert build(src, out).ok
    stale = out / "models" / "old.swpak"
    shutil.copyfile(out / "models" / "alpha.swpak", stale)
    (out / CACHE_NAME).write_bytes(damage)
    report = build(src, out)
    assert report.ok and report.count("built") == 2 and not report.removed
    assert stale.exists()
    assert state(out)["version"] == 2  # and the next state is good again


def test_stale_packs_of_a_good_state_are_removed(src, tmp_path):
    out = tmp_path / "out"
    assert build(src, out).ok
    shutil.rmtree(src / "models" / "beta")
    report = build(src, out)
    assert report.removed == ["models/beta.swpak"] and not (out / "models" / "beta.swpak").exists()


# ----------------------------------------------------------------------------- 2: limits


def test_an_effect_over_a_limit_is_one_line_exit_1_and_the_old_pack_stays(tmp_path):
    src = tmp_path / "src"
    (src / "particles").mkdir(parents=True)
    effect = src / "particles" / "puff.particle.json"
    effect.write_text(json.dumps(EFFECT))
    out = tmp_path / "out"
    assert run("build", src, "-o", out).returncode == 0
    good = (out / "particles" / "puff.swpak").read_bytes()
    keys = [[i / 4999, 1.0] for i in range(5000)]
    effect.write_text(json.dumps({**EFFECT, "emitters": [{"name": "puff", "over_lifetime": {"size": keys}}]}))
    result = run("build", src, "-o", out)
    assert result.returncode == 1 and "Traceback" not in result.stderr
    lines = [line for line in result.stderr.splitlines() if "puff.particle.json" in line]
    assert len(lines) == 1, result.stderr
    assert "emitters[0].over_lifetime.size: 5000 keys, over the limit of 1024" in lines[0]
    assert (out / "particles" / "puff.swpak").read_bytes() == good


def test_a_pack_over_the_readers_limit_is_refused_naming_the_source(tmp_path, monkeypatch):
    """Whatever the kind: the writer checks the container's limits, so no bad pack replaces a good one."""
    import game.assets.limits as limits

    src = tmp_path / "src"
    (src / "particles").mkdir(parents=True)
    effect = src / "particles" / "puff.particle.json"
    effect.write_text(json.dumps(EFFECT))
    out = tmp_path / "out"
    assert build(src, out).ok
    good = (out / "particles" / "puff.swpak").read_bytes()
    effect.write_text(json.dumps({**EFFECT, "name": "puff2"}))
    monkeypatch.setattr(limits, "MAX_META_BYTES", 500)  # the reader would refuse it: so must the writer
    report = build(src, out)
    (failed,) = [r for r in report.results if r.status == "failed"]
    assert failed.error.startswith(f"{effect}: cannot be packed: metadata is ")
    assert "over the limit of 500 bytes" in failed.error
    assert (out / "particles" / "puff.swpak").read_bytes() == good


# ----------------------------------------------------------------------------- 4: content hashes


def test_a_pack_corrupted_in_place_at_the_same_size_is_rebuilt_without_force(src, tmp_path):
    out = tmp_path / "out"
    assert build(src, out).ok
    pack = out / "models" / "alpha.swpak"
    good = pack.read_bytes()
    st = pack.stat()
    with open(pack, "r+b") as handle:  # in place: same inode, same size
        handle.seek(len(good) // 2)
        handle.write(bytes([good[len(good) // 2] ^ 0xFF]))
    os.utime(pack, ns=(st.st_atime_ns, st.st_mtime_ns))  # even with its time put back
    report = build(src, out)
    assert report.count("built") == 1 and report.count("up-to-date") == 1
    assert pack.read_bytes() == good
    open_pack(pack).close()


def test_a_touched_pack_is_checked_by_content_and_kept(src, tmp_path):
    out = tmp_path / "out"
    assert build(src, out).ok
    os.utime(out / "models" / "alpha.swpak")
    assert build(src, out).count("up-to-date") == 2


def test_a_source_rewritten_at_the_same_size_and_time_is_rebuilt(src, tmp_path):
    """The content hash is the truth: (size, mtime) alone would call it unchanged."""
    out = tmp_path / "out"
    assert build(src, out).ok
    anim = src / "models" / "alpha" / "wave.md5anim"
    st = anim.stat()
    changed = ANIM.replace("frameRate 24", "frameRate 30")
    assert len(changed) == len(ANIM)
    anim.write_text(changed)
    os.utime(anim, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert build(src, out).count("built") == 1


def test_an_unchanged_input_is_not_read_again(src, tmp_path, monkeypatch):
    import tools.asset_compiler.state as state_module

    out = tmp_path / "out"
    assert build(src, out).ok
    state_file = out / CACHE_NAME
    later = time.time_ns() + 10 * state_module.RACY_NS  # as if the build had recorded them well after they changed
    os.utime(state_file, ns=(later, later))
    read: list[str] = []
    real = state_module.hash_file
    monkeypatch.setattr(state_module, "hash_file", lambda path, digest: read.append(str(path)) or real(path, digest))
    report = build(src, out)
    assert report.count("up-to-date") == 2 and read == []


# ----------------------------------------------------------------------------- 5: killed builds


def test_temporaries_of_a_killed_build_are_removed_and_nothing_else(src, tmp_path):
    out = tmp_path / "out"
    assert build(src, out).ok
    (src / "models" / "alpha" / "wave.md5anim").write_text(ANIM.replace("frameRate 24", "frameRate 30"))
    code = (
        "import os, signal, sys\n"
        "from game.assets import fileio\n"
        "def killed(*args): os.kill(os.getpid(), signal.SIGKILL)\n"
        "fileio.os.replace = killed\n"  # kill -9 between writing the temporary and renaming it
        "from tools.asset_compiler.cli import main\n"
        "main(sys.argv[1:])\n"
    )
    killed = subprocess.run(
        [sys.executable, "-c", code, "build", str(src), "-o", str(out)],
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        capture_output=True,
        timeout=300,
    )
    assert killed.returncode == -signal.SIGKILL
    left = sorted(p.name for p in (out / "models").iterdir() if p.name.endswith(".tmp"))
    assert len(left) == 1 and left[0].startswith(".alpha.swpak.")
    # beside it, files that look alike but are not the build's own
    others = [
        out / "models" / ".stranger.swpak.abcd1234.tmp",  # not a pack this build writes
        out / "models" / "notes.tmp",
        out / "keep.txt",
        out / ".manifest.json.tmp",
    ]
    for path in others:
        path.write_text("mine")
    (out / "models" / ".beta.swpak.dir12345.tmp").mkdir()  # a folder, not a file
    (out / ".manifest.json.x1y2z3w4.tmp").write_text("left by a killed build")
    report = build(src, out)
    assert report.ok and report.count("built") == 1
    assert not [p for p in (out / "models").iterdir() if p.name.startswith(".alpha.swpak.")]
    assert not (out / ".manifest.json.x1y2z3w4.tmp").exists()
    assert all(path.read_text() == "mine" for path in others)
    assert (out / "models" / ".beta.swpak.dir12345.tmp").is_dir()
    assert any("removed 2 temporary file(s)" in note for note in report.notes)


def test_a_second_build_of_the_same_folder_is_refused_while_one_runs(src, tmp_path, monkeypatch):
    import tools.asset_compiler.build as build_module
    from tools.asset_compiler.errors import BuildError

    out = tmp_path / "out"
    inside = threading.Event()
    release = threading.Event()
    real = build_module.run_job

    def slow(job, out_root, durable=True):
        inside.set()
        release.wait(30)
        return real(job, out_root, durable)

    monkeypatch.setattr(build_module, "run_job", slow)
    first = threading.Thread(target=build, args=(src, out))
    first.start()
    assert inside.wait(30)
    try:
        with pytest.raises(BuildError, match="another build is writing this folder"):
            build(src, out)
    finally:
        release.set()
        first.join()


# ----------------------------------------------------------------------------- 6: full disk


def _fill_disk_after(monkeypatch, good_writes: int) -> None:
    """atomic_write_bytes of packs fails with ENOSPC after ``good_writes`` packs."""
    import game.assets.fileio as fileio

    real = fileio.atomic_write_bytes
    count = {"packs": 0}

    def write(path, data, durable=True):
        if str(path).endswith(".swpak"):
            count["packs"] += 1
            if count["packs"] > good_writes:
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        return real(path, data, durable)

    monkeypatch.setattr(fileio, "atomic_write_bytes", write)


def test_a_full_disk_names_the_file_says_what_was_built_and_keeps_old_packs(src, tmp_path, monkeypatch):
    add_model(src, "gamma")
    out = tmp_path / "out"
    assert build(src, out).ok
    old = {name: (out / "models" / f"{name}.swpak").read_bytes() for name in ("alpha", "beta", "gamma")}
    for name in ("alpha", "beta", "gamma"):
        (src / "models" / name / "wave.md5anim").write_text(ANIM.replace("frameRate 24", "frameRate 30"))
    _fill_disk_after(monkeypatch, good_writes=1)
    report = build(src, out)
    assert not report.ok
    status = {r.job.output: r.status for r in report.results}
    assert status == {"models/alpha.swpak": "built", "models/beta.swpak": "failed", "models/gamma.swpak": "skipped"}
    (failed,) = [r for r in report.results if r.status == "failed"]
    assert failed.error == f"{out / 'models' / 'beta.swpak'}: cannot write: No space left on device"
    (line,) = report.problems
    assert "No space left on device: built 1 (models/alpha.swpak)" in line
    assert "not built 2 (models/beta.swpak, models/gamma.swpak)" in line
    for name in ("beta", "gamma"):  # old packs stay valid, byte for byte
        assert (out / "models" / f"{name}.swpak").read_bytes() == old[name]
    assert not list(out.rglob("*.tmp"))
    monkeypatch.undo()
    again = build(src, out)
    assert again.ok and again.count("built") == 2 and again.count("up-to-date") == 1


def test_a_full_disk_from_the_command_line(src, tmp_path):
    """A real small file system: one line per failure naming the file, a summary, exit 1."""
    mount = tmp_path / "small"
    mount.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs root")
    made = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=6m", "tmpfs", str(mount)], capture_output=True)
    if made.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {made.stderr.decode().strip()}")
    try:
        soldier = REPO / "assets_src" / "models" / "soldier"
        big = tmp_path / "big"
        shutil.copytree(soldier, big / "models" / "soldier")
        out = mount / "out"
        first = run("build", big, "-o", out)
        assert first.returncode == 0, first.stderr  # one 3.7 MB pack fits in 6 MB
        good = (out / "models" / "soldier.swpak").read_bytes()
        idle = big / "models" / "soldier" / "idle.md5anim"
        idle.write_text(idle.read_text().replace("frameRate 30", "frameRate 24", 1))
        full = run("build", big, "-o", out)  # its replacement does not fit beside it
        assert full.returncode == 1 and "Traceback" not in full.stderr
        assert f"{out / 'models' / 'soldier.swpak'}: cannot write: No space left on device" in full.stderr
        assert "No space left on device: built 0 (none); not built 1 (models/soldier.swpak)" in full.stderr
        assert (out / "models" / "soldier.swpak").read_bytes() == good
        open_pack(out / "models" / "soldier.swpak").close()
        assert not list(out.rglob("*.tmp"))
    finally:
        subprocess.run(["umount", str(mount)], capture_output=True)


# ----------------------------------------------------------------------------- build --json


def test_build_json_is_the_last_line_of_stdout(src, tmp_path):
    out = tmp_path / "out"
    result = run("build", src, "-o", out, "--json")
    assert result.returncode == 0, result.stderr
    figures = json.loads(result.stdout.strip().splitlines()[-1])
    assert figures["built"] == 2 and figures["from_cache"] == 0 and figures["up_to_date"] == 0
    assert figures["failed"] == 0 and isinstance(figures["seconds"], float)
    (src / "models" / "beta" / "beta.md5mesh").write_text(MESH.replace("tri 0 0 1 2", "tri 0 0 1 9"))
    result = run("build", src, "-o", out, "--json")
    assert result.returncode == 1
    figures = json.loads(result.stdout.strip().splitlines()[-1])
    assert (figures["built"], figures["up_to_date"], figures["failed"]) == (0, 1, 1) and not figures["ok"]
