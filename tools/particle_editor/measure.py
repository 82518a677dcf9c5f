"""Frame rate of the real editor with a dense effect: ``python -m tools.particle_editor.measure``.

Needs an X display (``Xvfb :94 -screen 0 1280x1024x24 &`` then ``DISPLAY=:94``). Starts
from a preset, makes its first emitter keep ``--particles`` live particles (same
particles, emitted steadily: see ``dense``), plays it
and reports the whole editor loop's frames per second at each ``--scales`` particle
resolution (the same process and effect, so the figures compare), plus the pause
baseline (the preview still redrawn, the simulation stopped).
"""

from __future__ import annotations

import argparse
import sys
import time

from tools.particle_editor.document import PRESETS, EffectDocument


def dense(preset: str, particles: int, size: float | None = None, collision: bool = True) -> EffectDocument:
    """The preset with its first emitter emitting steadily enough to keep ``particles`` alive
    (pool size = particles, rate = particles / mean lifetime, bursts dropped); ``size``
    (metres) replaces the start size, ``collision=False`` turns collision off."""
    doc = EffectDocument.from_preset(preset)
    if size is not None:
        doc.set("emitters[0]", "start.size", {"min": size, "max": size})
    if not collision and "collision" in doc.emitter_dict("emitters[0]"):
        doc.set("emitters[0]", "collision.enabled", False)
    emission = doc.get("emitters[0]", "emission")
    lifetime = doc.get("emitters[0]", "start.lifetime")
    mean_life = (lifetime["min"] + lifetime["max"]) / 2 if isinstance(lifetime, dict) else float(lifetime)
    emission.update(
        max_particles=particles, rate=1.2 * particles / max(mean_life, 1e-3), bursts=[], looping=True, prewarm=True
    )
    doc.set("emitters[0]", "emission", emission)
    return doc


def measure(editor, seconds: float) -> tuple[float, float, float, float]:
    """(frames/s, mean live particles, mean preview ms, mean sim ms) over ``seconds``."""
    frames, t0 = editor._frames, time.perf_counter()
    counts, render_ms, sim_ms = [], [], []
    while time.perf_counter() - t0 < seconds:
        editor.frame()
        counts.append(editor.preview.player.system.count)
        render_ms.append(editor.preview.render_ms)
        sim_ms.append(editor.preview.sim_ms)
    elapsed = time.perf_counter() - t0
    n = len(counts)
    return (editor._frames - frames) / elapsed, sum(counts) / n, sum(render_ms) / n, sum(sim_ms) / n


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tools.particle_editor.measure")
    parser.add_argument("--preset", default="sparks", choices=PRESETS)
    parser.add_argument("--particles", type=int, default=20000)
    parser.add_argument("--size", type=float, default=None, help="start size in metres (default: the preset's)")
    parser.add_argument("--no-collision", action="store_true", help="turn the emitter's collision off")
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--scales", default="1.0,0.5", help="particle resolutions to compare, comma-separated")
    args = parser.parse_args(argv)
    try:
        scales = [float(s) for s in args.scales.split(",")]
    except ValueError:
        print(f"--scales: expected numbers like 1.0,0.5, got {args.scales!r}", file=sys.stderr)
        return 2
    import dearpygui.dearpygui as dpg

    from tools.particle_editor.app import ParticleEditor

    editor = ParticleEditor(dense(args.preset, args.particles, args.size, not args.no_collision))
    editor.build()
    editor.show()
    lines = []
    try:
        for _ in range(30):  # attach the preview, compile shaders, fill the pool
            editor.frame()
        for scale in scales:
            editor.preview.set_particle_scale(scale)
            for _ in range(5):
                editor.frame()
            fps, count, ms, sim = measure(editor, args.seconds)
            lines.append(
                f"particle_scale {scale}: {fps:.1f} frames/s, {count:.0f} particles, "
                f"preview {ms:.1f} ms (sim {sim:.1f} ms)"
            )
    finally:
        dpg.destroy_context()
    size = f", size {args.size} m" if args.size is not None else ""
    collision = ", no collision" if args.no_collision else ""
    print(
        f"{args.preset} x {args.particles} particles{size}{collision}, preview {editor.preview.size[0]}x{editor.preview.size[1]}"
    )
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
