"""Ground and wall contact of one body (and its position and velocity), read straight from chipmunk.

pymunk's ``Body.each_arbiter`` wraps every arbiter in a Python ``Arbiter``, every shape
in a ``Shape`` lookup and every vector in a ``Vec2d``: with 50 characters that was
about 1 ms a step. This reads the same C accessors (``cpArbiterGetShapes``,
``cpArbiterGetNormal``, ...) through pymunk's own cffi module with one shared callback,
so the answers are the same numbers in the same order. Not reentrant (one game thread).
"""

from __future__ import annotations

from typing import Any

import pymunk
from pymunk._chipmunk import ffi, lib  # type: ignore[import-not-found]

_first = ffi.new("cpShape *[1]")
_second = ffi.new("cpShape *[1]")
_DYNAMIC = lib.CP_BODY_TYPE_DYNAMIC
# [the sensing body's cpShape, grounded, wall, ground velocity]: written by _visit
_state: list[Any] = [None, False, 0, (0.0, 0.0)]


@ffi.callback("cpBodyArbiterIteratorFunc")
def _visit(_body: Any, arbiter: Any, _data: Any) -> None:
    lib.cpArbiterGetShapes(arbiter, _first, _second)
    mine = _first[0] == _state[0]
    other = _second[0] if mine else _first[0]
    if lib.cpShapeGetSensor(other):
        return
    normal = lib.cpArbiterGetNormal(arbiter)
    nx, ny = (normal.x, normal.y) if mine else (-normal.x, -normal.y)
    if ny < -0.6:  # pushing down on something: ground
        _state[1] = True
        body = lib.cpShapeGetBody(other)
        if lib.cpBodyGetType(body) != _DYNAMIC:
            v = lib.cpBodyGetVelocity(body)
            _state[3] = (v.x, v.y)
        else:
            _state[3] = (0.0, 0.0)
    elif abs(nx) > 0.8:
        _state[2] = 1 if nx > 0 else -1


def sense(body: pymunk.Body, shape: pymunk.Shape) -> tuple[bool, int, tuple[float, float]]:
    """(grounded, wall -1/0/+1, ground velocity) from ``body``'s arbiters this step, as
    seen from ``shape``: a downward normal onto a non-sensor is ground (the last such
    contact gives the velocity; a dynamic ground gives none), a sideways one a wall."""
    _state[:] = [shape._shape, False, 0, (0.0, 0.0)]
    lib.cpBodyEachArbiter(body._body, _visit, ffi.NULL)
    _state[0] = None
    return _state[1], _state[2], _state[3]


def position(body: pymunk.Body) -> tuple[float, float]:
    """``body.position`` as a plain tuple, without the Vec2d (the characters' hot read)."""
    p = lib.cpBodyGetPosition(body._body)
    return (p.x, p.y)


def velocity(body: pymunk.Body) -> tuple[float, float]:
    """``body.velocity`` as a plain tuple, without the Vec2d."""
    v = lib.cpBodyGetVelocity(body._body)
    return (v.x, v.y)


def set_velocity(body: pymunk.Body, vx: float, vy: float) -> None:
    """``body.velocity = (vx, vy)`` without pymunk's per-attribute ``__setattr__`` hook."""
    lib.cpBodySetVelocity(body._body, (vx, vy))
