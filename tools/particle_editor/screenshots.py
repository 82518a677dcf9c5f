"""Regenerate the screenshots in docs/particles/ from the real editor.

``DISPLAY=:99 python -m tools.particle_editor.screenshots [OUT_DIR]`` (an X display is
needed: ``Xvfb :99 -screen 0 1400x900x24 &``). The editor works on a preset and a
throw-away autosave folder, so sources and autosaves are untouched. The preview is
taken at full resolution (the pacing would lower it on a busy machine) and paused, so
each picture is of one known moment of the effect.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

import click
import numpy as np

from game.engine.cli import CONTEXT_SETTINGS, common_options, console_logging, require_display, run, verbosity_options

ROOT = Path(__file__).resolve().parents[2]
PROG = "python -m tools.particle_editor.screenshots"


def _frames(editor, n: int = 3) -> None:
    for _ in range(n):
        editor.frame()


def _show_moment(editor, at: float, timeout: float = 120.0) -> None:
    """Pause the preview at ``at`` seconds, at full resolution, and wait until it shows it."""
    import dearpygui.dearpygui as dpg

    preview = editor.preview
    dpg.set_value("resolution", "100%")
    preview.set_scale(1.0)
    deadline = time.monotonic() + timeout
    warm = preview.frames_shown
    while time.monotonic() < deadline:  # full size, shaders compiled, a few frames played
        editor.frame()
        if preview.size == preview.display and preview.frames_shown > warm + 3:
            break
    if preview.playing:
        editor._toggle_play()
    dpg.set_value("timeline", at)
    preview.seek(at)
    preview.settle()
    shown = preview.frames_shown
    while preview.frames_shown < shown + 1 and time.monotonic() < deadline:
        editor.frame()
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < 0.7:  # a settled frame-rate read-out
        editor.frame()


@click.command(context_settings=CONTEXT_SETTINGS)
@click.argument("out_dir", required=False, type=click.Path(file_okay=False, path_type=Path))
@verbosity_options
@common_options(PROG)
def command(out_dir: Path | None, verbose: int, quiet: bool) -> int:
    """Regenerate the particle editor's screenshots from the real editor.

    OUT_DIR defaults to the checkout's docs/particles (this is a developer tool).
    """
    console_logging(verbose, quiet)
    require_display()
    import dearpygui.dearpygui as dpg
    from PIL import Image

    from game.render.context import save_png
    from tools.particle_editor.app import ParticleEditor
    from tools.particle_editor.autosave import AutosaveStore
    from tools.particle_editor.document import EffectDocument
    from tools.particle_editor.measure import dense

    out = out_dir or ROOT / "docs" / "particles"
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["XDG_CACHE_HOME"] = tmp  # no autosave of these is ever offered
        store = AutosaveStore(directory=Path(tmp) / "autosaves")
        shots = [
            ("editor.png", EffectDocument.from_preset("fire", store=store), 1.5, ("Over lifetime",)),
            ("editor_20k_sparks.png", dense("sparks", 20000), 2.0, ()),
        ]
        for name, document, at, sections in shots:
            editor = ParticleEditor(document)
            editor.build()
            editor.show()
            try:
                _frames(editor, 5)
                for title in sections:
                    dpg.set_value(f"section:{title}", True)
                _show_moment(editor, at)
                dpg.output_frame_buffer(file=str(out / name))
                _frames(editor, 3)
            finally:
                editor.preview.close()
                dpg.destroy_context()
    for name, *_ in shots:  # the frame buffer's PNG, recompressed
        path = out / name
        if path.exists():
            save_png(np.asarray(Image.open(path).convert("RGB")), path)
    click.echo(f"wrote {', '.join(str(out / name) for name, *_ in shots)}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run(command, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
