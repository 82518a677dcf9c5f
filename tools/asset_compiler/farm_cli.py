"""The command line of builds past one machine: ``build --scheduler/--cache`` and ``cache stats|prune``.

Kept apart from :mod:`tools.asset_compiler.cli` so the local build's command stays small;
nothing here imports dask, distributed or fsspec until an option asks for them
(docs/distributed-builds.md).
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, TypeVar

import click

from game.errors import SweetwaterError

if TYPE_CHECKING:
    from tools.asset_compiler.cache import BuildCache
    from tools.asset_compiler.remote import ClusterStatus, DaskExecutor

F = TypeVar("F", bound=Callable[..., Any])


def farm_options(command: F) -> F:
    """``build``'s options for a dask cluster and a shared cache (arguments scheduler,
    connect_timeout, fallback_local, cache_url, cache_options)."""
    options = [
        click.option(
            "--scheduler",
            metavar="ADDRESS",
            envvar="SWEETWATER_SCHEDULER",
            help="Bake on a dask.distributed cluster: its scheduler, e.g. tcp://farm:8786 [env SWEETWATER_SCHEDULER].",
        ),
        click.option(
            "--connect-timeout",
            default=10.0,
            show_default=True,
            type=click.FloatRange(0.1, 600.0),
            help="Seconds to wait for the scheduler to answer.",
        ),
        click.option(
            "--fallback-local", is_flag=True, help="If the scheduler can't be reached, warn and bake here instead."
        ),
        click.option(
            "--cache",
            "cache_url",
            metavar="URL",
            envvar="SWEETWATER_CACHE",
            help="A shared cache of baked packs: a folder, file://, s3://bucket/prefix, any fsspec URL "
            "[env SWEETWATER_CACHE].",
        ),
        click.option(
            "--cache-option",
            "cache_options",
            multiple=True,
            metavar="KEY=VALUE",
            help="An fsspec storage option for --cache (repeatable), e.g. endpoint_url=http://minio:9000.",
        ),
    ]
    for option in reversed(options):
        command = option(command)
    return command


def open_cache(url: str | None, options: tuple[str, ...]) -> BuildCache | None:
    """The --cache, or None; fsspec is imported only when there is one."""
    if not url:
        return None
    from tools.asset_compiler.cache import BuildCache, parse_storage_options

    try:
        storage_options = parse_storage_options(options)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--cache-option") from None
    return BuildCache(url, storage_options, warn=lambda line: click.echo(line, err=True))


def connect(address: str, timeout: float, fallback_local: bool, status: StatusLine) -> DaskExecutor | None:
    """A connected DaskExecutor, or None (after a warning) with --fallback-local."""
    try:
        from tools.asset_compiler.remote import DaskExecutor, SchedulerUnreachable
    except ImportError as exc:
        missing = f"{exc.name} is not installed"
        raise SweetwaterError(
            f"--scheduler needs dask and distributed ({missing}): pip install 'sweetwater[distributed]'"
        ) from None
    executor = DaskExecutor(address, connect_timeout=timeout, status=status.show)
    try:
        executor.connect()
    except SchedulerUnreachable as exc:
        if not fallback_local:
            raise
        click.echo(f"warning: {exc}; baking here instead (--fallback-local)", err=True)
        return None
    return executor


class StatusLine:
    """A remote build's progress (jobs done / queued / running per worker) on stderr: one
    line rewritten in place on a terminal, else a line every few seconds."""

    def __init__(self, verbose: int, quiet: bool) -> None:
        self.quiet, self.tty = quiet, sys.stderr.isatty()
        self.every = 0.25 if self.tty else (2.0 if verbose else 10.0)
        self.last, self.shown, self.width = 0.0, "", 0

    def show(self, status: ClusterStatus) -> None:
        now = time.monotonic()
        line = status.line()
        if self.quiet or line == self.shown or (now - self.last < self.every and status.done < status.total):
            return
        self.last, self.shown = now, line
        if self.tty:
            click.echo("\r" + line.ljust(self.width), nl=False, err=True)
            self.width = len(line)
        else:
            click.echo(line, err=True)

    def end(self) -> None:
        if self.tty and self.width:
            click.echo("", err=True)
        self.width, self.shown = 0, ""


@click.group("cache")
def cache_group() -> None:
    """Look after a shared build cache (the URL of build --cache; docs/distributed-builds.md)."""


_CACHE_URL = click.argument("url", envvar="SWEETWATER_CACHE")
_CACHE_OPTIONS = click.option(
    "--cache-option", "cache_options", multiple=True, metavar="KEY=VALUE", help="An fsspec storage option (repeatable)."
)


def _strict_cache(url: str, options: tuple[str, ...]) -> BuildCache:
    cache = open_cache(url, options)
    if cache is None:
        raise click.BadParameter("give the cache's URL", param_hint="URL")
    cache.open(strict=True)
    return cache


@cache_group.command("stats")
@_CACHE_URL
@_CACHE_OPTIONS
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output.")
def cache_stats(url: str, cache_options: tuple[str, ...], as_json: bool) -> None:
    """Entries and bytes in the cache at URL, by kind, and the oldest and newest entry."""
    from tools.asset_compiler.cache import format_bytes

    stats = _strict_cache(url, cache_options).stats()
    if as_json:
        click.echo(json.dumps(stats.as_dict(), indent=2, sort_keys=True))
        return
    click.echo(f"{url}: {stats.entries} entries, {format_bytes(stats.bytes)}")
    for kind, figures in sorted(stats.by_kind.items()):
        click.echo(f"  {kind:<10} {figures['entries']:>7} entries {format_bytes(figures['bytes']):>12}")
    now = time.time()
    if stats.oldest is not None and stats.newest is not None:
        click.echo(f"oldest written {_age(now - stats.oldest)} ago, newest {_age(now - stats.newest)} ago")
    if stats.temporaries:
        click.echo(f"{stats.temporaries} unfinished writes (prune removes those over an hour old)")


def _age(seconds: float) -> str:
    seconds = max(0.0, seconds)
    for unit, size in (("d", 86400), ("h", 3600), ("min", 60)):
        if seconds >= size:
            return f"{seconds / size:.1f} {unit}"
    return f"{seconds:.0f} s"


def _byte_size(ctx: click.Context, param: click.Parameter, value: str) -> int:
    from tools.asset_compiler.cache import parse_byte_size

    try:
        return parse_byte_size(value)
    except ValueError as exc:
        raise click.BadParameter(str(exc)) from None


@cache_group.command("prune")
@_CACHE_URL
@_CACHE_OPTIONS
@click.option(
    "--max-size", required=True, callback=_byte_size, metavar="SIZE", help="Keep at most this much, e.g. 20G, 500M."
)
@click.option("--dry-run", is_flag=True, help="Say what would be removed; remove nothing.")
def cache_prune(url: str, cache_options: tuple[str, ...], max_size: int, dry_run: bool) -> None:
    """Remove the oldest entries until the cache at URL holds at most --max-size."""
    from tools.asset_compiler.cache import format_bytes

    report = _strict_cache(url, cache_options).prune(max_size, dry_run=dry_run)
    verb = "would remove" if dry_run else "removed"
    click.echo(
        f"{verb} {report.removed} entries ({format_bytes(report.removed_bytes)}), "
        f"kept {report.kept} ({format_bytes(report.kept_bytes)})"
        + (f"; {verb} {report.temporaries} stale temporaries" if report.temporaries else "")
    )
