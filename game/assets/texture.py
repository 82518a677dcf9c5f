"""Texture packs (``kind: "texture"``): the format (writer and reader), BCn decoding, OpenGL upload.

A texture pack stores every mip level as a section ``mip.0`` ... ``mip.N``: RGBA8
levels as (h, w, 4) u1, block-compressed levels as (blocks_y, blocks_x,
bytes_per_block) u1; the metadata gives each level's true [w, h]. Rows run top to
bottom as in the source image, matching glTF's UV origin (top-left), so level data
uploads as is. The compiler's texture bake encodes the levels and lays them out with
:func:`texture_pack`; :func:`load_texture` reads them back, every shape checked.

Compressed levels go to the GPU unchanged when the driver has S3TC/RGTC (Mesa's
llvmpipe does); otherwise they are decoded here once, with a log line saying so.
BC5 normal maps hold only x and y: shaders rebuild z = sqrt(1 - x^2 - y^2) (the
decoded fallback fills blue with that z, so either path gives the same normal).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from game.assets.pack import Pack, PackError, open_pack

log = logging.getLogger(__name__)

KIND = "texture"
BLOCK_BYTES = {"bc1": 8, "bc3": 16, "bc5": 16}
FORMATS = ("rgba8", "bc1", "bc3", "bc5")


def mip_section(level: int) -> str:
    """The section of mip level ``level`` (0: the largest)."""
    return f"mip.{level}"


# OpenGL enums (EXT_texture_compression_s3tc, EXT_texture_sRGB, ARB_texture_compression_rgtc)
GL_TEXTURE_2D = 0x0DE1
GL_TEXTURE0 = 0x84C0
GL_TEXTURE_MAX_LEVEL = 0x813D
GL_INTERNAL_FORMATS = {
    ("bc1", False): 0x83F0,  # COMPRESSED_RGB_S3TC_DXT1 (index 3 is opaque black)
    ("bc1", True): 0x8C4C,  # COMPRESSED_SRGB_S3TC_DXT1
    ("bc3", False): 0x83F3,  # COMPRESSED_RGBA_S3TC_DXT5
    ("bc3", True): 0x8C4F,  # COMPRESSED_SRGB_ALPHA_S3TC_DXT5
    ("bc5", False): 0x8DBD,  # COMPRESSED_RG_RGTC2
}
GL_SRGB8_ALPHA8 = 0x8C43
# BC5 stores a normal's x and y only. Until the mesh shader rebuilds z itself
# (z = sqrt(1 - x^2 - y^2)), BC5 normal maps are decoded here with z filled in.
SHADER_REBUILDS_NORMAL_Z = False
GL_RGBA8 = 0x8058


@dataclass(frozen=True)
class TextureLevel:
    width: int
    height: int
    data: np.ndarray  # zero-copy view of the pack section


@dataclass(frozen=True)
class TextureData:
    """One texture's mip chain as stored: format, colour space, levels (largest first)."""

    name: str
    format: str  # "rgba8" | "bc1" | "bc3" | "bc5"
    srgb: bool  # colour data encoded in sRGB (sample through an sRGB format)
    usage: str  # "color" | "normal"
    levels: tuple[TextureLevel, ...]
    pack: Pack | None = None  # keeps the mapping alive while views are in use

    @property
    def width(self) -> int:
        return self.levels[0].width

    @property
    def height(self) -> int:
        return self.levels[0].height

    def rgba(self, level: int = 0) -> np.ndarray:
        """Level ``level`` as (h, w, 4) u1, decoding block compression if needed."""
        lv = self.levels[level]
        return decode_level(lv.data, self.format, lv.width, lv.height, rebuild_z=self.usage == "normal")


def texture_pack(
    name: str,
    fmt: str,
    usage: str,
    srgb: bool,
    source_kind: str,
    opaque: bool,
    levels: list[np.ndarray],
    sizes: list[tuple[int, int]],
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The pack's metadata and arrays for encoded ``levels`` (largest first) of ``sizes`` [w, h]."""
    if fmt not in FORMATS or len(levels) != len(sizes) or not levels:
        raise ValueError(f"texture {name}: {len(levels)} {fmt} levels for {len(sizes)} sizes")
    for index, (level, (w, h)) in enumerate(zip(levels, sizes, strict=True)):
        if level.shape != level_shape(fmt, w, h) or level.dtype != np.uint8:
            raise ValueError(f"texture {name}: level {index} is {level.dtype} {level.shape}, not {fmt} {w}x{h}")
    meta = {
        "kind": KIND,
        "name": name,
        "format": fmt,
        "usage": usage,
        "srgb": srgb,
        "source_kind": source_kind,
        "opaque": opaque,
        "levels": [[int(w), int(h)] for w, h in sizes],
    }
    return meta, {mip_section(i): level for i, level in enumerate(levels)}


def load_texture(path: str | Path) -> TextureData:
    """Open a texture pack; every level's shape is checked against its size."""
    pack = open_pack(path)
    meta = pack.meta
    if meta.get("kind") != KIND:
        raise PackError(f"{path}: not a texture pack (kind {meta.get('kind')!r})")
    fmt = meta.get("format")
    if fmt not in FORMATS:
        raise PackError(f"{path}: unknown texture format {fmt!r}")
    sizes = meta.get("levels")
    if not isinstance(sizes, list) or not sizes:
        raise PackError(f"{path}: texture has no levels")
    levels = []
    for index, size in enumerate(sizes):
        name = mip_section(index)
        if name not in pack.sections:
            raise PackError(f"{path}: missing section {name}")
        w, h = int(size[0]), int(size[1])
        array = pack[name]
        if array.shape != level_shape(fmt, w, h):
            raise PackError(
                f"{path}: {name} has shape {array.shape}, a {w}x{h} {fmt} level needs {level_shape(fmt, w, h)}"
            )
        levels.append(TextureLevel(w, h, array))
    return TextureData(
        str(meta.get("name", Path(path).stem)),
        fmt,
        bool(meta.get("srgb")),
        str(meta.get("usage", "color")),
        tuple(levels),
        pack,
    )


def level_shape(fmt: str, width: int, height: int) -> tuple[int, ...]:
    """The section shape of a ``width`` x ``height`` level: texels, or 4x4 blocks."""
    if fmt == "rgba8":
        return (height, width, 4)
    return ((height + 3) // 4, (width + 3) // 4, BLOCK_BYTES[fmt])


# ---------------------------------------------------------------- numpy BCn decoding


def _expand565(c: np.ndarray) -> np.ndarray:
    r = (c >> 11) & 31
    g = (c >> 5) & 63
    b = c & 31
    return np.stack([(r << 3) | (r >> 2), (g << 2) | (g >> 4), (b << 3) | (b >> 2)], axis=-1).astype(np.int32)


def _color_block(blocks: np.ndarray, four_colour_only: bool) -> np.ndarray:
    """(N, 8) BC1 colour blocks -> (N, 16, 4) RGBA texels."""
    c0 = blocks[:, 0].astype(np.int32) | (blocks[:, 1].astype(np.int32) << 8)
    c1 = blocks[:, 2].astype(np.int32) | (blocks[:, 3].astype(np.int32) << 8)
    p0, p1 = _expand565(c0), _expand565(c1)
    four = (c0 > c1) | four_colour_only
    f = four[:, None]
    p2 = np.where(f, (2 * p0 + p1 + 1) // 3, (p0 + p1) // 2)
    p3 = np.where(f, (p0 + 2 * p1 + 1) // 3, 0)
    alpha = np.full((len(blocks), 4), 255, np.int32)
    alpha[:, 3] = np.where(four, 255, 0)
    palette = np.stack(
        [np.concatenate([p, alpha[:, i : i + 1]], axis=1) for i, p in enumerate((p0, p1, p2, p3))], axis=1
    )  # (N, 4, 4)
    bits = blocks[:, 4:8].copy().view("<u4")[:, 0]
    index = (bits[:, None] >> (2 * np.arange(16, dtype=np.uint32))) & 3
    return np.take_along_axis(palette, index[:, :, None].astype(np.intp), axis=1)


def _bc4_block(blocks: np.ndarray) -> np.ndarray:
    """(N, 8) BC4 (unsigned) blocks -> (N, 16) values."""
    a0 = blocks[:, 0].astype(np.int32)
    a1 = blocks[:, 1].astype(np.int32)
    eight = (a0 > a1)[:, None]
    k = np.arange(1, 7, dtype=np.int32)[None, :]
    interp8 = ((7 - k) * a0[:, None] + k * a1[:, None] + 3) // 7
    k5 = np.arange(1, 5, dtype=np.int32)[None, :]
    interp6 = ((5 - k5) * a0[:, None] + k5 * a1[:, None] + 2) // 5
    six = np.concatenate([interp6, np.zeros_like(a0)[:, None], np.full_like(a0, 255)[:, None]], axis=1)
    palette = np.concatenate([a0[:, None], a1[:, None], np.where(eight, interp8, six)], axis=1)
    raw = np.zeros((len(blocks), 8), np.uint8)
    raw[:, :6] = blocks[:, 2:8]
    bits = raw.view("<u8")[:, 0]
    index = (bits[:, None] >> (3 * np.arange(16, dtype=np.uint64))) & np.uint64(7)
    return np.take_along_axis(palette, index.astype(np.intp), axis=1)


def decode_level(data: np.ndarray, fmt: str, width: int, height: int, rebuild_z: bool = False) -> np.ndarray:
    """A stored level to (height, width, 4) u1 RGBA; BC5 gives (x, y, z or 0, 255)."""
    if fmt == "rgba8":
        return np.asarray(data)
    by, bx, nbytes = data.shape
    blocks = np.ascontiguousarray(data).reshape(-1, nbytes)
    if fmt == "bc1":
        texels = _color_block(blocks, four_colour_only=False)
    elif fmt == "bc3":
        texels = _color_block(blocks[:, 8:16], four_colour_only=True)
        texels[:, :, 3] = _bc4_block(blocks[:, 0:8])
    elif fmt == "bc5":
        texels = np.zeros((len(blocks), 16, 4), np.int32)
        texels[:, :, 0] = _bc4_block(blocks[:, 0:8])
        texels[:, :, 1] = _bc4_block(blocks[:, 8:16])
        texels[:, :, 3] = 255
        if rebuild_z:
            x = texels[:, :, 0] / 127.5 - 1.0
            y = texels[:, :, 1] / 127.5 - 1.0
            z = np.sqrt(np.clip(1.0 - x * x - y * y, 0.0, 1.0))
            texels[:, :, 2] = np.rint((z * 0.5 + 0.5) * 255.0).astype(np.int32)
    else:
        raise ValueError(f"unknown texture format {fmt!r}")
    image = texels.reshape(by, bx, 4, 4, 4).transpose(0, 2, 1, 3, 4).reshape(by * 4, bx * 4, 4)
    return np.ascontiguousarray(image[:height, :width]).astype(np.uint8)


# ---------------------------------------------------------------- OpenGL upload


class _GL:
    """The two GL entry points moderngl lacks (compressed image upload), via ctypes."""

    _instance: _GL | None = None

    def __init__(self) -> None:
        lib = None
        for name in ("libOpenGL.so.0", "libGL.so.1", ctypes.util.find_library("GL")):
            if not name:
                continue
            try:
                lib = ctypes.CDLL(name)
                break
            except OSError:
                continue
        if lib is None:
            raise OSError("no OpenGL library found for compressed texture upload")
        self.active_texture = lib.glActiveTexture
        self.active_texture.argtypes = [ctypes.c_uint]
        self.bind_texture = lib.glBindTexture
        self.bind_texture.argtypes = [ctypes.c_uint, ctypes.c_uint]
        self.compressed_tex_image_2d = lib.glCompressedTexImage2D
        self.compressed_tex_image_2d.argtypes = [
            ctypes.c_uint,
            ctypes.c_int,
            ctypes.c_uint,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_void_p,
        ]
        self.tex_parameter_i = lib.glTexParameteri
        self.tex_parameter_i.argtypes = [ctypes.c_uint, ctypes.c_uint, ctypes.c_int]

    @classmethod
    def get(cls) -> _GL:
        if cls._instance is None:
            cls._instance = cls()
        return cls._instance


def supports_compressed(ctx: Any, fmt: str) -> bool:
    """Whether the context takes ``fmt`` levels as they are."""
    ext = ctx.extensions
    if fmt in ("bc1", "bc3"):
        return "GL_EXT_texture_compression_s3tc" in ext
    if fmt == "bc5":
        return (
            "GL_ARB_texture_compression_rgtc" in ext
            or "GL_EXT_texture_compression_rgtc" in ext
            or ctx.version_code >= 300
        )
    return False


def upload_texture(ctx: Any, texture: TextureData, compressed: bool | None = None) -> Any:
    """A moderngl Texture with every stored level, trilinear filtering, repeat wrap.

    ``compressed=None`` uploads BCn directly where the driver supports it; ``False``
    forces the numpy decode path (also taken, with a log line, when support is missing).
    """
    import moderngl

    fmt = texture.format
    needs_z = fmt == "bc5" and texture.usage == "normal" and not SHADER_REBUILDS_NORMAL_Z
    if compressed is None:
        direct = fmt != "rgba8" and supports_compressed(ctx, fmt) and not needs_z
        if fmt != "rgba8" and not direct:
            why = "the shader reads z" if needs_z else "no driver support"
            log.info("texture %s: %s decoded to RGBA8 on load (%s)", texture.name, fmt, why)
    else:
        direct = fmt != "rgba8" and compressed
    srgb = texture.srgb and texture.usage == "color"
    if direct:
        internal = GL_INTERNAL_FORMATS[(fmt, srgb and fmt != "bc5")]
        tex = ctx.texture((texture.width, texture.height), 4)
        stale = ctx.error  # reading clears an error left by earlier, unrelated calls
        if stale != "GL_NO_ERROR":
            log.debug("texture %s: cleared an earlier pending %s", texture.name, stale)
        gl = _GL.get()
        gl.active_texture(GL_TEXTURE0 + ctx.default_texture_unit)
        gl.bind_texture(GL_TEXTURE_2D, tex.glo)
        for index, level in enumerate(texture.levels):
            data = np.ascontiguousarray(level.data)
            gl.compressed_tex_image_2d(
                GL_TEXTURE_2D, index, internal, level.width, level.height, 0, data.nbytes, data.ctypes.data
            )
        gl.tex_parameter_i(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, len(texture.levels) - 1)
        error = ctx.error
        if error != "GL_NO_ERROR":
            raise RuntimeError(f"texture {texture.name}: compressed upload failed: {error}")
    else:
        internal = GL_SRGB8_ALPHA8 if srgb else GL_RGBA8
        tex = ctx.texture((texture.width, texture.height), 4, texture.rgba(0).tobytes(), internal_format=internal)
        if len(texture.levels) > 1:
            tex.build_mipmaps(0, len(texture.levels) - 1)  # allocates the levels
            for index in range(1, len(texture.levels)):
                tex.write(texture.rgba(index).tobytes(), level=index)
    tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    tex.repeat_x = tex.repeat_y = True
    tex.anisotropy = 8.0  # floors and walls are seen at grazing angles in a side view
    return tex
