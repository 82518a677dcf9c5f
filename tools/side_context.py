"""A second OpenGL context beside Dear PyGui's, so a preview never holds up the UI frame.

On a software rasterizer (Mesa llvmpipe) each context has its own rasterizer threads
and its own queue of scenes. Drawn in Dear PyGui's own context, a preview's scene sits
in the queue ahead of the UI's, so every UI frame waits for the preview, and a draw
that samples what an earlier pass drew (the particles' composite) waits for that pass
on the calling thread. Drawn here instead (GLX, sharing textures with Dear PyGui's
context, issued from the main thread), the preview rasterizes beside the UI, and a
fence says when it is done: the caller issues the next step of the preview only then,
and the main thread never blocks on it.

Only GLX is supported (Dear PyGui on X11 and Xvfb); :func:`create` returns None with
the reason anywhere else, and the caller draws in Dear PyGui's context as before.
"""

from __future__ import annotations

import ctypes
import ctypes.util
from typing import Any

GLX_FBCONFIG_ID = 0x8013
GLX_PBUFFER_WIDTH, GLX_PBUFFER_HEIGHT = 0x8041, 0x8040
GLX_CONTEXT_MAJOR_VERSION, GLX_CONTEXT_MINOR_VERSION = 0x2091, 0x2092
GLX_CONTEXT_PROFILE_MASK, GLX_CONTEXT_CORE_PROFILE_BIT = 0x9126, 0x1
GL_SYNC_GPU_COMMANDS_COMPLETE = 0x9117
GL_ALREADY_SIGNALED, GL_CONDITION_SATISFIED = 0x911A, 0x911C


class _Glx:
    """The few GLX and GL entry points this needs, through ctypes (no GIL held while
    they run, unlike moderngl's)."""

    def __init__(self) -> None:
        gl_name, x11_name = ctypes.util.find_library("GL"), ctypes.util.find_library("X11")
        if not gl_name or not x11_name:
            raise OSError("libGL or libX11 not found")
        gl = self.gl = ctypes.CDLL(gl_name)
        self.x11 = ctypes.CDLL(x11_name)
        vp, ulong, cint = ctypes.c_void_p, ctypes.c_ulong, ctypes.c_int
        gl.glXGetCurrentDisplay.restype = vp
        gl.glXGetCurrentContext.restype = vp
        gl.glXGetCurrentDrawable.restype = ulong
        gl.glXGetCurrentReadDrawable.restype = ulong
        gl.glXGetProcAddressARB.restype = vp
        gl.glXGetProcAddressARB.argtypes = [ctypes.c_char_p]
        gl.glXQueryContext.argtypes = [vp, vp, cint, ctypes.POINTER(cint)]
        gl.glXChooseFBConfig.restype = ctypes.POINTER(vp)
        gl.glXChooseFBConfig.argtypes = [vp, cint, ctypes.POINTER(cint), ctypes.POINTER(cint)]
        gl.glXCreatePbuffer.restype = ulong
        gl.glXCreatePbuffer.argtypes = [vp, vp, ctypes.POINTER(cint)]
        gl.glXDestroyPbuffer.argtypes = [vp, ulong]
        gl.glXMakeContextCurrent.argtypes = [vp, ulong, ulong, vp]
        gl.glXMakeContextCurrent.restype = cint
        gl.glXDestroyContext.argtypes = [vp, vp]
        self.x11.XDefaultScreen.argtypes = [vp]
        self.x11.XFree.argtypes = [vp]

        def proc(name: bytes, restype: Any, *argtypes: Any) -> Any:
            address = gl.glXGetProcAddressARB(name)
            if not address:
                raise OSError(f"{name.decode()} not found")
            return ctypes.CFUNCTYPE(restype, *argtypes)(address)

        self.create_context = proc(b"glXCreateContextAttribsARB", vp, vp, vp, vp, cint, ctypes.POINTER(cint))
        self.fence_sync = proc(b"glFenceSync", vp, ctypes.c_uint, ctypes.c_uint)
        self.client_wait = proc(b"glClientWaitSync", ctypes.c_uint, vp, ctypes.c_uint, ctypes.c_uint64)
        self.delete_sync = proc(b"glDeleteSync", None, vp)
        self.flush = proc(b"glFlush", None)


class SideContext:
    """A core 3.3 context sharing objects with the context current when it was made (Dear
    PyGui's), with a tiny pbuffer to be current on. Switch with :meth:`enter`/:meth:`leave`
    on the main thread; ``ctx`` is its moderngl context."""

    def __init__(self) -> None:
        import moderngl

        glx = self.glx = _Glx()
        gl = glx.gl
        self.display = gl.glXGetCurrentDisplay()
        self.main = gl.glXGetCurrentContext()
        self.draw, self.read = gl.glXGetCurrentDrawable(), gl.glXGetCurrentReadDrawable()
        if not self.display or not self.main:
            raise OSError("no current GLX context to share with")
        fbconfig_id = ctypes.c_int()
        gl.glXQueryContext(self.display, self.main, GLX_FBCONFIG_ID, ctypes.byref(fbconfig_id))
        attributes = (ctypes.c_int * 3)(GLX_FBCONFIG_ID, fbconfig_id.value, 0)
        count = ctypes.c_int()
        configs = gl.glXChooseFBConfig(
            self.display, glx.x11.XDefaultScreen(self.display), attributes, ctypes.byref(count)
        )
        if not configs or count.value < 1:
            raise OSError("the shared context's framebuffer configuration was not found")
        config = configs[0]
        try:
            version = (ctypes.c_int * 7)(
                GLX_CONTEXT_PROFILE_MASK,
                GLX_CONTEXT_CORE_PROFILE_BIT,
                GLX_CONTEXT_MAJOR_VERSION,
                3,
                GLX_CONTEXT_MINOR_VERSION,
                3,
                0,
            )
            self.context = glx.create_context(self.display, config, self.main, 1, version)
            if not self.context:
                raise OSError("glXCreateContextAttribsARB failed")
            size = (ctypes.c_int * 5)(GLX_PBUFFER_WIDTH, 16, GLX_PBUFFER_HEIGHT, 16, 0)
            self.pbuffer = gl.glXCreatePbuffer(self.display, config, size)
        finally:
            glx.x11.XFree(configs)
        if not self.pbuffer:
            gl.glXDestroyContext(self.display, self.context)
            raise OSError("glXCreatePbuffer failed")
        self.enter()
        try:
            from ctypes.util import find_library

            from game.render.context import GL_REQUIRED, bind_some_framebuffer

            # a named libgl: never moderngl's default context (that is Dear PyGui's)
            # moderngl-stubs type each **settings value as a dict; the loader takes the library's name
            self.ctx = moderngl.create_context(require=GL_REQUIRED, libgl=find_library("GL"))  # type: ignore[arg-type]
            bind_some_framebuffer(self.ctx)
        finally:
            self.leave()

    def enter(self) -> None:
        """Make this context current (the main thread's GL calls now go here)."""
        if not self.glx.gl.glXMakeContextCurrent(self.display, self.pbuffer, self.pbuffer, self.context):
            raise OSError("glXMakeContextCurrent failed")

    def leave(self) -> None:
        """Make Dear PyGui's context current again."""
        self.glx.gl.glXMakeContextCurrent(self.display, self.draw, self.read, self.main)

    def fence(self) -> int:
        """A fence after everything issued so far (call while current), flushed so the
        rasterizer starts now."""
        fence = self.glx.fence_sync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0)
        self.glx.flush()
        return fence

    def done(self, fence: int) -> bool:
        """Whether a fence has been reached (never waits; any context of the share group)."""
        return self.glx.client_wait(fence, 0, 0) in (GL_ALREADY_SIGNALED, GL_CONDITION_SATISFIED)

    def delete(self, fence: int) -> None:
        self.glx.delete_sync(fence)


def create() -> tuple[SideContext | None, str | None]:
    """(side context, None), or (None, why not) when there is no GLX context to share."""
    try:
        return SideContext(), None
    except Exception as exc:  # ctypes, GLX and moderngl failures alike: the caller falls back
        return None, str(exc)
