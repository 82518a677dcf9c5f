"""The blender's folder chooser: a typed path taken as typed, and the folders to click.

Dear PyGui's own file dialog joins whatever is typed onto the folder it shows, so a
typed absolute path became ``<working folder>/data/soldier: not a folder``. This modal
window takes the path field literally: an absolute path (or ``~/...``) is used as it
is, a relative one is relative to the working folder, like the command line's
MODEL_DIR. It starts in the current model's folder and lists the subfolders of the
folder typed, model folders (those holding an ``.md5mesh``) marked, so clicking through
``..`` and a sibling opens another model. Used for Open and for Save As.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import dearpygui.dearpygui as dpg

MAX_LISTED = 200  # subfolders shown; a huge folder must not stall the window


def resolve_typed(text: str, base: Path | None = None) -> Path:
    """The folder a typed path means: ``~`` expanded, absolute as typed, else under
    ``base`` (default: the working folder)."""
    path = Path(os.path.expanduser(text.strip() or "."))
    if not path.is_absolute():
        path = (base or Path.cwd()) / path
    return Path(os.path.normpath(path))


def is_model_folder(folder: Path) -> bool:
    try:
        return any(p.suffix == ".md5mesh" for p in folder.iterdir() if p.is_file())
    except OSError:
        return False


class FolderDialog:
    """A modal window with a path field, the folder's subfolders and two buttons.

    ``on_choose(path)`` runs on the button (or Enter in the field); it returns an error
    line to keep the dialog open with that line, or None to close it. Tags are
    ``<tag>`` (the window), ``<tag>:path``, ``<tag>:list``, ``<tag>:ok``,
    ``<tag>:cancel``, ``<tag>:error``, ``<tag>:up`` and ``<tag>:dir:<name>``.
    """

    def __init__(
        self, tag: str, title: str, action: str, on_choose: Callable[[Path], str | None], must_exist: bool = True
    ) -> None:
        self.tag, self.title, self.action = tag, title, action
        self.on_choose = on_choose
        self.must_exist = must_exist  # Open: an existing folder; Save As: a new one
        self.listed: Path | None = None  # the folder whose subfolders are shown

    def build(self, width: int = 620, height: int = 440, pos: tuple[int, int] = (350, 140)) -> None:
        t = self.tag
        with dpg.window(
            label=self.title, tag=t, modal=True, show=False, width=width, height=height, pos=pos, no_close=True
        ):
            dpg.add_text("Folder (absolute, ~/..., or relative to the working folder):")
            dpg.add_input_text(
                tag=f"{t}:path", width=-1, on_enter=True, callback=lambda: self.choose(), hint="/path/to/models/name"
            )
            with dpg.group(horizontal=True):
                dpg.add_button(label=self.action, tag=f"{t}:ok", width=90, callback=lambda: self.choose())
                dpg.add_button(label="Cancel", tag=f"{t}:cancel", width=90, callback=lambda: self.hide())
                dpg.add_button(label="list this folder", tag=f"{t}:refresh", callback=lambda: self.list_typed())
            dpg.add_text("", tag=f"{t}:error", color=(255, 110, 100, 255), wrap=width - 30)
            dpg.add_text("", tag=f"{t}:where", color=(150, 150, 160, 255), wrap=width - 30)
            with dpg.child_window(tag=f"{t}:list", border=True, height=-1):
                pass

    def show(self, start: Path | None) -> None:
        """Open the dialog at ``start`` (the current model's folder), else the working folder."""
        start = Path(start) if start is not None else Path.cwd()
        dpg.set_value(f"{self.tag}:path", str(start))
        dpg.set_value(f"{self.tag}:error", "")
        self.list_folder(start)
        dpg.configure_item(self.tag, show=True)
        dpg.focus_item(f"{self.tag}:path")

    def hide(self) -> None:
        dpg.configure_item(self.tag, show=False)

    @property
    def shown(self) -> bool:
        return bool(dpg.is_item_shown(self.tag))

    def typed(self) -> Path:
        return resolve_typed(str(dpg.get_value(f"{self.tag}:path")))

    def list_typed(self) -> None:
        self.list_folder(self.typed())

    def list_folder(self, folder: Path) -> None:
        """Show ``folder``'s subfolders (the nearest existing parent's, for a new path)."""
        t = self.tag
        shown = folder
        while not shown.is_dir() and shown != shown.parent:
            shown = shown.parent
        self.listed = shown
        dpg.delete_item(f"{t}:list", children_only=True)
        try:
            subfolders = sorted((p for p in shown.iterdir() if p.is_dir() and not p.name.startswith(".")), key=str)
        except OSError as exc:
            subfolders = []
            dpg.set_value(f"{t}:error", f"{shown}: cannot list: {exc.strerror or exc}")
        note = "  (a model folder)" if is_model_folder(shown) else ""
        dpg.set_value(f"{t}:where", f"in {shown}{note}")
        dpg.add_selectable(label=".. (up)", tag=f"{t}:up", parent=f"{t}:list", callback=lambda: self.go(shown.parent))
        for sub in subfolders[:MAX_LISTED]:
            label = f"{sub.name}/" + ("   model" if is_model_folder(sub) else "")
            dpg.add_selectable(
                label=label, tag=f"{t}:dir:{sub.name}", parent=f"{t}:list", user_data=sub, callback=self._clicked
            )
        if len(subfolders) > MAX_LISTED:
            dpg.add_text(f"... and {len(subfolders) - MAX_LISTED} more: type the name", parent=f"{t}:list")

    def _clicked(self, sender, app_data, folder: Path) -> None:
        self.go(folder)

    def go(self, folder: Path) -> None:
        """Put ``folder`` in the path field and list it (a click in the list)."""
        dpg.set_value(f"{self.tag}:path", str(folder))
        dpg.set_value(f"{self.tag}:error", "")
        self.list_folder(folder)

    def choose(self) -> None:
        """The button: check the typed folder, then hand it to ``on_choose``."""
        path = self.typed()
        if self.must_exist and not path.is_dir():
            dpg.set_value(f"{self.tag}:error", f"{path}: not a folder")
            return
        if not self.must_exist and path.exists() and (not path.is_dir() or any(path.iterdir())):
            dpg.set_value(f"{self.tag}:error", f"{path}: already exists (choose a new folder name)")
            return
        error = self.on_choose(path)
        if error:
            dpg.set_value(f"{self.tag}:error", error)
            return
        self.hide()
