"""Quality tiers: what the renderer does on a real GPU, and what it does on a CPU.

A software rasterizer (Mesa's llvmpipe, what a machine without a GPU or a driver for
it has) shades every pixel on the CPU: the windowed game ran at 1-2 s a frame at
1280x720 there, in slow motion, and nothing said why. So the game reads GL_RENDERER,
and on a software renderer picks the ``low`` tier:

- the 3D frame is drawn at half the window's size or less (at most 90k pixels, 400x225
  at 16:9: the fill cost follows the pixels) and scaled up; the HUD stays at the
  window's size, so text stays sharp;
- shadow maps of 512 texels a side, one hardware-filtered tap (not 9);
- particles with a hard depth test (no soft fade, which reads the depth buffer);
- textures sampled from the nearest mip level, without anisotropic filtering.

Measured on llvmpipe, 2 cores, CPU time a frame at 960x540 over all threads, the
tiers interleaved: 90 ms with the 3D frame at 480x270 and trilinear sampling, 82 with
the nearest mip level, 65 at 400x225 (full quality: 550-750 ms).

The choice is said in one line (:func:`choose_quality`); ``--quality full`` or
``low`` overrides it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

SOFTWARE_RENDERERS = ("llvmpipe", "softpipe", "swrast", "swiftshader", "software rasterizer", "basic render")
CHOICES = ("auto", "full", "low")


@dataclass(frozen=True)
class Quality:
    name: str
    render_scale: float  # the 3D frame's size as a fraction of the window's, at most
    max_render_pixels: int | None  # ... and at most this many pixels (None: no limit)
    shadow_resolution: int  # texels a side of each shadow map
    shadow_filter: str  # game.render.renderer.SHADOW_FILTERS
    soft_particles: bool
    anisotropy: float  # texture sampling (1: none)
    trilinear: bool = True  # blend two mip levels (False: the nearest level, bilinear in it)

    def render_size(self, size: tuple[int, int]) -> tuple[int, int]:
        """The 3D frame's size for a window of ``size``."""
        w, h = int(size[0]), int(size[1])
        scale = self.render_scale
        if self.max_render_pixels is not None and w * h * scale * scale > self.max_render_pixels:
            scale = math.sqrt(self.max_render_pixels / (w * h))
        return (max(1, int(round(w * scale))), max(1, int(round(h * scale))))

    def describe(self) -> str:
        """What the tier does, in a few words."""
        if self.name == "full":
            return "full resolution, soft particles"
        size = f"{self.render_scale:.0%} of the window's size"
        if self.max_render_pixels is not None:
            size += f", {self.max_render_pixels // 1000}k pixels at most"
        return f"3D drawn at {size}, {self.shadow_resolution} shadow maps, hard-edged particles"


FULL = Quality("full", 1.0, None, 1024, "pcf3x3", True, 8.0)
LOW = Quality("low", 0.5, 400 * 225, 512, "pcf2x2", False, 1.0, trilinear=False)
TIERS = {"full": FULL, "low": LOW}


def is_software_renderer(renderer: str) -> bool:
    """Is a GL_RENDERER string a CPU rasterizer (llvmpipe, softpipe, SwiftShader...)?"""
    name = renderer.lower()
    return any(s in name for s in SOFTWARE_RENDERERS)


def choose_quality(renderer: str, requested: str = "auto") -> tuple[Quality, str]:
    """The tier for this GL_RENDERER (``requested``: auto, full or low) and the one line
    that says what was chosen and why."""
    if requested not in CHOICES:
        raise ValueError(f"quality must be one of {', '.join(CHOICES)}, not {requested!r}")
    software = is_software_renderer(renderer)
    if requested != "auto":
        quality = TIERS[requested]
        why = "as asked (--quality)"
    elif software:
        quality = LOW
        why = f"software renderer {renderer}: no GPU in use; --quality full for all of it"
    else:
        quality = FULL
        why = renderer
    return quality, f"quality {quality.name}: {quality.describe()} ({why})"
