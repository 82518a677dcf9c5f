"""The shared build cache on a folder (tools/asset_compiler/cache.py): hits, verification,
concurrent writers, an unreachable cache, stats and prune."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import pytest

pytest.importorskip("fsspec")

from tests.tools.asset_compiler.distributed_sources import md5_models, tree  # noqa: E402
from tests.tools.asset_compiler.model.md5_samples import ANIM  # noqa: E402
from tools.asset_compiler import build as build_module  # noqa: E402
from tools.asset_compiler.build import build  # noqa: E402
from tools.asset_compiler.cache import (  # noqa: E402
    LAYOUT,
    BuildCache,
    cache_key,
    decode_entry,
    encode_entry,
    parse_byte_size,
    parse_storage_options,
)
from tools.asset_compiler.jobs import BuildJob  # noqa: E402

REPO = Path(__file__).resolve().parents[3]
NAMES = ("alpha", "beta", "gamma")


def _sources(root: Path, names: tuple[str, ...] = NAMES) -> Path:
    md5_models(root, names)
    wav = REPO / "assets_src" / "sounds" / "jump.wav"
    (root / "sounds").mkdir()
    shutil.copy2(wav, root / "sounds" / wav.name)
    return root


def _entries(cache_dir: Path) -> list[Path]:
    return sorted(p for p in (cache_dir / LAYOUT).rglob("*") if p.is_file())


def _cache(url: Path | str, lines: list[str] | None = None) -> BuildCache:
    return BuildCache(str(url), warn=(lines.append if lines is not None else lambda line: None))


def _bake_counter(monkeypatch) -> list[str]:
    """Count the bakes a build runs (jobs=1 bakes in this process)."""
    baked: list[str] = []
    real = build_module.run_job

    def counted(job, out, durable=True):
        baked.append(job.output)
        return real(job, out, durable=durable)

    monkeypatch.setattr(build_module, "run_job", counted)
    return baked


def test_two_output_folders_sharing_a_cache_the_second_bakes_nothing(tmp_path: Path, monkeypatch) -> None:
    src, shared = _sources(tmp_path / "src"), tmp_path / "shared-cache"
    baked = _bake_counter(monkeypatch)
    first = build(src, tmp_path / "out1", shared_cache=_cache(shared))
    assert first.count("built") == 4 and first.from_cache == 0 and len(baked) == 4
    assert len(_entries(shared)) == 4
    baked.clear()
    second = build(src, tmp_path / "out2", shared_cache=_cache(shared))
    assert baked == [] and second.count("built") == 0 and second.from_cache == 4
    assert tree(tmp_path / "out2") == tree(tmp_path / "out1")
    assert second.as_json()["from_cache"] == 4 and "4 from cache" in second.summary()
    again = build(src, tmp_path / "out2", shared_cache=_cache(shared))  # restored packs are recorded as built ones
    assert baked == [] and again.count("up-to-date") == 4 and again.from_cache == 0
    # a fresh checkout somewhere else: other absolute paths, the same keys
    checkout = tmp_path / "elsewhere" / "checkout" / "assets_src"
    shutil.copytree(src, checkout)
    third = build(checkout, tmp_path / "out3", shared_cache=_cache(f"file://{shared}"))
    assert baked == [] and third.from_cache == 4
    assert tree(tmp_path / "out3") == tree(tmp_path / "out1")
    # the next build of a folder the cache filled is up to date: it asks the cache for nothing
    again = _cache(shared)
    fourth = build(src, tmp_path / "out2", shared_cache=again)
    assert fourth.count("up-to-date") == 4 and again.hits == again.misses == 0


def test_a_changed_source_misses_and_only_it_is_baked(tmp_path: Path, monkeypatch) -> None:
    src, shared = _sources(tmp_path / "src"), tmp_path / "cache"
    build(src, tmp_path / "out1", shared_cache=_cache(shared))
    (src / "models" / "beta" / "wave.md5anim").write_text(ANIM.replace("frameRate 24", "frameRate 30"))
    baked = _bake_counter(monkeypatch)
    report = build(src, tmp_path / "out2", shared_cache=_cache(shared))
    assert baked == ["models/beta.swpak"] and report.from_cache == 3
    assert len(_entries(shared)) == 5


@pytest.mark.parametrize("damage", ["flip", "truncate", "header", "other-key", "empty"])
def test_a_damaged_entry_is_refused_rebuilt_and_replaced(tmp_path: Path, monkeypatch, damage: str) -> None:
    src, shared = _sources(tmp_path / "src"), tmp_path / "cache"
    build(src, tmp_path / "out1", shared_cache=_cache(shared))
    entries = {decode_entry(p.name, p.read_bytes()).sha256: p for p in _entries(shared)}
    model_entry = next(p for p in _entries(shared) if p.parent.parent.name == "model")
    good = model_entry.read_bytes()
    if damage == "flip":
        data = bytearray(good)
        data[-100] ^= 0x40
        model_entry.write_bytes(bytes(data))
    elif damage == "truncate":
        model_entry.write_bytes(good[: len(good) // 2])
    elif damage == "header":
        model_entry.write_bytes(good.replace(b'"size": ', b'"size" ', 1))
    elif damage == "other-key":
        other = next(p for p in _entries(shared) if p != model_entry)
        model_entry.write_bytes(other.read_bytes())
    else:
        model_entry.write_bytes(b"")
    lines: list[str] = []
    baked = _bake_counter(monkeypatch)
    report = build(src, tmp_path / "out2", shared_cache=_cache(shared, lines))
    assert report.ok and len(baked) == 1 and report.from_cache == 3
    assert any("refused" in line for line in lines), lines
    assert tree(tmp_path / "out2") == tree(tmp_path / "out1")  # the damaged bytes never reached OUT
    assert model_entry.read_bytes() == good  # replaced by the rebuilt entry
    assert len(entries) == 4


def test_force_bakes_and_refreshes_the_cache(tmp_path: Path, monkeypatch) -> None:
    src, shared = _sources(tmp_path / "src"), tmp_path / "cache"
    build(src, tmp_path / "out", shared_cache=_cache(shared))
    baked = _bake_counter(monkeypatch)
    report = build(src, tmp_path / "out", force=True, shared_cache=_cache(shared))
    assert len(baked) == 4 and report.count("built") == 4 and report.from_cache == 0


def test_an_unreachable_cache_warns_once_and_builds_locally(tmp_path: Path) -> None:
    src = _sources(tmp_path / "src")
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("a file where the cache's folder would be")
    lines: list[str] = []
    report = build(src, tmp_path / "out", shared_cache=_cache(blocker / "cache", lines))
    assert report.ok and report.count("built") == 4
    assert len(lines) == 1 and lines[0].startswith("warning: cache ") and "building without it" in lines[0]


def test_a_cache_that_refuses_writes_still_serves_its_hits(tmp_path: Path, monkeypatch) -> None:
    src, shared = _sources(tmp_path / "src"), tmp_path / "cache"
    build(src, tmp_path / "out1", shared_cache=_cache(shared))
    (src / "models" / "beta" / "wave.md5anim").write_text(ANIM.replace("frameRate 24", "frameRate 30"))
    lines: list[str] = []
    cache = _cache(shared, lines)
    cache.open()

    def refuse(path: str, value: bytes, **kwargs) -> None:
        raise PermissionError(13, "Permission denied", path)

    monkeypatch.setattr(cache._fs, "pipe_file", refuse)  # as with read-only credentials
    report = build(src, tmp_path / "out2", shared_cache=cache)
    assert report.ok and report.from_cache == 3 and report.count("built") == 1
    assert len(lines) == 1 and "using it read-only" in lines[0]
    assert len(_entries(shared)) == 4


def test_the_command_line_warns_and_builds_when_the_cache_is_unreachable(tmp_path: Path) -> None:
    src = _sources(tmp_path / "src", ("alpha",))
    blocker = tmp_path / "file"
    blocker.write_text("x")
    done = _cli("build", src, "-o", tmp_path / "out", "--cache", blocker / "cache", "--json")
    assert done.returncode == 0, done.stderr
    assert "building without it" in done.stderr
    assert json.loads(done.stdout.splitlines()[-1])["built"] == 2


def _job(tmp_path: Path) -> tuple[BuildJob, Path]:
    source = tmp_path / "src" / "x.txt"
    source.parent.mkdir(parents=True, exist_ok=True)
    source.write_text("x")
    return BuildJob("sound", "x", "sounds/x.swpak", (source,), {}), source


def test_concurrent_writers_never_expose_a_partial_entry(tmp_path: Path) -> None:
    job, _ = _job(tmp_path)
    shared = tmp_path / "cache"
    data = os.urandom(3 << 20)
    (tmp_path / "out.swpak").write_bytes(data)
    import hashlib

    sha = hashlib.sha256(data).hexdigest()
    writers = [_cache(shared) for _ in range(4)]
    for cache in writers:
        cache.note_inputs([(job, "k")])
    seen: list[str] = []
    stop = threading.Event()

    def read() -> None:
        path = shared / LAYOUT / "sound" / cache_key("k")[:2] / cache_key("k")
        while not stop.is_set():
            try:
                blob = path.read_bytes()
            except FileNotFoundError:
                continue
            seen.append(decode_entry(cache_key("k"), blob).sha256)  # raises on a partial entry

    def write(cache: BuildCache) -> None:
        for _ in range(10):
            assert cache.store(job, "k", tmp_path / "out.swpak", sha, [], tmp_path / "src")

    reader = threading.Thread(target=read)
    reader.start()
    threads = [threading.Thread(target=write, args=(cache,)) for cache in writers]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    stop.set()
    reader.join()
    assert seen and set(seen) == {sha}
    assert [p.name for p in _entries(shared)] == [cache_key("k")]  # no temporaries left behind


def test_an_output_whose_sources_changed_while_it_baked_is_not_cached(tmp_path: Path) -> None:
    job, source = _job(tmp_path)
    (tmp_path / "out.swpak").write_bytes(b"pack")
    import hashlib

    lines: list[str] = []
    cache = _cache(tmp_path / "cache", lines)
    cache.note_inputs([(job, "k")])
    source.write_text("changed while baking")
    sha = hashlib.sha256(b"pack").hexdigest()
    assert not cache.store(job, "k", tmp_path / "out.swpak", sha, [], tmp_path / "src")
    assert "not cached" in lines[-1] and _entries(tmp_path / "cache") == []


def test_entries_round_trip_and_name_their_key() -> None:
    entry = encode_entry("k1", "models/a.swpak", b"\x00pack\n", ["w"])
    hit = decode_entry("k1", entry)
    assert hit.data == b"\x00pack\n" and hit.warnings == ["w"]
    with pytest.raises(ValueError, match="another key"):
        decode_entry("k2", entry)


def _cli(*args: object) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "tools.asset_compiler.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        timeout=300,
    )


def test_cache_stats_and_prune_from_the_command_line(tmp_path: Path) -> None:
    src, shared = _sources(tmp_path / "src"), tmp_path / "cache"
    build(src, tmp_path / "out", shared_cache=_cache(shared))
    entries = _entries(shared)
    sizes = {p: p.stat().st_size for p in entries}
    stats = _cli("cache", "stats", shared, "--json")
    assert stats.returncode == 0, stats.stderr
    figures = json.loads(stats.stdout)
    assert figures["entries"] == 4 and figures["bytes"] == sum(sizes.values())
    assert figures["by_kind"]["model"]["entries"] == 3 and figures["by_kind"]["sound"]["entries"] == 1
    text = _cli("cache", "stats", shared)
    assert "4 entries" in text.stdout and "model" in text.stdout
    # the oldest go first: make the sound the most recently used
    for age, path in enumerate(sorted(entries, key=lambda p: p.parent.parent.name != "sound")):
        os.utime(path, (1_000_000_000 - age * 1000, 1_000_000_000 - age * 1000))
    sound = next(p for p in entries if p.parent.parent.name == "sound")
    stale_tmp = sound.with_name(sound.name + ".tmp-deadbeef")
    stale_tmp.write_bytes(b"a writer died")
    os.utime(stale_tmp, (1_000_000_000, 1_000_000_000))
    dry = _cli("cache", "prune", shared, "--max-size", str(sizes[sound]), "--dry-run")
    assert dry.returncode == 0 and "would remove 3 entries" in dry.stdout
    assert len(_entries(shared)) == 5
    pruned = _cli("cache", "prune", shared, "--max-size", str(sizes[sound]))
    assert pruned.returncode == 0, pruned.stderr
    assert "removed 3 entries" in pruned.stdout and "kept 1" in pruned.stdout and "1 stale temporaries" in pruned.stdout
    assert _entries(shared) == [sound]
    # a build still works after a prune, and refills what was removed
    assert build(src, tmp_path / "out2", shared_cache=_cache(shared)).from_cache == 1
    assert len(_entries(shared)) == 4
    bad = _cli("cache", "prune", shared, "--max-size", "lots")
    assert bad.returncode == 2 and "is not a size" in bad.stderr


def test_cache_commands_on_a_cache_that_cannot_be_opened(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    done = _cli("cache", "stats", blocker / "cache")
    assert done.returncode == 1 and len(done.stderr.strip().splitlines()) == 1
    assert "no build cache there" in done.stderr
    done = _cli("cache", "stats", "nosuchprotocol://bucket/cache")
    assert done.returncode == 1 and len(done.stderr.strip().splitlines()) == 1
    assert "can't open the cache" in done.stderr
    # a mistyped path is refused, and not made into a cache
    typo = tmp_path / "no-such-cache"
    for command in (["stats"], ["prune", "--max-size", "1G"]):
        done = _cli("cache", *command, typo)
        assert done.returncode == 1, done.stderr
        assert done.stderr.strip().endswith("no build cache there (no sweetwater-cache-v1/ folder)")
    assert not typo.exists()


def test_sizes_and_storage_options() -> None:
    assert parse_byte_size("500M") == 500 << 20 and parse_byte_size("1.5GiB") == int(1.5 * (1 << 30))
    assert parse_byte_size("10000") == 10000 and parse_byte_size("2k") == 2048
    with pytest.raises(ValueError):
        parse_byte_size("-1G")
    options = parse_storage_options(["endpoint_url=http://127.0.0.1:9000", "anon=false", "client_kwargs.region=eu"])
    assert options == {"endpoint_url": "http://127.0.0.1:9000", "anon": False, "client_kwargs": {"region": "eu"}}
    with pytest.raises(ValueError):
        parse_storage_options(["novalue"])


def test_a_local_build_imports_neither_dask_nor_fsspec(tmp_path: Path) -> None:
    src = _sources(tmp_path / "src", ("alpha",))
    heavy = ["dask", "distributed", "fsspec", "s3fs", "tools.asset_compiler.remote", "tools.asset_compiler.cache"]

    def imported_by(*args: str) -> list[str]:
        argv = ["build", str(src), "-q", *args]
        code = f"import sys; from tools.asset_compiler.cli import main; assert main({argv!r}) == 0; "
        code += f"print([m for m in {heavy!r} if m in sys.modules])"
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)
        assert done.returncode == 0, done.stderr
        return eval(done.stdout.strip().splitlines()[-1])

    assert imported_by("-o", str(tmp_path / "out"), "-j", "2") == []
    # a cache needs fsspec, never dask
    cached = imported_by("-o", str(tmp_path / "out2"), "--cache", str(tmp_path / "cache"))
    assert "fsspec" in cached and "dask" not in cached and "distributed" not in cached
