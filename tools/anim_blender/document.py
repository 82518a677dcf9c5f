"""The edited model: per-animation settings with undo/redo, saved into anim.toml.

A document is one model source folder (one ``.md5mesh``, its ``.md5anim`` files, an
optional anim.toml named after the mesh or the folder: the compiler's rule,
:func:`tools.asset_compiler.model.anim_toml.anim_toml_path`). Opening bakes the folder once with the compiler's own
code, so the joints, clips and the settings the game would get are exactly the bake's.
Edits change an immutable snapshot of every animation's settings; undo and redo hold
whole snapshots (a model has a few dozen animations at most). Saving rewrites only the
keys that changed through tomlkit (comments and layout kept), atomically, checks the
result with the compiler's parser, and rebuilds the model's pack with the compiler.
No GUI here: the Dear PyGui view in ``app.py`` calls these methods.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import tomlkit

from game.assets.model import SKELETON_PARENTS
from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.model.anim_toml import anim_toml_path, parse_anim_toml

MAX_UNDO = 500
MAX_FADE = 10.0
HEADER = (
    "# {name}: how each animation is played and blended (docs/anim-toml.md).\n"
    "# Written by the animation blender (sweetwater-anim).\n"
)


class DocumentError(Exception):
    """A model that cannot be opened or saved, or a refused edit: ``str()`` is one line."""


@dataclass(frozen=True)
class ClipSettings:
    """What anim.toml says about one animation, with prioritized joints resolved."""

    priority: int
    loop: bool
    fade: float
    prioritized: frozenset[int]
    explicit: bool  # prioritized written in the file (else: the anim's flagged joints)


@dataclass(frozen=True)
class ClipInfo:
    """Read-only facts about one animation from the bake."""

    name: str
    frames: int
    frame_rate: float
    duration: float


Snapshot = dict[str, ClipSettings]


class AnimDocument:
    """One model folder being edited."""

    def __init__(
        self,
        folder: Path,
        meta: dict[str, Any],
        arrays: dict[str, Any],
        toml_text: str | None,
        warnings: list[str],
        toml_path: Path | None = None,
    ) -> None:
        self.folder = folder
        self.name = folder.name  # the pack's name, as the compiler's build names it
        self.toml_path = toml_path if toml_path is not None else folder / f"{folder.name}.anim.toml"
        self.meta = meta
        self.arrays = arrays
        self.warnings = warnings
        self.joint_names: list[str] = list(meta["joints"])
        self.parents: list[int] = [int(p) for p in arrays[SKELETON_PARENTS]]
        self.children: list[list[int]] = [[] for _ in self.joint_names]
        for j, p in enumerate(self.parents):
            if p >= 0:
                self.children[p].append(j)
        self.depth = [0] * len(self.parents)
        for j, p in enumerate(self.parents):
            self.depth[j] = self.depth[p] + 1 if p >= 0 else 0
        self.clips: dict[str, ClipInfo] = {}
        settings: Snapshot = {}
        written = _written_tables(toml_text)
        for info in meta["animations"]:
            name = info["name"]
            self.clips[name] = ClipInfo(name, int(info["frames"]), float(info["frame_rate"]), float(info["duration"]))
            settings[name] = ClipSettings(
                priority=int(info["priority"]),
                loop=bool(info["loop"]),
                fade=float(info["fade"]),
                prioritized=frozenset(int(j) for j in info["prioritized"]),
                explicit="prioritized" in written.get(name, ()),
            )
        self.settings: Snapshot = settings
        self.saved: Snapshot = dict(settings)
        self.toml_text = toml_text
        self.undo_stack: list[tuple[str, Snapshot]] = []
        self.redo_stack: list[tuple[str, Snapshot]] = []
        self.revision = 0  # bumps on every change: the preview re-applies settings

    # ------------------------------------------------------------------ opening
    @classmethod
    def open(cls, folder: str | os.PathLike[str]) -> AnimDocument:
        """Bake a model folder with the compiler (raises DocumentError with its one line)."""
        from tools.asset_compiler.model.bake import bake_folder

        folder = Path(folder).resolve()
        if not folder.is_dir():
            raise DocumentError(f"{folder}: not a folder (open a model's source folder)")
        warnings = BuildWarnings()
        try:
            meta, arrays = bake_folder(folder, warnings)
        except SourceError as exc:
            raise DocumentError(str(exc)) from None
        except (OSError, ValueError) as exc:
            raise DocumentError(f"{folder}: cannot bake: {exc}") from None
        if not meta["animations"]:
            raise DocumentError(f"{folder}: no .md5anim files beside the mesh")
        toml_path = anim_toml_path(folder, next(folder.glob("*.md5mesh")))  # the bake checked both
        text = toml_path.read_text(encoding="utf-8") if toml_path.exists() else None
        return cls(folder, meta, arrays, text, list(warnings.lines), toml_path)

    # ------------------------------------------------------------------ state
    @property
    def dirty(self) -> bool:
        return self.settings != self.saved

    @property
    def animation_names(self) -> list[str]:
        return list(self.clips)

    def subtree(self, joint: int) -> list[int]:
        """The joint and every joint below it."""
        out, stack = [], [joint]
        while stack:
            j = stack.pop()
            out.append(j)
            stack.extend(reversed(self.children[j]))
        return sorted(out)

    def patterns(self, name: str) -> list[str]:
        """The prioritized joints of an animation as anim.toml patterns, shortest form:
        ``"name/**"`` for every whole selected subtree, plain names for the rest."""
        chosen = self.settings[name].prioritized
        out: list[str] = []
        covered: set[int] = set()
        for j in range(len(self.joint_names)):
            if j in covered or j not in chosen:
                continue
            below = self.subtree(j)
            if len(below) > 1 and all(k in chosen for k in below):
                out.append(f"{self.joint_names[j]}/**")
                covered.update(below)
            else:
                out.append(self.joint_names[j])
        return out

    # ------------------------------------------------------------------ edits
    def _edit(self, label: str, name: str, merge: bool = False, **changes: Any) -> bool:
        if name not in self.settings:
            raise DocumentError(f"no animation '{name}' in {self.name}")
        current = self.settings[name]
        new = replace(current, **changes)
        if new == current:
            return False
        if merge and self.undo_stack and self.undo_stack[-1][0] == label:
            pass  # one drag is one undo step
        else:
            self.undo_stack.append((label, self.settings))
            del self.undo_stack[:-MAX_UNDO]
        self.redo_stack.clear()
        self.settings = {**self.settings, name: new}
        self.revision += 1
        return True

    def set_priority(self, name: str, priority: int) -> bool:
        if isinstance(priority, bool) or int(priority) != priority or not 0 <= priority <= 4:
            raise DocumentError(f"priority must be an integer 0..4, not {priority!r}")
        return self._edit(f"priority of {name}", name, priority=int(priority))

    def set_loop(self, name: str, loop: bool) -> bool:
        return self._edit(f"loop of {name}", name, loop=bool(loop))

    def set_fade(self, name: str, fade: float, merge: bool = False) -> bool:
        fade = round(float(fade), 4)
        if not 0.0 <= fade <= MAX_FADE:
            raise DocumentError(f"fade must be seconds in 0..{MAX_FADE:g}, not {fade!r}")
        return self._edit(f"fade of {name}", name, merge=merge, fade=fade)

    def set_joints(self, name: str, joints: list[int] | frozenset[int], on: bool) -> bool:
        """Add (on) or remove joints from an animation's prioritized set."""
        bad = [j for j in joints if not 0 <= j < len(self.joint_names)]
        if bad:
            raise DocumentError(f"no joint {bad[0]} in {self.name}")
        chosen = set(self.settings[name].prioritized)
        chosen = chosen | set(joints) if on else chosen - set(joints)
        return self._edit(f"prioritized joints of {name}", name, prioritized=frozenset(chosen), explicit=True)

    def set_joint(self, name: str, joint: int, on: bool) -> bool:
        return self.set_joints(name, [joint], on)

    def set_subtree(self, name: str, joint: int, on: bool) -> bool:
        return self.set_joints(name, self.subtree(joint), on)

    def undo(self) -> str | None:
        """Go back one edit; returns what was undone (None when there is nothing)."""
        if not self.undo_stack:
            return None
        label, before = self.undo_stack.pop()
        self.redo_stack.append((label, self.settings))
        self.settings = before
        self.revision += 1
        return label

    def revert(self) -> bool:
        """Back to the saved settings, as one undoable step; False when there is nothing to revert."""
        if not self.dirty:
            return False
        self.undo_stack.append(("revert", self.settings))
        del self.undo_stack[:-MAX_UNDO]
        self.redo_stack.clear()
        self.settings = dict(self.saved)
        self.revision += 1
        return True

    def redo(self) -> str | None:
        if not self.redo_stack:
            return None
        label, after = self.redo_stack.pop()
        self.undo_stack.append((label, self.settings))
        self.settings = after
        self.revision += 1
        return label

    # ------------------------------------------------------------------ saving
    def render_toml(self) -> str:
        """anim.toml text for the current settings: the file as it is, with only the
        changed keys rewritten (tomlkit keeps comments, order and layout)."""
        doc = (
            tomlkit.parse(self.toml_text)
            if self.toml_text is not None
            else tomlkit.parse(HEADER.format(name=self.name))
        )
        for name in self.clips:
            now, before = self.settings[name], self.saved[name]
            if now == before:
                continue
            if "animations" not in doc:
                doc["animations"] = tomlkit.table(is_super_table=True)
            animations = doc["animations"]
            created = name not in animations
            if created:
                animations[name] = tomlkit.table()
            table = animations[name]
            for key, value, old in (
                ("priority", now.priority, before.priority),
                ("loop", now.loop, before.loop),
                ("fade", now.fade, before.fade),
            ):
                if value != old or created:
                    table[key] = value
            if now.explicit and (now.prioritized != before.prioritized or not before.explicit):
                table["prioritized"] = self.patterns(name)
            elif not now.explicit and "prioritized" in table:
                del table["prioritized"]
        return tomlkit.dumps(doc)

    def save(self, out_root: str | os.PathLike[str]) -> Path:
        """Write anim.toml atomically, check it, and rebuild the pack under out_root.

        Returns the pack's path. Raises DocumentError (one line) when the written file
        does not parse or the bake fails; the previous file is kept in the first case.
        """
        text = self.render_toml()
        tmp = self.toml_path.with_name(self.toml_path.name + ".tmp")
        try:
            tmp.write_text(text, encoding="utf-8")
            try:
                parse_anim_toml(tmp)
            except SourceError as exc:
                raise DocumentError(f"not saved, the result would not parse: {exc}") from None
            os.replace(tmp, self.toml_path)
        except OSError as exc:
            raise DocumentError(f"{self.toml_path}: cannot write: {exc}") from None
        finally:
            if tmp.exists():
                tmp.unlink()
        self.toml_text = text
        self.saved = dict(self.settings)
        return self.rebuild_pack(out_root)

    def save_as(self, folder: str | os.PathLike[str]) -> Path:
        """Copy this model's source files into a new ``folder`` and write the edited
        anim.toml there (named after the .md5mesh, the compiler's rule); this document
        and its folder are left as they are. Returns the new folder's anim.toml."""
        import shutil

        folder = Path(folder).resolve()
        if folder == self.folder:
            raise DocumentError(f"{folder}: that is this model's folder (use Save)")
        if folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
            raise DocumentError(f"{folder}: already exists (choose a new folder name)")
        mesh = next(self.folder.glob("*.md5mesh"))
        text = self.render_toml()
        try:
            parse_check = folder.parent / f".{folder.name}.anim.toml.tmp"
            folder.parent.mkdir(parents=True, exist_ok=True)
            parse_check.write_text(text, encoding="utf-8")
            try:
                parse_anim_toml(parse_check)
            except SourceError as exc:
                raise DocumentError(f"not saved, the result would not parse: {exc}") from None
            finally:
                parse_check.unlink()
            folder.mkdir(parents=True, exist_ok=True)
            for source in sorted(self.folder.iterdir()):
                if source.is_file() and not source.name.endswith((".anim.toml", ".tmp")):
                    shutil.copy2(source, folder / source.name)
            toml_path = folder / f"{mesh.stem}.anim.toml"
            toml_path.write_text(text, encoding="utf-8")
        except OSError as exc:
            raise DocumentError(f"{folder}: cannot write: {exc}") from None
        return toml_path

    def rebuild_pack(self, out_root: str | os.PathLike[str]) -> Path:
        """Bake this model into ``out_root/models/<name>.swpak`` as the compiler's build does."""
        from tools.asset_compiler.build import run_job
        from tools.asset_compiler.jobs import BuildJob

        job = BuildJob(
            kind="model",
            name=self.name,
            output=f"models/{self.name}.swpak",
            inputs=(),
            settings={"folder": str(self.folder)},
        )
        result = run_job(job, str(out_root))
        if result.status != "built":
            raise DocumentError(f"anim.toml saved but the pack was not rebuilt: {result.error}")
        return Path(out_root) / job.output


def _written_tables(text: str | None) -> dict[str, set[str]]:
    """Keys written in each [animations.NAME] table of an anim.toml text."""
    if text is None:
        return {}
    import tomllib

    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return {}
    animations = data.get("animations", {})
    return {name: set(table) for name, table in animations.items() if isinstance(table, dict)}
