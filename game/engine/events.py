"""Input actions: keys, mouse buttons and gamepad controls mapped to game actions.

The core (:class:`InputMapper`) takes input *names* as strings (pyglet's key symbol
names such as ``"A"``, ``"LEFT"``, ``"SPACE"``; ``"MOUSE_LEFT"``; ``"PAD_A"``,
``"PAD_LEFTX-"``), so it runs headless in tests. The thin pyglet adapters at the end
turn pyglet key symbols, mouse buttons and ``pyglet.input.Controller`` events into
those names.

Edge detection fits a fixed-step loop: events arrive between steps and are counted;
:meth:`InputMapper.step` turns them into one :class:`InputSnapshot` and clears the
counts. A press that happens between two steps is seen by exactly one step, even when
the key is released again before that step runs; menus read
:attr:`InputSnapshot.presses`, every press in order, so three quick presses of Down move
three rows however slow the frame rate.
"""

from __future__ import annotations

import string
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Any


class Group(Enum):
    """Where an action is live; actions of overlapping groups may not share an input."""

    GAMEPLAY = "gameplay"
    MENU = "menu"
    GLOBAL = "global"  # live everywhere: overlaps both

    def overlaps(self, other: Group) -> bool:
        return self is other or Group.GLOBAL in (self, other)


class Action(Enum):
    MOVE_LEFT = "move_left"
    MOVE_RIGHT = "move_right"
    AIM_LEFT = "aim_left"  # face left whatever the movement (walk backward)
    AIM_RIGHT = "aim_right"
    JUMP = "jump"
    FIRE = "fire"
    RELOAD = "reload"
    SWITCH_WEAPON = "switch_weapon"
    USE_HEALTH = "use_health"
    PAUSE = "pause"
    DEBUG_VIEW = "debug_view"
    SCREENSHOT = "screenshot"
    MENU_UP = "menu_up"
    MENU_DOWN = "menu_down"
    MENU_SELECT = "menu_select"
    MENU_BACK = "menu_back"

    @property
    def group(self) -> Group:
        if self.value.startswith("menu_"):
            return Group.MENU
        if self in (Action.DEBUG_VIEW, Action.SCREENSHOT):
            return Group.GLOBAL
        return Group.GAMEPLAY


ACTIONS_BY_NAME: dict[str, Action] = {a.value: a for a in Action}

# -- input names ---------------------------------------------------------------------
# Keyboard names are pyglet.window.key symbol names (tests check they exist there).
KEY_NAMES: frozenset[str] = frozenset(
    list(string.ascii_uppercase)
    + [f"_{d}" for d in range(10)]
    + [f"NUM_{d}" for d in range(10)]
    + [f"F{n}" for n in range(1, 13)]
    + [
        "LEFT",
        "RIGHT",
        "UP",
        "DOWN",
        "SPACE",
        "ENTER",
        "ESCAPE",
        "TAB",
        "BACKSPACE",
        "DELETE",
        "INSERT",
        "HOME",
        "END",
        "PAGEUP",
        "PAGEDOWN",
        "LSHIFT",
        "RSHIFT",
        "LCTRL",
        "RCTRL",
        "LALT",
        "RALT",
        "CAPSLOCK",
        "QUOTELEFT",
        "MINUS",
        "EQUAL",
        "BRACKETLEFT",
        "BRACKETRIGHT",
        "BACKSLASH",
        "SEMICOLON",
        "APOSTROPHE",
        "COMMA",
        "PERIOD",
        "SLASH",
        "NUM_ENTER",
        "NUM_ADD",
        "NUM_SUBTRACT",
        "NUM_MULTIPLY",
        "NUM_DIVIDE",
        "NUM_DECIMAL",
        "PRINT",
        "PAUSE",
    ]
)
# other spellings pyglet has for the same symbol -> the name symbol_string() gives
KEY_ALIASES: dict[str, str] = {"RETURN": "ENTER", "GRAVE": "QUOTELEFT"}
MOUSE_NAMES: frozenset[str] = frozenset({"MOUSE_LEFT", "MOUSE_RIGHT", "MOUSE_MIDDLE"})
PAD_BUTTONS = (
    "a",
    "b",
    "x",
    "y",
    "leftshoulder",
    "rightshoulder",
    "leftstick",
    "rightstick",
    "start",
    "back",
    "guide",
    "dpup",
    "dpdown",
    "dpleft",
    "dpright",
)
PAD_BUTTON_NAMES: frozenset[str] = frozenset(f"PAD_{b.upper()}" for b in PAD_BUTTONS)
PAD_AXIS_NAMES: frozenset[str] = frozenset(
    [f"PAD_{axis}{sign}" for axis in ("LEFTX", "LEFTY", "RIGHTX", "RIGHTY") for sign in "-+"]
    + ["PAD_LEFTTRIGGER", "PAD_RIGHTTRIGGER"]
)
PAD_NAMES = PAD_BUTTON_NAMES | PAD_AXIS_NAMES
INPUT_NAMES = KEY_NAMES | MOUSE_NAMES | PAD_NAMES
DEADZONE = 0.35  # an axis counts as held past this


def canonical_name(name: str) -> str:
    """The spelling bindings store (``"return"`` -> ``"ENTER"``); raises BindingError if unknown."""
    upper = name.strip().upper()
    if not upper.startswith("_") and upper[:1].isdigit() and len(upper) == 1:
        upper = "_" + upper
    upper = KEY_ALIASES.get(upper, upper)
    if upper not in INPUT_NAMES:
        raise BindingError(f"unknown input name {name!r}")
    return upper


def is_pad_name(name: str) -> bool:
    return name in PAD_NAMES


DEFAULT_KEYS: dict[Action, tuple[str, ...]] = {
    Action.MOVE_LEFT: ("A", "LEFT"),
    Action.MOVE_RIGHT: ("D", "RIGHT"),
    Action.AIM_LEFT: ("Q",),
    Action.AIM_RIGHT: ("E",),
    Action.JUMP: ("SPACE", "W", "UP"),
    Action.FIRE: ("LCTRL", "J", "MOUSE_LEFT"),
    Action.RELOAD: ("R",),
    Action.SWITCH_WEAPON: ("TAB", "F"),
    Action.USE_HEALTH: ("H",),
    Action.PAUSE: ("ESCAPE", "P"),
    Action.DEBUG_VIEW: ("F3",),
    Action.SCREENSHOT: ("F12",),
    Action.MENU_UP: ("UP", "W"),
    Action.MENU_DOWN: ("DOWN", "S"),
    Action.MENU_SELECT: ("ENTER", "SPACE"),
    Action.MENU_BACK: ("ESCAPE", "BACKSPACE"),
}
DEFAULT_PAD: dict[Action, tuple[str, ...]] = {
    Action.MOVE_LEFT: ("PAD_LEFTX-", "PAD_DPLEFT"),
    Action.MOVE_RIGHT: ("PAD_LEFTX+", "PAD_DPRIGHT"),
    Action.AIM_LEFT: ("PAD_RIGHTX-",),
    Action.AIM_RIGHT: ("PAD_RIGHTX+",),
    Action.JUMP: ("PAD_A",),
    Action.FIRE: ("PAD_RIGHTTRIGGER", "PAD_RIGHTSHOULDER"),
    Action.RELOAD: ("PAD_X",),
    Action.SWITCH_WEAPON: ("PAD_Y",),
    Action.USE_HEALTH: ("PAD_LEFTSHOULDER",),
    Action.PAUSE: ("PAD_START",),
    Action.DEBUG_VIEW: ("PAD_BACK",),
    Action.SCREENSHOT: (),
    Action.MENU_UP: ("PAD_DPUP", "PAD_LEFTY+"),
    Action.MENU_DOWN: ("PAD_DPDOWN", "PAD_LEFTY-"),
    Action.MENU_SELECT: ("PAD_A",),
    Action.MENU_BACK: ("PAD_B",),
}


class BindingError(ValueError):
    """A binding names an unknown input or action."""


@dataclass(frozen=True)
class Conflict:
    """``name`` is bound to both actions, whose groups overlap."""

    name: str
    action: Action
    other: Action

    def __str__(self) -> str:
        return f"{self.name} is bound to both {self.action.value} and {self.other.value}"


class BindingConflict(ValueError):
    def __init__(self, conflicts: list[Conflict]) -> None:
        self.conflicts = conflicts
        super().__init__("; ".join(str(c) for c in conflicts))


def find_conflicts(bindings: Mapping[Action, Iterable[str]]) -> list[Conflict]:
    """Every input bound to two actions that are live at the same time, in a stable order."""
    owners: dict[str, list[Action]] = {}
    for action in Action:
        for name in bindings.get(action, ()):
            owners.setdefault(name, []).append(action)
    conflicts = []
    for name, actions in owners.items():
        for i, first in enumerate(actions):
            for second in actions[i + 1 :]:
                if first.group.overlaps(second.group):
                    conflicts.append(Conflict(name, first, second))
    return conflicts


# -- snapshots -------------------------------------------------------------------------
@dataclass(frozen=True)
class InputSnapshot:
    """What the input did during one fixed step."""

    step: int
    held: frozenset[Action] = frozenset()
    pressed: frozenset[Action] = frozenset()  # went down since the previous step
    released: frozenset[Action] = frozenset()  # went up since the previous step
    values: Mapping[Action, float] = field(default_factory=dict)  # 0..1 strength of held
    # every input that went down since the previous step, in order, repeats kept: for each,
    # the actions it pressed (one key may serve a gameplay and a menu action)
    presses: tuple[tuple[Action, ...], ...] = ()

    def is_held(self, action: Action) -> bool:
        return action in self.held

    def was_pressed(self, action: Action) -> bool:
        return action in self.pressed

    def was_released(self, action: Action) -> bool:
        return action in self.released

    def value(self, action: Action) -> float:
        return self.values.get(action, 0.0)


@dataclass
class PlayerInput:
    """One fixed step of the player's intent, already mapped from keys or a pad."""

    move: float = 0.0  # -1 left .. 1 right
    aim: int = 0  # -1 / +1 to aim that way (walking backward), 0: face movement
    jump: bool = False  # pressed this step
    jump_held: bool = False
    fire: bool = False  # held
    fire_pressed: bool = False  # pressed this step
    reload: bool = False
    switch_weapon: bool = False
    use_health: bool = False


def to_player_input(snapshot: InputSnapshot) -> PlayerInput:
    """The player's intent for one step (analog move from a stick, +-1 from keys)."""
    move = snapshot.value(Action.MOVE_RIGHT) - snapshot.value(Action.MOVE_LEFT)
    aim = int(snapshot.is_held(Action.AIM_RIGHT)) - int(snapshot.is_held(Action.AIM_LEFT))
    return PlayerInput(
        move=max(-1.0, min(1.0, move)),
        aim=aim,
        jump=snapshot.was_pressed(Action.JUMP),
        jump_held=snapshot.is_held(Action.JUMP),
        fire=snapshot.is_held(Action.FIRE) or snapshot.was_pressed(Action.FIRE),
        fire_pressed=snapshot.was_pressed(Action.FIRE),
        reload=snapshot.was_pressed(Action.RELOAD),
        switch_weapon=snapshot.was_pressed(Action.SWITCH_WEAPON),
        use_health=snapshot.was_pressed(Action.USE_HEALTH),
    )


# -- the mapper --------------------------------------------------------------------------
class InputMapper:
    """Bindings plus the live state of every input; one snapshot per fixed step."""

    def __init__(
        self, keys: Mapping[Action, Iterable[str]] | None = None, pad: Mapping[Action, Iterable[str]] | None = None
    ) -> None:
        self._bindings: dict[Action, tuple[str, ...]] = {}
        self._values: dict[str, float] = {}  # input name -> 0..1 while down
        self._pressed: set[Action] = set()
        self._released: set[Action] = set()
        self._presses: list[tuple[Action, ...]] = []
        self._step = 0
        self.set_bindings(DEFAULT_KEYS if keys is None else keys, DEFAULT_PAD if pad is None else pad)

    # bindings
    def set_bindings(self, keys: Mapping[Action, Iterable[str]], pad: Mapping[Action, Iterable[str]]) -> None:
        """Replace all bindings; raises BindingError / BindingConflict and keeps the old ones."""
        merged: dict[Action, tuple[str, ...]] = {}
        for action in Action:
            names = [canonical_name(n) for n in (*keys.get(action, ()), *pad.get(action, ()))]
            merged[action] = tuple(dict.fromkeys(names))
        conflicts = find_conflicts(merged)
        if conflicts:
            raise BindingConflict(conflicts)
        self._bindings = merged
        self.release_all()

    def bindings(self, action: Action) -> tuple[str, ...]:
        return self._bindings[action]

    def key_bindings(self) -> dict[Action, tuple[str, ...]]:
        return {a: tuple(n for n in names if not is_pad_name(n)) for a, names in self._bindings.items()}

    def pad_bindings(self) -> dict[Action, tuple[str, ...]]:
        return {a: tuple(n for n in names if is_pad_name(n)) for a, names in self._bindings.items()}

    def conflicts_for(self, action: Action, name: str) -> list[Conflict]:
        """What binding ``name`` to ``action`` would clash with."""
        name = canonical_name(name)
        return [
            Conflict(name, action, other)
            for other in Action
            if other is not action and name in self._bindings[other] and action.group.overlaps(other.group)
        ]

    def bind(self, action: Action, name: str, steal: bool = False) -> list[Conflict]:
        """Add ``name`` to ``action``. A clash raises BindingConflict unless ``steal``,
        which unbinds it from the other actions; returns the clashes resolved that way."""
        name = canonical_name(name)
        conflicts = self.conflicts_for(action, name)
        if conflicts and not steal:
            raise BindingConflict(conflicts)
        for conflict in conflicts:
            self._bindings[conflict.other] = tuple(n for n in self._bindings[conflict.other] if n != name)
        if name not in self._bindings[action]:
            self._bindings[action] = (*self._bindings[action], name)
        self.release_all()
        return conflicts

    def unbind(self, action: Action, name: str) -> None:
        name = canonical_name(name)
        self._bindings[action] = tuple(n for n in self._bindings[action] if n != name)
        self.release_all()

    def actions_for(self, name: str) -> list[Action]:
        return [a for a in Action if name in self._bindings[a]]

    # events (called between steps, from window / controller callbacks)
    def press(self, name: str) -> None:
        self.set_value(name, 1.0)

    def release(self, name: str) -> None:
        self.set_value(name, 0.0)

    def set_axis(self, name: str, value: float) -> None:
        """An analog half-axis or trigger moved: below the dead zone counts as released."""
        value = max(0.0, min(1.0, float(value)))
        self.set_value(name, value if value > DEADZONE else 0.0)

    def set_value(self, name: str, value: float) -> None:
        before = {a: self._action_value(a) > 0 for a in self.actions_for(name)}
        if value > 0:
            self._values[name] = value
        else:
            self._values.pop(name, None)
        went_down: list[Action] = []
        for action, was_down in before.items():
            now_down = self._action_value(action) > 0
            if now_down and not was_down:
                self._pressed.add(action)
                went_down.append(action)
            elif was_down and not now_down:
                self._released.add(action)
        if went_down:
            self._presses.append(tuple(went_down))

    def release_all(self) -> None:
        """Forget held inputs (window lost focus, bindings changed) without fake releases."""
        self._values.clear()

    def drop_presses(self) -> None:
        """Forget presses not yet stepped (a key the settings screen captured for rebinding)."""
        self._pressed.clear()
        self._presses.clear()

    # the step
    def step(self) -> InputSnapshot:
        """This fixed step's snapshot; the press / release counts start again afterwards."""
        values = {a: v for a in Action if (v := self._action_value(a)) > 0}
        snapshot = InputSnapshot(
            step=self._step,
            held=frozenset(values),
            pressed=frozenset(self._pressed),
            released=frozenset(self._released),
            values=values,
            presses=tuple(self._presses),
        )
        self._presses.clear()
        self._pressed.clear()
        self._released.clear()
        self._step += 1
        return snapshot

    def _action_value(self, action: Action) -> float:
        return max((self._values.get(n, 0.0) for n in self._bindings[action]), default=0.0)


# -- pyglet adapters (pyglet imported only here) -------------------------------------------
MOUSE_BUTTONS = {1: "MOUSE_LEFT", 2: "MOUSE_MIDDLE", 4: "MOUSE_RIGHT"}  # pyglet.window.mouse


def key_name(symbol: int) -> str:
    """pyglet key symbol -> the name bindings use (``key.A`` -> ``"A"``)."""
    from pyglet.window import key

    return key.symbol_string(symbol)


def mouse_button_name(button: int) -> str | None:
    return MOUSE_BUTTONS.get(button)


def attach_window(mapper: InputMapper, window: Any) -> None:
    """Feed a pyglet window's key and mouse-button events into ``mapper``."""

    def on_key_press(symbol: int, modifiers: int) -> None:
        name = key_name(symbol)
        if name in INPUT_NAMES:
            mapper.press(name)

    def on_key_release(symbol: int, modifiers: int) -> None:
        name = key_name(symbol)
        if name in INPUT_NAMES:
            mapper.release(name)

    def on_mouse_press(x: int, y: int, button: int, modifiers: int) -> None:
        if (name := mouse_button_name(button)) is not None:
            mapper.press(name)

    def on_mouse_release(x: int, y: int, button: int, modifiers: int) -> None:
        if (name := mouse_button_name(button)) is not None:
            mapper.release(name)

    def on_deactivate() -> None:
        mapper.release_all()

    window.push_handlers(
        on_key_press=on_key_press,
        on_key_release=on_key_release,
        on_mouse_press=on_mouse_press,
        on_mouse_release=on_mouse_release,
        on_deactivate=on_deactivate,
    )


def pad_button_name(button: str) -> str:
    return f"PAD_{button.upper()}"


def stick_values(stick: str, x: float, y: float) -> dict[str, float]:
    """``("leftstick", x, y)`` -> the four half-axis values (y up is ``+``)."""
    side = "LEFT" if stick.startswith("left") else "RIGHT"
    return {
        f"PAD_{side}X-": max(0.0, -x),
        f"PAD_{side}X+": max(0.0, x),
        f"PAD_{side}Y-": max(0.0, -y),
        f"PAD_{side}Y+": max(0.0, y),
    }


def dpad_values(x: float, y: float) -> dict[str, float]:
    return {
        "PAD_DPLEFT": float(x < 0),
        "PAD_DPRIGHT": float(x > 0),
        "PAD_DPDOWN": float(y < 0),
        "PAD_DPUP": float(y > 0),
    }


def attach_controller(mapper: InputMapper, controller: Any) -> None:
    """Feed a ``pyglet.input.Controller``'s events (already opened) into ``mapper``."""

    def on_button_press(ctrl: Any, button: str) -> None:
        if (name := pad_button_name(button)) in PAD_NAMES:
            mapper.press(name)

    def on_button_release(ctrl: Any, button: str) -> None:
        if (name := pad_button_name(button)) in PAD_NAMES:
            mapper.release(name)

    def on_stick_motion(ctrl: Any, stick: str, vector: Any) -> None:
        for name, value in stick_values(stick, vector[0], vector[1]).items():
            mapper.set_axis(name, value)

    def on_dpad_motion(ctrl: Any, vector: Any) -> None:
        for name, value in dpad_values(vector[0], vector[1]).items():
            mapper.set_value(name, value)

    def on_trigger_motion(ctrl: Any, trigger: str, value: float) -> None:
        mapper.set_axis(f"PAD_{trigger.upper()}", value)

    controller.push_handlers(
        on_button_press=on_button_press,
        on_button_release=on_button_release,
        on_stick_motion=on_stick_motion,
        on_dpad_motion=on_dpad_motion,
        on_trigger_motion=on_trigger_motion,
    )
