"""The effect model and its file format, ``*.particle.json`` (version 1).

An effect is a tree of emitters; children are sub-emitters fired when a parent
particle is born, dies or collides. Every field, its default and its range is
documented in docs/particles.md. Loading validates everything and reports the
first problem as ``path: field: message`` (an :class:`EffectError`); saving writes
canonical, sorted JSON atomically, so a saved file loads back to an equal effect.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, overload

from game.assets.jsontext import JsonProblem, parse_json
from game.assets.pack import atomic_write_bytes
from game.particles.curves import Curve, Gradient
from game.particles.errors import EffectError

FORMAT_VERSION = 1
SHAPES = ("point", "sphere", "hemisphere", "cone", "box", "circle", "edge")
EMIT_FROM = ("volume", "surface")
BLENDS = ("additive", "alpha", "premultiplied")
SORTS = ("none", "distance", "oldest_first", "youngest_first")
SPACES = ("world", "local")
FLIPBOOK_MODES = ("fps", "lifetime")
TRIGGERS = ("birth", "death", "collision")
MAX_PARTICLES_LIMIT = 1_000_000

Vec3 = tuple[float, float, float]
RGBA = tuple[float, float, float, float]


@dataclass
class Range:
    """A value drawn uniformly from [min, max] per particle (a constant when equal)."""

    min: float
    max: float

    @classmethod
    def of(cls, value: float) -> Range:
        return cls(float(value), float(value))


@dataclass
class ColorRange:
    """A start colour drawn per particle between two RGBA colours (one random t)."""

    min: RGBA = (1.0, 1.0, 1.0, 1.0)
    max: RGBA = (1.0, 1.0, 1.0, 1.0)


@dataclass
class Burst:
    """``count`` particles at ``time`` (seconds into each loop), fired ``repeat`` times
    ``interval`` seconds apart."""

    time: float = 0.0
    count: int = 10
    repeat: int = 1
    interval: float = 0.1


@dataclass
class Emission:
    rate: Curve = field(default_factory=lambda: Curve.constant(10.0))  # per second, t in seconds
    bursts: list[Burst] = field(default_factory=list)
    duration: float = 1.0
    looping: bool = True
    start_delay: float = 0.0
    prewarm: bool = False
    max_particles: int = 1000


@dataclass
class Shape:
    """Where particles start, in the emitter's frame (+Y is the shape's axis)."""

    type: str = "point"
    radius: float = 0.5
    angle: float = 25.0  # cone half-angle, degrees
    size: Vec3 = (1.0, 1.0, 1.0)  # box edge lengths
    length: float = 1.0  # edge length (along X)
    emit_from: str = "volume"


@dataclass
class Start:
    """Initial values of each particle."""

    lifetime: Range = field(default_factory=lambda: Range.of(1.0))
    speed: Range = field(default_factory=lambda: Range.of(1.0))
    direction: Vec3 = (0.0, 1.0, 0.0)  # the shape's +Y axis is turned onto this
    spread: float = 0.0  # degrees of random deviation
    size: Range = field(default_factory=lambda: Range.of(0.2))
    rotation: Range = field(default_factory=lambda: Range.of(0.0))  # degrees
    angular_velocity: Range = field(default_factory=lambda: Range.of(0.0))  # degrees/s
    color: ColorRange = field(default_factory=ColorRange)


@dataclass
class Turbulence:
    strength: float = 0.0  # acceleration, m/s^2
    frequency: float = 1.0  # spatial frequency, 1/m
    scroll: float = 0.5  # how fast the field changes, 1/s


@dataclass
class Attractor:
    position: Vec3 = (0.0, 0.0, 0.0)  # emitter space
    strength: float = 1.0  # m/s^2 towards the point (negative repels)
    radius: float = 1.0  # full strength outside, fading to zero inside


@dataclass
class Vortex:
    axis: Vec3 = (0.0, 1.0, 0.0)
    center: Vec3 = (0.0, 0.0, 0.0)
    strength: float = 0.0  # tangential acceleration, m/s^2


@dataclass
class Forces:
    gravity: Vec3 = (0.0, 0.0, 0.0)
    drag: float = 0.0  # 1/s: velocity relaxes towards the wind
    wind: Vec3 = (0.0, 0.0, 0.0)
    turbulence: Turbulence = field(default_factory=Turbulence)
    attractors: list[Attractor] = field(default_factory=list)
    vortex: Vortex = field(default_factory=Vortex)


@dataclass
class OverLifetime:
    """Curves over normalized age (0 at birth, 1 at death) multiplying start values."""

    color: Gradient = field(default_factory=Gradient)
    size: Curve = field(default_factory=Curve)
    speed: Curve = field(default_factory=Curve)
    rotation_speed: Curve = field(default_factory=Curve)


@dataclass
class Flipbook:
    rows: int = 1
    cols: int = 1
    mode: str = "lifetime"
    fps: float = 30.0
    random_start: bool = False

    @property
    def frames(self) -> int:
        return self.rows * self.cols


@dataclass
class Render:
    texture: str | None = None  # relative to the effect file's folder
    blend: str = "additive"
    soft_fade: float = 0.0  # metres over which sprites fade into the depth buffer
    sort: str = "none"
    space: str = "world"


@dataclass
class Collision:
    enabled: bool = False
    play_plane: bool = True  # particles stay on their side of z = plane_z
    plane_z: float = 0.0
    floor: bool = True  # and above y = floor_height
    floor_height: float = 0.0
    bounce: float = 0.5  # kept share of the normal speed
    friction: float = 0.0  # lost share of the tangential speed
    kill: bool = False  # die on contact instead of bouncing


@dataclass
class SubEmitter:
    trigger: str
    emitter: Emitter


@dataclass
class Emitter:
    name: str = "emitter"
    seed: int = 0
    emission: Emission = field(default_factory=Emission)
    shape: Shape = field(default_factory=Shape)
    start: Start = field(default_factory=Start)
    forces: Forces = field(default_factory=Forces)
    over_lifetime: OverLifetime = field(default_factory=OverLifetime)
    flipbook: Flipbook = field(default_factory=Flipbook)
    render: Render = field(default_factory=Render)
    collision: Collision = field(default_factory=Collision)
    children: list[SubEmitter] = field(default_factory=list)


@dataclass
class Effect:
    name: str = "effect"
    emitters: list[Emitter] = field(default_factory=list)

    def walk(self) -> list[tuple[str, Emitter]]:
        """Every emitter with its field path, parents before children (a stable order)."""
        out: list[tuple[str, Emitter]] = []

        def visit(prefix: str, emitter: Emitter) -> None:
            out.append((prefix, emitter))
            for i, child in enumerate(emitter.children):
                visit(f"{prefix}.children[{i}].emitter", child.emitter)

        for i, emitter in enumerate(self.emitters):
            visit(f"emitters[{i}]", emitter)
        return out


# ----------------------------------------------------------------------------- reading


class _Reader:
    """Reads one JSON object, checking types and ranges, naming the field on error."""

    def __init__(self, path: str, where: str, data: Any) -> None:
        self.path, self.where = path, where
        if not isinstance(data, dict):
            raise EffectError(path, where or "(top)", "must be an object")
        self.data = data
        self.seen: set[str] = set()

    def at(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def fail(self, key: str, message: str) -> EffectError:
        return EffectError(self.path, self.at(key), message)

    def get(self, key: str) -> Any:
        self.seen.add(key)
        return self.data.get(key)

    def has(self, key: str) -> bool:
        return key in self.data

    def done(self) -> None:
        unknown = sorted(set(self.data) - self.seen)
        if unknown:
            raise self.fail(unknown[0], "unknown field")

    def sub(self, key: str) -> _Reader:
        value = self.get(key)
        return _Reader(self.path, self.at(key), {} if value is None else value)

    def number(
        self, key: str, default: float, lo: float | None = None, hi: float | None = None, above: float | None = None
    ) -> float:
        value = self.get(key)
        if value is None:
            return float(default)
        return _check_number(self, key, value, lo, hi, above)

    def integer(self, key: str, default: int, lo: int | None = None, hi: int | None = None) -> int:
        value = self.get(key)
        if value is None:
            return default
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(key, "must be an integer")
        if lo is not None and value < lo:
            raise self.fail(key, f"must be >= {lo}")
        if hi is not None and value > hi:
            raise self.fail(key, f"must be <= {hi}")
        return value

    def boolean(self, key: str, default: bool) -> bool:
        value = self.get(key)
        if value is None:
            return default
        if not isinstance(value, bool):
            raise self.fail(key, "must be true or false")
        return value

    def choice(self, key: str, default: str, options: tuple[str, ...]) -> str:
        value = self.get(key)
        if value is None:
            return default
        if value not in options:
            raise self.fail(key, f"must be one of {', '.join(options)}")
        return value

    def string(self, key: str, default: str | None) -> str | None:
        value = self.get(key)
        if value is None:
            return default
        if not isinstance(value, str) or not value:
            raise self.fail(key, "must be a non-empty string")
        return value

    @overload
    def vector(
        self,
        key: str,
        default: tuple[float, float, float],
        n: Literal[3] = 3,
        lo: float | None = None,
        hi: float | None = None,
    ) -> tuple[float, float, float]: ...
    @overload
    def vector(
        self,
        key: str,
        default: tuple[float, float, float, float],
        n: Literal[4],
        lo: float | None = None,
        hi: float | None = None,
    ) -> tuple[float, float, float, float]: ...
    def vector(
        self, key: str, default: tuple[float, ...], n: int = 3, lo: float | None = None, hi: float | None = None
    ) -> tuple[float, ...]:
        value = self.get(key)
        if value is None:
            return tuple(default)
        return _check_vector(self, key, value, n, lo, hi)

    def range(self, key: str, default: float, lo: float | None = None) -> Range:
        value = self.get(key)
        if value is None:
            return Range.of(default)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            v = _check_number(self, key, value, lo, None, None)
            return Range(v, v)
        if isinstance(value, dict):
            r = _Reader(self.path, self.at(key), value)
            if not r.has("min") or not r.has("max"):
                raise self.fail(key, "a range needs min and max")
            lo_v, hi_v = r.number("min", 0.0, lo), r.number("max", 0.0, lo)
            r.done()
            if hi_v < lo_v:
                raise self.fail(key + ".max", "must be >= min")
            return Range(lo_v, hi_v)
        raise self.fail(key, "must be a number or {min, max}")

    def curve(self, key: str, default: Curve, lo: float | None = None, t_max: float | None = 1.0) -> Curve:
        value = self.get(key)
        if value is None:
            return Curve(list(default.keys))
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return Curve.constant(_check_number(self, key, value, lo, None, None))
        if not isinstance(value, list) or not value:
            raise self.fail(key, "must be a number or a non-empty list of [t, value] keys")
        keys: list[tuple[float, float]] = []
        for i, item in enumerate(value):
            where = f"{key}[{i}]"
            if not isinstance(item, list) or len(item) != 2:
                raise self.fail(where, "a key must be [t, value]")
            t = _check_number(self, where + ".t", item[0], 0.0, t_max, None)
            v = _check_number(self, where + ".value", item[1], lo, None, None)
            if keys and t < keys[-1][0]:
                raise self.fail(where + ".t", "keys must be sorted by t")
            keys.append((t, v))
        return Curve(keys)

    def gradient(self, key: str) -> Gradient:
        value = self.get(key)
        if value is None:
            return Gradient()
        if not isinstance(value, list) or not value:
            raise self.fail(key, "must be a non-empty list of {t, color} stops")
        stops: list[tuple[float, tuple[float, float, float, float]]] = []
        for i, item in enumerate(value):
            r = _Reader(self.path, self.at(f"{key}[{i}]"), item)
            if not r.has("t") or not r.has("color"):
                raise self.fail(f"{key}[{i}]", "a stop needs t and color")
            t = r.number("t", 0.0, 0.0, 1.0)
            color = r.vector("color", (1, 1, 1, 1), 4, 0.0, None)
            r.done()
            if stops and t < stops[-1][0]:
                raise self.fail(f"{key}[{i}].t", "stops must be sorted by t")
            stops.append((t, color))
        return Gradient(stops)


def _check_number(r: _Reader, key: str, value: Any, lo: float | None, hi: float | None, above: float | None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise r.fail(key, "must be a number")
    value = float(value)
    if not math.isfinite(value):
        raise r.fail(key, "must be finite")
    if lo is not None and value < lo:
        raise r.fail(key, f"must be >= {_fmt(lo)}")
    if hi is not None and value > hi:
        raise r.fail(key, f"must be <= {_fmt(hi)}")
    if above is not None and value <= above:
        raise r.fail(key, f"must be > {_fmt(above)}")
    return value


@overload
def _check_vector(
    r: _Reader, key: str, value: Any, n: Literal[3], lo: float | None, hi: float | None
) -> tuple[float, float, float]: ...
@overload
def _check_vector(
    r: _Reader, key: str, value: Any, n: Literal[4], lo: float | None, hi: float | None
) -> tuple[float, float, float, float]: ...
@overload
def _check_vector(
    r: _Reader, key: str, value: Any, n: int, lo: float | None, hi: float | None
) -> tuple[float, ...]: ...
def _check_vector(r: _Reader, key: str, value: Any, n: int, lo: float | None, hi: float | None) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != n:
        raise r.fail(key, f"must be a list of {n} numbers")
    return tuple(_check_number(r, f"{key}[{i}]", v, lo, hi, None) for i, v in enumerate(value))


def _fmt(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else str(x)


def _read_color_range(r: _Reader, key: str) -> ColorRange:
    value = r.get(key)
    if value is None:
        return ColorRange()
    if isinstance(value, list):
        c = _check_vector(r, key, value, 4, 0.0, None)
        return ColorRange(c, c)
    if isinstance(value, dict):
        sub = _Reader(r.path, r.at(key), value)
        if not sub.has("min") or not sub.has("max"):
            raise r.fail(key, "a colour range needs min and max")
        lo, hi = sub.vector("min", (1, 1, 1, 1), 4, 0.0), sub.vector("max", (1, 1, 1, 1), 4, 0.0)
        sub.done()
        return ColorRange(lo, hi)
    raise r.fail(key, "must be [r, g, b, a] or {min, max}")


def _read_emitter(path: str, where: str, data: Any, depth: int = 0) -> Emitter:
    r = _Reader(path, where, data)
    if depth > 8:
        raise r.fail("children", "sub-emitters nest deeper than 8 levels")
    e = Emitter()
    e.name = r.string("name", "emitter") or "emitter"
    e.seed = r.integer("seed", 0, 0, 2**32 - 1)

    em = r.sub("emission")
    e.emission = Emission(
        rate=em.curve("rate", Curve.constant(10.0), lo=0.0, t_max=None),
        duration=em.number("duration", 1.0, above=0.0),
        looping=em.boolean("looping", True),
        start_delay=em.number("start_delay", 0.0, lo=0.0),
        prewarm=em.boolean("prewarm", False),
        max_particles=em.integer("max_particles", 1000, 1, MAX_PARTICLES_LIMIT),
    )
    bursts = em.get("bursts")
    bursts = [] if bursts is None else bursts
    if not isinstance(bursts, list):
        raise em.fail("bursts", "must be a list")
    for i, item in enumerate(bursts):
        b = _Reader(path, em.at(f"bursts[{i}]"), item)
        e.emission.bursts.append(
            Burst(
                time=b.number("time", 0.0, lo=0.0),
                count=b.integer("count", 10, 0, MAX_PARTICLES_LIMIT),
                repeat=b.integer("repeat", 1, 1, 100_000),
                interval=b.number("interval", 0.1, above=0.0),
            )
        )
        b.done()
    em.done()

    sh = r.sub("shape")
    e.shape = Shape(
        type=sh.choice("type", "point", SHAPES),
        radius=sh.number("radius", 0.5, lo=0.0),
        angle=sh.number("angle", 25.0, 0.0, 90.0),
        size=sh.vector("size", (1.0, 1.0, 1.0), 3, 0.0),
        length=sh.number("length", 1.0, lo=0.0),
        emit_from=sh.choice("emit_from", "volume", EMIT_FROM),
    )
    sh.done()

    st = r.sub("start")
    e.start = Start(
        lifetime=st.range("lifetime", 1.0, lo=0.0),
        speed=st.range("speed", 1.0),
        direction=st.vector("direction", (0.0, 1.0, 0.0)),
        spread=st.number("spread", 0.0, 0.0, 180.0),
        size=st.range("size", 0.2, lo=0.0),
        rotation=st.range("rotation", 0.0),
        angular_velocity=st.range("angular_velocity", 0.0),
        color=_read_color_range(st, "color"),
    )
    if e.start.lifetime.min <= 0.0:
        raise st.fail("lifetime", "must be > 0")
    if math.hypot(*e.start.direction) < 1e-9:
        raise st.fail("direction", "must not be zero")
    st.done()

    fo = r.sub("forces")
    tu = fo.sub("turbulence")
    turbulence = Turbulence(
        strength=tu.number("strength", 0.0, lo=0.0),
        frequency=tu.number("frequency", 1.0, lo=0.0),
        scroll=tu.number("scroll", 0.5),
    )
    tu.done()
    vo = fo.sub("vortex")
    vortex = Vortex(
        axis=vo.vector("axis", (0.0, 1.0, 0.0)),
        center=vo.vector("center", (0.0, 0.0, 0.0)),
        strength=vo.number("strength", 0.0),
    )
    if math.hypot(*vortex.axis) < 1e-9:
        raise vo.fail("axis", "must not be zero")
    vo.done()
    attractors = []
    items = fo.get("attractors")
    items = [] if items is None else items
    if not isinstance(items, list):
        raise fo.fail("attractors", "must be a list")
    for i, item in enumerate(items):
        a = _Reader(path, fo.at(f"attractors[{i}]"), item)
        attractors.append(
            Attractor(
                position=a.vector("position", (0.0, 0.0, 0.0)),
                strength=a.number("strength", 1.0),
                radius=a.number("radius", 1.0, lo=0.0),
            )
        )
        a.done()
    e.forces = Forces(
        gravity=fo.vector("gravity", (0.0, 0.0, 0.0)),
        drag=fo.number("drag", 0.0, lo=0.0),
        wind=fo.vector("wind", (0.0, 0.0, 0.0)),
        turbulence=turbulence,
        attractors=attractors,
        vortex=vortex,
    )
    fo.done()

    ol = r.sub("over_lifetime")
    e.over_lifetime = OverLifetime(
        color=ol.gradient("color"),
        size=ol.curve("size", Curve(), lo=0.0),
        speed=ol.curve("speed", Curve()),
        rotation_speed=ol.curve("rotation_speed", Curve()),
    )
    ol.done()

    fb = r.sub("flipbook")
    e.flipbook = Flipbook(
        rows=fb.integer("rows", 1, 1, 64),
        cols=fb.integer("cols", 1, 1, 64),
        mode=fb.choice("mode", "lifetime", FLIPBOOK_MODES),
        fps=fb.number("fps", 30.0, above=0.0),
        random_start=fb.boolean("random_start", False),
    )
    fb.done()

    re = r.sub("render")
    e.render = Render(
        texture=re.string("texture", None),
        blend=re.choice("blend", "additive", BLENDS),
        soft_fade=re.number("soft_fade", 0.0, lo=0.0),
        sort=re.choice("sort", "none", SORTS),
        space=re.choice("space", "world", SPACES),
    )
    re.done()

    co = r.sub("collision")
    e.collision = Collision(
        enabled=co.boolean("enabled", False),
        play_plane=co.boolean("play_plane", True),
        plane_z=co.number("plane_z", 0.0),
        floor=co.boolean("floor", True),
        floor_height=co.number("floor_height", 0.0),
        bounce=co.number("bounce", 0.5, 0.0, 2.0),
        friction=co.number("friction", 0.0, 0.0, 1.0),
        kill=co.boolean("kill", False),
    )
    co.done()

    children = r.get("children")
    children = [] if children is None else children
    if not isinstance(children, list):
        raise r.fail("children", "must be a list")
    for i, item in enumerate(children):
        c = _Reader(path, r.at(f"children[{i}]"), item)
        trigger = c.get("trigger")
        if trigger is None:
            raise c.fail("trigger", "required (birth, death or collision)")
        trigger = c.choice("trigger", "death", TRIGGERS)
        if c.get("emitter") is None:
            raise c.fail("emitter", "required")
        e.children.append(SubEmitter(trigger, _read_emitter(path, c.at("emitter"), c.data["emitter"], depth + 1)))
        c.done()
    r.done()
    return e


def effect_from_dict(data: Any, path: str = "<effect>") -> Effect:
    """Validate a decoded JSON document and build the effect (raises EffectError)."""
    r = _Reader(path, "", data)
    version = r.get("version")
    if version is None:
        raise r.fail("version", "required (this runtime reads version 1)")
    if version != FORMAT_VERSION:
        raise r.fail("version", f"unsupported version {version!r} (this runtime reads version 1)")
    name = r.string("name", Path(path).name.split(".")[0] or "effect") or "effect"
    emitters = r.get("emitters")
    if not isinstance(emitters, list) or not emitters:
        raise r.fail("emitters", "must be a non-empty list")
    effect = Effect(name, [_read_emitter(path, f"emitters[{i}]", e) for i, e in enumerate(emitters)])
    seen: set[str] = set()
    for where, emitter in effect.walk():
        if emitter.name in seen:
            raise EffectError(path, f"{where}.name", f"duplicate emitter name {emitter.name!r}")
        seen.add(emitter.name)
    r.done()
    return effect


def load_effect(path: str | os.PathLike[str]) -> Effect:
    """Read and validate a ``.particle.json`` file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise EffectError(str(path), "", exc.strerror or str(exc)) from None
    except UnicodeDecodeError:
        raise EffectError(str(path), "", "not UTF-8 text") from None
    try:
        data = parse_json(text)
    except JsonProblem as exc:
        where = f"line {exc.line}: " if exc.line is not None else ""
        raise EffectError(str(path), "", f"{where}invalid JSON: {exc.message}") from None
    return effect_from_dict(data, str(path))


# ----------------------------------------------------------------------------- writing


def _range_json(r: Range) -> Any:
    return r.min if r.min == r.max else {"min": r.min, "max": r.max}


def _color_json(c: ColorRange) -> Any:
    return list(c.min) if c.min == c.max else {"min": list(c.min), "max": list(c.max)}


def emitter_to_dict(e: Emitter) -> dict[str, Any]:
    """The canonical JSON form: every field written, so files are self-describing."""
    em, sh, st, fo, ol, fb, re, co = (
        e.emission,
        e.shape,
        e.start,
        e.forces,
        e.over_lifetime,
        e.flipbook,
        e.render,
        e.collision,
    )
    return {
        "name": e.name,
        "seed": e.seed,
        "emission": {
            "rate": em.rate.to_json(),
            "duration": em.duration,
            "looping": em.looping,
            "start_delay": em.start_delay,
            "prewarm": em.prewarm,
            "max_particles": em.max_particles,
            "bursts": [
                {"time": b.time, "count": b.count, "repeat": b.repeat, "interval": b.interval} for b in em.bursts
            ],
        },
        "shape": {
            "type": sh.type,
            "radius": sh.radius,
            "angle": sh.angle,
            "size": list(sh.size),
            "length": sh.length,
            "emit_from": sh.emit_from,
        },
        "start": {
            "lifetime": _range_json(st.lifetime),
            "speed": _range_json(st.speed),
            "direction": list(st.direction),
            "spread": st.spread,
            "size": _range_json(st.size),
            "rotation": _range_json(st.rotation),
            "angular_velocity": _range_json(st.angular_velocity),
            "color": _color_json(st.color),
        },
        "forces": {
            "gravity": list(fo.gravity),
            "drag": fo.drag,
            "wind": list(fo.wind),
            "turbulence": {
                "strength": fo.turbulence.strength,
                "frequency": fo.turbulence.frequency,
                "scroll": fo.turbulence.scroll,
            },
            "attractors": [
                {"position": list(a.position), "strength": a.strength, "radius": a.radius} for a in fo.attractors
            ],
            "vortex": {"axis": list(fo.vortex.axis), "center": list(fo.vortex.center), "strength": fo.vortex.strength},
        },
        "over_lifetime": {
            "color": ol.color.to_json(),
            "size": ol.size.to_json(),
            "speed": ol.speed.to_json(),
            "rotation_speed": ol.rotation_speed.to_json(),
        },
        "flipbook": {"rows": fb.rows, "cols": fb.cols, "mode": fb.mode, "fps": fb.fps, "random_start": fb.random_start},
        "render": {
            "texture": re.texture,
            "blend": re.blend,
            "soft_fade": re.soft_fade,
            "sort": re.sort,
            "space": re.space,
        },
        "collision": {
            "enabled": co.enabled,
            "play_plane": co.play_plane,
            "plane_z": co.plane_z,
            "floor": co.floor,
            "floor_height": co.floor_height,
            "bounce": co.bounce,
            "friction": co.friction,
            "kill": co.kill,
        },
        "children": [{"trigger": c.trigger, "emitter": emitter_to_dict(c.emitter)} for c in e.children],
    }


def effect_to_dict(effect: Effect) -> dict[str, Any]:
    return {"version": FORMAT_VERSION, "name": effect.name, "emitters": [emitter_to_dict(e) for e in effect.emitters]}


def effect_to_json(effect: Effect) -> str:
    return json.dumps(effect_to_dict(effect), indent=2, sort_keys=True) + "\n"


def save_effect(effect: Effect, path: str | os.PathLike[str]) -> None:
    """Write the effect atomically (readers see the old file or the new one)."""
    atomic_write_bytes(path, effect_to_json(effect).encode("utf-8"))
