"""Texture bake: linear-light mips, normal renormalization, height maps, BCn round trips."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from game.assets.pack import encode_pack, load_pack_bytes
from game.assets.texture import TextureData, TextureLevel, decode_level, load_texture
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.jobs import BuildJob
from tools.asset_compiler.texture import bake as texture_bake
from tools.asset_compiler.texture import discover as texture_discover
from tools.asset_compiler.texture.encode import encode_level
from tools.asset_compiler.texture.mips import color_chain, decode_normals, halve, height_to_normals, normal_chain
from tools.asset_compiler.texture.settings import settings_for

REPO = Path(__file__).resolve().parents[4]


def checker(size: int = 64) -> np.ndarray:
    y, x = np.mgrid[0:size, 0:size]
    rgba = np.zeros((size, size, 4), np.uint8)
    rgba[..., 3] = 255
    rgba[(x + y) % 2 == 0, :3] = 255
    return rgba


def bake_image(tmp_path: Path, name: str, image: np.ndarray | Image.Image, **settings: object) -> tuple[dict, dict]:
    path = tmp_path / f"{name}.png"
    (image if isinstance(image, Image.Image) else Image.fromarray(image)).save(path)
    job = BuildJob("texture", name, f"textures/{name}.swpak", (path,), {**settings_for(name, {}), **settings})
    return texture_bake.bake(job, BuildWarnings())


def texture_of(meta: dict, arrays: dict) -> TextureData:
    levels = tuple(TextureLevel(w, h, arrays[f"mip.{i}"]) for i, (w, h) in enumerate(meta["levels"]))
    return TextureData(meta["name"], meta["format"], meta["srgb"], meta["usage"], levels)


def test_checkerboard_mips_stay_mid_grey_in_linear_light() -> None:
    levels = color_chain(checker(64), srgb=True)
    assert [level.shape[0] for level in levels] == [64, 32, 16, 8, 4, 2, 1]
    for level in levels[1:]:
        # linear 0.5 is sRGB 188; a naive average of stored values would give 128
        assert np.all(np.abs(level[..., :3].astype(int) - 188) <= 1)
    naive = color_chain(checker(64), srgb=False)
    assert np.all(np.abs(naive[1][..., :3].astype(int) - 128) <= 1)


def test_checkerboard_survives_the_whole_bake_in_srgb(tmp_path: Path) -> None:
    meta, arrays = bake_image(tmp_path, "check", checker(32), compression="rgba8")
    assert meta["format"] == "rgba8" and meta["srgb"] and meta["usage"] == "color"
    assert meta["levels"] == [[32, 32], [16, 16], [8, 8], [4, 4], [2, 2], [1, 1]]
    assert set(arrays) == {f"mip.{i}" for i in range(6)}
    assert abs(int(arrays["mip.5"][0, 0, 0]) - 188) <= 1


def test_odd_sizes_follow_the_gl_mip_rule_and_keep_every_texel() -> None:
    image = np.zeros((5, 3, 1), np.float32)
    image[4, 2, 0] = 15.0  # only the last texel is lit
    half = halve(image)
    assert half.shape[:2] == (2, 1)
    assert np.isclose(half.sum() * (5 * 3) / (2 * 1), 15.0, rtol=0.5)  # not dropped
    assert half[1, 0, 0] > 0
    sizes = [level.shape[:2] for level in color_chain(np.zeros((5, 12, 4), np.uint8))]
    assert sizes == [(5, 12), (2, 6), (1, 3), (1, 1)]


def test_normal_mips_are_renormalized_per_level() -> None:
    rng = np.random.RandomState(3)
    v = rng.normal(size=(32, 32, 3))
    v[..., 2] = np.abs(v[..., 2]) + 0.2
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    rgba = np.concatenate(
        [np.rint((v * 0.5 + 0.5) * 255).astype(np.uint8), np.full((32, 32, 1), 255, np.uint8)], axis=-1
    )
    levels = normal_chain(rgba)
    for level in levels:
        length = np.linalg.norm(level[..., :3].astype(np.float64) / 127.5 - 1.0, axis=-1)
        assert np.all(np.abs(length - 1.0) < 0.02)
    # plain averaging of such divergent normals would shorten them a lot
    plain = halve(decode_normals(rgba[..., :3]))
    assert np.linalg.norm(plain, axis=-1).mean() < 0.9


def test_height_map_becomes_a_green_up_normal_map() -> None:
    x = np.tile(np.linspace(0, 1, 16, endpoint=False), (16, 1))
    # a rise of 1/16 per texel at strength 16 is a 45 degree slope
    rising_right = height_to_normals(x, strength=16.0)
    centre = rising_right[8, 8, :3].astype(float) / 127.5 - 1.0
    assert abs(centre[0] + 0.707) < 0.02 and abs(centre[1]) < 0.01 and abs(centre[2] - 0.707) < 0.02
    rising_up = height_to_normals(x.T[::-1], strength=16.0)  # higher towards row 0
    centre = rising_up[8, 8, :3].astype(float) / 127.5 - 1.0
    assert abs(centre[1] + 0.707) < 0.02 and abs(centre[0]) < 0.01


def test_height_named_texture_bakes_to_a_bc5_normal_map(tmp_path: Path) -> None:
    h = (np.sin(np.mgrid[0:64, 0:64][1] / 5.0) * 0.5 + 0.5) * 255
    meta, arrays = bake_image(tmp_path, "waves_h", Image.fromarray(h.astype(np.uint8), "L"))
    assert meta["source_kind"] == "height" and meta["usage"] == "normal"
    assert meta["format"] == "bc5" and not meta["srgb"]
    assert arrays["mip.0"].shape == (16, 16, 16)
    rgba = texture_of(meta, arrays).rgba(0)
    n = rgba[..., :3].astype(float) / 127.5 - 1.0
    assert np.all(np.abs(np.linalg.norm(n, axis=-1) - 1.0) < 0.05)  # z rebuilt on decode


@pytest.mark.parametrize("fmt,bound", [("bc1", 6.0), ("bc3", 6.0), ("bc5", 4.0)])
def test_block_compression_round_trips_within_bound(fmt: str, bound: float) -> None:
    with Image.open(REPO / "assets_src" / "textures" / "metal_plate.png") as im:
        rgba = np.asarray(im.convert("RGBA")).copy()
    rgba[..., 3] = np.linspace(0, 255, rgba.shape[1]).astype(np.uint8)[None, :]
    blocks = encode_level(rgba, fmt)
    assert blocks.shape == (64, 64, {"bc1": 8, "bc3": 16, "bc5": 16}[fmt])
    decoded = decode_level(blocks, fmt, 256, 256).astype(int)
    channels = {"bc1": slice(0, 3), "bc3": slice(0, 4), "bc5": slice(0, 2)}[fmt]
    error = np.abs(decoded[..., channels] - rgba[..., channels].astype(int))
    assert error.mean() < bound, error.mean()
    assert error.max() < 64


def test_bc1_decoder_matches_a_hand_made_block() -> None:
    # c0 = pure red (0xF800) > c1 = pure blue (0x001F): four-colour mode
    block = np.array([[[0x00, 0xF8, 0x1F, 0x00, 0b11100100, 0, 0, 0]]], np.uint8)
    texels = decode_level(block, "bc1", 4, 4)
    assert texels[0, 0].tolist() == [255, 0, 0, 255]
    assert texels[0, 1].tolist() == [0, 0, 255, 255]
    assert texels[0, 2].tolist() == [170, 0, 85, 255]
    assert texels[0, 3].tolist() == [85, 0, 170, 255]
    assert texels[1, 0].tolist() == [255, 0, 0, 255]  # indices 0 on row 1


def test_small_levels_are_padded_to_whole_blocks(tmp_path: Path) -> None:
    image = np.full((6, 10, 4), 200, np.uint8)
    image[..., 3] = 255
    meta, arrays = bake_image(tmp_path, "tiny", image)
    assert meta["format"] == "bc1"
    assert meta["levels"][0] == [10, 6]
    assert arrays["mip.0"].shape == (2, 3, 8)
    assert arrays[f"mip.{len(meta['levels']) - 1}"].shape == (1, 1, 8)
    level = texture_of(meta, arrays).rgba(0)
    assert level.shape == (6, 10, 4) and np.all(np.abs(level[..., :3].astype(int) - 200) <= 8)  # one 565 step


def test_alpha_picks_bc3_and_max_size_drops_top_levels(tmp_path: Path) -> None:
    image = np.full((128, 128, 4), 90, np.uint8)
    image[:, :64, 3] = 0
    meta, arrays = bake_image(tmp_path, "cutout", image, max_size=32)
    assert meta["format"] == "bc3" and not meta["opaque"]
    assert meta["levels"][0] == [32, 32] and len(meta["levels"]) == 6


def test_bake_is_deterministic(tmp_path: Path) -> None:
    first = encode_pack(*bake_image(tmp_path, "a", checker(64)))
    second = encode_pack(*bake_image(tmp_path, "a", checker(64)))
    assert first == second
    pack = load_pack_bytes(first)
    assert pack.meta["kind"] == "texture"


def test_settings_file_errors_are_one_line(tmp_path: Path) -> None:
    root = tmp_path / "src"
    (root / "textures").mkdir(parents=True)
    Image.fromarray(checker(8)).save(root / "textures" / "a.png")
    toml = root / "textures" / "textures.toml"
    toml.write_text('[a]\ncompression = "bc9"\n')
    with pytest.raises(SourceError) as err:
        texture_discover.discover(root)
    assert str(err.value) == f"{toml}: [a] compression 'bc9': use one of auto, rgba8, bc1, bc3, bc5"
    toml.write_text("[a]\nmax_sise = 4\n")
    with pytest.raises(SourceError, match=r"unknown setting 'max_sise'"):
        texture_discover.discover(root)
    toml.write_text("[a\n")
    with pytest.raises(SourceError, match="not valid TOML"):
        texture_discover.discover(root)


def test_unreadable_image_is_a_source_error(tmp_path: Path) -> None:
    bad = tmp_path / "broken.png"
    bad.write_bytes(b"not a png")
    job = BuildJob("texture", "broken", "textures/broken.swpak", (bad,), settings_for("broken", {}))
    with pytest.raises(SourceError, match=r"broken.png: cannot read image"):
        texture_bake.bake(job, BuildWarnings())


def test_discover_finds_textures_and_level_images_with_their_kinds() -> None:
    jobs = {job.output: job for job in texture_discover.discover(REPO / "assets_src")}
    assert "textures/metal_plate.swpak" in jobs and "textures/metal_plate_h.swpak" in jobs
    assert jobs["textures/metal_plate.swpak"].settings["kind"] == "color"
    assert jobs["textures/metal_plate_h.swpak"].settings["kind"] == "height"
    assert jobs["textures/metal_plate_h.swpak"].settings["strength"] == 4.0  # textures.toml
    assert jobs["textures/metal_plate.swpak"].settings["max_size"] == 1024


def test_level_folder_images_take_their_kind_from_the_material(tmp_path: Path) -> None:
    import shutil

    root = tmp_path / "src"
    shutil.copytree("/work/shared/gltf_real/blender_level", root / "levels" / "blender")
    jobs = {job.output: job for job in texture_discover.discover(root)}
    assert jobs["textures/levels/blender/brick_normal.swpak"].settings["kind"] == "normal"
    assert jobs["textures/levels/blender/brick_albedo.swpak"].settings["kind"] == "color"


def test_texture_pack_loads_and_checks_shapes(tmp_path: Path) -> None:
    from game.assets.pack import PackError, write_pack

    meta, arrays = bake_image(tmp_path, "c", checker(16))
    write_pack(tmp_path / "c.swpak", meta, arrays)
    texture = load_texture(tmp_path / "c.swpak")
    assert texture.width == 16 and len(texture.levels) == 5 and texture.format == "bc1"
    arrays["mip.1"] = arrays["mip.0"]
    write_pack(tmp_path / "bad.swpak", meta, arrays)
    with pytest.raises(PackError, match="mip.1 has shape"):
        load_texture(tmp_path / "bad.swpak")


@pytest.mark.parametrize("suffix", [".tga", ".jpg"])
def test_tga_and_jpeg_sources_bake(tmp_path: Path, suffix: str) -> None:
    image = np.zeros((16, 16, 3), np.uint8)
    image[:, :8] = (200, 40, 40)
    path = tmp_path / f"red{suffix}"
    Image.fromarray(image).save(path, quality=95) if suffix == ".jpg" else Image.fromarray(image).save(path)
    job = BuildJob("texture", "red", "textures/red.swpak", (path,), settings_for("red", {}))
    meta, arrays = texture_bake.bake(job, BuildWarnings())
    assert meta["format"] == "bc1" and meta["levels"][0] == [16, 16]
    decoded = texture_of(meta, arrays).rgba(0).astype(int)
    assert np.abs(decoded[4, 2, :3] - [200, 40, 40]).max() < 16
