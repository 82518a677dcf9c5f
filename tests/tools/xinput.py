"""Real X input for the GUI tests: key presses, mouse moves and clicks through XTEST.

What xdotool does, from inside the program under test (ctypes, libX11 + libXtst): the
events go through the X server (Xvfb) to the window as a user's would, so Dear PyGui's
and GLFW's own input handling (focus, active widgets, text fields) sees them. The
program draws frames between events itself (act on frame counts, not seconds).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
from collections.abc import Callable

KEYSYMS = {
    "ctrl": 0xFFE3,
    "shift": 0xFFE1,
    "return": 0xFF0D,
    "escape": 0xFF1B,
    "backspace": 0xFF08,
    "tab": 0xFF09,
    "delete": 0xFFFF,
    "space": 0x20,
}


class XInput:
    """Synthetic input on ``display`` (default: $DISPLAY)."""

    def __init__(self, display: str | None = None) -> None:
        self.x11 = ctypes.CDLL(ctypes.util.find_library("X11") or "libX11.so.6")
        self.xtst = ctypes.CDLL(ctypes.util.find_library("Xtst") or "libXtst.so.6")
        self.x11.XOpenDisplay.restype = ctypes.c_void_p
        self.x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
        self.x11.XKeysymToKeycode.argtypes = [ctypes.c_void_p, ctypes.c_ulong]
        self.x11.XKeysymToKeycode.restype = ctypes.c_ubyte
        self.x11.XKeycodeToKeysym.argtypes = [ctypes.c_void_p, ctypes.c_ubyte, ctypes.c_int]
        self.x11.XKeycodeToKeysym.restype = ctypes.c_ulong
        self.x11.XFlush.argtypes = [ctypes.c_void_p]
        self.x11.XSync.argtypes = [ctypes.c_void_p, ctypes.c_int]
        self.x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
        self.xtst.XTestFakeKeyEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_ulong]
        self.xtst.XTestFakeButtonEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_ulong]
        self.xtst.XTestFakeMotionEvent.argtypes = [
            ctypes.c_void_p,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_ulong,
        ]
        name = (display or os.environ["DISPLAY"]).encode()
        self.dpy = self.x11.XOpenDisplay(name)
        if not self.dpy:
            raise RuntimeError(f"cannot open display {name!r}")

    def close(self) -> None:
        if self.dpy:
            self.x11.XCloseDisplay(self.dpy)
            self.dpy = None

    def _sync(self) -> None:
        self.x11.XSync(self.dpy, 0)

    def _keycodes(self, key: str) -> list[int]:
        """The keycodes to hold for one key name or character (Shift first when the
        character is on a key's shifted level: "_", "A", ":")."""
        keysym = KEYSYMS.get(key.lower()) if len(key) > 1 else ord(key)
        if keysym is None:
            raise ValueError(f"no keysym for {key!r}")
        code = self.x11.XKeysymToKeycode(self.dpy, keysym)
        if not code:
            raise ValueError(f"no keycode for {key!r}")
        if len(key) == 1 and self.x11.XKeycodeToKeysym(self.dpy, code, 0) != keysym:
            return [self.x11.XKeysymToKeycode(self.dpy, KEYSYMS["shift"]), code]
        return [code]

    def key(self, combo: str, down: bool | None = None) -> None:
        """Press and release ``combo`` ("z", "ctrl+z", "return", "_"); ``down`` True/False
        only presses or only releases it."""
        parts = [combo] if combo == "+" else combo.split("+")
        codes = [c for k in parts for c in self._keycodes(k)]
        if down is None or down:
            for code in codes:
                self.xtst.XTestFakeKeyEvent(self.dpy, code, 1, 0)
        if down is None or not down:
            for code in reversed(codes):
                self.xtst.XTestFakeKeyEvent(self.dpy, code, 0, 0)
        self._sync()

    def type(self, text: str) -> None:
        for ch in text:
            self.key(ch)

    def move(self, x: float, y: float) -> None:
        """Move the pointer to screen pixel (x, y) (a window at 0, 0 with no decorations:
        its client pixels)."""
        self.xtst.XTestFakeMotionEvent(self.dpy, -1, int(round(x)), int(round(y)), 0)
        self._sync()

    def button(self, down: bool, button: int = 1) -> None:
        self.xtst.XTestFakeButtonEvent(self.dpy, button, 1 if down else 0, 0)
        self._sync()


def settle(frame: Callable[[], None], frames: int = 3) -> None:
    """Draw a few frames so the program handles the events sent (by frames, not seconds)."""
    for _ in range(frames):
        frame()
