"""A level drawn and lit through game.render: its draw items, its lights, a headless screenshot.

The level pack itself (sections, metadata, the checked reader ``load_level``) is
game.assets.level; this turns a loaded :class:`~game.assets.level.Level` into what the
renderer draws. ``python -m game.gameplay.level PACK`` prints a summary or renders it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, cast

import click
import numpy as np

from game.assets.level import Entity, Level, load_level
from game.engine.cli import CONTEXT_SETTINGS, common_options, console_logging, run, verbosity_options

LUMENS_PER_WATT = 683.0
"""Packs keep glTF's photometric units (lux, candela); the renderer's intensity 1.0 lights
a white surface to its albedo. Dividing by 683 undoes Blender's export factor, so a sun
of strength 3 (W/m2) in Blender shows as intensity 3 here, a 500 W spot as 500/4pi."""


def render_lights(level: Level, shadow_distance: float = 40.0) -> list[Any]:
    """The level's lights as game.render light objects (directional keeps its shadow flag);
    ``shadow_distance``: metres of the view the key light's shadow map covers."""
    import math

    from game.render.lights import DirectionalLight, PointLight, SpotLight

    out: list[Any] = []
    for light in level.lights:
        colour = cast("tuple[float, float, float]", tuple(float(c) for c in light["color"]))  # the baker writes RGB
        power = float(light["intensity"]) / LUMENS_PER_WATT
        reach = float(light["range"]) if light.get("range") else 20.0
        if light["type"] == "directional":
            out.append(
                DirectionalLight(
                    direction=tuple(light["direction"]),
                    colour=colour,
                    intensity=power,
                    shadow=bool(light.get("shadow")),
                    shadow_distance=shadow_distance,
                )
            )
        elif light["type"] == "point":
            out.append(PointLight(position=tuple(light["position"]), colour=colour, intensity=power, range=reach))
        else:
            out.append(
                SpotLight(
                    position=tuple(light["position"]),
                    direction=tuple(light["direction"]),
                    colour=colour,
                    intensity=power,
                    range=reach,
                    inner_angle=math.degrees(light.get("inner_cone", 0.3)),
                    outer_angle=math.degrees(light.get("outer_cone", 0.5)),
                    shadow=bool(light.get("shadow")),
                )
            )
    return out


def entity_matrix(entity: Entity) -> np.ndarray:
    """An entity's placement as a 4x4 (column vectors): T * R * S."""
    x, y, z, w = entity.rotation
    r = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    m = np.eye(4, dtype=np.float32)
    m[:3, :3] = r * np.asarray(entity.scale)[None, :]
    m[:3, 3] = entity.position
    return m


def draw_items(level: Level, ctx: Any, asset_root: str | Path) -> list[Any]:
    """GPU meshes and materials for every batch, as game.render DrawItems.

    Entity batches are placed at their entity's transform; the game moves them later by
    changing ``item.transform``. Textures are loaded from ``asset_root`` once each.
    """
    from game.assets.texture import load_texture, upload_texture
    from game.render.materials import Material
    from game.render.meshes import upload_arrays
    from game.render.renderer import DrawItem

    root = Path(asset_root)
    textures: dict[str, Any] = {}

    def texture(name: str | None) -> Any:
        if not name:
            return None
        if name not in textures:
            textures[name] = upload_texture(ctx, load_texture(root / name))
        return textures[name]

    materials = []
    for m in level.materials:
        materials.append(
            Material(
                base_colour=cast("tuple[float, float, float, float]", tuple(float(c) for c in m["base_color"])),  # RGBA
                base_texture=texture(m.get("base_color_texture")),
                normal_texture=texture(m.get("normal_texture")),
                normal_strength=float(m.get("normal_scale", 1.0)),
                specular=0.1 + 0.5 * float(m.get("metallic", 0.0)) * (1.0 - float(m.get("roughness", 1.0))),
                shininess=8.0 + 120.0 * (1.0 - float(m.get("roughness", 1.0))) ** 2,
                double_sided=bool(m.get("double_sided", False)),
            )
        )
    items = []
    for index, batch in enumerate(level.batches):
        mesh = upload_arrays(
            ctx,
            batch.positions,
            batch.normals,
            batch.indices.reshape(-1, 3),
            tangents=batch.tangents,
            uvs=batch.uvs,
            name=f"{level.name}.batch{index}",
        )
        transform = np.eye(4, dtype=np.float32) if batch.entity < 0 else entity_matrix(level.entities[batch.entity])
        items.append(DrawItem(mesh, materials[batch.material], transform))
    return items


def screenshot(
    level: Level,
    asset_root: str | Path,
    size: tuple[int, int] = (1280, 720),
    eye: tuple[float, float, float] | None = None,
    target: tuple[float, float, float] | None = None,
    fov_y: float = 40.0,
    debug_collision: bool = False,
) -> np.ndarray:
    """A headless render of the level (RGBA u1, top row first), by default the whole
    level seen from the front; with ``debug_collision`` the play-plane section on top."""
    from game.render.camera import Camera
    from game.render.context import RenderTarget, create_headless_context
    from game.render.debug import DebugLines
    from game.render.renderer import Renderer

    ctx = create_headless_context()
    low, high = (np.asarray(b, np.float64) for b in level.meta["bounds"])
    centre = (low + high) / 2.0
    if target is None:
        target = (float(centre[0]), float(centre[1]), 0.0)
    if eye is None:
        import math

        span = max((high[0] - low[0]) / (size[0] / size[1]), high[1] - low[1])
        distance = 0.55 * span / math.tan(math.radians(fov_y) / 2.0)
        eye = (target[0], target[1] + 0.25 * span, distance)
    camera = Camera(position=eye, target=target, fov_y=fov_y, near=0.5, far=400.0)
    renderer = Renderer(ctx)
    frame = RenderTarget(ctx, size)
    lines = None
    if debug_collision:
        lines = DebugLines()
        lines.segments_2d(level.collision.segments, plane_z=level.collision.plane_z + 0.01)
    reach = float(np.linalg.norm(np.asarray(eye) - np.asarray(target))) + float(np.max(high - low))
    renderer.render(
        frame,
        camera,
        draw_items(level, ctx, asset_root),
        render_lights(level, shadow_distance=reach),
        ambient=(0.06, 0.06, 0.07),
        scene_bounds=np.stack([low, high]),
        debug=lines,
    )
    image = frame.read()
    frame.release()
    return image


PROG = "python -m game.gameplay.level"


@click.command(context_settings=CONTEXT_SETTINGS)
@click.argument("pack", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--screenshot",
    "screenshot_path",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Render the level to this PNG.",
)
@click.option(
    "--assets",
    type=click.Path(file_okay=False, path_type=Path),
    help="Asset root holding textures/ (default: the pack's parent's parent).",
)
@click.option("--collision", is_flag=True, help="Draw the play-plane section.")
@click.option(
    "--view",
    nargs=6,
    type=float,
    default=None,
    metavar="EX EY EZ TX TY TZ",
    help="Camera eye and target (default: the whole level from the front).",
)
@verbosity_options
@common_options(PROG)
def command(
    pack: Path,
    screenshot_path: Path | None,
    assets: Path | None,
    collision: bool,
    view: tuple[float, float, float, float, float, float] | None,
    verbose: int,
    quiet: bool,
) -> int:
    """A level pack's summary (triangles, batches, lights, entities), or a render of it."""
    console_logging(verbose, quiet)
    level = load_level(pack)  # a bad pack is a PackError: one line, exit 1
    stats = level.meta.get("stats", {})
    click.echo(
        f"{level.name}: {stats.get('triangles', 0)} triangles in {len(level.batches)} batches, "
        f"{len(level.lights)} lights, {len(level.cameras)} cameras, {len(level.entities)} "
        f"entities, {len(level.collision.polygons)} collision polygons"
    )
    if screenshot_path is not None:
        from game.render.context import save_png

        root = assets if assets is not None else pack.resolve().parent.parent
        eye, target = (view[:3], view[3:]) if view else (None, None)
        save_png(screenshot(level, root, eye=eye, target=target, debug_collision=collision), screenshot_path)
        click.echo(f"wrote {screenshot_path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python -m game.gameplay.level PACK [--screenshot OUT.png] [--assets DIR]``: summary/render."""
    return run(command, PROG, argv)


if __name__ == "__main__":
    raise SystemExit(main())
