"""``sweetwater``: the game's command line. Checks the options, then a window or headless.

The simulation runs at a fixed 60 steps a second; rendering happens as often as the
display allows and is interpolated between the last two steps, so the game plays the
same at any frame rate. ``--headless`` renders through EGL with no display at all;
with ``--demo`` a bot plays through both levels and screenshots plus a frame-time
report are written (what ``make play`` does on a machine without a display).
"""

from __future__ import annotations

import sys
from pathlib import Path

import click

from game.app.session import GameOptions
from game.assets.fileio import PACK_SUFFIX
from game.engine.cli import (
    CONTEXT_SETTINGS,
    SizeType,
    common_options,
    display_problem,
    help_epilog,
    log_level,
    run,
    verbosity_options,
)
from game.engine.userfiles import default_assets, user_dir
from game.errors import SweetwaterError

PROG = "sweetwater"


def check_assets(assets: Path) -> None:
    needed = [assets / "levels" / f"cellblock{PACK_SUFFIX}", assets / "models" / f"soldier{PACK_SUFFIX}"]
    missing = [str(p) for p in needed if not p.exists()]
    if missing:
        raise SweetwaterError(
            f"baked assets missing ({', '.join(missing)}); run: sweetwater-assets build assets_src -o {assets}"
        )


def check_level(assets: Path, level: str | None) -> None:
    """A --level must name a baked level pack (a designer's new level works as well)."""
    if level is None or (assets / "levels" / f"{level}.swpak").is_file():
        return
    found = sorted(p.stem for p in (assets / "levels").glob("*.swpak")) if (assets / "levels").is_dir() else []
    raise click.BadParameter(
        f"no level {level!r} in {assets / 'levels'} (baked: {', '.join(found) or 'none'})", param_hint="'--level'"
    )


def _epilog() -> str:
    return help_epilog(
        PROG,
        "Relative paths are relative to the working folder. Settings are read from\n"
        f"{user_dir('config') / 'settings.toml'}, saves kept in {user_dir('data')},\n"
        f"the log written to {user_dir('state')} ($SWEETWATER_CONFIG_DIR, _DATA_DIR, _STATE_DIR override them).",
    )


@click.command(context_settings=CONTEXT_SETTINGS, epilog=_epilog())
@click.option(
    "--assets",
    type=click.Path(file_okay=False, path_type=Path),
    default=default_assets,
    show_default="$SWEETWATER_ASSETS or build/assets",
    help="Folder of baked packs (sweetwater-assets build assets_src -o DIR).",
)
@click.option("--headless", is_flag=True, help="No window: render offscreen through EGL.")
@click.option("--demo", is_flag=True, help="A bot plays through both levels.")
@click.option(
    "--seconds",
    type=click.FloatRange(min=0, min_open=True),
    default=20.0,
    show_default=True,
    help="How long the headless run lasts (game time).",
)
@click.option(
    "--screenshots",
    type=click.Path(file_okay=False, path_type=Path),
    help="Write screenshots and frame_report.json here.",
)
@click.option(
    "--shot-every",
    type=click.FloatRange(min=0, min_open=True),
    default=2.0,
    show_default=True,
    help="Seconds of game time between screenshots.",
)
@click.option(
    "--level",
    metavar="[cellblock|hangar|...]",
    help="Start in this level (any baked one: cellblock, hangar, yours).",
)
@click.option(
    "--size", type=SizeType((64, 64)), default=None, help="Render size WxH (default: the settings', or 1280x720)."
)
@click.option("--seed", type=int, default=1, show_default=True, help="Random seed (same seed and inputs, same run).")
@click.option("--fullscreen", is_flag=True, help="Fullscreen window.")
@click.option("--debug-view", is_flag=True, help="Start with the debug view on.")
@click.option(
    "--quality",
    type=click.Choice(("auto", "full", "low")),
    default="auto",
    show_default=True,
    help="Rendering quality. auto: low on a software renderer (no GPU: 3D at half size or less, "
    "small shadow maps, hard-edged particles), else full. Headless runs draw full unless told.",
)
@verbosity_options
@common_options(PROG)
def command(verbose: int, quiet: bool, **values: object) -> int:
    """Sweet Water: escape the prison ship."""
    options = GameOptions(**values)  # type: ignore[arg-type]  # click has checked each value's type
    check_level(options.assets, options.level)
    from game.engine.log import setup_logging

    setup_logging(console_level=log_level(verbose, quiet))
    check_assets(options.assets)
    if options.headless:
        from game.app.headless import run_headless

        return run_headless(options)
    problem = display_problem()
    if problem is not None:
        raise SweetwaterError(f"{problem}; use --headless (--demo: a bot plays)")
    from game.app.window import WindowApp

    return WindowApp(options).run()


def main(argv: list[str] | None = None) -> int:
    return run(command, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
