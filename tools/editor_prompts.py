"""The unsaved-changes prompt both editors show: Save, Discard or Cancel, then the action.

One implementation, so the two editors ask the same question with the same buttons
(tags ``discard_prompt``, ``prompt_text``, ``prompt_save``, ``prompt_discard``,
``prompt_cancel``, which the GUI tests click) and treat the answer the same way: Save
runs the action only when saving worked; Discard drops the edits (and whatever the
editor keeps for them, such as an autosave) and runs it; Cancel keeps everything.
"""

from __future__ import annotations

from collections.abc import Callable

import dearpygui.dearpygui as dpg

TAG = "discard_prompt"


class UnsavedChangesPrompt:
    """Ask before an action that would lose unsaved edits.

    ``is_dirty`` says whether there is anything to lose, ``name`` what the document is
    called, ``save`` saves it (False when it did not, e.g. a Save-as dialog opened
    instead) and ``on_discard`` forgets what the editor kept for the dropped edits.
    """

    def __init__(
        self,
        *,
        is_dirty: Callable[[], bool],
        name: Callable[[], str],
        save: Callable[[], bool],
        on_discard: Callable[[], None] | None = None,
    ) -> None:
        self.is_dirty = is_dirty
        self.name = name
        self.save = save
        self.on_discard = on_discard
        self.pending: Callable[[], object] | None = None

    def build(self, width: int = 460, height: int = 130, pos: tuple[int, int] = (430, 300)) -> None:
        """Create the (hidden) modal window; call inside the editor's Dear PyGui context."""
        with dpg.window(
            label="Unsaved changes",
            modal=True,
            show=False,
            tag=TAG,
            no_close=True,
            width=width,
            height=height,
            pos=pos,
        ):
            dpg.add_text("This document has unsaved changes.", tag="prompt_text", wrap=width - 20)
            with dpg.group(horizontal=True):
                dpg.add_button(label="Save", tag="prompt_save", callback=lambda: self.resolve("save"))
                dpg.add_button(label="Discard", tag="prompt_discard", callback=lambda: self.resolve("discard"))
                dpg.add_button(label="Cancel", tag="prompt_cancel", callback=lambda: self.resolve("cancel"))

    def guard(self, action: Callable[[], object], before: str | None = None) -> None:
        """Run ``action`` now, or after asking when there are unsaved changes; ``before``
        names what it does ("closing"), for the question."""
        if not self.is_dirty():
            action()
            return
        self.pending = action
        question = f"Save them before {before}?" if before else "Save them first?"
        dpg.set_value("prompt_text", f"'{self.name()}' has unsaved changes. {question}")
        dpg.configure_item(TAG, show=True)

    def resolve(self, choice: str) -> None:
        """The answer: ``"save"``, ``"discard"`` or ``"cancel"``."""
        dpg.configure_item(TAG, show=False)
        action, self.pending = self.pending, None
        if action is None or choice not in ("save", "discard"):
            return
        if choice == "save" and not self.save():
            return
        if choice == "discard" and self.on_discard is not None:
            self.on_discard()
        action()
