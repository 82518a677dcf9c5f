"""Logging for the game: a rotating log file in the user's state dir plus console output.

Every game module logs through ``logging.getLogger(__name__)``, so configuring the
``game`` logger here catches them all. The file keeps everything from DEBUG up, so a
player's bug report has the details; the console shows what the ``--log-level`` flag
asks for. :func:`warn_bad_data` reports a bad asset or save once, not every frame.
"""

from __future__ import annotations

import logging
import logging.handlers
import os
import threading
from pathlib import Path

from game.engine.userfiles import user_dir

LOGGER_NAME = "game"
FILE_NAME = "sweetwater.log"
MAX_BYTES = 1 << 20
BACKUPS = 3
FORMAT = "%(asctime)s %(levelname)-7s %(name)s: %(message)s"
CONSOLE_FORMAT = "%(levelname)s %(name)s: %(message)s"
LEVELS = ("debug", "info", "warning", "error", "critical")

_handlers: list[logging.Handler] = []
_seen: set[str] = set()
_seen_lock = threading.Lock()


def log_path() -> Path:
    return user_dir("state") / FILE_NAME


def parse_level(level: str | int) -> int:
    """``"info"`` / ``"INFO"`` / 20 -> 20; an unknown name raises ValueError naming the choices."""
    if isinstance(level, int):
        return level
    name = level.strip().lower()
    if name not in LEVELS:
        raise ValueError(f"unknown log level {level!r} (choose from {', '.join(LEVELS)})")
    return getattr(logging, name.upper())


def setup_logging(
    console_level: str | int = "warning",
    log_file: Path | None | bool = True,
    file_level: str | int = "debug",
    console: bool = True,
) -> Path | None:
    """Configure the game's logging; returns the log file's path (None without a file).

    ``log_file``: True for the default place, a path, or False for no file. A log file
    that cannot be opened (read-only home) is reported on the console, not raised.
    Calling it again replaces the earlier set-up.
    """
    shutdown_logging()
    logger = logging.getLogger(LOGGER_NAME)
    levels = [parse_level(console_level)] if console else []
    path: Path | None = None
    if console:
        stream = logging.StreamHandler()
        stream.setLevel(levels[0])
        stream.setFormatter(logging.Formatter(CONSOLE_FORMAT))
        _add(logger, stream)
    if log_file:
        path = log_path() if log_file is True else Path(log_file)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            handler = logging.handlers.RotatingFileHandler(
                path, maxBytes=MAX_BYTES, backupCount=BACKUPS, encoding="utf-8"
            )
        except OSError as exc:
            logger.warning("no log file: cannot open %s (%s)", path, exc.strerror or exc)
            path = None
        else:
            handler.setLevel(parse_level(file_level))
            handler.setFormatter(logging.Formatter(FORMAT))
            _add(logger, handler)
            levels.append(handler.level)
    logger.setLevel(min(levels) if levels else logging.WARNING)
    logger.propagate = False
    logger.debug("logging started (pid %d), file %s", os.getpid(), path)
    return path


def _add(logger: logging.Logger, handler: logging.Handler) -> None:
    logger.addHandler(handler)
    _handlers.append(handler)


def shutdown_logging() -> None:
    """Flush and close what setup_logging added (before exit, and in tests)."""
    logger = logging.getLogger(LOGGER_NAME)
    while _handlers:
        handler = _handlers.pop()
        logger.removeHandler(handler)
        handler.close()
    logger.propagate = True
    logger.setLevel(logging.NOTSET)


def warn_bad_data(message: str, logger: logging.Logger | str | None = None) -> bool:
    """Log a warning about bad data the first time this exact message is seen.

    Returns True when it was logged. Per-frame code can call it freely.
    """
    with _seen_lock:
        if message in _seen:
            return False
        _seen.add(message)
    if not isinstance(logger, logging.Logger):
        logger = logging.getLogger(logger or f"{LOGGER_NAME}.data")
    logger.warning("%s", message)
    return True


def reset_bad_data_warnings() -> None:
    """Forget which bad-data warnings were given (a new level, tests)."""
    with _seen_lock:
        _seen.clear()
