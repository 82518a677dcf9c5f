"""Frame rate of the real editor: ``python -m tools.anim_blender.measure [MODEL_DIR]``.

Needs an X display (``Xvfb :99 &`` then ``DISPLAY=:99``). Opens the model (default: the
soldier, copied to a temporary folder so nothing is written beside the sources), plays
run + fire and reports frames per second of the whole editor loop with the preview
redrawn every frame, then with the mix paused (the preview is not redrawn), which is the
Dear PyGui window's own cost: the baseline measured in the same process.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

DEFAULT_MODEL = Path(__file__).resolve().parents[2] / "assets_src" / "models" / "soldier"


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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tools.anim_blender.measure")
    parser.add_argument("model_dir", nargs="?", default=str(DEFAULT_MODEL))
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--size", type=int, default=512, help="preview pixels a side")
    parser.add_argument("--mix", default="run,fire", help="animations to play, comma-separated")
    args = parser.parse_args(argv)
    import dearpygui.dearpygui as dpg

    from tools.anim_blender.app import AnimBlender

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / Path(args.model_dir).name
        shutil.copytree(args.model_dir, folder)
        editor = AnimBlender(Path(tmp) / "out", (args.size, args.size))
        editor.build()
        editor.show()
        try:
            if not editor.load(folder):
                print(editor.status, file=sys.stderr)
                return 1
            for name in editor.doc.animation_names:
                editor.set_in_mix(name, name in args.mix.split(","))
            for _ in range(10):
                editor.frame()
            fps, renders, ms = measure(editor, args.seconds)
            editor.toggle_play()
            idle_fps, _, _ = measure(editor, min(args.seconds, 2.0))
        finally:
            dpg.destroy_context()
    print(
        f"playing {args.mix}: {fps:.1f} frames/s, preview {args.size}x{args.size} redrawn "
        f"{renders:.1f}/s ({ms:.1f} ms each); paused (window only): {idle_fps:.1f} frames/s"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
