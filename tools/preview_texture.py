"""A Dear PyGui texture that the editors' moderngl previews draw into directly.

Dear PyGui uploads every dynamic and raw texture from host memory on every frame (4 MB
of floats for a 512x512 preview, converted on the CPU), and exposes no GL handle. A
*static* texture is uploaded once and then left alone, so after Dear PyGui has made it
we find its GL name in the shared context (it is the 2D texture of our size holding the
signature pattern we gave it), give it sRGB storage that samples without decoding
(EXT_texture_sRGB_decode: Dear PyGui then shows the encoded bytes as they are) and make
it the colour buffer of an sRGB RenderTarget. The renderer draws straight into what the
widget shows: no copy, no read-back, no float conversion, no upload. (A same-size blit
would not do: llvmpipe turns it into a CPU copy that waits for the whole scene.)
Where the name or the extension cannot be found, it falls back to reading back into a
raw texture, as slow as before but working.

GL textures put row 0 at the bottom, so the image widget must show it flipped:
``dpg.add_image(tag, uv_min=UV_MIN, uv_max=UV_MAX)``.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import zlib
from typing import TYPE_CHECKING

import moderngl
import numpy as np

if TYPE_CHECKING:  # imported where used
    from game.render.context import RenderTarget

UV_MIN, UV_MAX = (0.0, 1.0), (1.0, 0.0)  # GL's bottom-up rows shown top-down
GL_TEXTURE_2D = 0x0DE1
GL_TEXTURE_WIDTH, GL_TEXTURE_HEIGHT = 0x1000, 0x1001
GL_TEXTURE_BINDING_2D = 0x8069
GL_SRGB8_ALPHA8, GL_RGBA, GL_UNSIGNED_BYTE = 0x8C43, 0x1908, 0x1401
GL_TEXTURE_SRGB_DECODE_EXT, GL_SKIP_DECODE_EXT = 0x8A48, 0x8A4A
MAX_GL_NAME = 4096  # texture names Mesa hands out count up from 1


def _signature(tag: str, size: tuple[int, int]) -> np.ndarray:
    """(H, W, 4) uint8 noise seeded by the tag: no other texture holds it."""
    rng = np.random.default_rng(zlib.crc32(tag.encode()))
    return rng.integers(0, 256, (size[1], size[0], 4), dtype=np.uint8)


def _load_gl():
    name = ctypes.util.find_library("GL") or "libGL.so.1"
    gl = ctypes.CDLL(name)
    gl.glIsTexture.restype = ctypes.c_ubyte
    gl.glIsTexture.argtypes = [ctypes.c_uint]
    gl.glBindTexture.argtypes = [ctypes.c_uint, ctypes.c_uint]
    gl.glTexImage2D.argtypes = [
        ctypes.c_uint,
        ctypes.c_int,
        ctypes.c_int,
        ctypes.c_int,
        ctypes.c_int,
        ctypes.c_int,
        ctypes.c_uint,
        ctypes.c_uint,
        ctypes.c_void_p,
    ]
    gl.glTexParameteri.argtypes = [ctypes.c_uint, ctypes.c_uint, ctypes.c_int]
    return gl


def make_srgb_undecoded(name: int, size: tuple[int, int]) -> None:
    """Give texture ``name`` sRGB storage whose sampling returns the stored bytes."""
    gl = _load_gl()
    bound = ctypes.c_int()
    gl.glGetIntegerv(GL_TEXTURE_BINDING_2D, ctypes.byref(bound))
    try:
        gl.glBindTexture(GL_TEXTURE_2D, name)
        gl.glTexImage2D(
            GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, int(size[0]), int(size[1]), 0, GL_RGBA, GL_UNSIGNED_BYTE, None
        )
        gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_SRGB_DECODE_EXT, GL_SKIP_DECODE_EXT)
    finally:
        gl.glBindTexture(GL_TEXTURE_2D, bound.value)


def find_texture_name(ctx, size: tuple[int, int], signature: np.ndarray) -> int | None:
    """The GL name of the current context's 2D texture of ``size`` holding ``signature``."""
    try:
        gl = _load_gl()
    except OSError:
        return None
    bound = ctypes.c_int()
    gl.glGetIntegerv(GL_TEXTURE_BINDING_2D, ctypes.byref(bound))
    found = None
    try:
        for name in range(1, MAX_GL_NAME):
            if not gl.glIsTexture(name):
                continue
            gl.glBindTexture(GL_TEXTURE_2D, name)
            w, h = ctypes.c_int(), ctypes.c_int()
            gl.glGetTexLevelParameteriv(GL_TEXTURE_2D, 0, GL_TEXTURE_WIDTH, ctypes.byref(w))
            gl.glGetTexLevelParameteriv(GL_TEXTURE_2D, 0, GL_TEXTURE_HEIGHT, ctypes.byref(h))
            if (w.value, h.value) != tuple(size):
                continue
            try:  # a depth or float texture of this size does not read as RGBA8
                data = np.frombuffer(ctx.external_texture(name, tuple(size), 4, 0, "f1").read(alignment=1), np.uint8)
            except moderngl.Error:
                continue
            if data.size == signature.size and np.array_equal(data.reshape(signature.shape), signature):
                found = name
                break
    finally:
        gl.glBindTexture(GL_TEXTURE_2D, bound.value)
    return found


class PreviewTexture:
    """The texture an editor's image widget shows, and the RenderTarget that draws it."""

    def __init__(self, dpg, tag: str, size: tuple[int, int], registry, shown_by: tuple[str, ...] = ()) -> None:
        """Add the static texture to ``registry`` (call before the first frame is drawn);
        ``shown_by``: the image widgets showing it (switched over if it falls back)."""
        self.dpg, self.tag, self.size, self.registry = dpg, tag, (int(size[0]), int(size[1])), registry
        self.shown_by = tuple(shown_by)
        self._signature = _signature(tag, self.size)
        dpg.add_static_texture(
            self.size[0],
            self.size[1],
            (self._signature.reshape(-1) / np.float32(255)).astype(np.float32),
            tag=tag,
            parent=registry,
        )
        self.ctx: moderngl.Context | None = None
        self.target: RenderTarget | None = None  # the sRGB target to draw frames into
        self.direct = False  # True: target's colour is the widget's own texture
        self.pixels: np.ndarray | None = None  # fallback: float RGBA of the raw texture
        self._readback: np.ndarray | None = None
        self._raw_tag = f"{tag}:raw"

    def attach(self, ctx) -> None:
        """Find the texture in ``ctx`` (Dear PyGui's own context, after a frame was drawn)
        and make :attr:`target`; when it cannot be used, switch the widgets showing it to
        a raw texture fed by read-back."""
        if self.ctx is not None:
            return
        from game.render.context import RenderTarget

        self.ctx = ctx
        try:
            name = None
            if "GL_EXT_texture_sRGB_decode" in ctx.extensions:
                name = find_texture_name(ctx, self.size, self._signature)
            if name is not None:
                make_srgb_undecoded(name, self.size)
                colour = ctx.external_texture(name, self.size, 4, 0, "f1")
                self.target = RenderTarget(ctx, self.size, hdr=False, colour=colour)
                self.direct = True
                return
        except (OSError, AttributeError, moderngl.Error):  # no usable libGL entry points
            self.target, self.direct = None, False
        self.target = RenderTarget(ctx, self.size, hdr=False)
        w, h = self.size
        self.pixels = np.zeros(w * h * 4, np.float32)
        self._readback = np.zeros((h, w, 4), np.uint8)
        self.dpg.add_raw_texture(
            w, h, self.pixels, format=self.dpg.mvFormat_Float_rgba, tag=self._raw_tag, parent=self.registry
        )
        for tag in self.shown_by:
            self.dpg.configure_item(tag, texture_tag=self._raw_tag)

    @property
    def shown_tag(self) -> str:
        """The Dear PyGui texture to show: the static one, or the raw one it fell back to."""
        return self._raw_tag if self.ctx is not None and not self.direct else self.tag

    def present(self) -> None:
        """After drawing a frame into :attr:`target`: show it (fallback: read it back)."""
        if self.ctx is None:
            return
        if not self.direct:
            assert self.target is not None and self._readback is not None and self.pixels is not None  # the fallback
            self.target.output.read_into(self._readback, alignment=1)
            np.multiply(
                self._readback, np.float32(1.0 / 255.0), out=self.pixels.reshape(self._readback.shape), casting="unsafe"
            )
        if self.ctx.screen is not None:
            self.ctx.screen.use()  # hand the window's framebuffer back to Dear PyGui

    def image(self) -> np.ndarray:
        """What the widget shows, as (H, W, 4) uint8, top row first (tests, screenshots)."""
        if self.target is None:
            return np.zeros((self.size[1], self.size[0], 4), np.uint8)
        return self.target.read()


def attach_to_window(output: PreviewTexture | None):
    """(moderngl context, None) attached to this thread's GL context (Dear PyGui's), with
    ``output`` attached to it; or (None, error line) for the preview to show."""
    from game.render.context import try_wrap_window_context

    ctx, error = try_wrap_window_context()
    if ctx is not None and output is not None:
        output.attach(ctx)
    return ctx, error
