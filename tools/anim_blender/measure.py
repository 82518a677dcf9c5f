"""Frame rate of the real editor: ``python -m tools.anim_blender.measure [MODEL_DIR]``.

Needs an X display (``Xvfb :99 &`` then ``DISPLAY=:99``). Opens the model (default: the
soldier, ``assets_src/models/soldier`` under the working folder, copied to a temporary
folder so nothing is written beside the sources), plays run + fire and reports frames
per second of the whole editor loop as it runs (the preview within its frame budget,
tools/anim_blender/budget.py), then with the preview redrawn every frame at full size,
then with the mix paused (the preview is not redrawn), which is the Dear PyGui window's
own cost: the baselines measured in the same process.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from pathlib import Path

import click

from game.engine.cli import CONTEXT_SETTINGS, common_options, console_logging, require_display, run, verbosity_options
from game.errors import SweetwaterError

DEFAULT_MODEL = Path("assets_src/models/soldier")  # relative to the working folder: the repository root


def measure(editor, seconds: float) -> tuple[float, float, float]:
    """(frames/s, preview renders/s, mean preview ms) over ``seconds`` of editor frames."""
    frames, renders, t0 = editor._frames, editor.viewport.renders, time.perf_counter()
    preview_ms = []
    while time.perf_counter() - t0 < seconds:
        before = editor.viewport.renders
        editor.frame()
        if editor.viewport.renders != before:
            preview_ms.append(editor.viewport.render_ms)
    elapsed = time.perf_counter() - t0
    mean = sum(preview_ms) / len(preview_ms) if preview_ms else 0.0
    return (editor._frames - frames) / elapsed, (editor.viewport.renders - renders) / elapsed, mean


PROG = "python -m tools.anim_blender.measure"


@click.command(context_settings=CONTEXT_SETTINGS)
@click.argument("model_dir", required=False, type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option(
    "--seconds", type=click.FloatRange(min=0, min_open=True), default=5.0, show_default=True, help="Time per figure."
)
@click.option("--size", type=click.IntRange(64, 2048), default=512, show_default=True, help="Preview pixels a side.")
@click.option("--mix", default="run,fire", show_default=True, help="Animations to play, comma-separated.")
@verbosity_options
@common_options(PROG)
def command(model_dir: Path | None, seconds: float, size: int, mix: str, verbose: int, quiet: bool) -> int:
    """Frames per second of the real animation blender, playing and paused.

    MODEL_DIR defaults to assets_src/models/soldier under the working folder (run from
    the repository root); it is copied to a temporary folder, so nothing is written beside it.
    """
    console_logging(verbose, quiet)
    require_display()
    if model_dir is None and not DEFAULT_MODEL.is_dir():
        raise click.UsageError(f"no {DEFAULT_MODEL}/ here: run from the repository root or name MODEL_DIR")
    import dearpygui.dearpygui as dpg

    from tools.anim_blender.app import AnimBlender
    from tools.anim_blender.budget import PreviewBudget
    from tools.anim_blender.mix_memory import MixMemory

    source = model_dir or DEFAULT_MODEL
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / source.name
        shutil.copytree(source, folder)
        editor = AnimBlender(Path(tmp) / "out", (size, size), memory=MixMemory(Path(tmp) / "mixes.json"))
        editor.build()
        editor.show()
        try:
            if not editor.load(folder):
                raise SweetwaterError(editor.status)
            for name in editor.document.animation_names:
                editor.set_in_mix(name, name in mix.split(","))
            for _ in range(10):
                editor.frame()
            fps, renders, ms = measure(editor, seconds)
            scale = editor.budget.scale
            editor.budget = PreviewBudget.unlimited()
            editor.frame()
            every_fps, every_renders, every_ms = measure(editor, seconds)
            editor.toggle_play()
            idle_fps, _, _ = measure(editor, min(seconds, 2.0))
        finally:
            dpg.destroy_context()
    click.echo(
        f"playing {mix}: {fps:.1f} frames/s with the frame budget (preview {renders:.1f}/s at "
        f"{scale:.0%} of {size}x{size}, {ms:.1f} ms each); every frame at full size: {every_fps:.1f} "
        f"frames/s ({every_renders:.1f} previews/s, {every_ms:.1f} ms each); paused (window only): "
        f"{idle_fps:.1f} frames/s"
    )
    return 0


def main(argv: list[str] | None = None) -> int:
    return run(command, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
