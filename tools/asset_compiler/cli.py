"""``sweetwater-assets``: build, inspect, validate and export packs.

Run through :func:`game.engine.cli.run` like every program: exit 0 ok, 1 bad input
(one ``path:line: message`` line each), 2 usage; ``--debug`` shows tracebacks instead
of one-line errors, ``--version`` the installed version.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from game.engine.cli import CONTEXT_SETTINGS, SizeType, common_options, help_epilog, run, verbosity_options
from game.errors import SweetwaterError
from tools.asset_compiler.farm_cli import StatusLine, cache_group, connect, farm_options, open_cache

if TYPE_CHECKING:  # imported where used: the CLI starts without numpy
    from game.anim.animator import Animator
    from game.anim.model import ModelAsset
    from game.assets.model import ModelData
    from tools.asset_compiler.build import Executor, JobResult
    from tools.asset_compiler.cache import BuildCache

PROG = "sweetwater-assets"


class Failure(SweetwaterError):
    """An expected failure already phrased for the user (exit 1, one line)."""


@click.group(
    context_settings=CONTEXT_SETTINGS,
    epilog=help_epilog(
        PROG,
        "Paths are relative to the working folder; the game reads packs from build/assets\n"
        "(or $SWEETWATER_ASSETS), so: sweetwater-assets build assets_src -o build/assets",
    ),
)
@common_options(PROG)
def cli() -> None:
    """Bake Sweet Water's sources (assets_src/) into packed .swpak assets."""


@cli.command()
@click.argument("src", type=click.Path(file_okay=False, path_type=Path))
@click.option(
    "-o",
    "--out",
    "out",
    required=True,
    type=click.Path(file_okay=False, path_type=Path),
    help="Output folder for the packs.",
)
@click.option("-j", "--jobs", default=1, show_default=True, type=click.IntRange(1, 64), help="Parallel bake processes.")
@click.option("--force", is_flag=True, help="Rebuild everything, even what is up to date.")
@click.option("--dry-run", is_flag=True, help="Say what would be built; write nothing.")
@verbosity_options
@click.option("--watch", is_flag=True, help="Keep running: rebuild whenever a source changes.")
@click.option(
    "--check-determinism", is_flag=True, help="Build twice from scratch into temporary folders and compare every byte."
)
@farm_options
@click.option(
    "--json",
    "as_json",
    is_flag=True,
    help="End stdout with one JSON line: built, from_cache, up_to_date, failed, not_built, seconds (for CI).",
)
def build(
    src: Path,
    out: Path,
    jobs: int,
    force: bool,
    dry_run: bool,
    verbose: int,
    quiet: bool,
    watch: bool,
    check_determinism: bool,
    scheduler: str | None,
    connect_timeout: float,
    fallback_local: bool,
    cache_url: str | None,
    cache_options: tuple[str, ...],
    as_json: bool,
) -> None:
    """Bake every asset under SRC into OUT (incremental: unchanged sources are skipped).

    With --scheduler the bakes run on a dask cluster's workers; with --cache packs
    another build already made are copied instead of baked (docs/distributed-builds.md).
    """
    if check_determinism:
        from tools.asset_compiler.build import check_determinism as run_check

        differences = run_check(src, jobs=jobs)
        if differences:
            for line in differences:
                click.echo(line, err=True)
            raise SystemExit(1)
        click.echo("deterministic: two clean builds gave identical bytes")
        return
    status = StatusLine(verbose, quiet)
    setup: dict[str, Any] = {"cache": open_cache(cache_url, cache_options), "as_json": as_json, "status": status}
    if scheduler:
        setup["executor"] = connect(scheduler, connect_timeout, fallback_local, status)
    try:
        if not watch:
            _build_once(src, out, jobs, force, dry_run, verbose, quiet, **setup)
            return
        from tools.asset_compiler.watch import report_failure, watch_sources

        try:
            _build_once(src, out, jobs, force, dry_run, verbose, quiet, exit_on_error=False, **setup)
        except Exception as exc:  # noqa: BLE001 - watch mode reports and goes on watching
            report_failure(exc)
        click.echo(f"watching {src} (Ctrl+C to stop); bad sources are reported and watching goes on", err=True)
        watch_sources(
            src, lambda: _build_once(src, out, jobs, False, False, verbose, quiet, exit_on_error=False, **setup)
        )
    finally:
        if setup.get("executor") is not None:
            setup["executor"].close()


def _build_once(
    src: Path,
    out: Path,
    jobs: int,
    force: bool,
    dry_run: bool,
    verbose: int,
    quiet: bool,
    exit_on_error: bool = True,
    executor: Executor | None = None,
    cache: BuildCache | None = None,
    as_json: bool = False,
    status: StatusLine | None = None,
) -> bool:
    from tools.asset_compiler import COMPILER_VERSION
    from tools.asset_compiler.build import build as run_build
    from tools.asset_compiler.build import discover_jobs, load_state

    state = load_state(out, COMPILER_VERSION)
    discovered = discover_jobs(src, state) if src.is_dir() else None
    total = len(discovered or ())
    show_bar = not quiet and not verbose and sys.stderr.isatty() and total > 1 and executor is None
    bar = click.progressbar(length=total, label="baking", file=sys.stderr) if show_bar else None

    def progress(result: JobResult) -> None:
        if bar is not None:
            bar.update(1)
        if verbose and result.status == "built":
            click.echo(f"built {result.job.output} ({result.size} bytes, {result.seconds:.2f} s)")
        elif verbose and result.status == "from-cache":
            click.echo(f"from cache {result.job.output} ({result.size} bytes)")

    if bar is not None:
        bar.__enter__()
    try:
        report = run_build(
            src,
            out,
            jobs=jobs,
            force=force,
            dry_run=dry_run,
            progress=progress,
            discovered=discovered,
            state=state,
            executor=executor,
            shared_cache=cache,
        )
    finally:
        if bar is not None:
            bar.__exit__(None, None, None)
        if status is not None:
            status.end()
    for line in report.notes:
        click.echo(f"{PROG}: {line}", err=True)
    for result in report.results:
        for line in result.warnings:
            click.echo(line, err=True)
        if result.status == "failed":
            click.echo(result.error, err=True)
        elif verbose and result.status == "up-to-date":
            click.echo(f"up to date {result.job.output}")
        elif result.status == "would-build":
            click.echo(f"would build {result.job.output}")
    for line in report.problems:
        click.echo(line, err=True)
    if not quiet or not report.ok:
        click.echo(report.summary(), err=not report.ok or as_json)
    if as_json:
        click.echo(json.dumps(report.as_json(), sort_keys=True))
    if not report.ok and exit_on_error:
        raise SystemExit(1)
    return report.ok


@cli.command()
@click.argument("pack", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output.")
def inspect(pack: Path, as_json: bool) -> None:
    """Show a pack's sections, skeleton, meshes and animations.

    The pack is checked by its kind's reader first (as ``validate`` does); a pack that
    fails is shown as a container only (sections and metadata), and the command exits 1.
    """
    from game.assets.pack import open_pack
    from tools.asset_compiler.validate import check_pack

    problem = None
    model = None
    with open_pack(pack) as opened:
        sections: list[dict[str, Any]] = [
            {"name": s.name, "dtype": str(s.dtype), "shape": list(s.shape), "offset": s.offset, "bytes": s.nbytes}
            for s in sorted(opened.sections.values(), key=lambda s: s.offset)
        ]
        info = {"path": str(pack), "size": opened.file_size, "meta": opened.meta, "sections": sections}
        try:
            check_pack(opened)
        except SweetwaterError as exc:
            problem = exc
        if problem is None and opened.kind == "model":
            from game.assets.model import read_model

            model = read_model(opened)
            info["parents"] = model.parents.tolist()
        if as_json:
            click.echo(json.dumps(info, indent=2, sort_keys=True))
        else:
            _show_pack(pack, info, model)
        model = None
    if problem is not None:
        raise problem


def _show_pack(pack: Path, info: dict[str, Any], model: ModelData | None) -> None:
    """The human-readable listing; ``model`` (a checked ModelData) for model packs."""
    meta, sections = info["meta"], info["sections"]
    kind, name = meta.get("kind", "?"), meta.get("name", "")
    click.echo(f"{pack}: {kind!s:.40} pack '{name!s:.80}', {info['size']} bytes, {len(sections)} sections")
    if model is not None:
        joints, parents = model.joints, model.parents
        depth = [0] * len(joints)
        for j in range(len(joints)):  # a checked skeleton: every parent comes before its child
            depth[j] = 0 if parents[j] < 0 else depth[parents[j]] + 1
        click.echo(f"skeleton: {len(joints)} joints")
        for j, joint in enumerate(joints):
            click.echo(f"  {j:3d} {'  ' * depth[j]}{joint}")
        click.echo(f"meshes: {len(model.meshes)}")
        for m, mesh_info in zip(model.meshes, meta["meshes"], strict=True):
            vis = "" if m.visible else " (hidden)"
            tex = ", ".join(f"{k}={v}" for k, v in sorted(m.texture_files.items()))
            click.echo(
                f"  {m.name}{vis}: {m.num_vertices} vertices, {len(m.triangles)} triangles, "
                f"{len(m.weights['weight_joint'])} weights, {mesh_info['influences']} influences, shader "
                f"'{m.shader}'" + (f", {tex}" if tex else "")
            )
        click.echo(f"animations: {len(model.clips)}")
        for a in model.clips:
            pj = [int(j) for j in a.prioritized]
            names = ", ".join(joints[j] for j in pj[:6]) + (", ..." if len(pj) > 6 else "")
            duration = (len(a.pos) - 1) / a.frame_rate
            click.echo(
                f"  {a.name}: {len(a.pos)} frames @ {a.frame_rate:g} fps "
                f"({duration:.3f} s), priority {a.priority}, "
                f"{'loop' if a.loop else 'one-shot'}, fade {a.fade:g} s, "
                f"{len(pj)} prioritized joints [{names}]"
            )
    click.echo("sections:")
    for s in sections:
        click.echo(
            f"  {s['name']:<28} {s['dtype']:<8} {str(tuple(s['shape'])):<18} {s['bytes']:>10} bytes @ {s['offset']}"
        )


@cli.command()
@click.argument("packs", nargs=-1, required=True, type=click.Path(dir_okay=False, path_type=Path))
def validate(packs: tuple[Path, ...]) -> None:
    """Check packs as the game reads them: structure, every checksum, and everything the
    game relies on for the pack's kind; exit 1 where any pack is bad."""
    from tools.asset_compiler.validate import validate_file

    bad = 0
    for path in packs:
        try:
            kind = validate_file(path)
            click.echo(f"{path}: ok ({kind})")
        except SweetwaterError as exc:
            bad += 1
            click.echo(str(exc), err=True)
    if bad:
        raise SystemExit(1)


@cli.command()
@click.argument("pack", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "-o", "--out", "out", required=True, type=click.Path(dir_okay=False, path_type=Path), help="The OBJ file to write."
)
@click.option(
    "--anim",
    "anims",
    multiple=True,
    metavar="NAME@SECONDS",
    help="Play an animation at a time; repeat to blend several by priority.",
)
@click.option(
    "--space",
    type=click.Choice(["source", "game"]),
    default="source",
    show_default=True,
    help="source: the MD5 file's own frame and units; game: Y up, metres.",
)
@click.option(
    "--gpu", is_flag=True, help="Skin with the game's own vertex shader (transform feedback) instead of the CPU."
)
def export(pack: Path, out: Path, anims: tuple[str, ...], space: str, gpu: bool) -> None:
    """Write the skinned mesh (bind pose, or posed by --anim) as Wavefront OBJ."""
    from tools.asset_compiler.export import gpu_skinned_meshes, skinned_meshes, write_obj

    _refuse_overwriting_a_pack(out, pack)
    model, animator = _posed_model(pack, anims)
    if gpu:
        from game.render.context import RenderUnavailable

        try:
            meshes = gpu_skinned_meshes(model, animator)
        except RenderUnavailable as exc:
            raise Failure(f"{pack}: --gpu needs OpenGL 3.3 (EGL): {exc}") from None
    else:
        meshes = skinned_meshes(model, animator)
    write_obj(out, model, meshes, space=space)
    click.echo(f"wrote {out}")


def _refuse_overwriting_a_pack(out: Path, pack: Path) -> None:
    """``-o`` may never name the input pack, or any other pack: those belong to a build."""
    from game.assets.pack import MAGIC

    if out.resolve() == pack.resolve() or (out.exists() and pack.exists() and out.samefile(pack)):
        raise Failure(f"{out}: is the input pack; refusing to overwrite it (choose another -o)")
    if out.suffix == ".swpak":
        raise Failure(f"{out}: -o may not name a .swpak file (packs are written only by a build)")
    try:
        with open(out, "rb") as f:
            head = f.read(len(MAGIC))
    except OSError:
        return
    if head == MAGIC:
        raise Failure(f"{out}: is a pack; refusing to overwrite it (choose another -o)")


def _posed_model(pack: Path, anims: tuple[str, ...]) -> tuple[ModelAsset, Animator]:
    """Load a model pack and pose it by NAME@SECONDS specs (usage errors exit 2)."""
    from game.anim.model import load_model
    from tools.asset_compiler.export import parse_anim_spec, pose_animator

    try:
        specs = [parse_anim_spec(a) for a in anims]
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--anim") from None
    model = load_model(pack)
    try:
        return model, pose_animator(model, specs)
    except KeyError as exc:
        raise click.BadParameter(str(exc.args[0]), param_hint="--anim") from None


@cli.command()
@click.argument("pack", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "-o", "--out", "out", required=True, type=click.Path(dir_okay=False, path_type=Path), help="The PNG to write."
)
@click.option(
    "--anim",
    "anims",
    multiple=True,
    metavar="NAME@SECONDS",
    help="Play an animation at a time; repeat to blend several by priority.",
)
@click.option("--size", type=SizeType(), default="800x600", show_default=True, help="Image size WxH.")
def preview(pack: Path, out: Path, anims: tuple[str, ...], size: tuple[int, int]) -> None:
    """Render the model lit, shadowed and normal-mapped on a floor, framed automatically."""
    from game.render.context import RenderUnavailable, save_png
    from game.render.preview import render_model_preview

    _refuse_overwriting_a_pack(out, pack)
    model, animator = _posed_model(pack, anims)
    try:
        image = render_model_preview(model, animator.skin_palette(), size=size)
    except RenderUnavailable as exc:
        raise Failure(f"{pack}: preview needs OpenGL 3.3 (EGL): {exc}") from None
    save_png(image, out)
    click.echo(f"wrote {out}")


cli.add_command(cache_group)


def main(argv: list[str] | None = None) -> int:
    """Console entry point: the shared conventions of :mod:`game.engine.cli`."""
    return run(cli, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
