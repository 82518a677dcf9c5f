"""The unsaved-changes prompt both editors share (a Dear PyGui context; no window needed)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

dpg = pytest.importorskip("dearpygui.dearpygui")

from tools.editor_prompts import UnsavedChangesPrompt  # noqa: E402


@pytest.fixture()
def context() -> Iterator[None]:
    dpg.create_context()
    try:
        yield
    finally:
        dpg.destroy_context()


class Doc:
    def __init__(self, saves: bool = True) -> None:
        self.dirty, self.saves, self.log = True, saves, []

    def save(self) -> bool:
        self.log.append("save")
        if self.saves:
            self.dirty = False
        return self.saves

    def prompt(self) -> UnsavedChangesPrompt:
        prompt = UnsavedChangesPrompt(
            is_dirty=lambda: self.dirty, name=lambda: "fire", save=self.save, on_discard=lambda: self.log.append("drop")
        )
        prompt.build()
        return prompt


def press(button: str) -> None:
    dpg.get_item_configuration(button)["callback"]()


def test_clean_runs_at_once(context) -> None:
    doc = Doc()
    doc.dirty = False
    prompt = doc.prompt()
    prompt.guard(lambda: doc.log.append("act"), "closing")
    assert doc.log == ["act"] and not dpg.is_item_shown("discard_prompt")


@pytest.mark.parametrize(
    ("button", "saves", "log"),
    [
        ("prompt_save", True, ["save", "act"]),
        ("prompt_save", False, ["save"]),  # saving did not happen (a Save-as dialog): nothing is lost
        ("prompt_discard", True, ["drop", "act"]),
        ("prompt_cancel", True, []),
    ],
)
def test_answers(context, button: str, saves: bool, log: list[str]) -> None:
    doc = Doc(saves)
    prompt = doc.prompt()
    prompt.guard(lambda: doc.log.append("act"), "closing")
    assert dpg.is_item_shown("discard_prompt") and doc.log == []
    assert dpg.get_value("prompt_text") == "'fire' has unsaved changes. Save them before closing?"
    press(button)
    assert doc.log == log and not dpg.is_item_shown("discard_prompt") and prompt.pending is None


def test_without_a_reason(context) -> None:
    doc = Doc()
    doc.prompt().guard(lambda: None)
    assert dpg.get_value("prompt_text") == "'fire' has unsaved changes. Save them first?"
