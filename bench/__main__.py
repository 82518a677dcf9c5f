"""``python -m bench [NAME...] [--json]``: run the benchmarks and print one table.

Each ``bench/bench_*.py`` module has ``run() -> dict`` (figure name -> number). The
figures are ratios or times measured beside their baseline in the same run, since
these machines are noisy.
"""

from __future__ import annotations

import importlib
import json
import os
import pkgutil
import sys
import time
import traceback
from pathlib import Path
from typing import Any

import click

from game.engine.cli import CONTEXT_SETTINGS, DEBUG_ENV, common_options, console_logging, run, verbosity_options

PROG = "python -m bench"


def modules() -> list[str]:
    here = Path(__file__).parent
    return sorted(m.name for m in pkgutil.iter_modules([str(here)]) if m.name.startswith("bench_"))


def _names(ctx: click.Context, param: click.Parameter, values: tuple[str, ...]) -> list[str]:
    """NAME... as module names; an unknown one is a usage error naming the choices."""
    known = modules()
    chosen = []
    for name in values:
        module = name if name in known else f"bench_{name}"
        if module not in known:
            choices = ", ".join(m[len("bench_") :] for m in known)
            raise click.BadParameter(f"no benchmark {name!r} (choose from {choices})")
        chosen.append(module)
    return [m for m in known if m in chosen] if chosen else known


@click.command(context_settings=CONTEXT_SETTINGS)
@click.argument("names", nargs=-1, callback=_names, metavar="[NAME]...")
@click.option("--json", "as_json", is_flag=True, help="Print the figures as JSON.")
@verbosity_options
@common_options(PROG)
def command(names: list[str], as_json: bool, verbose: int, quiet: bool) -> int:
    """Run the benchmarks and print one table.

    NAME: anim, build, md5, render, particles, levels, game, distributed (default: all).

    Each figure is measured beside its baseline in the same run. A benchmark that
    fails is one line (--debug: its traceback) and does not stop the others; the exit
    status is then 1.
    """
    console_logging(verbose, quiet)
    results: dict[str, dict[str, Any]] = {}
    failed = False
    for name in names:
        started = time.perf_counter()
        try:
            figures = importlib.import_module(f"bench.{name}").run()
        except Exception as exc:  # noqa: BLE001 - one broken benchmark should not hide the others
            if os.environ.get(DEBUG_ENV):
                traceback.print_exc()
            click.echo(f"{PROG}: {name} failed: {type(exc).__name__}: {exc}", err=True)
            failed = True
            continue
        figures = {k: v for k, v in figures.items() if not k.startswith("_")}  # large attachments (images)
        results[name] = {"figures": figures, "seconds": round(time.perf_counter() - started, 2)}
        if not as_json:
            click.echo(f"\n{name} ({results[name]['seconds']} s)")
            width = max((len(k) for k in figures), default=10)
            for key, value in figures.items():
                shown = f"{value:,.4g}" if isinstance(value, (int, float)) and not isinstance(value, bool) else value
                click.echo(f"  {key:<{width}}  {shown}")
    if as_json:
        click.echo(json.dumps(results, indent=2, sort_keys=True, default=str))
    return 1 if failed else 0


def main(argv: list[str] | None = None) -> int:
    return run(command, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
