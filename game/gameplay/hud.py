"""The HUD and the menu screens: drawn with Pillow into an RGBA overlay, composited on GL.

The overlay image is redrawn only when what it shows changes (health, ammo, a message,
the menu), then uploaded once; compositing it is one full-screen textured triangle.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np
from PIL import Image, ImageDraw, ImageFont

KEY_COLOURS = {"red": (230, 60, 50), "blue": (60, 120, 240), "green": (60, 200, 90), "yellow": (240, 200, 40)}
MESSAGE_TIME = 2.5


@lru_cache(maxsize=16)
def font(size: int, bold: bool = False) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    name = "DejaVuSans-Bold.ttf" if bold else "DejaVuSans.ttf"
    for path in (f"/usr/share/fonts/truetype/dejavu/{name}", name):
        try:
            return ImageFont.truetype(path, size)
        except OSError:
            continue
    return ImageFont.load_default(size=size)


@dataclass
class HudState:
    """Everything the HUD shows; the overlay is redrawn when this changes."""

    health: int = 100
    lives: int = 3
    weapon: str = "pistol"
    loaded: int = 0
    reserve: int = 0
    infinite: bool = False
    reloading: bool = False
    keys: tuple[str, ...] = ()
    health_packs: int = 0
    messages: tuple[str, ...] = ()
    stats: str = ""
    screen: str = "playing"  # playing | title | paused | settings | game_over | complete | ending
    menu: tuple[str, ...] = ()
    menu_index: int = 0
    disabled: tuple[int, ...] = ()  # menu rows that do nothing now (dimmed)
    subtitle: str = ""


@dataclass
class MessageLog:
    """Short-lived messages ("Picked up: rifle", "Needs the red keycard")."""

    items: list[tuple[str, float]] = field(default_factory=list)

    def add(self, text: str, now: float) -> None:
        if self.items and self.items[-1][0] == text:
            self.items[-1] = (text, now)
            return
        self.items.append((text, now))
        self.items = self.items[-4:]

    def current(self, now: float) -> tuple[str, ...]:
        self.items = [(t, at) for t, at in self.items if now - at < MESSAGE_TIME]
        return tuple(t for t, _ in self.items)


def draw_hud(state: HudState, size: tuple[int, int]) -> Image.Image:
    """The overlay for one state: transparent where nothing is drawn."""
    w, h = size
    image = Image.new("RGBA", (w, h), (0, 0, 0, 0))
    d = ImageDraw.Draw(image)
    s = max(0.6, h / 720.0)
    if state.screen in ("playing", "paused", "settings"):
        _draw_status(d, state, w, h, s)
    if state.messages:
        f = font(int(22 * s))
        y = int(90 * s)
        for text in state.messages:
            tw = d.textlength(text, font=f)
            _shadowed(d, ((w - tw) / 2, y), text, f, (255, 240, 200, 255))
            y += int(30 * s)
    if state.stats:
        _draw_stats(d, state.stats, w, s)
    if state.screen != "playing":
        _draw_screen(image, d, state, w, h, s)
    return image


STATS_MIN_FONT = 10  # pixels: the stats line stays readable in a small window


def _draw_stats(d: ImageDraw.ImageDraw, text: str, w: int, s: float) -> None:
    """The stats line at the top right, right-aligned and always whole: the font shrinks
    (to STATS_MIN_FONT) when the window is narrow, and the line is cut at a word only if
    even that does not fit."""
    pad = max(6, int(12 * s))
    room = w - 2 * pad
    size = max(STATS_MIN_FONT, int(14 * s))
    f = font(size)
    while d.textlength(text, font=f) > room and size > STATS_MIN_FONT:
        size -= 1
        f = font(size)
    while d.textlength(text, font=f) > room and " " in text:
        text = text.rsplit(" ", 1)[0].rstrip()
    _shadowed(d, (w - pad - d.textlength(text, font=f), pad), text, f, (200, 255, 200, 255))


def _shadowed(d: ImageDraw.ImageDraw, xy, text: str, f, colour) -> None:
    x, y = xy
    d.text((x + 2, y + 2), text, font=f, fill=(0, 0, 0, 200))
    d.text((x, y), text, font=f, fill=colour)


def _draw_status(d: ImageDraw.ImageDraw, st: HudState, w: int, h: int, s: float) -> None:
    pad = int(18 * s)
    # health bar
    bw, bh = int(260 * s), int(22 * s)
    x0, y0 = pad, h - pad - bh
    d.rounded_rectangle((x0 - 4, y0 - 30 * s, x0 + bw + 4, y0 + bh + 4), radius=int(8 * s), fill=(10, 12, 16, 150))
    frac = max(0.0, min(1.0, st.health / 100.0))
    colour: tuple[int, ...] = (
        (70, 210, 90, 255) if frac > 0.5 else (240, 190, 40, 255) if frac > 0.25 else (235, 60, 50, 255)
    )
    d.rectangle((x0, y0, x0 + bw, y0 + bh), fill=(40, 40, 40, 220))
    d.rectangle((x0, y0, x0 + int(bw * frac), y0 + bh), fill=colour)
    small = font(int(16 * s), bold=True)
    d.text((x0 + 6, y0 - 26 * s), f"HEALTH {st.health}", font=small, fill=(235, 235, 235, 255))
    lives = "  ".join(["\u25cf"] * max(0, st.lives))
    d.text((x0 + bw - d.textlength(lives, font=small) - 4, y0 - 26 * s), lives, font=small, fill=(240, 120, 100, 255))
    if st.health_packs:
        d.text((x0 + bw * 0.45, y0 - 26 * s), f"+{st.health_packs} [H]", font=small, fill=(150, 240, 150, 255))
    # weapon and ammo
    big = font(int(34 * s), bold=True)
    ammo = f"{st.loaded}" + ("" if st.infinite else f" / {st.reserve}")
    label = "RELOADING" if st.reloading else st.weapon.upper()
    aw = max(d.textlength(ammo, font=big), d.textlength(label, font=small)) + 24 * s
    ax0 = w - pad - aw
    d.rounded_rectangle((ax0, h - pad - 70 * s, w - pad, h - pad), radius=int(8 * s), fill=(10, 12, 16, 150))
    d.text(
        (ax0 + 12 * s, h - pad - 66 * s),
        label,
        font=small,
        fill=(255, 200, 80, 255) if st.reloading else (200, 210, 220, 255),
    )
    d.text(
        (ax0 + 12 * s, h - pad - 46 * s),
        ammo,
        font=big,
        fill=(235, 60, 50, 255) if st.loaded == 0 else (245, 245, 245, 255),
    )
    # keycards
    kx = pad
    for key in st.keys:
        colour = KEY_COLOURS.get(key, (220, 220, 220))
        d.rounded_rectangle(
            (kx, pad, kx + 46 * s, pad + 30 * s),
            radius=int(5 * s),
            fill=colour + (235,),
            outline=(255, 255, 255, 255),
            width=2,
        )
        d.text((kx + 7 * s, pad + 6 * s), "KEY", font=font(int(14 * s), bold=True), fill=(20, 20, 20, 255))
        kx += int(56 * s)


TITLES = {
    "title": "SWEET WATER",
    "paused": "PAUSED",
    "settings": "SETTINGS",
    "game_over": "GAME OVER",
    "complete": "LEVEL COMPLETE",
    "ending": "YOU ESCAPED",
}


def _draw_screen(image: Image.Image, d: ImageDraw.ImageDraw, st: HudState, w: int, h: int, s: float) -> None:
    shade = 200 if st.screen in ("title", "ending", "game_over") else 140
    d.rectangle((0, 0, w, h), fill=(4, 6, 10, shade))
    long_menu = len(st.menu) > 6
    title = TITLES.get(st.screen, st.screen.upper())
    f = font(int((44 if long_menu else 72) * s), bold=True)
    tw = d.textlength(title, font=f)
    colour = (235, 70, 60, 255) if st.screen == "game_over" else (240, 230, 200, 255)
    _shadowed(d, ((w - tw) / 2, h * (0.08 if long_menu else 0.22)), title, f, colour)
    if st.subtitle:
        sf = font(int(22 * s))
        for i, line in enumerate(st.subtitle.split("\n")):
            sw = d.textlength(line, font=sf)
            d.text(((w - sw) / 2, h * 0.22 + 95 * s + i * 30 * s), line, font=sf, fill=(190, 200, 210, 255))
    mf = font(int((19 if long_menu else 30) * s), bold=True)
    y = h * (0.2 if long_menu else 0.52)
    spacing = (h * 0.72 / len(st.menu)) if long_menu else 46 * s
    for i, item in enumerate(st.menu):
        selected = i == st.menu_index
        text = f"\u25b6  {item}  \u25c0" if selected else item
        iw = d.textlength(text, font=mf)
        colour = (255, 210, 90, 255) if selected else (170, 175, 185, 255)
        if i in st.disabled:
            colour = (88, 92, 100, 255)  # dimmed: nothing to continue yet
        d.text(((w - iw) / 2, y), text, font=mf, fill=colour)
        y += spacing


class HudOverlay:
    """Uploads the overlay when the state changes and composites it onto a RenderTarget."""

    def __init__(self, ctx) -> None:
        self.ctx = ctx
        self.texture: Any = None  # a moderngl Texture once drawn
        self.state: HudState | None = None
        self.size: tuple[int, int] | None = None
        self.image: np.ndarray | None = None
        self.redraws = 0

    def update(self, state: HudState, size: tuple[int, int]) -> None:
        if state == self.state and size == self.size:
            return
        self.state, self.size = state, size
        self.image = np.asarray(draw_hud(state, size), dtype=np.uint8)
        self.redraws += 1
        if self.texture is None or self.texture.size != size:
            if self.texture is not None:
                self.texture.release()
            self.texture = self.ctx.texture(size, 4, dtype="f1")
        self.texture.write(np.ascontiguousarray(self.image[::-1]).tobytes())

    def composite(self, target, library) -> None:
        """Alpha-blend the overlay over the target's resolved output."""
        import moderngl

        from game.render.fullscreen import draw_fullscreen

        if self.texture is None:
            return
        prog = library.program("fullscreen.vert", "overlay.frag")
        target.output_fbo.use()
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        self.texture.use(0)
        prog["u_overlay"].value = 0
        draw_fullscreen(self.ctx, prog)
        self.ctx.disable(moderngl.BLEND)
