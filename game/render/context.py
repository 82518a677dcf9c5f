"""OpenGL contexts and offscreen frames: the same drawing code runs in a window or headless.

Headless rendering goes through EGL (Mesa llvmpipe works with no display at all), so
tests, previews and the game's headless mode render for real.  A :class:`RenderTarget`
is what every pass draws into: a linear HDR colour buffer (RGBA16F, so lighting and
particle blending happen in linear light) plus a depth texture (read by soft particles),
resolved by :meth:`RenderTarget.resolve` into an 8-bit sRGB-encoded image.

``RenderTarget(..., hdr=False)`` is the cheap form for editors' previews on a software
rasterizer: the colour buffer is itself 8-bit sRGB and every pass writes through
GL_FRAMEBUFFER_SRGB (blending still in linear light), so there is no resolve pass; the
price is no exposure and clamping at each write rather than at the end.
"""

from __future__ import annotations

import os
from pathlib import Path

import moderngl
import numpy as np

from game.render.gl_cache import context_cache

GL_REQUIRED = 330
GL_SRGB8_ALPHA8 = 0x8C43
GL_FRAMEBUFFER_SRGB = 0x8DB9


class RenderUnavailable(RuntimeError):
    """No OpenGL 3.3 context could be made (no EGL, no display): callers skip or report."""


_headless: moderngl.Context | None = None


def bind_some_framebuffer(ctx: moderngl.Context) -> None:
    """Bind a tiny framebuffer: EGL transform feedback writes nothing without one (KNOWHOW.md)."""
    cache = context_cache(ctx)
    fbo = cache.get("dummy_fbo")
    if fbo is None:
        fbo = cache["dummy_fbo"] = ctx.simple_framebuffer((4, 4))
    fbo.use()


def create_headless_context(shared: bool = True) -> moderngl.Context:
    """An OpenGL 3.3+ core context through EGL with no window (cached unless shared=False)."""
    global _headless
    if shared and _headless is not None:
        return _headless
    try:
        ctx = moderngl.create_standalone_context(backend="egl", require=GL_REQUIRED)  # type: ignore[arg-type]  # stub types **settings as dicts
    except Exception as exc:  # moderngl raises plain Exception subclasses from glcontext
        raise RenderUnavailable(f"no headless OpenGL {GL_REQUIRED} context through EGL: {exc}") from exc
    _prepare(ctx)
    if shared:
        _headless = ctx
    return ctx


def wrap_window_context() -> moderngl.Context:
    """Attach to the OpenGL context current in this thread (pyglet window, Dear PyGui)."""
    try:
        ctx = moderngl.create_context(require=GL_REQUIRED)
    except Exception as exc:
        raise RenderUnavailable(f"no current OpenGL {GL_REQUIRED} context to attach to: {exc}") from exc
    _prepare(ctx)
    return ctx


def try_wrap_window_context() -> tuple[moderngl.Context | None, str | None]:
    """(context, None) attached to this thread's current GL context, or (None, error line):
    for editors, whose preview shows the error instead of failing."""
    try:
        return wrap_window_context(), None
    except RenderUnavailable as exc:
        return None, f"preview unavailable: {exc}"


def _prepare(ctx: moderngl.Context) -> None:
    bind_some_framebuffer(ctx)


class RenderTarget:
    """An offscreen frame of any size: HDR colour + depth for drawing, RGBA8 sRGB for output
    (hdr=False: the colour is the sRGB output, drawn through GL_FRAMEBUFFER_SRGB)."""

    def __init__(
        self, ctx: moderngl.Context, size: tuple[int, int], hdr: bool = True, colour: moderngl.Texture | None = None
    ) -> None:
        """colour: an sRGB-format texture of this size to draw into (hdr=False only),
        e.g. one another library displays."""
        w, h = int(size[0]), int(size[1])
        if w <= 0 or h <= 0:
            raise ValueError(f"render target size must be positive, got {w}x{h}")
        self.ctx = ctx
        self.size = (w, h)
        self.hdr = bool(hdr)
        if colour is not None and self.hdr:
            raise ValueError("a given colour texture needs hdr=False (it is the sRGB output)")
        self._owned_colour = colour is None
        if colour is not None:
            self.colour = colour
        elif self.hdr:
            self.colour = ctx.texture((w, h), 4, dtype="f2")
        else:
            self.colour = ctx.texture((w, h), 4, internal_format=GL_SRGB8_ALPHA8)
        self.depth = ctx.depth_texture((w, h))
        self.colour.filter = self.depth.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.depth.compare_func = ""  # read as plain depth values (soft particles), not compared
        self.scene_fbo = ctx.framebuffer([self.colour], self.depth)
        # Particles sample the scene depth, so they draw into a colour-only framebuffer
        # (sampling an attached depth buffer would be a feedback loop).
        self.colour_only_fbo = ctx.framebuffer([self.colour])
        if self.hdr:
            self.output = ctx.texture((w, h), 4)
            self.output_fbo = ctx.framebuffer([self.output])
        else:
            self.output, self.output_fbo = self.colour, self.colour_only_fbo

    def begin(self) -> None:
        """Before drawing into an sRGB (hdr=False) target: encode every write."""
        if not self.hdr:
            self.ctx.enable_direct(GL_FRAMEBUFFER_SRGB)

    def end(self) -> None:
        """After drawing: writes to other framebuffers (a window, a blit) stay raw."""
        if not self.hdr:
            self.ctx.disable_direct(GL_FRAMEBUFFER_SRGB)

    def clear(self, colour: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)) -> None:
        """Clear colour (linear RGBA) and depth."""
        self.scene_fbo.use()
        self.scene_fbo.clear(*colour, depth=1.0)

    def resolve(self, library, exposure: float = 1.0) -> None:
        """Encode the linear HDR colour into the 8-bit sRGB output (a full-screen pass);
        nothing to do for an sRGB target, whose colour is its output."""
        if not self.hdr:
            return
        from game.render.fullscreen import draw_fullscreen

        prog = library.program("fullscreen.vert", "resolve.frag")
        self.output_fbo.use()
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)
        self.colour.use(0)
        prog["u_colour"].value = 0
        prog["u_exposure"].value = float(exposure)
        draw_fullscreen(self.ctx, prog)

    def present(self, framebuffer: moderngl.Framebuffer | None = None) -> None:
        """Copy the resolved output to a window (default: ctx.screen), scaling if sizes differ."""
        dst = framebuffer or self.ctx.screen
        if dst is None:
            raise RenderUnavailable("no window framebuffer to present to (headless context)")
        self.ctx.copy_framebuffer(dst, self.output_fbo)

    def read(self) -> np.ndarray:
        """The resolved image as (H, W, 4) uint8 RGBA, top row first."""
        w, h = self.size
        data = np.frombuffer(self.output.read(alignment=1), dtype=np.uint8)
        return data.reshape(h, w, 4)[::-1].copy()

    def read_depth(self) -> np.ndarray:
        """The depth buffer as (H, W) float32 window depth in [0, 1], top row first."""
        w, h = self.size
        data = np.frombuffer(self.depth.read(alignment=1), dtype=np.float32)
        return data.reshape(h, w)[::-1].copy()

    def release(self) -> None:
        owned: list[moderngl.Framebuffer | moderngl.Texture] = [
            self.scene_fbo,
            self.colour_only_fbo,
            self.output_fbo,
            self.depth,
        ]
        if self._owned_colour:
            owned += [self.colour, self.output]
        for obj in {id(o): o for o in owned}.values():  # sRGB targets: output is colour
            obj.release()


def save_png(image: np.ndarray, path: str | os.PathLike[str]) -> None:
    """Write an (H, W, 3|4) uint8 image as PNG atomically (temp file + rename)."""
    from PIL import Image

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    Image.fromarray(np.ascontiguousarray(image)).save(tmp, format="PNG")
    os.replace(tmp, path)


def load_png(path: str | os.PathLike[str]) -> np.ndarray:
    """Read a PNG as (H, W, 4) uint8 RGBA."""
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGBA")).copy()
