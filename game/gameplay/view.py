"""What the player sees: the world drawn through game.render, with particles and a HUD.

The view only reads the world: entity positions (interpolated between fixed steps),
animators (batched per model into skinning palettes) and the world's events, which
it turns into particle effects (muzzle flashes, sparks, impacts, steam, fire, smoke).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from game.anim.animator import evaluate_animators, skin_palettes
from game.gameplay.entities import Character, Crate, Door, Elevator, Pickup, Projectile
from game.gameplay.world import GameEvent, GameWorld
from game.particles import ParticleSystem
from game.particles.library import EffectLibrary
from game.particles.render_adapter import ParticleDrawer
from game.render import primitives
from game.render.camera import Camera, frustum_planes, spheres_in_frustum
from game.render.debug import DebugLines
from game.render.lights import lights_in_view
from game.render.materials import Material
from game.render.meshes import upload_arrays, upload_mesh
from game.render.renderer import DrawItem, FrameStats, Renderer
from game.render.textures import texture_from_image

log = logging.getLogger(__name__)

FACING_YAW = math.radians(70.0)  # characters turn three-quarters toward the camera
CAMERA_DISTANCE = 13.0
CAMERA_HEIGHT = 1.2  # the eye above the point looked at: a slight downward view
CAMERA_AIM = 1.9  # the point looked at, above the player's feet
FOV_Y = 42.0
CHARACTER_CULL_RADIUS = 4.0  # metres round a character's middle: its body, weapon and shadow
LOOK_AHEAD = 2.2
RELOAD_CHECK_STEPS = 60  # look for rebuilt effect packs once a second
EFFECT_FOR_EVENT = {
    "impact": ("bullet_impact", "sparks"),
    "impact_flesh": ("bullet_impact",),
    "death": ("smoke",),
    "door": ("steam",),
    "intro_event": ("explosion",),
    "elevator_start": ("steam",),
}
PICKUP_COLOURS = {
    "health": (0.9, 0.15, 0.15, 1.0),
    "ammo": (0.85, 0.7, 0.2, 1.0),
    "rifle": (0.3, 0.3, 0.32, 1.0),
    "keycard_red": (0.95, 0.2, 0.15, 1.0),
    "keycard_blue": (0.2, 0.45, 0.95, 1.0),
}


def yaw_matrices(positions: list[tuple[float, float]], yaws: list[float]) -> np.ndarray:
    """(N, 4, 4) float32 :func:`yaw_matrix` of many (x, y) positions at z = 0, in one go."""
    xy = np.asarray(positions, np.float64).reshape(-1, 2)
    yaw = np.asarray(yaws, np.float64)
    c, s = np.cos(yaw), np.sin(yaw)
    m = np.zeros((len(yaw), 4, 4), np.float32)
    m[:, 0, 0] = c
    m[:, 0, 2] = s
    m[:, 1, 1] = 1.0
    m[:, 2, 0] = -s
    m[:, 2, 2] = c
    m[:, 0, 3] = xy[:, 0]
    m[:, 1, 3] = xy[:, 1]
    m[:, 3, 3] = 1.0
    return m


def yaw_matrix(x: float, y: float, z: float, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    m = np.eye(4, dtype=np.float32)
    m[0, 0], m[0, 2], m[2, 0], m[2, 2] = c, s, -s, c
    m[:3, 3] = (x, y, z)
    return m


@dataclass
class FollowCamera:
    """Side-on camera that follows the player with look-ahead, critically damped."""

    x: float = 0.0
    y: float = 2.0
    vx: float = 0.0
    vy: float = 0.0
    stiffness: float = 18.0
    x_range: tuple[float, float] | None = None  # keep the view inside the level's walls
    y_max: float | None = None  # ... and under its roof
    aspect: float = 16 / 9

    def snap(self, x: float, y: float) -> None:
        self.x, self.y, self.vx, self.vy = x, y, 0.0, 0.0

    def update(self, target_x: float, target_y: float, dt: float) -> None:
        k = self.stiffness
        damping = 2.0 * math.sqrt(k)
        for axis in ("x", "y"):
            pos, vel = getattr(self, axis), getattr(self, "v" + axis)
            target = target_x if axis == "x" else target_y
            acc = k * (target - pos) - damping * vel
            vel += acc * dt
            pos += vel * dt
            setattr(self, axis, pos)
            setattr(self, "v" + axis, vel)

    def view_x(self) -> float:
        """The camera's x: following, but never showing past the level's end walls."""
        if self.x_range is None:
            return self.x
        lo, hi = self.x_range
        # half the view's width at the back wall (about 3 m behind the play plane)
        half = (CAMERA_DISTANCE + 3.0) * math.tan(math.radians(FOV_Y / 2)) * self.aspect
        if hi - lo <= 2 * half:
            return (lo + hi) / 2
        return min(max(self.x, lo + half), hi - half)

    def camera(self) -> Camera:
        aim = self.y + CAMERA_AIM
        if self.y_max is not None:
            half_height = (CAMERA_DISTANCE + 3.0) * math.tan(math.radians(FOV_Y / 2))
            tilt = CAMERA_HEIGHT / CAMERA_DISTANCE * 3.0  # the view's centre drops toward the wall
            aim = min(aim, self.y_max - half_height + tilt)
        x = self.view_x()
        return Camera(
            position=(x, aim + CAMERA_HEIGHT, CAMERA_DISTANCE),
            target=(x, aim, 0.0),
            fov_y=FOV_Y,
            near=0.3,
            far=80.0,
            aspect=self.aspect,
        )


class CharacterMeshes:
    """One model's meshes and materials on the GPU, shared by every character using it."""

    def __init__(self, ctx, model) -> None:
        self.model = model
        self.meshes = []
        for mesh in model.meshes:
            if not mesh.visible or mesh.num_vertices == 0:
                continue
            colour, normal = mesh.textures.get("color"), mesh.textures.get("normal")
            material = Material(
                base_colour=(1.0, 1.0, 1.0, 1.0),
                base_texture=texture_from_image(ctx, np.asarray(colour)) if colour is not None else None,
                normal_texture=texture_from_image(ctx, np.asarray(normal), srgb=False) if normal is not None else None,
                specular=0.18,
                shininess=24.0,
            )
            self.meshes.append((upload_mesh(ctx, mesh), material))


class GameView:
    """Draws a GameWorld: level, props, characters, bullets, particles, debug lines."""

    def __init__(
        self, ctx, world: GameWorld, asset_root: str | Path, renderer: Renderer | None = None, quality=None
    ) -> None:
        """quality: a game.render.quality.Quality (default: full)."""
        from game.gameplay.level import draw_items, render_lights
        from game.render.quality import FULL

        self.ctx = ctx
        self.quality = quality or FULL
        self.world = world
        self.asset_root = Path(asset_root)
        self.renderer = renderer or Renderer(ctx)
        level = world.level
        self.level_items = draw_items(level, ctx, self.asset_root)
        self.lights = render_lights(level)
        self.bounds = np.asarray(level.meta.get("bounds", [[-1, -1, -4], [80, 20, 4]]), dtype=np.float32)
        # entity-bound level geometry follows its entity (doors, elevators, crates)
        self.entity_items: list[tuple[Any, DrawItem, np.ndarray, tuple[float, float]]] = []
        for batch, item in zip(level.batches, self.level_items, strict=False):
            if batch.entity >= 0:
                node = level.entities[batch.entity]
                live = world.find(node.name)
                if live is not None:
                    self.entity_items.append(
                        (live, item, item.transform.copy(), (float(node.position[0]), float(node.position[1])))
                    )
        self.characters = {name: CharacterMeshes(ctx, model) for name, model in world.models.items()}
        self.particles = ParticleSystem()
        self.effects = EffectLibrary(self.asset_root)
        self.drawer = ParticleDrawer(ctx)
        self.follow = FollowCamera(
            x_range=(float(self.bounds[0][0]), float(self.bounds[1][0])), y_max=float(self.bounds[1][1])
        )
        assert world.player is not None  # GameWorld raises when a level has no player_start
        px, py = world.player.position
        self.follow.snap(px + LOOK_AHEAD, py)
        self.pickup_mesh = self._upload(primitives.box((0.36, 0.36, 0.36)), "pickup")
        self.pickup_materials = {
            k: Material(base_colour=c, specular=0.6, shininess=64.0) for k, c in PICKUP_COLOURS.items()
        }
        self.bullet_mesh = self._upload(primitives.uv_sphere(0.05, rings=6, segments=8), "bullet")
        self.bullet_material = Material(base_colour=(4.0, 3.2, 1.5, 1.0), specular=0.0)
        self.debug = False
        self.last_stats = FrameStats()
        self._sample_textures(self.quality.anisotropy, self.quality.trilinear)
        self._ambient_started = False
        self._steps = 0
        world.listeners.append(self.on_event)

    def _sample_textures(self, anisotropy: float, trilinear: bool) -> None:
        """Set the level's and the characters' texture sampling (the quality tier's)."""
        import moderngl

        materials = [item.material for item in self.level_items]
        materials += [m for meshes in self.characters.values() for _, m in meshes.meshes]
        minify = moderngl.LINEAR_MIPMAP_LINEAR if trilinear else moderngl.LINEAR_MIPMAP_NEAREST
        for material in materials:
            for texture in (material.base_texture, material.normal_texture):
                if texture is None:
                    continue
                if texture.anisotropy != anisotropy:
                    texture.anisotropy = anisotropy
                if texture.filter[0] in (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR_MIPMAP_NEAREST):
                    texture.filter = (minify, texture.filter[1])  # mipmapped ones only

    def _upload(self, mesh: dict, name: str):
        return upload_arrays(
            self.ctx,
            mesh["positions"],
            mesh["normals"],
            mesh["triangles"],
            tangents=mesh.get("tangents"),
            uvs=mesh.get("uvs"),
            name=name,
        )

    # -- simulation-side hooks (called once per fixed step) ------------------------
    def on_event(self, event: GameEvent) -> None:
        position = event.data.get("position")
        if position is None:
            return
        x, y = float(position[0]), float(position[1])
        if event.kind == "shot":
            self.play_effect("muzzle_flash", (x, y, 0.0))
            return
        for name in EFFECT_FOR_EVENT.get(event.kind, ()):
            self.play_effect(name, (x, y + (1.0 if event.kind == "death" else 0.0), 0.0))
        if event.kind == "intro_event":
            self.play_effect("fire", (x + 1.5, 0.0, -1.6))
            self.play_effect("smoke", (x + 1.5, 0.5, -1.8))

    def play_effect(self, name: str, position: tuple[float, float, float]) -> None:
        try:
            effect = self.effects.get(name)
        except Exception as exc:  # a missing or bad effect pack must not stop the game
            log.warning("effect %s unavailable: %s", name, exc)
            return
        self.particles.play(effect, position=position, seed=int(self.world.steps * 31 + len(name)))

    def step(self, dt: float) -> None:
        """Advance view-side state one fixed step: particles and the camera."""
        if not self._ambient_started:
            self._ambient_started = True
            self._start_ambient()
        self.particles.step()
        self._steps += 1
        if self._steps % RELOAD_CHECK_STEPS == 0:
            for name in self.effects.reload_changed():  # a rebuilt effect pack: use it now
                log.info("particle effect %s reloaded", name)
        player = self.world.player
        assert player is not None  # GameWorld raises when a level has no player_start
        px, py = player.position
        vx = player.body.velocity[0]
        self.follow.update(px + player.facing * LOOK_AHEAD + vx * 0.15, py, dt)

    def _start_ambient(self) -> None:
        """Steam from leaking pipes along the back wall, one every ~14 m."""
        lo, hi = self.bounds
        for x in np.arange(float(lo[0]) + 8.0, float(hi[0]) - 4.0, 14.0):
            self.play_effect("steam", (float(x), 2.2, -2.5))

    # -- drawing -----------------------------------------------------------------------
    def draw_items(self, alpha: float, planes: np.ndarray | None = None) -> list[DrawItem]:
        """What to draw this frame; ``planes`` (game.render.camera.frustum_planes): leave
        out the characters that can neither be seen nor cast a shadow into the view."""
        items = list(self.level_items)
        for entity, item, base, (nx, ny) in self.entity_items:
            if not entity.alive:
                continue
            ex, ey = entity.interpolated(alpha)
            dx, dy = ex - nx, ey - ny
            m = base.copy()
            if isinstance(entity, Crate):
                c, s = math.cos(entity.angle), math.sin(entity.angle)
                rot = np.eye(4, dtype=np.float32)
                rot[0, 0], rot[0, 1], rot[1, 0], rot[1, 1] = c, -s, s, c
                m[:3, :3] = rot[:3, :3] @ base[:3, :3]
            m[0, 3] += dx
            m[1, 3] += dy
            item.transform = m
        items.extend(self._character_items(alpha, planes))
        for pickup in self.world.of_kind(Pickup):
            x, y = pickup.position
            bob = 0.12 * math.sin(pickup.spin * 3.0)
            material = self.pickup_materials.get(pickup.item, self.pickup_materials["ammo"])
            items.append(
                DrawItem(
                    self.pickup_mesh, material, yaw_matrix(x, y + 0.25 + bob, 0.0, pickup.spin * 2.0), cast_shadow=True
                )
            )
        for bullet in self.world.of_kind(Projectile):
            x, y = bullet.interpolated(alpha)
            items.append(
                DrawItem(self.bullet_mesh, self.bullet_material, yaw_matrix(x, y, 0.0, 0.0), cast_shadow=False)
            )
        return items

    def _character_items(self, alpha: float, planes: np.ndarray | None = None) -> list[DrawItem]:
        chars = [e for e in self.world.of_kind(Character) if e.animator is not None and e.model_name in self.characters]
        where = [c.interpolated(alpha) for c in chars]
        if planes is not None and chars:
            # far off screen: no skinning, no vertices (a software renderer shades them on
            # the main thread, twice with the shadow pass); one test for all characters
            centres = np.array([(x, y + 1.0, 0.0) for x, y in where], np.float64)
            seen = spheres_in_frustum(planes, centres, CHARACTER_CULL_RADIUS).tolist()
            chars = [c for c, keep in zip(chars, seen, strict=True) if keep]
            where = [w for w, keep in zip(where, seen, strict=True) if keep]
        groups: dict[str, list[tuple[Character, tuple[float, float]]]] = {}
        for char, position in zip(chars, where, strict=True):
            groups.setdefault(char.model_name, []).append((char, position))
        items = []
        for name, members in groups.items():
            meshes = self.characters[name]
            mats = evaluate_animators([c.animator for c, _ in members])
            palettes = skin_palettes(mats, meshes.model.skeleton)
            transforms = yaw_matrices(
                [p for _, p in members],
                [-FACING_YAW if c.facing > 0 else math.pi + FACING_YAW for c, _ in members],
            )
            for gpu_mesh, material in meshes.meshes:  # each mesh once for the whole crowd, one palette upload
                items.append(DrawItem(gpu_mesh, material, transforms, palette=palettes))
        return items

    def debug_lines(self) -> DebugLines:
        lines = DebugLines()
        collision = self.world.level.collision
        lines.grid_2d(collision.grid, origin=collision.grid_origin, cell=collision.cell, colour=(0.2, 0.4, 0.9))
        lines.polygons_2d(collision.polygons, colour=(0.1, 1.0, 0.3))
        for entity in self.world.of_kind(Character):
            x, y = entity.position
            body = entity.body
            lines.circles_2d(
                [(x, y + body.radius), (x, y + body.height - body.radius)],
                [body.radius, body.radius],
                colour=(1.0, 0.8, 0.1) if not entity.dead else (0.5, 0.5, 0.5),
            )
        for entity in self.world.of_kind(Door) + self.world.of_kind(Elevator):
            x0, y0, x1, y1 = entity.extent
            x, y = entity.position
            lines.polygons_2d(
                [np.array([(x + x0, y + y0), (x + x1, y + y0), (x + x1, y + y1), (x + x0, y + y1)])],
                colour=(1.0, 0.3, 0.9),
            )
        lines.light_gizmos(self.lights)
        for name, meshes in self.characters.items():
            for char in self.world.of_kind(Character):
                if char.model_name != name or char.animator is None:
                    continue
                x, y = char.position
                yaw = -FACING_YAW if char.facing > 0 else math.pi + FACING_YAW
                world_mats = yaw_matrix(x, y, 0.0, yaw) @ char.animator.model_matrices()
                lines.skeleton(world_mats, meshes.model.skeleton.parents, colour=(1.0, 0.9, 0.1), axes=False)
        return lines

    def camera(self) -> Camera:
        return self.follow.camera()

    def render(self, target, alpha: float = 1.0) -> FrameStats:
        self.follow.aspect = target.size[0] / target.size[1]
        camera = self.camera()
        view_proj = camera.view_proj()
        batches = self.drawer.convert(self.particles.render_batches(camera.position))
        if not self.quality.soft_particles:
            for batch in batches:
                batch.soft_distance = 0.0  # a hard depth test: no depth-buffer reads per sprite
        planes = frustum_planes(view_proj)
        stats = self.renderer.render(
            target,
            camera,
            self.draw_items(alpha, planes),
            lights_in_view(self.lights, view_proj, planes),
            ambient=(0.05, 0.055, 0.07),
            scene_bounds=self.bounds,
            particles=batches,
            debug=self.debug_lines() if self.debug else None,
            clear_colour=(0.01, 0.012, 0.018, 1.0),
        )
        self.last_stats = stats
        return stats
