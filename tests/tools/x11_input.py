"""Real X input for the GUI tests: pointer moves, clicks and key strokes sent through the
X server's XTEST extension (what xdotool does), so the programs receive them exactly as
they receive a user's. ctypes over libX11 and libXtst; no Python X bindings needed.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import time

_KEYSYMS = {
    "Return": 0xFF0D,
    "Tab": 0xFF09,
    "Escape": 0xFF1B,
    "BackSpace": 0xFF08,
    "Delete": 0xFFFF,
    "Control_L": 0xFFE3,
    "Shift_L": 0xFFE1,
    "Home": 0xFF50,
    "End": 0xFF57,
    "Left": 0xFF51,
    "Right": 0xFF53,
    "period": 0x2E,
    "minus": 0x2D,
    "space": 0x20,
}


class XInput:
    """One connection to ``display`` sending synthetic (XTEST) input events."""

    def __init__(self, display: str) -> None:
        x11_name = ctypes.util.find_library("X11")
        xtst_name = ctypes.util.find_library("Xtst")
        if not x11_name or not xtst_name:
            raise OSError("libX11 or libXtst not found")
        self.x11 = ctypes.CDLL(x11_name)
        self.xtst = ctypes.CDLL(xtst_name)
        self.x11.XOpenDisplay.restype = ctypes.c_void_p
        self.x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
        self.x11.XKeysymToKeycode.argtypes = [ctypes.c_void_p, ctypes.c_ulong]
        self.x11.XKeysymToKeycode.restype = ctypes.c_ubyte
        self.x11.XFlush.argtypes = [ctypes.c_void_p]
        self.x11.XSync.argtypes = [ctypes.c_void_p, ctypes.c_int]
        self.x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
        self.xtst.XTestFakeMotionEvent.argtypes = [
            ctypes.c_void_p,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_ulong,
        ]
        self.xtst.XTestFakeButtonEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_ulong]
        self.xtst.XTestFakeKeyEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_ulong]
        self.x11.XAutoRepeatOff.argtypes = [ctypes.c_void_p]
        self.dpy = self.x11.XOpenDisplay(display.encode())
        if not self.dpy:
            raise OSError(f"cannot open display {display}")
        # A key held past the repeat delay (a slow frame under load) would type twice: the
        # tests' own X servers press each key exactly once.
        self.x11.XAutoRepeatOff(self.dpy)
        self._flush()

    def close(self) -> None:
        if self.dpy:
            self.x11.XCloseDisplay(self.dpy)
            self.dpy = None

    def _flush(self) -> None:
        self.x11.XSync(self.dpy, 0)

    def move(self, x: float, y: float) -> None:
        """Move the pointer to screen pixel (x, y)."""
        self.xtst.XTestFakeMotionEvent(self.dpy, -1, int(round(x)), int(round(y)), 0)
        self._flush()

    def button(self, down: bool, button: int = 1) -> None:
        self.xtst.XTestFakeButtonEvent(self.dpy, button, 1 if down else 0, 0)
        self._flush()

    def _keycode(self, key: str) -> int:
        sym = _KEYSYMS.get(key)
        if sym is None:
            if len(key) != 1:
                raise ValueError(f"unknown key {key!r}")
            sym = ord(key)
        code = self.x11.XKeysymToKeycode(self.dpy, sym)
        if not code:
            raise ValueError(f"no keycode for {key!r}")
        return code

    def key(self, key: str, down: bool) -> None:
        self.xtst.XTestFakeKeyEvent(self.dpy, self._keycode(key), 1 if down else 0, 0)
        self._flush()


def pump(frame, frames: int = 2) -> None:
    """Let the program see what was sent: a short pause and a few of its frames."""
    for _ in range(frames):
        time.sleep(0.01)
        frame()
