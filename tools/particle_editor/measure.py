"""Frame rate of the real editor with a dense effect: ``python -m tools.particle_editor.measure``.

Needs an X display (``Xvfb :94 -screen 0 1280x1024x24 &`` then ``DISPLAY=:94``). Starts
from a preset, makes its first emitter keep ``--particles`` live particles (same
particles, emitted steadily: see ``dense``), plays it
and reports the whole editor loop's frames per second at each ``--scales`` particle
resolution (the same process and effect, so the figures compare), plus the pause
baseline (the preview still redrawn, the simulation stopped).
"""

from __future__ import annotations

import sys
import time

import click

from game.engine.cli import CONTEXT_SETTINGS, common_options, console_logging, require_display, run, verbosity_options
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


PROG = "python -m tools.particle_editor.measure"


def _scales(ctx: click.Context, param: click.Parameter, value: str) -> list[float]:
    """``--scales``: each a valid particle resolution, checked before any window opens."""
    from game.render.particles import check_scale

    try:
        return [check_scale(float(v)) for v in value.split(",")]
    except ValueError as exc:
        raise click.BadParameter(f"{value!r}: {exc} (e.g. 1.0,0.5)") from None


@click.command(context_settings=CONTEXT_SETTINGS)
@click.option(
    "--preset", type=click.Choice(PRESETS), default="sparks", show_default=True, help="The effect to start from."
)
@click.option(
    "--particles", type=click.IntRange(min=1), default=20000, show_default=True, help="Live particles to keep."
)
@click.option(
    "--size",
    type=click.FloatRange(min=0, min_open=True),
    default=None,
    help="Start size in metres (default: the preset's).",
)
@click.option("--no-collision", is_flag=True, help="Turn the emitter's collision off.")
@click.option(
    "--seconds", type=click.FloatRange(min=0, min_open=True), default=5.0, show_default=True, help="Time per figure."
)
@click.option(
    "--scales",
    default="1.0,0.5",
    show_default=True,
    callback=_scales,
    help="Particle resolutions to compare, comma-separated.",
)
@verbosity_options
@common_options(PROG)
def command(
    preset: str,
    particles: int,
    size: float | None,
    no_collision: bool,
    seconds: float,
    scales: list[float],
    verbose: int,
    quiet: bool,
) -> int:
    """Frames per second of the real particle editor with a dense effect, at each particle resolution."""
    console_logging(verbose, quiet)
    require_display()
    import dearpygui.dearpygui as dpg

    from tools.particle_editor.app import ParticleEditor

    editor = ParticleEditor(dense(preset, particles, size, not no_collision))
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
            fps, count, ms, sim = measure(editor, seconds)
            lines.append(
                f"particle_scale {scale}: {fps:.1f} frames/s, {count:.0f} particles, "
                f"preview {ms:.1f} ms (sim {sim:.1f} ms)"
            )
    finally:
        dpg.destroy_context()
    size_note = f", size {size} m" if size is not None else ""
    collision = ", no collision" if no_collision else ""
    width, height = editor.preview.size
    click.echo(f"{preset} x {particles} particles{size_note}{collision}, preview {width}x{height}")
    click.echo("\n".join(lines))
    return 0


def main(argv: list[str] | None = None) -> int:
    return run(command, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
