"""Renderer objects shared per GL context (shader library, default textures, vertex arrays).

Kept apart from ``ctx.extra`` so the application may use that freely; entries go away
with their context.
"""

from __future__ import annotations

import weakref
from typing import Any

import moderngl

_per_context: weakref.WeakKeyDictionary[moderngl.Context, dict[Any, Any]] = weakref.WeakKeyDictionary()


def context_cache(ctx: moderngl.Context) -> dict[Any, Any]:
    """Renderer objects shared per GL context (shader library, defaults), leaving ctx.extra
    free for the application."""
    cache = _per_context.get(ctx)
    if cache is None:
        cache = _per_context[ctx] = {}
    return cache
