"""A lit floor, a camera and an effect's particles drawn by game.render: previews,
golden images and the particle editor's viewport all come from here."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from game.particles.player import EffectPlayer
from game.particles.render_adapter import ParticleDrawer
from game.particles.simulation import RenderBatch


class Batches(Protocol):
    """What a scene draws: an EffectPlayer, or one state's batches packed elsewhere (the
    editor's simulation thread)."""

    def batches(self, camera_position: tuple[float, float, float] | None = None) -> list[RenderBatch]: ...


@dataclass
class PreviewScene:
    size: tuple[int, int] = (320, 240)
    eye: tuple[float, float, float] = (0.0, 1.3, 3.4)
    target: tuple[float, float, float] = (0.0, 0.9, 0.0)
    floor: bool = True
    background: tuple[float, float, float, float] = (0.008, 0.01, 0.016, 1.0)
    _state: dict = field(default_factory=dict, repr=False)

    def _setup(self, ctx):
        from game.render.context import RenderTarget
        from game.render.lights import DirectionalLight
        from game.render.materials import Material
        from game.render.meshes import upload_arrays
        from game.render.primitives import plane
        from game.render.renderer import DrawItem, Renderer

        s = self._state
        if s.get("ctx") is ctx and s.get("size") == self.size:
            return s
        floor = plane(8.0)
        mesh = upload_arrays(
            ctx,
            floor["positions"],
            floor["normals"],
            floor["triangles"],
            tangents=floor.get("tangents"),
            uvs=floor.get("uvs"),
            name="floor",
        )
        s.update(
            ctx=ctx,
            size=self.size,
            renderer=Renderer(ctx),
            target=RenderTarget(ctx, self.size),
            floor=DrawItem(mesh, Material(base_colour=(0.07, 0.07, 0.08, 1.0), matte=True)),
            lights=[DirectionalLight(direction=(-0.3, -1.0, -0.4), intensity=0.8)],
            drawer=ParticleDrawer(ctx),
        )
        return s

    def draw(self, ctx, player: Batches, target=None, defer_particles: bool = False):
        """Draw the player's current state into ``target`` (a RenderTarget of this size;
        default: the scene's own HDR one) and return that target. defer_particles: see
        Renderer.render; finish with :meth:`finish`."""
        from game.render.camera import Camera

        s = self._setup(ctx)
        target = target if target is not None else s["target"]
        camera = Camera(position=self.eye, target=self.target)
        batches = s["drawer"].convert(player.batches(self.eye))
        items = [s["floor"]] if self.floor else []
        s["renderer"].render(
            target,
            camera,
            items,
            s["lights"],
            ambient=(0.15, 0.15, 0.17),
            particles=batches,
            clear_colour=self.background,
            defer_particles=defer_particles,
        )
        return target

    def finish(self, target) -> None:
        """Composite particles a deferred :meth:`draw` left pending."""
        self._state["renderer"].finish_particles(target)

    def render(self, ctx, player: EffectPlayer) -> np.ndarray:
        """(H, W, 4) uint8 sRGB image of the player's current state."""
        return self.draw(ctx, player).read()


def preview_image(player: EffectPlayer, time: float, ctx=None, scene: PreviewScene | None = None) -> np.ndarray:
    """The effect at ``time`` seconds, rendered headless (EGL unless a context is given)."""
    if ctx is None:
        from game.render.context import create_headless_context

        ctx = create_headless_context()
    player.seek(time)
    return (scene or PreviewScene()).render(ctx, player)
