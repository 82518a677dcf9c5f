"""The player's settings: a validated dataclass stored as TOML in the user's config dir.

A bad file never stops the game: an unparsable file gives the defaults, a wrong field
gives that field's default, each with a logged warning, and the bad file is kept beside
the good one as ``settings.toml.bak-N`` before the repaired settings are written back.

Where the file lives and how a bad one is kept aside come from :mod:`game.engine.userfiles`.
"""

from __future__ import annotations

import logging
import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from game.assets.fileio import atomic_write_bytes
from game.engine.events import (
    DEFAULT_KEYS,
    DEFAULT_PAD,
    Action,
    BindingError,
    InputMapper,
    canonical_name,
    find_conflicts,
    is_pad_name,
)
from game.engine.size import parse_size
from game.engine.userfiles import PARSE_ERRORS, keep_backup, read_user_text, user_dir

log = logging.getLogger(__name__)

FILE_NAME = "settings.toml"


def settings_path() -> Path:
    return user_dir("config") / FILE_NAME


# -- the settings -------------------------------------------------------------------------
DIFFICULTIES = ("easy", "normal", "hard")
MIN_RESOLUTION = (320, 240)
MAX_RESOLUTION = (7680, 4320)


@dataclass
class VideoSettings:
    resolution: tuple[int, int] = (1280, 720)
    fullscreen: bool = False
    vsync: bool = True


@dataclass
class AudioSettings:
    master: float = 0.8
    music: float = 0.6
    effects: float = 1.0


def _names(bindings: dict[Action, tuple[str, ...]]) -> dict[str, list[str]]:
    return {action.value: list(names) for action, names in bindings.items()}


@dataclass
class ControlSettings:
    """Bindings by action name: keyboard / mouse names and gamepad names (see game.engine.events)."""

    keys: dict[str, list[str]] = field(default_factory=lambda: _names(DEFAULT_KEYS))
    gamepad: dict[str, list[str]] = field(default_factory=lambda: _names(DEFAULT_PAD))

    def mapper(self) -> InputMapper:
        """An InputMapper with these bindings (valid: parse_settings resolved conflicts)."""
        return InputMapper(*self.bindings())

    def bindings(self) -> tuple[dict[Action, list[str]], dict[Action, list[str]]]:
        """(keys, gamepad) by action, for :meth:`InputMapper.set_bindings`."""
        return {Action(a): n for a, n in self.keys.items()}, {Action(a): n for a, n in self.gamepad.items()}


@dataclass
class GameplaySettings:
    difficulty: str = "normal"
    show_fps: bool = False
    debug_view: bool = False  # start with the debug view on (its key: controls.keys.debug_view)


@dataclass
class Settings:
    video: VideoSettings = field(default_factory=VideoSettings)
    audio: AudioSettings = field(default_factory=AudioSettings)
    controls: ControlSettings = field(default_factory=ControlSettings)
    gameplay: GameplaySettings = field(default_factory=GameplaySettings)

    def to_dict(self) -> dict[str, Any]:
        """Plain TOML-ready data (resolution as ``"WxH"``)."""
        w, h = self.video.resolution
        return {
            "video": {"resolution": f"{w}x{h}", "fullscreen": self.video.fullscreen, "vsync": self.video.vsync},
            "audio": {"master": self.audio.master, "music": self.audio.music, "effects": self.audio.effects},
            "controls": {
                "keys": {a: list(n) for a, n in self.controls.keys.items()},
                "gamepad": {a: list(n) for a, n in self.controls.gamepad.items()},
            },
            "gameplay": {
                "difficulty": self.gameplay.difficulty,
                "show_fps": self.gameplay.show_fps,
                "debug_view": self.gameplay.debug_view,
            },
        }


# -- validation ---------------------------------------------------------------------------
class _Invalid(ValueError):
    pass


def _bool(value: Any) -> bool:
    if not isinstance(value, bool):
        raise _Invalid(f"expected true or false, got {value!r}")
    return value


def _volume(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _Invalid(f"expected a number from 0 to 1, got {value!r}")
    if not 0.0 <= value <= 1.0:
        raise _Invalid(f"{value!r} is outside 0..1")
    return float(value)


def _resolution(value: Any) -> tuple[int, int]:
    if not isinstance(value, str):
        raise _Invalid(f'expected "WIDTHxHEIGHT", got {value!r}')
    try:
        return parse_size(value, MIN_RESOLUTION, MAX_RESOLUTION)
    except ValueError as exc:
        raise _Invalid(str(exc)) from None


def _difficulty(value: Any) -> str:
    if value not in DIFFICULTIES:
        raise _Invalid(f"expected one of {', '.join(DIFFICULTIES)}, got {value!r}")
    return str(value)


_FIELDS: dict[str, tuple[type, dict[str, Callable[[Any], Any]]]] = {
    "video": (VideoSettings, {"resolution": _resolution, "fullscreen": _bool, "vsync": _bool}),
    "audio": (AudioSettings, {"master": _volume, "music": _volume, "effects": _volume}),
    "gameplay": (GameplaySettings, {"difficulty": _difficulty, "show_fps": _bool, "debug_view": _bool}),
}


def _section(data: dict, name: str, problems: list[str]) -> dict:
    value = data.get(name, {})
    if not isinstance(value, dict):
        problems.append(f"[{name}]: expected a table, got {value!r}; using defaults")
        return {}
    return value


def _parse_simple(data: dict, name: str, problems: list[str]) -> Any:
    cls, checks = _FIELDS[name]
    table = _section(data, name, problems)
    values = {}
    for key, value in table.items():
        if key not in checks:
            problems.append(f"{name}.{key}: unknown setting, ignored")
            continue
        try:
            values[key] = checks[key](value)
        except _Invalid as exc:
            default = getattr(cls(), key)
            problems.append(f"{name}.{key}: {exc}; using the default {default!r}")
    return cls(**values)


def _parse_bindings(
    table: Any, where: str, defaults: dict[Action, tuple[str, ...]], pad: bool, problems: list[str]
) -> tuple[dict[Action, list[str]], set[Action]]:
    """One bindings table; returns the bindings and the actions the file set explicitly."""
    bindings = {a: list(n) for a, n in defaults.items()}
    explicit: set[Action] = set()
    if not isinstance(table, dict):
        problems.append(f"{where}: expected a table of action = [inputs], got {table!r}; using defaults")
        return bindings, explicit
    for key, names in table.items():
        try:
            action = Action(key)
        except ValueError:
            problems.append(f"{where}.{key}: unknown action, ignored")
            continue
        if isinstance(names, str):
            names = [names]
        if not isinstance(names, list):
            problems.append(f"{where}.{key}: expected a list of input names, got {names!r}; using the default")
            continue
        good: list[str] = []
        for name in names:
            try:
                canon = canonical_name(name) if isinstance(name, str) else None
            except BindingError:
                canon = None
            if canon is None or is_pad_name(canon) != pad:
                kind = "gamepad" if pad else "keyboard or mouse"
                problems.append(f"{where}.{key}: {name!r} is not a {kind} input name, dropped")
            elif canon not in good:
                good.append(canon)
        bindings[action] = good
        explicit.add(action)
    return bindings, explicit


def _parse_controls(data: dict, problems: list[str]) -> ControlSettings:
    table = _section(data, "controls", problems)
    for key in table:
        if key not in ("keys", "gamepad"):
            problems.append(f"controls.{key}: unknown setting, ignored")
    keys, explicit_keys = _parse_bindings(table.get("keys", {}), "controls.keys", DEFAULT_KEYS, False, problems)
    pad, explicit_pad = _parse_bindings(table.get("gamepad", {}), "controls.gamepad", DEFAULT_PAD, True, problems)
    for bindings, explicit, where in ((keys, explicit_keys, "keys"), (pad, explicit_pad, "gamepad")):
        for conflict in find_conflicts(bindings):
            # the action the file did not set (still on its default) gives the input up
            loser = conflict.other
            if conflict.other in explicit and conflict.action not in explicit:
                loser = conflict.action
            if conflict.name in bindings[loser]:
                bindings[loser].remove(conflict.name)
                problems.append(f"controls.{where}: {conflict}; removed from {loser.value}")
    return ControlSettings({a.value: n for a, n in keys.items()}, {a.value: n for a, n in pad.items()})


def parse_settings(data: dict[str, Any]) -> tuple[Settings, list[str]]:
    """Settings from TOML data: every bad field falls back to its default, with a problem line."""
    problems: list[str] = []
    for key in data:
        if key not in ("video", "audio", "controls", "gameplay"):
            problems.append(f"[{key}]: unknown section, ignored")
    settings = Settings(
        video=_parse_simple(data, "video", problems),
        audio=_parse_simple(data, "audio", problems),
        controls=_parse_controls(data, problems),
        gameplay=_parse_simple(data, "gameplay", problems),
    )
    return settings, problems


def validate(settings: Settings) -> list[str]:
    """Problems with settings built in code (e.g. a menu): empty when they can be saved."""
    return parse_settings(settings.to_dict())[1]


# -- reading and writing -----------------------------------------------------------------
@dataclass
class SettingsLoad:
    settings: Settings
    problems: list[str]
    backup: Path | None = None


def read_settings(path: Path | None = None, repair: bool = True) -> SettingsLoad:
    """Read settings; a bad file is kept as a backup and (``repair``) rewritten repaired."""
    path = Path(path) if path is not None else settings_path()
    if not path.exists():
        return SettingsLoad(Settings(), [])
    try:
        data = tomllib.loads(read_user_text(path))
        settings, problems = parse_settings(data)
    except OSError as exc:
        return SettingsLoad(Settings(), [f"cannot be read ({exc.strerror}); using all defaults"])
    except PARSE_ERRORS as exc:  # TOMLDecodeError is a ValueError
        settings, problems = Settings(), [f"not valid TOML ({_short(exc)}); using all defaults"]
    if not problems:
        return SettingsLoad(settings, [])
    backup = None
    try:
        backup = keep_backup(path)
        if repair:
            save_settings(settings, path)
    except OSError as exc:
        problems.append(f"could not keep a backup or repair the file ({exc})")
    return SettingsLoad(settings, problems, backup)


def _short(exc: BaseException) -> str:
    """One line for a parse failure (a RecursionError's own text is unhelpful)."""
    if isinstance(exc, RecursionError):
        return "nested too deeply"
    return str(exc).splitlines()[0][:200] if str(exc) else type(exc).__name__


def load_settings(path: Path | None = None) -> Settings:
    """The game's settings; every problem is a logged warning, never an exception."""
    path = Path(path) if path is not None else settings_path()
    result = read_settings(path)
    for problem in result.problems:
        log.warning("%s: %s", path, problem)
    if result.backup is not None:
        log.warning("%s: the bad file is kept as %s", path, result.backup)
    return result.settings


def settings_toml(settings: Settings) -> str:
    """The TOML text of settings, with a comment per section."""
    import tomlkit

    data = settings.to_dict()
    doc = tomlkit.document()
    doc.add(
        tomlkit.comment(
            "Sweet Water settings. A bad value falls back to its default; the bad file is kept as settings.toml.bak-N."
        )
    )
    notes = {
        "video": 'resolution "WIDTHxHEIGHT"',
        "audio": "volumes from 0 to 1",
        "controls": "action = [input names]: pyglet key names (A, LEFT, SPACE, LCTRL), MOUSE_LEFT; "
        "gamepad PAD_A, PAD_DPUP, PAD_LEFTX-, PAD_RIGHTTRIGGER",
        "gameplay": f"difficulty: {', '.join(DIFFICULTIES)}",
    }
    for name in ("video", "audio", "controls", "gameplay"):
        table = tomlkit.table()
        table.add(tomlkit.comment(notes[name]))
        for key, value in data[name].items():
            table.add(key, value)
        doc.add(tomlkit.nl())
        doc.add(name, table)
    return tomlkit.dumps(doc)


def save_settings(settings: Settings, path: Path | None = None) -> Path:
    """Write settings atomically; invalid settings raise ValueError and write nothing."""
    problems = validate(settings)
    if problems:
        raise ValueError("invalid settings: " + "; ".join(problems))
    path = Path(path) if path is not None else settings_path()
    atomic_write_bytes(path, settings_toml(settings).encode("utf-8"))
    return path
