"""Texture packs on the GPU: compressed levels uploaded as they are match the numpy decode."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from game.assets.pack import write_pack
from game.assets.texture import load_texture, supports_compressed, upload_texture
from tools.asset_compiler.errors import BuildWarnings
from tools.asset_compiler.jobs import BuildJob
from tools.asset_compiler.texture import bake as texture_bake
from tools.asset_compiler.texture.settings import settings_for

REPO = Path(__file__).resolve().parents[4]


@pytest.fixture(scope="module")
def ctx():
    moderngl = pytest.importorskip("moderngl")
    try:
        context = moderngl.create_standalone_context(backend="egl")
    except Exception as exc:  # no EGL on this machine
        pytest.skip(f"no headless OpenGL: {exc}")
    yield context
    context.release()


def baked(tmp_path: Path, source: Path, name: str, **settings: object):
    job = BuildJob("texture", name, f"textures/{name}.swpak", (source,), {**settings_for(name, {}), **settings})
    meta, arrays = texture_bake.bake(job, BuildWarnings())
    write_pack(tmp_path / f"{name}.swpak", meta, arrays)
    return load_texture(tmp_path / f"{name}.swpak")


@pytest.mark.parametrize("fmt", ["bc1", "bc3", "bc5"])
def test_direct_upload_equals_decoded_upload(ctx, tmp_path: Path, fmt: str) -> None:
    if not supports_compressed(ctx, fmt):
        pytest.skip(f"driver lacks {fmt}")
    texture = baked(tmp_path, REPO / "assets_src" / "textures" / "crate.png", "crate", compression=fmt, kind="linear")
    direct = upload_texture(ctx, texture, compressed=True)
    decoded = upload_texture(ctx, texture, compressed=False)
    assert ctx.error == "GL_NO_ERROR"
    a = np.frombuffer(direct.read(), np.uint8).reshape(256, 256, 4).astype(int)
    b = np.frombuffer(decoded.read(level=3), np.uint8).reshape(32, 32, 4)
    c = np.frombuffer(decoded.read(), np.uint8).reshape(256, 256, 4).astype(int)
    channels = 2 if fmt == "bc5" else 3
    assert np.abs(a[..., :channels] - c[..., :channels]).max() <= 2  # driver vs numpy decoder
    assert np.array_equal(b, texture.rgba(3))  # levels are the stored ones


def test_srgb_colour_maps_get_an_srgb_format(ctx, tmp_path: Path) -> None:
    texture = baked(tmp_path, REPO / "assets_src" / "textures" / "concrete.png", "concrete")
    assert texture.srgb and texture.format == "bc1"
    tex = upload_texture(ctx, texture)
    assert tex.size == (256, 256)
    assert ctx.error == "GL_NO_ERROR"


def test_bc5_normal_maps_are_decoded_with_z_while_the_shader_reads_z(ctx, tmp_path: Path) -> None:
    texture = baked(tmp_path, REPO / "assets_src" / "textures" / "metal_plate_h.png", "metal_plate_h")
    assert texture.format == "bc5" and texture.usage == "normal"
    tex = upload_texture(ctx, texture)
    texels = np.frombuffer(tex.read(), np.uint8).reshape(256, 256, 4)
    n = texels[..., :3].astype(float) / 127.5 - 1.0
    assert np.all(np.abs(np.linalg.norm(n, axis=-1) - 1.0) < 0.05)
