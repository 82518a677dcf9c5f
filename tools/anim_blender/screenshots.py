"""Regenerate the screenshots in docs/anim_blender/ from the real editor.

``DISPLAY=:99 python -m tools.anim_blender.screenshots [OUT_DIR]`` from the repository
root (an X display is needed: ``Xvfb :99 &``). Works on a temporary copy of the soldier, so the sources and
the build folder are untouched.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from pathlib import Path

import click
import numpy as np

from game.engine.cli import CONTEXT_SETTINGS, common_options, console_logging, require_display, run, verbosity_options

# relative to the working folder (the repository root), not to this file: an installed copy works the same
MODEL = Path("assets_src/models/soldier")
DOCS = Path("docs/anim_blender")


def _settle(editor, frames: int = 3) -> None:
    for _ in range(frames):
        editor.frame()


def _step(editor, seconds: float) -> np.ndarray:
    """Advance the paused mix by exactly ``seconds`` and return the preview drawn for it."""
    editor.mix.playing = True
    editor.mix.advance(seconds)
    editor.mix.playing = False
    _settle(editor, 3)  # drawn, resolved, read back: one frame each
    return editor.viewport.image()


PROG = "python -m tools.anim_blender.screenshots"


@click.command(context_settings=CONTEXT_SETTINGS)
@click.argument("out_dir", required=False, type=click.Path(file_okay=False, path_type=Path))
@verbosity_options
@common_options(PROG)
def command(out_dir: Path | None, verbose: int, quiet: bool) -> int:
    """Regenerate the animation blender's screenshots from the real editor.

    Run from the repository root: OUT_DIR defaults to docs/anim_blender and the model is
    assets_src/models/soldier, both under the working folder; the editor works on a
    temporary copy of the soldier.
    """
    console_logging(verbose, quiet)
    require_display()
    if not MODEL.is_dir():
        raise click.UsageError(f"no {MODEL}/ here: run from the repository root")
    import dearpygui.dearpygui as dpg
    from PIL import Image, ImageDraw

    from game.render.context import save_png
    from tools.anim_blender.app import AnimBlender
    from tools.anim_blender.budget import PreviewBudget
    from tools.anim_blender.mix_memory import MixMemory

    out = out_dir or DOCS
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "soldier"
        shutil.copytree(MODEL, folder)
        editor = AnimBlender(Path(tmp) / "out", memory=MixMemory(Path(tmp) / "mixes.json"))
        editor.budget = PreviewBudget.unlimited()  # every frame drawn, at full size
        editor.build()
        editor.show()
        try:
            editor.load(folder)
            _settle(editor)
            # the mix: run below, fire over the upper body (its prioritized joints)
            editor.set_in_mix("idle", False)
            editor.set_in_mix("run", True)
            editor.set_in_mix("fire", True)
            editor.select("fire")
            editor.restart()
            editor.active_mix.playing = False
            _step(editor, 0.0)
            _step(editor, 0.2)
            t0 = time.perf_counter()
            while time.perf_counter() - t0 < 0.7:  # a settled frame-rate read-out
                editor.frame()
            dpg.output_frame_buffer(file=str(out / "editor.png"))
            _settle(editor)
            # the cross-fade: reload (upper body) ramping in over run with a 0.3 s fade
            editor.set_in_mix("fire", False)
            editor.set_in_mix("reload", True)
            editor.edit(lambda: editor.document.set_fade("reload", 0.3))
            _settle(editor)
            editor.restart()
            frames, weights = [], []
            for step in (0.0, 0.1, 0.1, 0.1):
                frames.append(_step(editor, step))
                weights.append(editor.active_mix.weight("reload"))
            strip = np.concatenate([f[40:470, 106:406] for f in frames], axis=1)
            image = Image.fromarray(np.ascontiguousarray(strip))
            draw = ImageDraw.Draw(image)
            for k, w in enumerate(weights):
                draw.text((k * 300 + 8, 8), f"reload weight {w:.2f}", fill=(255, 255, 255, 255))
            image.save(out / "crossfade.png")
            editor.undo()
            # the unsaved-changes prompt
            editor.edit(lambda: editor.document.set_priority("fire", 2))
            editor.request_quit()
            _settle(editor, 4)
            dpg.output_frame_buffer(file=str(out / "unsaved_prompt.png"))
            _settle(editor)
            editor.resolve_prompt("cancel")
            editor.undo()
            # the Open dialog, in the model's folder's parent after one click on ".."
            _settle(editor)  # the prompt's popup closes first
            editor.ask_open()
            editor.open_dialog.go(folder.parent)
            _settle(editor, 4)
            dpg.output_frame_buffer(file=str(out / "open_dialog.png"))
            _settle(editor)
            editor.open_dialog.hide()
            # a bad file: the error line in the window, the model stays open
            bad = Path(tmp) / "broken"
            shutil.copytree(folder, bad)
            (bad / "soldier.md5mesh").rename(bad / "broken.md5mesh")
            (bad / "soldier.anim.toml").unlink()
            (bad / "broken.anim.toml").write_text("[animations.fire]\npriority = 7\n")
            editor.load(bad)
            _settle(editor, 4)
            dpg.output_frame_buffer(file=str(out / "error.png"))
            _settle(editor)
        finally:
            dpg.destroy_context()
    # the frame buffer's PNGs, recompressed
    for name in ("editor.png", "unsaved_prompt.png", "open_dialog.png", "error.png"):
        path = out / name
        if path.exists():
            save_png(np.asarray(Image.open(path).convert("RGB")), path)
    click.echo(f"wrote {out}/editor.png, crossfade.png, unsaved_prompt.png, open_dialog.png, error.png")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run(command, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
