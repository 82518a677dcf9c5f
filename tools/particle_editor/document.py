"""The edited effect: every edit validated, undoable, and saved atomically.

The document is kept as the canonical JSON dict of the effect. An edit changes a copy,
validates it with the runtime's own loader and only then replaces the document, so
the document is always a valid effect (a bad value is refused with the loader's
one-line message). Undo and redo hold whole documents (effects are small). Saving
writes what the artist set, patched into the file's own text (sourcetext.py): no
defaults filled in, shortest numbers, the file's layout and key order, so a diff is
just the edit. Autosaves go to a cache folder, never beside the sources, one per
resolved path (autosave.py).
"""

from __future__ import annotations

import copy
import itertools
import os
import re
import time
from pathlib import Path
from typing import Any

from game.assets.fileio import atomic_write_bytes
from game.engine.packagedata import data_dir
from game.particles.compiled import CompiledEffect, compile_effect
from game.particles.effect import Effect, Emitter, effect_from_dict, effect_to_dict, emitter_to_dict
from game.particles.errors import EffectError
from game.particles.textures import load_effect_textures
from tools.particle_editor.autosave import AutosaveStore, Recovery, autosave_dir, content_hash, file_hash
from tools.particle_editor.sourcetext import ListOf, Node, SourceSyntaxError, authored, dumps, fresh, parse, patch

__all__ = ["PRESETS", "EditError", "EffectDocument", "Recovery", "autosave_dir"]

# package data tools/particle_editor/presets: the effects of assets_src/particles (and their textures)
PRESETS_DIR = data_dir("tools.particle_editor", "presets", "assets_src/particles")
PRESETS = ("fire", "smoke", "sparks", "muzzle_flash", "explosion", "bullet_impact", "steam")
MAX_UNDO = 200
_INDEX = re.compile(r"^(\w+)\[(\d+)\]$")
_UNTITLED = itertools.count(1)  # numbers this session's never-saved documents


def _defaults() -> dict[str, Any]:
    """The canonical defaults a file may leave out (sourcetext.authored): the emitter's,
    with names and triggers always written and list elements described by ListOf."""
    emitter = emitter_to_dict(Emitter())
    emitter["name"] = None  # always written: the tree shows it
    emitter["emission"]["bursts"] = ListOf()
    emitter["forces"]["attractors"] = ListOf()
    emitter["children"] = ListOf({"trigger": None, "emitter": emitter})
    return {"version": None, "name": None, "emitters": ListOf(emitter)}


DEFAULTS = _defaults()


class SourceText:
    """The text a document's file said when it was opened or last saved, and what it
    means: saving patches the edits into it (sourcetext.py)."""

    def __init__(self, text: str) -> None:
        from game.assets.jsontext import parse_json

        self.text = text
        self.root: Node = parse(text)
        self.data = parse_json(text)
        self.canonical = effect_to_dict(effect_from_dict(self.data))

    @classmethod
    def maybe(cls, text: str | None) -> SourceText | None:
        """None when there is no text or it is not one this can patch (a fresh file then)."""
        if text is None:
            return None
        try:
            return cls(text)
        except (SourceSyntaxError, EffectError, ValueError):
            return None

    def render(self, doc: dict) -> str:
        """The text that says ``doc``: this text with only the differences patched in."""
        return patch(self.text, self.root, authored(self.data, self.canonical, doc, DEFAULTS))


def fresh_text(doc: dict) -> str:
    """A new file for ``doc``: the presets' layout, no defaults."""
    return dumps(fresh(doc, DEFAULTS)) + "\n"


def _preset_source(name: str) -> SourceText | None:
    """A preset's text: an effect started from it saves in its layout."""
    try:
        return SourceText.maybe((PRESETS_DIR / f"{name}.particle.json").read_text(encoding="utf-8"))
    except OSError:
        return None


class EditError(Exception):
    """An edit that was refused; ``str()`` is the one line to show."""


class EffectDocument:
    def __init__(
        self,
        effect: Effect,
        path: Path | None = None,
        dirty: bool = False,
        store: AutosaveStore | None = None,
        source_hash: str | None = None,
        source: SourceText | None = None,
    ) -> None:
        self.doc: dict[str, Any] = effect_to_dict(effect)
        self.source = source  # the file's text, that saving patches
        self.effect = effect
        self.path = path
        self.dirty = dirty
        self.store = store or AutosaveStore()
        self.source_hash = source_hash  # of the file the edits start from (opened or last saved)
        self.untitled_id = f"{self.store.session}-{next(_UNTITLED)}"  # keys the autosave while path is None
        self.preset: str | None = None  # the preset a new document started from
        self.edited_at = time.time()
        self._autosaved_revision = -1
        self._recovered = False
        self.undo_stack: list[tuple[str, dict]] = []
        self.redo_stack: list[tuple[str, dict]] = []
        self.revision = 0  # bumps on every change: the preview rebuilds when it moves
        self._textures: dict[str, Any] = {}
        self._textures_key: tuple | None = None

    # ------------------------------------------------------------------ files
    @classmethod
    def open(cls, path: str | os.PathLike[str], store: AutosaveStore | None = None) -> EffectDocument:
        """Load a file (raises EffectError with the loader's one-line message)."""
        from game.particles.effect import load_effect

        path = Path(path)
        effect = load_effect(path)
        try:
            text = path.read_bytes().decode("utf-8")
        except (OSError, UnicodeDecodeError):
            text = None
        return cls(effect, path, store=store, source_hash=file_hash(path), source=SourceText.maybe(text))

    @classmethod
    def from_preset(cls, name: str, store: AutosaveStore | None = None) -> EffectDocument:
        """A new, unsaved effect starting from a shipped preset."""
        if name not in PRESETS:
            raise EditError(f"unknown preset {name!r} (one of {', '.join(PRESETS)})")
        from game.particles.effect import load_effect

        effect = load_effect(PRESETS_DIR / f"{name}.particle.json")
        effect.name = f"new_{name}"
        doc = cls(effect, None, dirty=True, store=store, source=_preset_source(name))
        doc.texture_base = PRESETS_DIR
        doc.preset = name
        return doc

    texture_base: Path | None = None

    @property
    def pristine(self) -> bool:
        """A new document straight from a preset, not edited: replacing it loses nothing."""
        return self.path is None and self.preset is not None and self.revision == 0 and not self._recovered

    @property
    def base_dir(self) -> Path:
        """Where texture paths are resolved: the file's folder, else the presets folder."""
        if self.path is not None:
            return self.path.parent
        return self.texture_base or PRESETS_DIR

    def text(self) -> str:
        """What saving writes: the source text with the edits patched in (or a fresh file)."""
        if self.source is not None:
            return self.source.render(self.doc)
        return fresh_text(self.doc)

    def save(self, path: str | os.PathLike[str] | None = None) -> Path:
        """Atomic save (to ``path`` if given: save as). Clears the autosave."""
        target = Path(path) if path is not None else self.path
        if target is None:
            raise EditError("no file name yet: use save as")
        if not target.name.endswith(".particle.json"):
            target = target.with_name(target.name.split(".")[0] + ".particle.json")
        text = self.text()
        data = text.encode("utf-8")
        atomic_write_bytes(target, data)
        self.discard_autosave()  # the one of the old key (untitled, or the old path on save as)
        self.path, self.dirty, self.source_hash = target, False, content_hash(data)
        self.source = SourceText.maybe(text)
        return target

    def autosave_path(self) -> Path:
        """Where this document's autosave goes: keyed by its resolved path, or by its
        session id while it has none."""
        return self.store.key_path(self.path, self.untitled_id)

    def autosave(self) -> Path | None:
        """Write the unsaved state to the cache folder (nothing when saved, or when
        nothing changed since the last autosave)."""
        if not self.dirty:
            return None
        path = self.autosave_path()
        if self._autosaved_revision == self.revision and path.exists():
            return path
        self.store.write(
            self.doc,
            self.path,
            untitled=self.untitled_id,
            source_hash=self.source_hash,
            edited_at=self.edited_at,
            preset=self.preset,
        )
        self._autosaved_revision = self.revision
        return path

    def discard_autosave(self) -> None:
        self.store.remove(self.autosave_path())
        self._autosaved_revision = -1

    def recoveries(self) -> list[Recovery]:
        """This file's autosaves that hold edits the file lacks (offer to restore them),
        newest first. Never one of another file, even one with the same name."""
        if self.path is None:
            return []
        return self.store.for_file(self.path, self.doc)

    def recovery(self) -> Recovery | None:
        """The newest of :meth:`recoveries`, or None."""
        found = self.recoveries()
        return found[0] if found else None

    def restore(self, recovery: Recovery) -> None:
        """Take a recovered document (undoable). The recovered autosave is replaced at
        once by this document's own (no longer stale: it now starts from the file as it
        is), so that a second crash loses nothing."""
        data = recovery.document
        self._apply("recover autosave", lambda doc: doc.clear() or doc.update(copy.deepcopy(data)))
        self.edited_at = recovery.edited_at
        self.autosave()
        if recovery.file != self.autosave_path():
            self.store.remove(recovery.file)

    def discard(self, recovery: Recovery) -> None:
        """Drop a recovered autosave the user turned down."""
        self.store.remove(recovery.file)

    @classmethod
    def from_recovery(cls, recovery: Recovery, store: AutosaveStore | None = None) -> EffectDocument:
        """A never-saved document recovered from its autosave (which it takes over:
        the old one is removed once this one's own is written)."""
        source = _preset_source(recovery.preset) if recovery.preset in PRESETS else None
        doc = cls(effect_from_dict(recovery.document, str(recovery.file)), None, dirty=True, store=store, source=source)
        doc.texture_base = PRESETS_DIR
        doc.preset = recovery.preset
        doc.edited_at = recovery.edited_at
        doc._recovered = True
        doc.autosave()
        doc.store.remove(recovery.file)
        return doc

    # ------------------------------------------------------------------ edits
    _merge_key: str | None = None

    def _apply(self, label: str, change, merge: str | None = None) -> None:
        """Validate and take an edit. Consecutive edits with the same ``merge`` key (one
        slider drag) are one undo step."""
        new = copy.deepcopy(self.doc)
        change(new)
        try:
            effect = effect_from_dict(new, str(self.path or "<unsaved>"))
        except EffectError as exc:
            raise EditError(str(exc)) from None
        new = effect_to_dict(effect)  # canonical: 0.5 and [[0, 0.5]] are one document
        if new == self.doc:
            return
        if merge is None or merge != self._merge_key or not self.undo_stack:
            self.undo_stack.append((label, self.doc))
            del self.undo_stack[:-MAX_UNDO]
        self._merge_key = merge
        self.redo_stack.clear()
        self._set(new, effect)

    def _set(self, doc: dict, effect: Effect | None = None) -> None:
        self.doc = doc
        self.effect = effect or effect_from_dict(doc)
        self.dirty = True
        self.revision += 1
        self.edited_at = time.time()

    def undo(self) -> str | None:
        self._merge_key = None
        if not self.undo_stack:
            return None
        label, doc = self.undo_stack.pop()
        self.redo_stack.append((label, self.doc))
        self._set(doc)
        return label

    def redo(self) -> str | None:
        self._merge_key = None
        if not self.redo_stack:
            return None
        label, doc = self.redo_stack.pop()
        self.undo_stack.append((label, self.doc))
        self._set(doc)
        return label

    # ------------------------------------------------------------------ navigation
    def emitter_dict(self, path: str) -> dict:
        try:
            return self._node(self.doc, path)
        except (KeyError, IndexError, TypeError):
            raise EditError(f"{path}: no such emitter") from None

    def emitter_paths(self) -> list[tuple[str, int, str]]:
        """(path, depth, name) of every emitter, tree order."""
        return [(p, p.count(".children["), e.name) for p, e in self.effect.walk()]

    def get(self, path: str, field: str) -> Any:
        node: Any = self.emitter_dict(path)
        for key in field.split("."):
            node = node[int(key)] if key.isdigit() else node[key]
        return copy.deepcopy(node)

    def set(self, path: str, field: str, value: Any, merge: str | None = None) -> None:
        """Set one emitter field, e.g. ``set("emitters[0]", "shape.radius", 0.3)``."""

        def change(doc: dict) -> None:
            node: Any = self._node(doc, path)
            keys = field.split(".")
            for key in keys[:-1]:
                node = node[int(key)] if key.isdigit() else node[key]
            last = keys[-1]
            node[int(last) if last.isdigit() else last] = copy.deepcopy(value)

        self._apply(f"set {field}", change, merge)

    def set_effect_name(self, name: str) -> None:
        self._apply("rename effect", lambda doc: doc.__setitem__("name", name))

    def _node(self, doc: dict, path: str) -> dict:
        node: Any = doc
        for part in path.split("."):
            m = _INDEX.match(part)
            node = node[m.group(1)][int(m.group(2))] if m else node[part]
        return node

    def _unique_name(self, base: str) -> str:
        names = {e.name for _, e in self.effect.walk()}
        if base not in names:
            return base
        k = 2
        while f"{base}_{k}" in names:
            k += 1
        return f"{base}_{k}"

    @staticmethod
    def _entry_path(path: str) -> tuple[str, str, int]:
        """(parent emitter path or '', list key, index) of an emitter path."""
        if path.endswith(".emitter"):
            path = path[: -len(".emitter")]
        head, _, last = path.rpartition(".")
        m = _INDEX.match(last)
        if not m:
            raise EditError(f"{path}: not an emitter path")
        return head, m.group(1), int(m.group(2))

    def _list(self, doc: dict, parent: str, key: str) -> list:
        return (self._node(doc, parent) if parent else doc)[key]

    def add_emitter(self, parent: str | None = None, trigger: str = "death", template: dict | None = None) -> str:
        """Add a root emitter, or a sub-emitter of ``parent``; returns its path."""
        entry = copy.deepcopy(template) if template else emitter_to_dict(Emitter())
        entry["name"] = self._unique_name(entry.get("name", "emitter"))
        if parent is None:
            index = len(self.doc["emitters"])
            self._apply("add emitter", lambda doc: doc["emitters"].append(entry))
            return f"emitters[{index}]"
        index = len(self.emitter_dict(parent)["children"])
        self._apply(
            "add sub-emitter",
            lambda doc: self._node(doc, parent)["children"].append({"trigger": trigger, "emitter": entry}),
        )
        return f"{parent}.children[{index}].emitter"

    def remove_emitter(self, path: str) -> None:
        parent, key, index = self._entry_path(path)
        self._apply("remove emitter", lambda doc: self._list(doc, parent, key).pop(index))

    def duplicate_emitter(self, path: str) -> str:
        parent, key, index = self._entry_path(path)
        twin = copy.deepcopy(self._list(self.doc, parent, key)[index])
        target = twin["emitter"] if key == "children" else twin
        names = {e.name for _, e in self.effect.walk()}
        counter = [2]

        def rename(emitter: dict) -> None:
            base = emitter["name"]
            name = f"{base}_copy"
            while name in names:
                name = f"{base}_copy{counter[0]}"
                counter[0] += 1
            names.add(name)
            emitter["name"] = name
            for child in emitter.get("children", []):
                rename(child["emitter"])

        rename(target)
        self._apply("duplicate emitter", lambda doc: self._list(doc, parent, key).insert(index + 1, twin))
        new = f"{parent + '.' if parent else ''}{key}[{index + 1}]"
        return new + ".emitter" if key == "children" else new

    def move_emitter(self, path: str, delta: int) -> str:
        """Move among its siblings; returns the new path."""
        parent, key, index = self._entry_path(path)
        siblings = self._list(self.doc, parent, key)
        new_index = max(0, min(len(siblings) - 1, index + delta))
        if new_index != index:

            def change(doc: dict) -> None:
                items = self._list(doc, parent, key)
                items.insert(new_index, items.pop(index))

            self._apply("move emitter", change)
        new = f"{parent + '.' if parent else ''}{key}[{new_index}]"
        return new + ".emitter" if key == "children" else new

    def rename_emitter(self, path: str, name: str) -> None:
        self.set(path, "name", name)

    def end_merge(self) -> None:
        """The end of a drag: the next edit of the same field is an undo step of its own."""
        self._merge_key = None

    # ------------------------------------------------------------------ preview
    def texture_stamps(self) -> tuple:
        """(name, modification time, size) of each texture file the effect names: what
        :meth:`compiled` re-reads them on (an artist re-exporting a sprite sees it)."""
        stamps: list[tuple[str, int | None, int | None]] = []
        for name in sorted({e.render.texture for _, e in self.effect.walk() if e.render.texture}):
            try:
                st = (self.base_dir / name).stat()
                stamps.append((name, st.st_mtime_ns, st.st_size))
            except OSError:
                stamps.append((name, None, None))
        return tuple(stamps)

    def textures_changed(self) -> bool:
        """Whether a texture file changed since :meth:`compiled` last read them."""
        return self._textures_key is not None and self.texture_stamps() != self._textures_key

    def compiled(self) -> CompiledEffect:
        """The effect compiled with its textures (re-read when the names or the files change)."""
        key = self.texture_stamps()
        if key != self._textures_key:
            try:
                self._textures = load_effect_textures(self.effect, self.base_dir, str(self.path or "<unsaved>"))
            except EffectError:
                self._textures = {}
            self._textures_key = key
        return compile_effect(self.effect, textures=self._textures)
