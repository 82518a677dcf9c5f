"""Build benchmarks (issue 14, "Builds"): whole processes, timed as a user waits for them.

Every figure is one ``sweetwater-assets build`` process, started fresh and reaped with
``os.wait4``, so its start-up, its imports and its worker processes are all counted:
wall seconds, CPU seconds (user + system of it and its workers) and peak RSS (the
largest single process). The baseline measured in the same run is the interpreter's
own floor, ``python -c "import click"``; the machine's load average is printed beside,
since on a shared machine wall time is CPU time stretched by whatever else runs.

- the no-op rebuild of assets_src/ (target <= 0.3 s)
- a small glTF level (one box) baked from scratch (target <= 0.5 s)
- for N copies of the soldier model (1, 10, 100, 300; ``SWEETWATER_BENCH_BUILD_MODELS``
  changes the list): the full build with -j 2 (wall <= 0.6 x CPU), the no-op rebuild
  (target <= 0.5 s at 300) and the one-touch rebuild (one animation changed)

The full build's wall / CPU is also given over that of two processes that only compute,
measured beside it: on a machine shared with other work, wall time stretches for both,
and the ratio of the two says how well the build's workers overlap (1.0: as well as
anything can).

With ``PYTHONDONTWRITEBYTECODE`` set (as in some sandboxes) every process would compile
every module it imports; the children here keep their bytecode in a private cache
instead (``PYTHONPYCACHEPREFIX``), as an installed package does, so the figures are the
program's and not the compiler's.

    .venv/bin/python -m bench build
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / "assets_src"
SOLDIER = SRC / "models" / "soldier"
SIZES_ENV = "SWEETWATER_BENCH_BUILD_MODELS"
DEFAULT_SIZES = (1, 10, 100, 300)

# one box, one material, its buffer inline: the smallest level a designer makes
_BOX_POSITIONS = [(-1, 0, -1), (1, 0, -1), (1, 2, -1), (-1, 2, -1), (-1, 0, 1), (1, 0, 1), (1, 2, 1), (-1, 2, 1)]
_BOX_FACES = [0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4]
_BOX_FACES += [3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5]


class Process:
    """One finished whole-process run: wall and CPU seconds, peak RSS."""

    def __init__(self, wall: float, cpu: float, peak_mib: float, code: int) -> None:
        self.wall, self.cpu, self.peak_mib, self.code = wall, cpu, peak_mib, code


def _env(cache: Path) -> dict[str, str]:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    if env.pop("PYTHONDONTWRITEBYTECODE", None):
        env["PYTHONPYCACHEPREFIX"] = str(cache)
    return env


# A small process runs and reaps each measured one: a child's ru_maxrss starts from the
# memory of the process that forked it (the kernel carries the high-water mark across
# fork and exec), so a child of this benchmark process, which may hold other benchmarks'
# hundreds of MiB, would report those as its own peak.
_LAUNCHER = """
import json, os, subprocess, sys, time
started = time.perf_counter()
child = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
errors = child.stderr.read().decode(errors="replace")
_, status, usage = os.wait4(child.pid, 0)
wall = time.perf_counter() - started
cpu = usage.ru_utime + usage.ru_stime
print(json.dumps([wall, cpu, usage.ru_maxrss, os.waitstatus_to_exitcode(status), errors[-500:]]))
"""


def measure(args: list[str], env: dict[str, str]) -> Process:
    """Run ``python args...`` once; its figures from the kernel's own accounting (through
    the small launcher above, so this process's own memory is not counted)."""
    launched = subprocess.run(
        [sys.executable, "-S", "-c", _LAUNCHER, sys.executable, *args],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    wall, cpu, maxrss_kib, code, errors = json.loads(launched.stdout)
    if code != 0:
        raise RuntimeError(f"{' '.join(args)} exited {code}: {errors.strip()}")
    return Process(wall, cpu, maxrss_kib / 1024.0, code)


def median(runs: list[Process], field: str) -> float:
    return statistics.median(getattr(run, field) for run in runs)


def build_args(src: Path, out: Path, *extra: str) -> list[str]:
    return ["-m", "tools.asset_compiler.cli", "build", str(src), "-o", str(out), "-q", *extra]


def model_tree(root: Path, count: int) -> Path:
    """``count`` copies of the soldier (mesh, animations, skins) as models/soldier_NNN/."""
    for i in range(count):
        name = f"soldier_{i:03d}"
        folder = root / "models" / name
        folder.mkdir(parents=True)
        for path in SOLDIER.iterdir():
            target = path.name.replace("soldier", name) if path.suffix in (".md5mesh", ".toml") else path.name
            shutil.copyfile(path, folder / target)
    return root


def box_level(root: Path) -> Path:
    """levels/box/box.gltf: one box, a player start on it, one material, the buffer as a data: URI (about 1 KB)."""
    import base64
    import struct

    positions = b"".join(struct.pack("<3f", *p) for p in _BOX_POSITIONS)
    indices = struct.pack(f"<{len(_BOX_FACES)}H", *_BOX_FACES)
    buffer = positions + indices
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [
            {"mesh": 0, "name": "box"},
            {"name": "PlayerStart", "translation": [0, 2, 0], "extras": {"entity": "player_start"}},
        ],
        "materials": [{"name": "grey", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1]}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
        "buffers": [
            {
                "byteLength": len(buffer),
                "uri": "data:application/octet-stream;base64," + base64.b64encode(buffer).decode(),
            }
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(positions)},
            {"buffer": 0, "byteOffset": len(positions), "byteLength": len(indices)},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": [-1, 0, -1], "max": [1, 2, 1]},
            {"bufferView": 1, "componentType": 5123, "count": len(_BOX_FACES), "type": "SCALAR"},
        ],
    }
    folder = root / "levels" / "box"
    folder.mkdir(parents=True)
    (folder / "box.gltf").write_text(json.dumps(doc))
    return root


_BURN = """
import multiprocessing, sys
def burn(n):
    x = 0
    for i in range(n):
        x += i * i
    return x
if __name__ == "__main__":
    with multiprocessing.Pool(2) as pool:
        pool.map(burn, [int(sys.argv[1])] * 8)
"""


def reference_overlap(env: dict[str, str], tmp: Path) -> float:
    """wall / CPU of two processes that only compute: what -j 2 can reach on this machine now
    (0.5 on an idle two-core machine; more when other work shares the cores)."""
    script = tmp / "burn.py"
    script.write_text(_BURN)
    runs = [measure([str(script), "2000000"], env) for _ in range(3)]
    return statistics.median(run.wall / run.cpu for run in runs)


def _touch_one(src: Path, round_: int) -> None:
    """Change one animation of one model (its frame rate), alternating between two values."""
    anim = src / "models" / "soldier_000" / "idle.md5anim"
    text = anim.read_text()
    rates = ("frameRate 30", "frameRate 24")
    anim.write_text(text.replace(rates[round_ % 2], rates[(round_ + 1) % 2], 1))


def _load() -> str:
    try:
        return " ".join(f"{x:.1f}" for x in os.getloadavg())
    except OSError:
        return "?"


def run() -> dict:
    sizes = [int(n) for n in os.environ.get(SIZES_ENV, ",".join(map(str, DEFAULT_SIZES))).split(",") if n.strip()]
    figures: dict = {"load average at start (1, 5, 15 min)": _load()}
    with tempfile.TemporaryDirectory(prefix="bench_build_") as tmp:
        tmp_path = Path(tmp)
        env = _env(tmp_path / "pycache")
        measure(["-c", "import click"], env)  # writes the bytecode cache
        floor = [measure(["-c", "import click"], env) for _ in range(5)]
        figures["baseline: python start-up + click, wall s"] = round(median(floor, "wall"), 3)
        figures["baseline: python start-up + click, CPU s"] = round(median(floor, "cpu"), 3)

        out = tmp_path / "assets"
        measure(build_args(SRC, out, "-j", "2"), env)
        noop = [measure(build_args(SRC, out), env) for _ in range(7)]
        figures["assets_src no-op, wall s (target <= 0.3)"] = round(median(noop, "wall"), 3)
        figures["assets_src no-op, CPU s"] = round(median(noop, "cpu"), 3)

        level_src = box_level(tmp_path / "level_src")
        level_out = tmp_path / "level_out"
        level = [measure(build_args(level_src, level_out, "--force"), env) for _ in range(5)]
        figures["small glTF level bake, wall s (target <= 0.5)"] = round(median(level, "wall"), 3)
        figures["small glTF level bake, CPU s"] = round(median(level, "cpu"), 3)
        figures["small glTF level bake, peak MiB"] = round(median(level, "peak_mib"), 1)

        for count in sizes:
            src = model_tree(tmp_path / f"models_{count}", count)
            out = tmp_path / f"out_{count}"
            full = measure(build_args(src, out, "-j", "2"), env)
            figures[f"{count} models: full -j 2, wall s"] = round(full.wall, 2)
            figures[f"{count} models: full -j 2, CPU s"] = round(full.cpu, 2)
            figures[f"{count} models: full -j 2, wall / CPU (target <= 0.6)"] = round(full.wall / full.cpu, 3)
            reference = reference_overlap(env, tmp_path)
            figures[f"{count} models: two pure-CPU processes now, wall / CPU (the floor)"] = round(reference, 3)
            figures[f"{count} models: full -j 2 wall / CPU over that floor (target <= 1.2)"] = round(
                full.wall / full.cpu / reference, 3
            )
            figures[f"{count} models: full -j 2, peak MiB"] = round(full.peak_mib, 1)
            noop = [measure(build_args(src, out, "-j", "2"), env) for _ in range(5)]
            target = " (target <= 0.5)" if count == 300 else ""
            figures[f"{count} models: no-op, wall s{target}"] = round(median(noop, "wall"), 3)
            figures[f"{count} models: no-op, CPU s"] = round(median(noop, "cpu"), 3)
            touched = []
            for round_ in range(3):
                _touch_one(src, round_)
                touched.append(measure(build_args(src, out, "-j", "2"), env))
            figures[f"{count} models: one touched, wall s"] = round(median(touched, "wall"), 3)
            figures[f"{count} models: one touched, CPU s"] = round(median(touched, "cpu"), 3)
            figures[f"{count} models: one touched, peak MiB"] = round(median(touched, "peak_mib"), 1)
            shutil.rmtree(src)
            shutil.rmtree(out)
    figures["load average at end (1, 5, 15 min)"] = _load()
    return figures


if __name__ == "__main__":
    for key, value in run().items():
        print(f"{key:<58} {value:,.4g}" if isinstance(value, float) else f"{key:<58} {value}")
