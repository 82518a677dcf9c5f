"""One command-line style for all four programs: click, the same flags, one way to fail.

Every program (``sweetwater``, ``sweetwater-assets``, ``sweetwater-anim``,
``sweetwater-particles``) is a click command run through :func:`run`, which maps the
outcome to an exit code once: 0 ok; 2 a usage error (click names the option); 1 an
expected failure (a :class:`~game.errors.SweetwaterError` or an ``OSError``), said in
one line; 1 ``internal error`` for a bug, whose traceback ``--debug`` shows.
Shell completion is click's: ``eval "$(_SWEETWATER_COMPLETE=bash_source sweetwater)"``
(each program's ``--help`` ends with its own line: :func:`help_epilog`).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
import traceback
from collections.abc import Callable, Sequence
from importlib import metadata
from typing import Any, TypeVar

import click

from game.engine.size import parse_size
from game.errors import PackError, SourceError, SweetwaterError

CONTEXT_SETTINGS: dict[str, Any] = {"help_option_names": ["-h", "--help"], "max_content_width": 100}
DEBUG_ENV = "SWEETWATER_DEBUG"
F = TypeVar("F", bound=Callable[..., Any])


def package_version() -> str:
    """The installed distribution's version (the one place it is written is pyproject.toml)."""
    try:
        return metadata.version("sweetwater")
    except metadata.PackageNotFoundError:  # running from a checkout that was never installed
        return "0+unknown"


def _set_debug(ctx: click.Context, _param: click.Parameter, value: bool) -> bool:
    if value:
        os.environ[DEBUG_ENV] = "1"
    return value


def common_options(prog_name: str) -> Callable[[F], F]:
    """``--version`` and ``--debug``: the flags every program (or group) carries."""

    def decorate(f: F) -> F:
        f = click.option(
            "--debug",
            is_flag=True,
            expose_value=False,
            is_eager=True,
            callback=_set_debug,
            help="Show tracebacks instead of one-line errors.",
        )(f)
        return click.version_option(
            package_version(), "--version", prog_name=prog_name, message="%(prog)s %(version)s"
        )(f)

    return decorate


def completion_var(prog_name: str) -> str:
    """The environment variable click's shell completion reads for ``prog_name``."""
    return "_" + prog_name.replace("-", "_").replace(".", "_").upper() + "_COMPLETE"


def help_epilog(prog_name: str, *notes: str) -> str:
    """A ``--help`` epilog: the program's notes (defaults, folders), one paragraph each,
    then how to turn on shell completion; ``\\b`` keeps click from rewrapping them."""
    shells = (
        "Shell completion (add to ~/.bashrc; zsh: zsh_source, fish: fish_source):\n"
        f'  eval "$({completion_var(prog_name)}=bash_source {prog_name})"'
    )
    return "\n\n".join(f"\b\n{text}" for text in (*notes, shells))


def verbosity_options(f: F) -> F:
    """``-v/--verbose`` (repeatable) and ``-q/--quiet``, passed as ``verbose`` and ``quiet``."""
    f = click.option("-q", "--quiet", is_flag=True, help="Only errors and warnings.")(f)
    return click.option("-v", "--verbose", count=True, help="More detail (-vv: debug messages).")(f)


def log_level(verbose: int, quiet: bool) -> str:
    """The console log level that ``-v``/``-q`` ask for."""
    if quiet:
        return "error"
    return {0: "warning", 1: "info"}.get(verbose, "debug")


def console_logging(verbose: int, quiet: bool) -> None:
    """Log to the console only, at the level ``-v``/``-q`` ask for (the tools keep no log file)."""
    from game.engine.log import setup_logging

    setup_logging(console_level=log_level(verbose, quiet), log_file=False)


class SizeType(click.ParamType):
    """``WIDTHxHEIGHT`` on the command line; a bad value is a usage error naming the option."""

    name = "WxH"

    def __init__(self, smallest: tuple[int, int] = (1, 1), largest: tuple[int, int] = (8192, 8192)) -> None:
        self.smallest = smallest
        self.largest = largest

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> tuple[int, int]:
        if isinstance(value, tuple):
            return value
        try:
            return parse_size(str(value), self.smallest, self.largest)
        except ValueError as exc:
            self.fail(str(exc), param, ctx)


def display_problem() -> str | None:
    """Why no window can open here (no ``DISPLAY``, or it can't be reached), or ``None``."""
    if not sys.platform.startswith("linux"):
        return None
    display = os.environ.get("DISPLAY")
    if not display:
        if os.environ.get("WAYLAND_DISPLAY"):
            return None
        return "no display (DISPLAY is not set; run under a desktop session or Xvfb)"
    name = ctypes.util.find_library("X11")
    if name is None:
        return None  # can't check without Xlib: let the window library try
    xlib = ctypes.CDLL(name)
    xlib.XOpenDisplay.restype = ctypes.c_void_p
    xlib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    xlib.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = xlib.XOpenDisplay(display.encode())
    if not handle:
        return f"cannot open display {display!r}"
    xlib.XCloseDisplay(handle)
    return None


def require_display() -> None:
    """Refuse to start a GUI program without a usable display: one line, exit 1."""
    problem = display_problem()
    if problem is not None:
        raise SweetwaterError(problem)


def error_line(prog_name: str, exc: BaseException) -> str:
    """The one line a failure is shown as."""
    if isinstance(exc, (SourceError, PackError)):
        return str(exc)  # already ``path[:line]: message``, the file first like a compiler's
    if isinstance(exc, SweetwaterError):
        return f"{prog_name}: {exc}"
    if isinstance(exc, OSError):
        where = f"{exc.filename}: " if exc.filename else ""
        return f"{prog_name}: {where}{exc.strerror or exc}"
    return f"{prog_name}: internal error: {type(exc).__name__}: {exc} (a bug; run with --debug for the traceback)"


def run(command: click.Command, prog_name: str, argv: Sequence[str] | None = None) -> int:
    """Run a program's click command and map its outcome to an exit code, once."""
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        result = command.main(args=args, prog_name=prog_name, standalone_mode=False)
    except click.ClickException as exc:
        exc.show()
        return exc.exit_code
    except click.exceptions.Abort:
        click.echo(f"{prog_name}: aborted", err=True)
        return 1
    except KeyboardInterrupt:
        click.echo(f"{prog_name}: interrupted", err=True)
        return 130
    except Exception as exc:  # noqa: BLE001 - the one place every failure becomes an exit code
        if os.environ.get(DEBUG_ENV) or "--debug" in args:
            traceback.print_exc()
        click.echo(error_line(prog_name, exc), err=True)
        return exc.exit_code if isinstance(exc, SweetwaterError) else 1
    return result if isinstance(result, int) else 0
