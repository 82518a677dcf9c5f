"""Uniform values remembered per program, so a draw loop sets only the ones that change.

A GL program keeps its uniforms between draws, and moderngl's ``Uniform.value`` setter is
a few Python calls deep: with ~50 draws a frame, re-setting a material's unchanged
colour, specular and cut-off was a visible part of the renderer's own Python time.
The memory lives with the Program object (a weak mapping), so renderers sharing a
context's programs share it, and a hot-reloaded program starts with none.
"""

from __future__ import annotations

import weakref
from typing import Any, cast

import moderngl

_last: weakref.WeakKeyDictionary[moderngl.Program, dict[str, Any]] = weakref.WeakKeyDictionary()


def set_uniform(prog: moderngl.Program, name: str, value: Any) -> None:
    """Set a float / int / tuple uniform unless it already holds ``value`` (a name the
    program lacks, or optimized out, is skipped). Only correct while every write of that
    uniform goes through here: the renderer's material and texture-unit uniforms do."""
    seen = _last.get(prog)
    if seen is None:
        seen = _last[prog] = {}
    elif name in seen and seen[name] == value:
        return
    member = cast("moderngl.Uniform | None", prog.get(name, None))
    if member is not None:
        member.value = value
    seen[name] = value
