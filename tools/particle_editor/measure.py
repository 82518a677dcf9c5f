"""Frame rates of the real editor with a dense effect: ``python -m tools.particle_editor.measure``.

Needs an X display (``Xvfb :94 -screen 0 1280x1024x24 &`` then ``DISPLAY=:94``). Starts
from a preset, makes its first emitter keep ``--particles`` live particles (same
particles, emitted steadily: see ``dense``), plays it and reports, all in one process
and on one effect so the figures compare:

- the UI's frames per second while the preview runs, the preview's own frames per
  second and the resolution it settled at, at each ``--scales`` particle resolution;
- the UI alone (the preview neither simulated nor drawn): the baseline;
- the UI with the preview drawn synchronously every frame, as the editor used to.

The machine may be shared: the three are measured in turns (``--rounds``), and the
load average is printed with them.
"""

from __future__ import annotations

import os
import sys
import time

import click

from game.engine.cli import CONTEXT_SETTINGS, common_options, console_logging, require_display, run, verbosity_options
from tools.particle_editor.document import PRESETS, EffectDocument


def dense(preset: str, particles: int, size: float | None = None, collision: bool = True) -> EffectDocument:
    """The preset with its first emitter emitting steadily enough to keep ``particles`` alive
    (pool size = particles, rate = particles / mean lifetime, bursts dropped); ``size``
    (metres) replaces the start size, ``collision=False`` turns collision off."""
    from tools.particle_editor.autosave import AutosaveStore

    doc = EffectDocument.from_preset(preset, store=AutosaveStore(directory=_scratch_cache()))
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


def _scratch_cache():
    """A throw-away autosave folder: a measurement never leaves an effect to recover."""
    import tempfile
    from pathlib import Path

    return Path(tempfile.mkdtemp(prefix="particle-measure-"))


def measure(editor, seconds: float) -> dict[str, float]:
    """The editor loop for ``seconds``: UI frames/s, preview frames/s, mean live
    particles, mean draw and sim ms, and the slowest UI frame (ms)."""
    frames, shown, t0 = editor._frames, editor.preview.frames_shown, time.perf_counter()
    counts, render_ms, sim_ms = [], [], []
    while time.perf_counter() - t0 < seconds:
        editor.frame()
        player = editor.preview.player
        counts.append(player.system.count if player is not None else 0)
        render_ms.append(editor.preview.render_ms)
        sim_ms.append(editor.preview.sim_ms)
    elapsed = time.perf_counter() - t0
    n = max(1, len(counts))
    count = editor._frames - frames  # the window keeps its latest 600 frame times only
    times = (editor.frame_times[-count:] if count > 0 else []) or [0.0]
    return {
        "ui": (editor._frames - frames) / elapsed,
        "preview": (editor.preview.frames_shown - shown) / elapsed,
        "particles": sum(counts) / n,
        "draw_ms": sum(render_ms) / n,
        "sim_ms": sum(sim_ms) / n,
        "worst_ms": max(times) * 1e3,
    }


def alone(editor, seconds: float) -> dict[str, float]:
    """The UI with the preview neither simulated nor drawn (the baseline)."""
    editor.preview.enabled = False
    try:
        with editor.preview.sim.hold():
            return measure(editor, seconds)
    finally:
        editor.preview.enabled = True


def every_frame(editor, seconds: float) -> float:
    """UI frames/s with the preview simulated and drawn synchronously each frame, in Dear
    PyGui's own context, as the editor did before it kept to a budget."""
    import dearpygui.dearpygui as dpg

    from game.render.context import RenderTarget

    preview = editor.preview
    target = RenderTarget(preview.ctx, preview.size, hdr=False)
    preview.enabled = False
    frames, t0 = 0, time.perf_counter()
    last = t0
    hold = preview.sim.hold()
    hold.__enter__()  # the simulation thread waits: this loop steps the player itself
    try:
        while time.perf_counter() - t0 < seconds:
            editor.frame()  # the UI, without the preview
            now = time.perf_counter()
            preview.scene.eye, preview.scene.target = preview.eye(), preview.target
            preview.scene.draw(preview.ctx, preview.player, target, defer_particles=True)
            steps = min(int((now - last) / preview.player.system.dt), 8)
            preview.player.step(steps)
            last += steps * preview.player.system.dt
            preview.scene.finish(target)
            preview.ctx.screen.use()
            frames += 1
        dpg.set_value("stats", "")
    finally:
        hold.__exit__(None, None, None)
        preview.enabled = True
    return frames / (time.perf_counter() - t0)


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
    "--seconds", type=click.FloatRange(min=0, min_open=True), default=4.0, show_default=True, help="Time per figure."
)
@click.option(
    "--scales",
    default="0.5",
    show_default=True,
    callback=_scales,
    help="Particle resolutions to compare, comma-separated.",
)
@click.option("--rounds", type=click.IntRange(min=1), default=2, show_default=True, help="Turns of each figure.")
@verbosity_options
@common_options(PROG)
def command(
    preset: str,
    particles: int,
    size: float | None,
    no_collision: bool,
    seconds: float,
    scales: list[float],
    rounds: int,
    verbose: int,
    quiet: bool,
) -> int:
    """Frames per second of the real particle editor with a dense effect: the UI while the
    preview runs, against the UI alone and the old every-frame preview, in one process."""
    console_logging(verbose, quiet)
    require_display()
    import dearpygui.dearpygui as dpg

    from tools.particle_editor.app import ParticleEditor

    editor = ParticleEditor(dense(preset, particles, size, not no_collision))
    editor.build()
    editor.show()
    lines = []
    try:
        for _ in range(60):  # attach the preview, compile shaders, fill the pool, settle the size
            editor.frame()
        for r in range(rounds):
            load = os.getloadavg()[0]
            for scale in scales:
                editor.preview.set_particle_scale(scale)
                for _ in range(5):
                    editor.frame()
                m = measure(editor, seconds)
                w, h = editor.preview.size
                lines.append(
                    f"round {r + 1}, particle_scale {scale}: UI {m['ui']:.1f} frames/s (slowest frame "
                    f"{m['worst_ms']:.0f} ms) while the preview shows {m['preview']:.1f} frames/s at {w}x{h}, "
                    f"{m['particles']:.0f} particles, slow motion x{editor.preview.sim_rate:.2f}"
                )
            base = alone(editor, seconds)
            old = every_frame(editor, seconds)
            lines.append(
                f"round {r + 1}: UI alone {base['ui']:.1f} frames/s (slowest frame {base['worst_ms']:.0f} ms); "
                f"preview drawn every frame (before) {old:.1f} frames/s; load average {load:.1f}"
            )
    finally:
        dpg.destroy_context()
    size_note = f", size {size} m" if size is not None else ""
    collision = ", no collision" if no_collision else ""
    side = "side context" if editor.preview.side is not None else f"no side context ({editor.preview.side_error})"
    click.echo(f"{preset} x {particles} particles{size_note}{collision}, preview pane {editor.preview.display}, {side}")
    click.echo("\n".join(lines))
    return 0


def main(argv: list[str] | None = None) -> int:
    return run(command, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
