"""Input mapping: edge detection across fixed steps, analog axes, rebinding and conflicts."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from game.engine.events import (
    DEFAULT_KEYS,
    DEFAULT_PAD,
    Action,
    BindingConflict,
    BindingError,
    InputMapper,
    canonical_name,
    dpad_values,
    find_conflicts,
    stick_values,
    to_player_input,
)

REPO = Path(__file__).resolve().parents[3]


def test_tap_between_two_steps_is_seen_by_exactly_one_step():
    m = InputMapper()
    m.step()
    m.press("SPACE")
    m.release("SPACE")  # released before the next step runs
    first, second = m.step(), m.step()
    assert first.was_pressed(Action.JUMP) and first.was_released(Action.JUMP)
    assert not first.is_held(Action.JUMP)
    assert not second.was_pressed(Action.JUMP) and not second.was_released(Action.JUMP)


def test_held_key_is_pressed_once_then_held_then_released():
    m = InputMapper()
    m.press("D")
    steps = [m.step() for _ in range(3)]
    assert [s.was_pressed(Action.MOVE_RIGHT) for s in steps] == [True, False, False]
    assert all(s.is_held(Action.MOVE_RIGHT) for s in steps)
    m.release("D")
    last = m.step()
    assert last.was_released(Action.MOVE_RIGHT) and not last.is_held(Action.MOVE_RIGHT)
    assert [s.step for s in steps] == [0, 1, 2] and last.step == 3


def test_catch_up_steps_in_one_frame_see_one_press():
    m = InputMapper()
    m.press("MOUSE_LEFT")
    frame = [m.step() for _ in range(4)]  # a slow frame runs four fixed steps
    assert sum(s.was_pressed(Action.FIRE) for s in frame) == 1


def test_two_inputs_on_one_action_do_not_make_extra_edges():
    m = InputMapper()
    m.press("A")
    m.step()
    m.press("LEFT")  # second key for move_left while the first is down
    s = m.step()
    assert not s.was_pressed(Action.MOVE_LEFT) and s.is_held(Action.MOVE_LEFT)
    m.release("A")
    s = m.step()
    assert not s.was_released(Action.MOVE_LEFT) and s.is_held(Action.MOVE_LEFT)
    m.release("LEFT")
    assert m.step().was_released(Action.MOVE_LEFT)


def test_key_repeat_does_not_press_again():
    m = InputMapper()
    m.press("R")
    m.step()
    m.press("R")  # an auto-repeated press of a held key
    assert not m.step().was_pressed(Action.RELOAD)


def test_one_key_feeds_gameplay_and_menu_actions():
    m = InputMapper()
    m.press("ESCAPE")
    s = m.step()
    assert s.was_pressed(Action.PAUSE) and s.was_pressed(Action.MENU_BACK)


def test_axes_have_a_dead_zone_and_give_analog_move():
    m = InputMapper()
    m.set_axis("PAD_LEFTX+", 0.2)
    assert not m.step().is_held(Action.MOVE_RIGHT)
    m.set_axis("PAD_LEFTX+", 0.6)
    s = m.step()
    assert s.was_pressed(Action.MOVE_RIGHT) and s.value(Action.MOVE_RIGHT) == pytest.approx(0.6)
    assert to_player_input(s).move == pytest.approx(0.6)
    m.set_axis("PAD_LEFTX+", 0.9)  # moving further is not a new press
    assert not m.step().was_pressed(Action.MOVE_RIGHT)


def test_to_player_input_maps_every_field():
    m = InputMapper()
    for name in ("A", "E", "SPACE", "J", "R", "TAB", "H"):
        m.press(name)
    inp = to_player_input(m.step())
    assert (inp.move, inp.aim) == (-1.0, 1)  # walking left while aiming right: backward
    assert inp.jump and inp.jump_held and inp.fire and inp.fire_pressed
    assert inp.reload and inp.switch_weapon and inp.use_health
    held = to_player_input(m.step())
    assert held.jump_held and not held.jump and held.fire and not held.fire_pressed and not held.reload
    m.press("D")
    assert to_player_input(m.step()).move == 0.0  # both directions cancel


def test_a_fire_tap_between_steps_still_fires():
    m = InputMapper()
    m.press("LCTRL")
    m.release("LCTRL")
    inp = to_player_input(m.step())
    assert inp.fire and inp.fire_pressed


def test_rebinding_a_used_key_raises_unless_stolen():
    m = InputMapper()
    with pytest.raises(BindingConflict) as info:
        m.bind(Action.JUMP, "R")
    assert info.value.conflicts[0].other is Action.RELOAD and "reload" in str(info.value)
    assert "R" not in m.bindings(Action.JUMP)
    resolved = m.bind(Action.JUMP, "R", steal=True)
    assert [c.other for c in resolved] == [Action.RELOAD]
    assert "R" in m.bindings(Action.JUMP) and "R" not in m.bindings(Action.RELOAD)
    m.press("R")
    s = m.step()
    assert s.was_pressed(Action.JUMP) and not s.was_pressed(Action.RELOAD)


def test_menu_and_gameplay_may_share_but_global_may_not():
    m = InputMapper()
    assert m.conflicts_for(Action.MENU_SELECT, "R") == []
    m.bind(Action.MENU_SELECT, "R")
    with pytest.raises(BindingConflict):
        m.bind(Action.SCREENSHOT, "ENTER")  # global clashes with the menu's ENTER
    with pytest.raises(BindingConflict):
        m.bind(Action.DEBUG_VIEW, "SPACE")  # and with gameplay's SPACE


def test_set_bindings_with_conflicts_keeps_the_old_bindings():
    m = InputMapper()
    keys = dict(DEFAULT_KEYS)
    keys[Action.FIRE] = ("SPACE",)  # jump has SPACE too
    with pytest.raises(BindingConflict):
        m.set_bindings(keys, DEFAULT_PAD)
    assert m.bindings(Action.FIRE)[0] == "LCTRL"
    with pytest.raises(BindingError):
        m.set_bindings({Action.FIRE: ("NOT_A_KEY",)}, {})


def test_unbind_and_pad_split():
    m = InputMapper()
    m.unbind(Action.JUMP, "space")
    assert "SPACE" not in m.bindings(Action.JUMP)
    assert m.key_bindings()[Action.JUMP] == ("W", "UP")
    assert m.pad_bindings()[Action.JUMP] == ("PAD_A",)


def test_rebinding_forgets_held_inputs():
    m = InputMapper()
    m.press("D")
    m.step()
    m.bind(Action.MOVE_RIGHT, "L")
    assert not m.step().is_held(Action.MOVE_RIGHT)


def test_defaults_have_no_conflicts():
    merged = {a: DEFAULT_KEYS[a] + DEFAULT_PAD[a] for a in Action}
    assert find_conflicts(merged) == []
    assert set(DEFAULT_KEYS) == set(Action) == set(DEFAULT_PAD)


@pytest.mark.parametrize(
    "name, canon",
    [("return", "ENTER"), ("1", "_1"), (" a ", "A"), ("pad_leftx-", "PAD_LEFTX-"), ("mouse_left", "MOUSE_LEFT")],
)
def test_canonical_names(name, canon):
    assert canonical_name(name) == canon


def test_unknown_names_are_rejected():
    for bad in ("", "SPACEBAR", "PAD_Z", "MOUSE_4"):
        with pytest.raises(BindingError):
            canonical_name(bad)


def test_stick_and_dpad_split_into_half_axes():
    assert stick_values("leftstick", -0.5, 0.8) == {
        "PAD_LEFTX-": 0.5,
        "PAD_LEFTX+": 0.0,
        "PAD_LEFTY-": 0.0,
        "PAD_LEFTY+": 0.8,
    }
    assert dpad_values(1, -1) == {"PAD_DPLEFT": 0.0, "PAD_DPRIGHT": 1.0, "PAD_DPDOWN": 1.0, "PAD_DPUP": 0.0}


class FakeController:
    def push_handlers(self, **handlers):
        self.handlers = handlers


def test_controller_adapter_feeds_the_mapper():
    from game.engine.events import attach_controller

    m, pad = InputMapper(), FakeController()
    attach_controller(m, pad)
    pad.handlers["on_button_press"](pad, "a")
    pad.handlers["on_stick_motion"](pad, "leftstick", (-0.7, 0.0))
    pad.handlers["on_trigger_motion"](pad, "righttrigger", 0.9)
    s = m.step()
    assert s.was_pressed(Action.JUMP) and s.value(Action.MOVE_LEFT) == pytest.approx(0.7)
    assert s.is_held(Action.FIRE)
    pad.handlers["on_button_release"](pad, "a")
    pad.handlers["on_dpad_motion"](pad, (1, 0))
    s = m.step()
    assert s.was_released(Action.JUMP) and s.is_held(Action.MOVE_RIGHT)


def test_pyglet_window_adapter_and_key_names():
    """Real pyglet key symbols through the window adapter (a subprocess: pyglet headless)."""
    code = textwrap.dedent("""
        import pyglet
        pyglet.options["headless"] = True
        from pyglet.window import key, mouse
        from game.engine.events import KEY_NAMES, Action, InputMapper, attach_window, key_name
        assert [n for n in KEY_NAMES if key_name(getattr(key, n)) != n] == []
        class FakeWindow:
            def push_handlers(self, **h): self.h = h
        m, w = InputMapper(), FakeWindow()
        attach_window(m, w)
        w.h["on_key_press"](key.SPACE, 0)
        w.h["on_mouse_press"](0, 0, mouse.LEFT, 0)
        w.h["on_key_press"](key.NUMLOCK, 0)        # a key no binding can name: ignored
        s = m.step()
        assert s.was_pressed(Action.JUMP) and s.is_held(Action.FIRE), s
        w.h["on_deactivate"]()
        assert not m.step().held
        print("ok")
    """)
    result = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=60)
    if "NoSuchDisplay" in result.stderr or "EGL" in result.stderr and result.returncode:
        pytest.skip("pyglet cannot start headless here")
    assert result.returncode == 0 and result.stdout.strip() == "ok", result.stderr[-2000:]


def test_every_press_between_steps_is_queued_in_order():
    """Three taps of Down and then Return before one step: all four, in order (the menu moves
    three rows, then selects), and a key serving two groups is one press with both actions."""
    mapper = InputMapper()
    for name in ("DOWN", "DOWN", "DOWN", "ENTER", "ESCAPE"):
        mapper.press(name)
        mapper.release(name)
    snapshot = mapper.step()
    assert [actions[0] for actions in snapshot.presses[:4]] == [Action.MENU_DOWN] * 3 + [Action.MENU_SELECT]
    assert set(snapshot.presses[4]) == {Action.PAUSE, Action.MENU_BACK}
    assert mapper.step().presses == ()
