"""GLSL loading from shaders/ (shipped as package data): a tiny ``#include "file"`` step, file:line errors, hot reload.

Each stage is one file (``mesh.vert``, ``mesh.frag``); shared code lives in
``shaders/common/*.glsl`` and is pulled in with ``#include "common/lighting.glsl"``
(paths relative to the including file, then to the shader root; each file is included
once per stage).  Every line of the expanded source remembers which file and line it
came from, so a driver message such as ``0:57(12): error: ...`` is reported as
``shaders/common/lighting.glsl:14: error: ...``.  :meth:`ShaderLibrary.reload_changed`
recompiles programs whose files changed on disk (by mtime) and keeps the old program
when the new source does not compile, so a typo never kills a running game.
"""

from __future__ import annotations

import contextlib
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import moderngl

from game.engine.packagedata import data_dir

# package data game/shaders (the top-level shaders/ folder of the source tree)
SHADER_ROOT = data_dir("game", "shaders", "shaders").resolve()

_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*$')
_VERSION = re.compile(r"^\s*#\s*version\b")
# Mesa: "0:12(5): error: ..."; NVIDIA: "0(12) : error ..."; AMD/Intel: "ERROR: 0:12: ..."
_DRIVER_LINE = re.compile(r"(?:^|\s)\d+[:(](\d+)[)(:]")
_STAGE_HEADING = {"vertex_shader": "vertex", "fragment_shader": "fragment", "geometry_shader": "geometry"}


def uniform(prog: moderngl.Program, name: str) -> moderngl.Uniform:
    """``prog[name]`` as the Uniform it is: moderngl types a lookup as any kind of program member."""
    return cast(moderngl.Uniform, prog[name])


class ShaderError(Exception):
    """A shader that does not load, compile or link; the message names GLSL file:line."""


@dataclass
class ExpandedSource:
    """GLSL text after includes, with the (file, line) each output line came from."""

    text: str
    origins: list[tuple[str, int]]
    files: set[Path] = field(default_factory=set)

    def origin(self, line: int) -> tuple[str, int]:
        """Map a 1-based line of the expanded text back to (file, line)."""
        if 1 <= line <= len(self.origins):
            return self.origins[line - 1]
        return self.origins[-1] if self.origins else ("?", line)


def _display(path: Path) -> str:
    try:
        return str(path.relative_to(SHADER_ROOT.parent))
    except ValueError:
        return str(path)


def expand(path: Path, root: Path, defines: dict[str, object] | None = None) -> ExpandedSource:
    """Read a stage file, splice includes, insert ``#define``s right after ``#version``."""
    out_lines: list[str] = []
    origins: list[tuple[str, int]] = []
    files: set[Path] = set()

    def visit(file: Path, stack: tuple[Path, ...], site: tuple[str, int] | None) -> None:
        file = file.resolve()
        if file in stack:
            assert site is not None  # only the top file has no site, and it starts the stack
            raise ShaderError(f"{site[0]}:{site[1]}: include cycle through {_display(file)}")
        if file in files:
            return
        try:
            text = file.read_text(encoding="utf-8")
        except OSError as exc:
            where = f"{site[0]}:{site[1]}: " if site else ""
            raise ShaderError(f"{where}cannot read shader {_display(file)}: {exc.strerror}") from None
        files.add(file)
        name = _display(file)
        for number, line in enumerate(text.splitlines(), start=1):
            match = _INCLUDE.match(line)
            if match:
                target = file.parent / match.group(1)
                if not target.exists():
                    target = root / match.group(1)
                visit(target, stack + (file,), (name, number))
                continue
            out_lines.append(line)
            origins.append((name, number))
            if _VERSION.match(line) and not stack:
                for key, value in sorted((defines or {}).items()):
                    out_lines.append(f"#define {key} {value}" if value is not None else f"#define {key}")
                    origins.append(("<defines>", 0))

    visit(path, (), None)
    if not out_lines or not _VERSION.match(out_lines[0]):
        raise ShaderError(f"{_display(path)}:1: first line must be #version 330 core (or later)")
    return ExpandedSource("\n".join(out_lines) + "\n", origins, files)


def map_driver_log(log: str, source: ExpandedSource) -> list[str]:
    """Turn a driver info log into ``file:line: message`` lines."""
    result = []
    for raw in log.splitlines():
        raw = raw.strip()
        if not raw or set(raw) <= {"="} or raw in _STAGE_HEADING or raw.startswith("GLSL Compiler failed"):
            continue
        match = _DRIVER_LINE.search(raw)
        if match:
            file, line = source.origin(int(match.group(1)))
            message = raw[match.end() :].lstrip(" :")
            result.append(f"{file}:{line}: {message}")
        else:
            result.append(raw)
    return result


@dataclass
class _Entry:
    program: moderngl.Program
    stages: dict[str, str]
    defines: dict[str, object]
    varyings: tuple[str, ...]
    mtimes: dict[Path, float]
    generation: int = 0


class ShaderLibrary:
    """Compiled programs keyed by (stage files, defines, varyings), loaded from shaders/."""

    def __init__(self, ctx: moderngl.Context, root: str | os.PathLike[str] | None = None) -> None:
        self.ctx = ctx
        self.root = Path(root).resolve() if root else SHADER_ROOT
        self._entries: dict[tuple, _Entry] = {}
        self.reloads = 0  # bumped whenever any program is replaced (VAO caches key on it)

    def program(
        self,
        vertex: str,
        fragment: str | None = None,
        *,
        geometry: str | None = None,
        defines: Mapping[str, object] | None = None,
        varyings: tuple[str, ...] | list[str] = (),
    ) -> moderngl.Program:
        """The program for these stage files (names relative to the shader root), cached."""
        defines = dict(defines or {})
        stages = {"vertex": vertex}
        if fragment:
            stages["fragment"] = fragment
        if geometry:
            stages["geometry"] = geometry
        key = (tuple(sorted(stages.items())), tuple(sorted(defines.items())), tuple(varyings))
        entry = self._entries.get(key)
        if entry is None:
            prog, mtimes = self._build(stages, defines, tuple(varyings))
            entry = self._entries[key] = _Entry(prog, stages, defines, tuple(varyings), mtimes)
        return entry.program

    def generation(self, program: moderngl.Program) -> int:
        """Bumped on each hot reload of the program, so VAO caches can notice."""
        for entry in self._entries.values():
            if entry.program is program:
                return entry.generation
        return 0

    def _build(
        self, stages: dict[str, str], defines: dict[str, object], varyings: tuple[str, ...]
    ) -> tuple[moderngl.Program, dict[Path, float]]:
        sources = {stage: expand(self.root / name, self.root, defines) for stage, name in stages.items()}
        # Compile each stage alone first so an error is attributed to the right file.
        for stage, src in sources.items():
            self._check_stage(stage, src)
        try:
            prog = self.ctx.program(
                vertex_shader=sources["vertex"].text,
                fragment_shader=sources["fragment"].text if "fragment" in sources else None,
                geometry_shader=sources["geometry"].text if "geometry" in sources else None,
                varyings=varyings or (),
            )
        except moderngl.Error as exc:
            names = " + ".join(_display(self.root / n) for n in stages.values())
            detail = "; ".join(
                line.strip() for line in str(exc).splitlines() if line.strip() and not set(line.strip()) <= {"="}
            )
            raise ShaderError(f"{names}: link failed: {detail}") from None
        mtimes: dict[Path, float] = {}
        for src in sources.values():
            for f in src.files:
                mtimes[f] = f.stat().st_mtime_ns
        return prog, mtimes

    def _check_stage(self, stage: str, src: ExpandedSource) -> None:
        kwargs: dict[str, Any] | None = {
            "vertex": {"vertex_shader": src.text},
            "fragment": {"vertex_shader": _TRIVIAL_VERT, "fragment_shader": src.text},
            "geometry": None,
        }[stage]
        if kwargs is None:
            return
        try:
            self.ctx.program(**kwargs).release()
        except moderngl.Error as exc:
            message = str(exc)
            if (
                stage == "fragment"
                and "vertex_shader" in message.split("fragment_shader")[0]
                and "fragment_shader" not in message
            ):
                raise ShaderError(f"internal: trivial vertex shader failed: {message}") from None
            if "link" in message.lower() and "compiler failed" not in message.lower():
                return  # linking against the trivial stage may fail; the real link reports it
            lines = map_driver_log(message, src)
            raise ShaderError("\n".join(lines) if lines else message) from None

    def changed(self) -> list[tuple]:
        """Keys of programs with a source file newer than when it was compiled."""
        stale = []
        for key, entry in self._entries.items():
            for path, mtime in entry.mtimes.items():
                try:
                    if path.stat().st_mtime_ns != mtime:
                        stale.append(key)
                        break
                except OSError:
                    stale.append(key)
                    break
        return stale

    def reload_changed(self) -> list[str]:
        """Recompile programs whose files changed; returns error lines (old program kept)."""
        errors = []
        for key in self.changed():
            entry = self._entries[key]
            try:
                prog, mtimes = self._build(entry.stages, entry.defines, entry.varyings)
            except ShaderError as exc:
                errors.append(str(exc))
                for path in entry.mtimes:  # do not retry until the file changes again
                    with contextlib.suppress(OSError):
                        entry.mtimes[path] = path.stat().st_mtime_ns
                continue
            entry.program.release()
            entry.program, entry.mtimes = prog, mtimes
            entry.generation += 1
            self.reloads += 1
        return errors


_TRIVIAL_VERT = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n"
