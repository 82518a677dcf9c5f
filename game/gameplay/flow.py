"""The game's flow: title, playing, pause, settings, level complete, game over, ending.

``GameFlow`` owns the current :class:`GameWorld` and moves between screens on menu
actions and world states. It knows nothing of windows or GL: the app feeds it actions
and draws what it says (``hud_state``), so the flow is tested headless.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path
from typing import Any

from game.assets.fileio import PACK_SUFFIX
from game.engine.events import PlayerInput
from game.gameplay.hud import HudState, MessageLog
from game.gameplay.inventory import Inventory
from game.gameplay.progress import Progress
from game.gameplay.world import GameEvent, GameWorld

log = logging.getLogger(__name__)

LEVELS = ("cellblock", "hangar")
LEVEL_TITLES = {"cellblock": "Level 1: the cell block", "hangar": "Level 2: the hangar"}
MENUS = {
    "title": ("New game", "Continue", "Settings", "Quit"),
    "paused": ("Resume", "Restart from checkpoint", "Settings", "Quit to title"),
    "complete": ("Continue",),
    "game_over": ("Try again", "Quit to title"),
    "ending": ("Back to title",),
}
RESOLUTIONS = ((960, 540), (1280, 720), (1600, 900), (1920, 1080), (2560, 1440))
REBINDABLE = (
    "move_left",
    "move_right",
    "jump",
    "fire",
    "reload",
    "switch_weapon",
    "aim_left",
    "aim_right",
    "use_health",
    "pause",
    "debug_view",
    "screenshot",
)
FIXED_KEYS = {"pause": ("ESCAPE",)}  # kept when rebinding: Esc always pauses (and backs out of menus)
SETTINGS_ROWS = 6  # resolution, fullscreen, three volumes, show stats; then the key list
PICKUP_NAMES = {
    "health": "a health pack",
    "ammo": "ammo",
    "rifle": "the rifle",
    "keycard_red": "the red keycard",
    "keycard_blue": "the blue keycard",
}


def key_label(action: str) -> str:
    """A key-list row's name: "Move left", "Debug view"."""
    return action.replace("_", " ").capitalize()


class GameFlow:
    """Screens and transitions around the running world."""

    def __init__(
        self,
        asset_root: str | Path,
        seed: int = 1,
        start_screen: str = "title",
        load_progress: Callable[[], Progress | None] | None = None,
        save_progress: Callable[[Progress], object] | None = None,
        on_world: Callable[[GameWorld], None] | None = None,
        has_save: Callable[[], bool] | None = None,
    ) -> None:
        """has_save: is there a saved game (default: load_progress gives one)."""
        self.asset_root = Path(asset_root)
        self.seed = seed
        self.screen = start_screen
        self.menu_index = 0
        self.world: GameWorld | None = None
        self.progress = Progress()
        self.messages = MessageLog()
        self.load_progress = load_progress or (lambda: None)
        self.save_progress = save_progress or (lambda progress: None)
        self.on_world = on_world or (lambda world: None)
        self.has_save = has_save or (lambda: self.load_progress() is not None)
        self.models: dict[str, Any] = {}
        self.quit_requested = False
        self.settings_return = "title"
        self.subtitle = ""
        self.settings: Any = None  # game.engine.settings.Settings, set by the app
        self.on_settings_changed: Callable[[], None] | None = None
        self.awaiting_key: str | None = None  # an action being rebound: the next key wins
        self.guards_down_before = 0
        self._save_exists: bool | None = None  # cached: hud_state asks every frame

    # -- levels ------------------------------------------------------------------
    def _models(self) -> dict[str, Any]:
        if not self.models:
            from game.anim.model import load_model

            for name in ("soldier", "guard"):
                path = self.asset_root / "models" / f"{name}{PACK_SUFFIX}"
                if path.exists():
                    self.models[name] = load_model(path)
                else:
                    log.warning("model pack %s missing: %s will not be drawn", path, name)
        return self.models

    def start_level(
        self,
        name: str,
        inventory: Inventory | None = None,
        checkpoint: tuple[float, float] | None = None,
        lives: int | None = None,
    ) -> GameWorld:
        from game.assets.level import load_level

        level = load_level(self.asset_root / "levels" / f"{name}{PACK_SUFFIX}")
        world = GameWorld(level, self._models(), seed=self.seed, inventory=inventory, level_name=name)
        assert world.player is not None  # GameWorld raises when a level has no player_start
        if checkpoint is not None:
            world.player.checkpoint = checkpoint
            world.player.respawn()
        if lives is not None:
            world.player.lives = lives
        world.listeners.append(self._on_event)
        self.world = world
        self.progress.level = name
        self.screen = "playing"
        self.messages.add(LEVEL_TITLES.get(name, name), world.time)
        self.on_world(world)
        return world

    def new_game(self) -> GameWorld:
        self.progress = Progress()
        self.guards_down_before = 0
        return self.start_level(LEVELS[0])

    def can_continue(self) -> bool:
        """Is there a saved game to continue (checked once, then kept up to date by saves)?"""
        if self._save_exists is None:
            try:
                self._save_exists = bool(self.has_save())
            except (OSError, ValueError) as exc:  # an unreadable save: nothing to continue
                log.warning("saved game unreadable: %s", exc)
                self._save_exists = False
        return self._save_exists

    def disabled_items(self) -> tuple[int, ...]:
        """Menu rows that do nothing now (shown dimmed, skipped by up and down)."""
        if self.screen == "title" and not self.can_continue():
            return (MENUS["title"].index("Continue"),)
        return ()

    def continue_game(self) -> GameWorld:
        saved = self.load_progress()
        if saved is None or saved.level not in LEVELS:
            return self.new_game()
        self.progress = saved
        inventory = Inventory.from_dict(saved.inventory) if saved.inventory else None
        return self.start_level(saved.level, inventory, saved.checkpoint, saved.lives)

    def _save(self, at_checkpoint: bool = True) -> None:
        """Write progress: the player's kit and lives, and where to start again."""
        world = self.world
        if world is None or world.player is None:
            return
        player = world.player
        if at_checkpoint:
            self.progress.checkpoint = (player.checkpoint[0], player.checkpoint[1])
        self.progress.inventory = player.inventory.to_dict()
        self.progress.lives = player.lives
        try:
            self.save_progress(self.progress)
            self._save_exists = True
        except OSError as exc:
            log.warning("could not save progress: %s", exc)

    # -- events from the world -----------------------------------------------------------
    def _on_event(self, event: GameEvent) -> None:
        now = self.world.time if self.world else 0.0
        if event.kind == "pickup":
            self.messages.add(f"Picked up {PICKUP_NAMES.get(event.data['item'], event.data['item'])}", now)
        elif event.kind == "locked":
            self.messages.add(f"This door needs the {event.data['key']} keycard", now)
        elif event.kind == "checkpoint":
            self.messages.add("Checkpoint", now)
            self._save()
        elif event.kind == "intro_event":
            self.messages.add("A blast rocks the ship... your cell door is open!", now)
        elif event.kind == "respawn":
            self.messages.add("Back at the checkpoint", now)

    # -- per step ------------------------------------------------------------------------
    def step(self, player_input: PlayerInput, dt: float) -> None:
        """One fixed step: the world runs only while playing."""
        if self.screen != "playing" or self.world is None:
            return
        self.world.step(player_input, dt)
        if self.world.state == "complete":
            name = self.progress.level
            if name not in self.progress.levels_completed:
                self.progress.levels_completed.append(name)
            nxt = self.world.next_level
            if nxt and nxt in LEVELS:
                self.progress.level = nxt
                self.progress.checkpoint = None
                self._save_between_levels(nxt)
                self.screen = "complete"
                self.subtitle = f"Next: {LEVEL_TITLES.get(nxt, nxt)}"
            else:
                self.screen = "ending"
                self.subtitle = (
                    "You stole a shuttle and left the Sweet Water behind.\n"
                    f"Guards down: {self.guards_down}   Thanks for playing."
                )
            self.menu_index = 0
        elif self.world.state == "game_over":
            self.screen = "game_over"
            self.subtitle = "The guards got you."
            self.menu_index = 0

    @property
    def guards_down(self) -> int:
        """Guards beaten in finished levels plus the current one (for the ending)."""
        from game.gameplay.entities import Guard

        current = sum(1 for g in self.world.of_kind(Guard) if g.dead) if self.world else 0
        return self.guards_down_before + current

    def _save_between_levels(self, next_level: str) -> None:
        self.guards_down_before = self.guards_down
        self._save(at_checkpoint=False)

    # -- menus -------------------------------------------------------------------------
    def toggle_pause(self) -> None:
        if self.screen == "playing":
            self.screen, self.menu_index = "paused", 0
        elif self.screen == "paused":
            self.screen = "playing"

    def menu_items(self) -> tuple[str, ...]:
        if self.screen == "settings":
            return self.settings_items()
        return MENUS.get(self.screen, ())

    def menu_move(self, step: int) -> None:
        items = self.menu_items()
        disabled = self.disabled_items()
        if not items or len(disabled) >= len(items):
            return
        index = (self.menu_index + step) % len(items)
        while index in disabled:
            index = (index + step) % len(items)
        self.menu_index = index

    # -- the settings screen ------------------------------------------------------------
    def settings_items(self) -> tuple[str, ...]:
        st = self.settings
        if st is None:
            return ("Back",)
        w, h = st.video.resolution
        items = [
            f"Resolution: {w}x{h}",
            f"Fullscreen: {'on' if st.video.fullscreen else 'off'}",
            f"Master volume: {round(st.audio.master * 100)}%",
            f"Music volume: {round(st.audio.music * 100)}%",
            f"Effects volume: {round(st.audio.effects * 100)}%",
            f"Show stats: {'on' if st.gameplay.show_fps else 'off'}",
        ]
        for action in REBINDABLE:
            keys = st.controls.keys.get(action, [])
            shown = "press a key..." if self.awaiting_key == action else (" / ".join(keys) or "-")
            items.append(f"{key_label(action)}: {shown}")
        items.append("Back")
        return tuple(items)

    def menu_adjust(self, step: int) -> None:
        """Left / right on a settings line: cycle a choice or change a volume."""
        if self.screen != "settings" or self.settings is None:
            return
        st, i = self.settings, self.menu_index
        if i == 0:
            current = tuple(st.video.resolution)
            options = list(RESOLUTIONS)
            at = options.index(current) if current in options else 1
            st.video.resolution = options[(at + step) % len(options)]
        elif i == 1:
            st.video.fullscreen = not st.video.fullscreen
        elif i in (2, 3, 4):
            name = ("master", "music", "effects")[i - 2]
            value = round(min(1.0, max(0.0, getattr(st.audio, name) + 0.1 * step)), 2)
            setattr(st.audio, name, value)
        elif i == 5:
            st.gameplay.show_fps = not st.gameplay.show_fps
        else:
            return
        self._settings_changed()

    def _settings_changed(self) -> None:
        if self.on_settings_changed is not None:
            self.on_settings_changed()

    def capture_key(self, name: str) -> bool:
        """While rebinding, the next key becomes the action's key (taken from any other
        gameplay action that had it). Returns True when the key was used."""
        if self.awaiting_key is None or self.settings is None:
            return False
        action, self.awaiting_key = self.awaiting_key, None
        if name == "ESCAPE":
            return True
        from game.engine.events import Action, BindingConflict

        mapper = self.settings.controls.mapper()
        kept = FIXED_KEYS.get(action, ())
        try:
            for old in mapper.bindings(Action(action)):
                if not old.startswith(("PAD_", "MOUSE_")) and old not in kept:
                    mapper.unbind(Action(action), old)
            mapper.bind(Action(action), name, steal=True)
        except (BindingConflict, ValueError) as exc:
            self.messages.add(f"Cannot bind {name}: {exc}", self.world.time if self.world else 0.0)
            return True
        self.settings.controls.keys = {a.value: list(n) for a, n in mapper.key_bindings().items()}
        self._settings_changed()
        return True

    def menu_back(self) -> None:
        if self.screen == "paused":
            self.screen = "playing"
        elif self.screen == "settings":
            self.screen, self.menu_index = self.settings_return, 0

    def menu_select(self, index: int | None = None) -> None:
        items = self.menu_items()
        if not items:
            return
        index = self.menu_index if index is None else index
        choice = items[index]
        if index in self.disabled_items():
            if choice == "Continue":
                self.messages.add("No saved game yet: choose New game", self.world.time if self.world else 0.0)
            return
        if self.screen == "settings":
            if choice == "Back":
                self.menu_back()
            elif index < SETTINGS_ROWS:
                self.menu_adjust(1)
            else:
                self.awaiting_key = REBINDABLE[index - SETTINGS_ROWS]
            return
        if choice == "New game":
            self.new_game()
        elif choice == "Continue" and self.screen == "title":
            self.continue_game()
        elif choice == "Continue":  # level complete
            inventory = Inventory.from_dict(self.progress.inventory)
            self.start_level(self.progress.level, inventory, None, self.progress.lives)
        elif choice == "Settings":
            self.settings_return = self.screen
            self.screen, self.menu_index = "settings", 0
        elif choice == "Quit":
            self.quit_requested = True
        elif choice == "Resume":
            self.screen = "playing"
        elif choice == "Restart from checkpoint":
            assert self.world is not None and self.world.player is not None  # the pause menu is shown in play
            self.world.player.respawn()
            self.screen = "playing"
        elif choice in ("Quit to title", "Back to title"):
            self._save()
            self.screen, self.menu_index, self.world = "title", 0, None
            self._save_exists = None  # look again: the save may not have been written
        elif choice == "Try again":
            self.start_level(
                self.progress.level, Inventory.from_dict(self.progress.inventory) if self.progress.inventory else None
            )

    # -- what to draw ----------------------------------------------------------------------
    def hud_state(self, stats: str = "") -> HudState:
        world = self.world
        now = world.time if world else 0.0
        state = HudState(
            screen=self.screen,
            menu=self.menu_items(),
            menu_index=self.menu_index,
            disabled=self.disabled_items(),
            messages=self.messages.current(now),
            stats=stats,
            subtitle=self.subtitle
            if self.screen in ("complete", "ending", "game_over")
            else ("Escape the prison ship" if self.screen == "title" else ""),
        )
        if world is not None and world.player is not None:
            player = world.player
            inv = player.inventory
            state.health = int(round(player.health))
            state.lives = player.lives
            state.weapon = inv.current
            state.loaded = inv.weapon.loaded
            state.reserve = inv.weapon.reserve
            state.infinite = inv.weapon.spec.infinite_reserve
            state.reloading = player.reloading > 0
            state.keys = tuple(sorted(inv.keys))
            state.health_packs = inv.health_packs
        return state
