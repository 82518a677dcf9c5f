"""Images from an untrusted mod (issue 11, item 13): the limits (file bytes, dimensions,
decoded bytes) are checked on the header before a pixel is decoded, Pillow's own bomb guard
is a LimitError, data: URIs are limited, and the texture bake's memory stays bounded while
its bytes stay exactly those of the whole-image chain."""

from __future__ import annotations

import json
import os
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from game.errors import LimitError
from tests.tools.asset_compiler.level.gltf_samples import quad_level
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.texture import mips
from tools.asset_compiler.texture.mips import color_chain, fit_max_size, height_to_normals, normal_chain

REPO = Path(__file__).resolve().parents[4]


def png_header_only(path: Path, width: int, height: int) -> Path:
    """A PNG that claims ``width`` x ``height`` but holds one row: Image.open reads the header only."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)
    idat = zlib.compress(b"\0" + b"\0" * 4 * min(width, 64))
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat) + chunk(b"IEND", b""))
    return path


@pytest.mark.parametrize(
    "size,needle",
    [((100_000, 100_000), "larger than 16384"), ((20_000, 100), "larger than 16384"), ((13000, 13000), "MiB")],
)
def test_a_texture_over_the_limits_is_refused_on_its_header(tmp_path: Path, size, needle: str, monkeypatch) -> None:
    from PIL import ImageFile

    from tools.asset_compiler.jobs import BuildJob
    from tools.asset_compiler.texture.bake import bake

    decoded = []
    real_load = ImageFile.ImageFile.load
    monkeypatch.setattr(ImageFile.ImageFile, "load", lambda self: decoded.append(self) or real_load(self))
    image = png_header_only(tmp_path / "huge.png", *size)
    job = BuildJob("texture", "huge", "textures/huge.swpak", (image,), {"kind": "color", "max_size": 2048})
    with pytest.raises(LimitError, match=needle) as err:
        bake(job, BuildWarnings())
    assert str(err.value).startswith(str(image)) and not decoded


def test_a_sprite_is_refused_on_its_header_before_decoding(tmp_path: Path, monkeypatch) -> None:
    from PIL import ImageFile

    from tools.asset_compiler.particle.bake import bake_file

    effect = json.loads((REPO / "assets_src/particles/sparks.particle.json").read_text())
    effect["emitters"][0].setdefault("render", {})["texture"] = "big.png"
    (tmp_path / "fx.particle.json").write_text(json.dumps(effect))
    png_header_only(tmp_path / "big.png", 5000, 5000)
    decoded = []
    real_load = ImageFile.ImageFile.load
    monkeypatch.setattr(ImageFile.ImageFile, "load", lambda self: decoded.append(self) or real_load(self))
    with pytest.raises(SourceError, match="larger than 4096"):
        bake_file(tmp_path / "fx.particle.json")
    assert not decoded


def test_pillows_decompression_bomb_is_a_limit_error_not_an_internal_error(tmp_path: Path) -> None:
    from tools.asset_compiler.texture.bake import load_rgba

    image = png_header_only(tmp_path / "bomb.png", 16000, 16000)  # 256 Mpixel: past Pillow's own guard
    with pytest.raises(LimitError):
        load_rgba(image)


def test_a_data_uri_over_the_limit_is_refused(tmp_path: Path, monkeypatch) -> None:
    from tools.asset_compiler.level import gltf_decode
    from tools.asset_compiler.level.bake import bake_file

    assert gltf_decode.MAX_DATA_URI_CHARS <= 64 << 20  # the documented limit (docs/limits.md)
    monkeypatch.setattr(gltf_decode, "MAX_DATA_URI_CHARS", 1000)
    path = quad_level().write_gltf(tmp_path / "levels" / "q" / "q.gltf", embed=True)
    doc = json.loads(path.read_text())
    doc["buffers"][0]["uri"] += "A" * 1000  # a valid prefix, then more than the limit
    path.write_text(json.dumps(doc))
    with pytest.raises(LimitError, match="data: URI is .* characters, over the limit of 1000"):
        bake_file(path, BuildWarnings())


MEASURE = """
import sys, time
from pathlib import Path
from tools.asset_compiler.errors import BuildWarnings
from tools.asset_compiler.jobs import BuildJob
from tools.asset_compiler.texture.bake import bake
job = BuildJob("texture", "big", "textures/big.swpak", (Path(sys.argv[1]),), {"kind": sys.argv[2], "max_size": 8192,
               "srgb": sys.argv[2] == "color", "strength": 2.0})
start = time.perf_counter()
meta, arrays = bake(job, BuildWarnings())
# VmHWM: this process's own peak (ru_maxrss would count the forking parent's pages too)
peak = next(int(line.split()[1]) for line in open("/proc/self/status") if line.startswith("VmHWM:"))
print(peak, time.perf_counter() - start, meta["levels"][0])
"""


@pytest.mark.skipif(not Path("/proc/self/status").is_file(), reason="reads VmHWM from /proc")
@pytest.mark.parametrize("kind", ["color"])  # "height" too: 993 MiB, but twice the time
def test_an_8192_texture_bakes_in_bounded_memory(tmp_path: Path, kind: str) -> None:
    """At most 1.5 GB peak RSS for an 8192x8192 source kept at full size (issue 11 item 13).

    The source is a pattern (quick to write and read); the bake measures its own peak RSS
    (VmHWM) in a fresh process.
    """
    y, x = np.mgrid[0:8192, 0:8192].astype(np.uint16)
    rgba = np.empty((8192, 8192, 4), np.uint8)
    rgba[..., 0] = x & 255
    rgba[..., 1] = y & 255
    rgba[..., 2] = (x ^ y) & 255
    rgba[..., 3] = 255
    del x, y
    Image.fromarray(rgba[..., 0] if kind == "height" else rgba).save(tmp_path / "big.png", compress_level=1)
    del rgba
    result = subprocess.run(
        [sys.executable, "-c", MEASURE, str(tmp_path / "big.png"), kind],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        timeout=600,
    )
    assert result.returncode == 0, result.stderr
    peak_kib, seconds, size = result.stdout.split(maxsplit=2)
    print(f"8192x8192 {kind}: peak RSS {int(peak_kib) / 1024:.0f} MiB in {float(seconds):.1f} s")
    assert size.strip() == "[8192, 8192]"
    assert int(peak_kib) * 1024 <= 1.5e9, f"peak RSS {int(peak_kib) / 1024:.0f} MiB"


# ---------------------------------------------------------------- the chain in strips


def test_a_colour_byte_survives_decoding_to_light_and_back() -> None:
    """Why a colour map's kept top level is its source bytes (StripChain keeps no float copy)."""
    values = np.arange(256, dtype=np.uint8)
    assert np.array_equal(mips._encode_srgb_bytes(mips._DECODE[values]), values)
    assert np.array_equal(mips.to_bytes(values.astype(np.float32) / 255.0), values)


def _whole_chain(path: Path, kind: str, max_size: int) -> list[np.ndarray]:
    """The chain as the bake made it before: the whole image as floats, every level, then the top ones dropped."""
    with Image.open(path) as image:
        image.load()
        if kind == "height":
            height = np.asarray(image.convert("L"), dtype=np.float32) / 255.0
            return fit_max_size(normal_chain(height_to_normals(height, 3.0)), max_size)
        rgba = np.asarray(image.convert("RGBA"), dtype=np.uint8)
    chain = normal_chain(rgba) if kind == "normal" else color_chain(rgba, srgb=kind == "color")
    return fit_max_size(chain, max_size)


@pytest.mark.parametrize("rows", [2, 6, 256])
@pytest.mark.parametrize("size", [(1, 1), (7, 1), (1, 9), (13, 9), (31, 33), (40, 21)])
def test_the_chain_in_strips_is_the_whole_image_chain_byte_for_byte(tmp_path: Path, monkeypatch, rows, size) -> None:
    from tools.asset_compiler.texture.bake import build_levels

    monkeypatch.setattr(mips, "STRIP_ROWS", rows)
    rgba = np.random.default_rng(sum(size)).integers(0, 256, (size[1], size[0], 4), dtype=np.uint8)
    Image.fromarray(rgba).save(tmp_path / "t.png")
    for kind in ("color", "linear", "normal", "height"):
        for max_size in (1, 4, 2048):
            settings = {"kind": kind, "srgb": kind == "color", "strength": 3.0}
            whole = _whole_chain(tmp_path / "t.png", kind, max_size)
            strips, _ = build_levels(tmp_path / "t.png", settings, max_size)
            assert len(whole) == len(strips)
            for a, b in zip(whole, strips, strict=True):
                assert np.array_equal(a, b), (kind, max_size)


def test_block_compression_of_strips_is_the_whole_images() -> None:
    from tools.asset_compiler.texture.encode import encode_level

    rgba = np.random.default_rng(5).integers(0, 256, (263, 37, 4), dtype=np.uint8)
    for fmt in ("bc1", "bc3", "bc5"):
        strips = [encode_level(rgba[a:b], fmt) for a, b in mips.strip_bounds(263, rows=8)]
        assert np.array_equal(np.concatenate(strips), encode_level(rgba, fmt))
