"""Sweet Water's two levels as code, and a glTF 2.0 writer (.gltf + .bin) laid out as Blender exports.

    python assets_src/make_level_blends.py        # the shipped .blend sources, through the add-on
    python assets_src/generate_levels.py OUT      # the same levels as glTF in OUT/levels/<name>/

``cellblock()`` and ``hangar()`` place every box, pipe, entity, light and camera through
a level object: :class:`GltfLevel` here (tests use it for small levels too), or
make_level_blends.py's BlendLevel, which makes the objects in Blender with the add-on.

Deterministic: same script, same bytes. The files look like Blender 3.x output: one
node per object, mesh data named ``<object>_mesh``, doubleSided materials whose
textures sit in ../../textures/, KHR_lights_punctual in extensionsRequired with
Blender's units (lux for the sun, candela for point and spot), cameras, and entity
empties whose custom properties (glTF ``extras``) say what they are. Play happens
along x at z = 0; walls at z ~ -3 and floors spanning z -3..+2 are for looks.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
TILE = 2.0  # metres per texture repeat
WATTS_TO_CANDELA = 683.0 / (4.0 * math.pi)

MATERIALS = {
    # name: (colour texture, height texture, base colour factor, metallic, roughness, emissive)
    "MetalPlate": ("metal_plate", "metal_plate_h", (1.0, 1.0, 1.0, 1.0), 0.8, 0.45, None),
    "Grating": ("grating", "grating_h", (1.0, 1.0, 1.0, 1.0), 0.9, 0.5, None),
    "Concrete": ("concrete", "concrete_h", (1.0, 1.0, 1.0, 1.0), 0.0, 0.9, None),
    "WarningStripes": ("warning_stripes", "warning_stripes_h", (1.0, 1.0, 1.0, 1.0), 0.3, 0.6, None),
    "WallPanel": ("wall_panel", "wall_panel_h", (1.0, 1.0, 1.0, 1.0), 0.6, 0.55, None),
    "Crate": ("crate", "crate_h", (1.0, 1.0, 1.0, 1.0), 0.1, 0.8, None),
    "Hull": ("hull", "hull_h", (1.0, 1.0, 1.0, 1.0), 0.85, 0.35, None),
    "DoorRed": ("warning_stripes", "warning_stripes_h", (1.0, 0.35, 0.3, 1.0), 0.4, 0.5, None),
    "DoorBlue": ("metal_plate", "metal_plate_h", (0.45, 0.6, 1.0, 1.0), 0.7, 0.4, None),
    "LampGlow": (None, None, (1.0, 0.9, 0.7, 1.0), 0.0, 0.5, (1.0, 0.85, 0.6)),
}


# ---------------------------------------------------------------- mesh shapes


def _face_frame(axis: int, sign: int) -> tuple[np.ndarray, np.ndarray]:
    """(texture right, texture up) world directions for a box face, so text reads upright."""
    e = np.eye(3)
    if axis == 1:  # floor / ceiling: u along x, up along -z
        return e[0], -e[2] * sign
    if axis == 2:  # front/back: u along +-x
        return e[0] * sign, e[1]
    return -e[2] * sign, e[1]  # sides: u along -+z


def box(size: tuple[float, float, float], world_offset: np.ndarray) -> dict[str, np.ndarray]:
    """An axis-aligned box centred on the node: 24 vertices, hard edges, world-tiled UVs."""
    half = np.asarray(size, dtype=np.float64) / 2.0
    positions, normals, uvs, indices = [], [], [], []
    for axis in range(3):
        u_axis, v_axis = (axis + 1) % 3, (axis + 2) % 3
        for sign in (1, -1):
            corners = []
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = np.zeros(3)
                p[axis] = sign * half[axis]
                p[u_axis] = a * half[u_axis]
                p[v_axis] = b * half[v_axis]
                corners.append(p)
            if sign < 0:
                corners = corners[::-1]
            right, up = _face_frame(axis, sign)
            base = len(positions)
            for p in corners:
                world = p + world_offset
                positions.append(p)
                n = np.zeros(3)
                n[axis] = sign
                normals.append(n)
                uvs.append((world @ right / TILE, -(world @ up) / TILE))
            indices += [base, base + 1, base + 2, base, base + 2, base + 3]
    return {
        "POSITION": np.asarray(positions),
        "NORMAL": np.asarray(normals),
        "TEXCOORD_0": np.asarray(uvs),
        "indices": np.asarray(indices),
    }


def cylinder_x(radius: float, length: float, segments: int = 16) -> dict[str, np.ndarray]:
    """A pipe along x (sides only, smooth normals; the ends are hidden in walls)."""
    positions, normals, uvs, indices = [], [], [], []
    for i in range(segments + 1):
        angle = 2.0 * math.pi * i / segments
        n = np.array([0.0, math.cos(angle), math.sin(angle)])
        for end in (-0.5, 0.5):
            positions.append([end * length, n[1] * radius, n[2] * radius])
            normals.append(n)
            uvs.append(((end + 0.5) * length / TILE, i / segments))
    for i in range(segments):
        a, b, c, d = 2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3
        indices += [a, c, b, b, c, d]
    return {
        "POSITION": np.asarray(positions),
        "NORMAL": np.asarray(normals),
        "TEXCOORD_0": np.asarray(uvs),
        "indices": np.asarray(indices),
    }


def look_rotation(direction: tuple[float, float, float]) -> list[float]:
    """Quaternion (x, y, z, w) turning the node's -Z (glTF's light/camera axis) to direction."""
    forward = np.asarray(direction, dtype=np.float64)
    forward /= np.linalg.norm(forward)
    z_axis = -forward
    up = np.array([0.0, 1.0, 0.0]) if abs(z_axis[1]) < 0.99 else np.array([1.0, 0.0, 0.0])
    x_axis = np.cross(up, z_axis)
    x_axis /= np.linalg.norm(x_axis)
    y_axis = np.cross(z_axis, x_axis)
    m = np.column_stack([x_axis, y_axis, z_axis])
    w = math.sqrt(max(0.0, 1.0 + m[0, 0] + m[1, 1] + m[2, 2])) / 2.0
    if w > 1e-6:
        q = [(m[2, 1] - m[1, 2]) / (4 * w), (m[0, 2] - m[2, 0]) / (4 * w), (m[1, 0] - m[0, 1]) / (4 * w), w]
    else:  # 180 degrees: any axis perpendicular works
        q = [0.0, 1.0, 0.0, 0.0] if abs(m[0, 0] + 1) < 1e-6 else [1.0, 0.0, 0.0, 0.0]
    return [round(float(v), 7) for v in q]


# ---------------------------------------------------------------- the glTF writer


class GltfLevel:
    """Collects objects like a Blender scene and writes .gltf + .bin."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.nodes: list[dict] = []
        self.roots: list[int] = []
        self.meshes: list[dict] = []
        self.accessors: list[dict] = []
        self.views: list[dict] = []
        self.blob = bytearray()
        self.lights: list[dict] = []
        self.cameras: list[dict] = []
        self.material_index: dict[str, int] = {}
        self.materials: list[dict] = []
        self.images: list[dict] = []
        self.image_index: dict[str, int] = {}

    # -- buffers
    def _accessor(self, data: np.ndarray, kind: str, target: int | None, with_bounds: bool) -> int:
        if kind == "SCALAR":
            data = data.astype("<u2" if data.max() < 65535 else "<u4")
            component = 5123 if data.dtype == np.dtype("<u2") else 5125
        else:
            data = data.astype("<f4")
            component = 5126
        while len(self.blob) % 4:
            self.blob.append(0)
        view = {"buffer": 0, "byteLength": data.nbytes, "byteOffset": len(self.blob)}
        if target is not None:
            view["target"] = target
        self.blob += data.tobytes()
        self.views.append(view)
        accessor = {
            "bufferView": len(self.views) - 1,
            "componentType": component,
            "count": int(len(data)),
            "type": kind,
        }
        if with_bounds:
            accessor["max"] = [round(float(v), 6) for v in data.max(axis=0)]
            accessor["min"] = [round(float(v), 6) for v in data.min(axis=0)]
        self.accessors.append(accessor)
        return len(self.accessors) - 1

    def _material(self, name: str) -> int:
        if name in self.material_index:
            return self.material_index[name]
        colour, height, factor, metallic, roughness, emissive = MATERIALS[name]
        pbr: dict = {"metallicFactor": metallic, "roughnessFactor": roughness}
        if factor != (1.0, 1.0, 1.0, 1.0):
            pbr["baseColorFactor"] = list(factor)
        material: dict = {"doubleSided": True, "name": name}
        if height:
            material["normalTexture"] = {"index": self._texture(height)}
        if colour:
            pbr["baseColorTexture"] = {"index": self._texture(colour)}
        if emissive:
            material["emissiveFactor"] = list(emissive)
        material["pbrMetallicRoughness"] = pbr
        self.materials.append(material)
        self.material_index[name] = len(self.materials) - 1
        return self.material_index[name]

    def _texture(self, image: str) -> int:
        if image not in self.image_index:
            self.images.append({"mimeType": "image/png", "name": image, "uri": f"../../textures/{image}.png"})
            self.image_index[image] = len(self.images) - 1
        return self.image_index[image]

    def _mesh(self, name: str, shape: dict[str, np.ndarray], material: str) -> int:
        attributes = {
            "POSITION": self._accessor(shape["POSITION"], "VEC3", 34962, True),
            "NORMAL": self._accessor(shape["NORMAL"], "VEC3", 34962, False),
            "TEXCOORD_0": self._accessor(shape["TEXCOORD_0"], "VEC2", 34962, False),
        }
        indices = self._accessor(shape["indices"], "SCALAR", 34963, False)
        self.meshes.append(
            {
                "name": f"{name}_mesh",
                "primitives": [{"attributes": attributes, "indices": indices, "material": self._material(material)}],
            }
        )
        return len(self.meshes) - 1

    # -- objects
    def _node(self, node: dict, parent: int | None) -> int:
        self.nodes.append(node)
        index = len(self.nodes) - 1
        if parent is None:
            self.roots.append(index)
        else:
            self.nodes[parent].setdefault("children", []).append(index)
        return index

    def block(
        self,
        name: str,
        low: tuple[float, float, float],
        high: tuple[float, float, float],
        material: str,
        parent: int | None = None,
        parent_origin=(0.0, 0.0, 0.0),
        extras: dict | None = None,
    ) -> int:
        """A box object from corner ``low`` to ``high`` (world metres), origin at its centre."""
        low_a, high_a = np.asarray(low, float), np.asarray(high, float)
        centre = (low_a + high_a) / 2.0
        mesh = self._mesh(name, box(tuple(high_a - low_a), centre), material)
        node = {
            "mesh": mesh,
            "name": name,
            "translation": [round(float(v), 6) for v in centre - np.asarray(parent_origin)],
        }
        if extras:
            node["extras"] = extras
        return self._node(node, parent)

    def pipe(self, name: str, x0: float, x1: float, y: float, z: float, radius: float) -> int:
        mesh = self._mesh(name, cylinder_x(radius, x1 - x0), "MetalPlate")
        return self._node(
            {"extras": {"collision": False}, "mesh": mesh, "name": name, "translation": [(x0 + x1) / 2.0, y, z]}, None
        )

    def entity(self, name: str, position: tuple[float, float, float], extras: dict) -> int:
        return self._node({"extras": extras, "name": name, "translation": [float(v) for v in position]}, None)

    def light(
        self,
        name: str,
        kind: str,
        position,
        colour,
        power: float,
        direction=(0.0, -1.0, 0.0),
        cone_deg: float = 30.0,
        blend: float = 0.15,
        shadow: bool = False,
        range_m: float | None = None,
    ) -> int:
        """Blender units in: sun strength W/m2 (-> lux x683), lamp watts (-> candela)."""
        light: dict = {"color": [round(float(c), 6) for c in colour], "name": f"{name}_data", "type": kind}
        light["intensity"] = round(power * 683.0 if kind == "directional" else power * WATTS_TO_CANDELA, 4)
        if kind == "spot":
            outer = math.radians(cone_deg)
            light["spot"] = {"innerConeAngle": round(outer * (1.0 - blend), 6), "outerConeAngle": round(outer, 6)}
        if range_m is not None:
            light["range"] = range_m
        self.lights.append(light)
        node = {
            "extensions": {"KHR_lights_punctual": {"light": len(self.lights) - 1}},
            "name": name,
            "rotation": look_rotation(direction),
            "translation": [float(v) for v in position],
        }
        if shadow:
            node["extras"] = {"shadow": True}
        return self._node(node, None)

    def camera(
        self,
        name: str,
        position,
        direction=(0.0, 0.0, -1.0),
        yfov_deg: float = 40.0,
        orthographic: tuple[float, float] | None = None,
    ) -> int:
        if orthographic:
            camera = {
                "name": f"{name}_data",
                "type": "orthographic",
                "orthographic": {"xmag": orthographic[0], "ymag": orthographic[1], "znear": 0.1, "zfar": 200.0},
            }
        else:
            camera = {
                "name": f"{name}_data",
                "type": "perspective",
                "perspective": {
                    "aspectRatio": 1.7777777777777777,
                    "yfov": round(math.radians(yfov_deg), 7),
                    "zfar": 200.0,
                    "znear": 0.1,
                },
            }
        self.cameras.append(camera)
        return self._node(
            {
                "camera": len(self.cameras) - 1,
                "name": name,
                "rotation": look_rotation(direction),
                "translation": [float(v) for v in position],
            },
            None,
        )

    def write(self, folder: Path) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        while len(self.blob) % 4:
            self.blob.append(0)
        bin_name = f"{self.name}.bin"
        doc = {
            "asset": {"generator": "Sweet Water generate_levels.py (Blender glTF I/O layout)", "version": "2.0"},
            "extensionsUsed": ["KHR_lights_punctual"],
            "extensionsRequired": ["KHR_lights_punctual"],
            "extensions": {"KHR_lights_punctual": {"lights": self.lights}},
            "scene": 0,
            "scenes": [{"name": "Scene", "nodes": self.roots}],
            "nodes": self.nodes,
            "cameras": self.cameras,
            "materials": self.materials,
            "meshes": self.meshes,
            "textures": [{"sampler": 0, "source": i} for i in range(len(self.images))],
            "images": self.images,
            "accessors": self.accessors,
            "bufferViews": self.views,
            "samplers": [{"magFilter": 9729, "minFilter": 9987}],
            "buffers": [{"byteLength": len(self.blob), "uri": bin_name}],
        }
        text = json.dumps(doc, indent=1, sort_keys=False) + "\n"
        _atomic_write(folder / f"{self.name}.gltf", text.encode("utf-8"))
        _atomic_write(folder / bin_name, bytes(self.blob))


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    tmp.replace(path)


# ---------------------------------------------------------------- shared pieces


def shell(level: GltfLevel, x0: float, x1: float, height: float, floor_material: str) -> None:
    """Floor slab, back wall, end walls and roof: the box the level plays in."""
    level.block("Floor", (x0 - 1, -4.0, -3.0), (x1 + 1, 0.0, 2.0), floor_material)  # deep: no void below the view
    level.block("BackWall", (x0 - 1, 0.0, -3.4), (x1 + 1, height, -3.0), "WallPanel")
    level.block("Wall_Left", (x0 - 1, 0.0, -3.0), (x0, height, 2.0), "WallPanel")
    level.block("Wall_Right", (x1, 0.0, -3.0), (x1 + 1, height, 2.0), "WallPanel")
    level.block("Roof", (x0 - 1, height, -3.4), (x1 + 1, height + 0.5, 2.0), "Hull")


def door(level: GltfLevel, name: str, x: float, floor_y: float, key: str, material: str, height: float = 2.6) -> None:
    """A door entity at the floor, with its panel as a child mesh (it slides up)."""
    origin = (x, floor_y, 0.0)
    node = level.entity(name, origin, {"entity": "door", "key": key, "open_height": height})
    level.block(
        f"{name}_Panel",
        (x - 0.2, floor_y, -1.2),
        (x + 0.2, floor_y + height, 1.2),
        material,
        parent=node,
        parent_origin=origin,
    )


def elevator(level: GltfLevel, name: str, x0: float, x1: float, y: float, travel: float) -> None:
    origin = ((x0 + x1) / 2.0, y, 0.0)
    node = level.entity(name, origin, {"entity": "elevator", "travel": travel, "speed": 2.0})
    level.block(
        f"{name}_Platform", (x0, y - 0.3, -1.5), (x1, y, 1.5), "WarningStripes", parent=node, parent_origin=origin
    )


def crate(level: GltfLevel, name: str, x: float, y: float, size: float = 1.2) -> None:
    origin = (x, y + size / 2.0, 0.0)
    node = level.entity(name, origin, {"entity": "crate"})
    level.block(
        f"{name}_Box",
        (x - size / 2, y, -size / 2),
        (x + size / 2, y + size, size / 2),
        "Crate",
        parent=node,
        parent_origin=origin,
    )


def railing(level: GltfLevel, name: str, x0: float, x1: float, y: float, z: float) -> None:
    """Decoration along the front of a walkway: a top rail and posts (no collision)."""
    level.block(
        f"{name}_Rail", (x0, y + 1.0, z - 0.04), (x1, y + 1.08, z + 0.04), "MetalPlate", extras={"collision": False}
    )
    for i, x in enumerate(np.arange(x0 + 0.1, x1, 2.0)):
        level.block(
            f"{name}_Post{i}",
            (x - 0.04, y, z - 0.04),
            (x + 0.04, y + 1.0, z + 0.04),
            "MetalPlate",
            extras={"collision": False},
        )


def lamp(level: GltfLevel, name: str, x: float, y: float, power: float = 120.0, colour=(1.0, 0.8, 0.55)) -> None:
    """A wall lamp on the back wall: a glowing box and its point light."""
    level.block(
        f"{name}_Glow", (x - 0.3, y - 0.1, -3.0), (x + 0.3, y + 0.1, -2.85), "LampGlow", extras={"collision": False}
    )
    level.light(name, "point", (x, y - 0.3, -2.4), colour, power, range_m=9.0)


# ---------------------------------------------------------------- level 1: the cell block


def cellblock(lv: GltfLevel | None = None) -> GltfLevel:
    """Break out of the cell block: cell door, corridor, steps to the upper walkway,
    the red keycard below it, the red door, the elevator shaft and the exit above."""
    lv = lv if lv is not None else GltfLevel("cellblock")
    shell(lv, 0.0, 64.0, 14.0, "Concrete")
    # the cell: ceiling and the wall over its door
    lv.block("Cell_Ceiling", (0.0, 3.6, -3.0), (6.2, 4.0, 2.0), "MetalPlate")
    lv.block("Cell_DoorHeader", (5.8, 2.6, -3.0), (6.2, 3.6, 2.0), "MetalPlate")
    lv.block("Cell_Bunk", (0.5, 0.0, -2.9), (2.5, 0.6, -1.9), "MetalPlate", extras={"collision": False})
    door(lv, "Door_Cell", 6.0, 0.0, "none", "MetalPlate")
    # steps up to the walkway
    lv.block("Step_Low", (20.0, 0.0, -2.5), (23.0, 1.3, 1.5), "MetalPlate")
    lv.block("Step_High", (23.0, 0.0, -2.5), (26.0, 2.6, 1.5), "MetalPlate")
    lv.block("Step_Edge_Low", (20.0, 1.3, 1.3), (23.0, 1.36, 1.5), "WarningStripes", extras={"collision": False})
    lv.block("Step_Edge_High", (23.0, 2.6, 1.3), (26.0, 2.66, 1.5), "WarningStripes", extras={"collision": False})
    # a ledge below the top step: down into the gap under the walkway, and back up
    lv.block("Step_Return", (26.0, 0.0, -2.5), (27.2, 1.3, 1.5), "MetalPlate")
    lv.block("Step_Edge_Return", (26.0, 1.3, 1.3), (27.2, 1.36, 1.5), "WarningStripes", extras={"collision": False})
    # the upper walkway over the end of the corridor (a leap from the top step), and
    # the shaft base below it
    lv.block("Walkway_Upper", (28.5, 3.6, -3.0), (44.0, 4.0, 2.0), "Grating")
    railing(lv, "Walkway_Railing", 28.5, 44.0, 4.0, 1.8)
    lv.block("Shaft_Base", (44.0, 0.0, -3.0), (48.0, 3.7, 2.0), "Concrete")
    door(lv, "Door_Red", 44.0, 4.0, "red", "DoorRed")
    lv.block("Door_Red_Header", (43.8, 6.6, -3.0), (44.2, 14.0, 2.0), "WallPanel")
    elevator(lv, "Elevator_Shaft", 44.3, 47.9, 4.0, 6.0)
    lv.block("Shaft_Wall", (48.0, 0.0, -3.0), (49.0, 9.6, 2.0), "WallPanel")
    # the top floor and the way out
    lv.block("Floor_Top", (48.0, 9.6, -3.0), (64.0, 10.0, 2.0), "Grating")
    railing(lv, "Top_Railing", 49.0, 64.0, 10.0, 1.8)
    # pipes along the back wall
    lv.pipe("Pipe_Low", 0.0, 64.0, 2.2, -2.7, 0.15)
    lv.pipe("Pipe_High", 6.0, 64.0, 7.5, -2.6, 0.25)
    lv.pipe("Pipe_Top", 44.0, 64.0, 12.5, -2.7, 0.12)
    # entities
    lv.entity("PlayerStart", (2.5, 0.0, 0.0), {"entity": "player_start", "facing": "right"})
    lv.entity("Pickup_Health_Cell", (1.5, 0.6, 0.0), {"entity": "pickup", "item": "health"})
    lv.entity("Pickup_Ammo_Corridor", (10.0, 0.5, 0.0), {"entity": "pickup", "item": "ammo", "amount": 12})
    lv.entity("Guard_Corridor", (15.0, 0.0, 0.0), {"entity": "guard", "patrol": 5.0})
    crate(lv, "Crate_Corridor", 18.5, 0.0)
    lv.entity("Checkpoint_Steps", (21.0, 1.3, 0.0), {"entity": "checkpoint"})
    lv.entity("Pickup_Keycard_Red", (41.0, 0.5, 0.0), {"entity": "pickup", "item": "keycard_red"})
    lv.entity("Guard_Below", (34.0, 0.0, 0.0), {"entity": "guard", "patrol": 6.0, "facing": "right"})
    lv.entity("Guard_Walkway", (36.0, 4.0, 0.0), {"entity": "guard", "patrol": 6.0})
    lv.entity("Pickup_Rifle", (52.0, 10.5, 0.0), {"entity": "pickup", "item": "rifle"})
    lv.entity("Guard_Top", (57.0, 10.0, 0.0), {"entity": "guard", "patrol": 4.0})
    lv.entity("Exit_Cellblock", (62.0, 10.0, 0.0), {"entity": "exit", "next": "hangar"})
    # lights: a shadowed key light, spots, lamps
    lv.light(
        "KeyLight", "directional", (30.0, 20.0, 12.0), (1.0, 0.96, 0.9), 2.2, direction=(0.35, -0.8, -0.5), shadow=True
    )
    lv.light(
        "Spot_Cell",
        "spot",
        (3.0, 3.5, 1.0),
        (0.7, 0.8, 1.0),
        250.0,
        direction=(0.0, -1.0, -0.2),
        cone_deg=40.0,
        range_m=8.0,
    )
    lv.light(
        "Spot_Guard",
        "spot",
        (15.0, 7.0, 2.0),
        (1.0, 0.95, 0.85),
        600.0,
        direction=(0.0, -1.0, -0.25),
        cone_deg=35.0,
        range_m=12.0,
    )
    lv.light(
        "Spot_RedDoor",
        "spot",
        (42.0, 8.0, 2.5),
        (1.0, 0.3, 0.25),
        500.0,
        direction=(0.2, -1.0, -0.4),
        cone_deg=30.0,
        range_m=10.0,
    )
    lv.light(
        "Spot_Exit",
        "spot",
        (60.0, 13.5, 1.5),
        (0.4, 1.0, 0.5),
        500.0,
        direction=(0.1, -1.0, -0.2),
        cone_deg=35.0,
        range_m=9.0,
    )
    for i, (x, y) in enumerate(((10.0, 2.8), (30.0, 2.8), (36.0, 6.0), (54.0, 12.0))):
        lamp(lv, f"Lamp_{i}", x, y)
    lv.camera("MainCamera", (2.5, 3.0, 16.0), direction=(0.0, -0.1, -1.0))
    lv.camera("Overview", (32.0, 7.0, 40.0), orthographic=(34.0, 9.0))
    return lv


# ---------------------------------------------------------------- level 2: the hangar


def hangar(lv: GltfLevel | None = None) -> GltfLevel:
    """Escape from the hangar: containers and catwalks, an elevator to the high catwalk,
    the blue keycard, the blue bay door, and the escape ship beyond it."""
    lv = lv if lv is not None else GltfLevel("hangar")
    shell(lv, 0.0, 84.0, 16.0, "Concrete")
    # containers as steps up to the first catwalk
    lv.block("Container_A", (14.0, 0.0, -2.8), (17.0, 1.2, 1.2), "MetalPlate")
    lv.block("Container_B", (17.0, 0.0, -2.8), (20.0, 2.4, 1.2), "MetalPlate")
    lv.block("Container_C", (20.0, 0.0, -2.8), (22.0, 3.6, 1.2), "MetalPlate")
    lv.block("Catwalk_Low", (22.0, 4.4, -2.0), (36.0, 4.8, 1.6), "Grating")
    railing(lv, "Catwalk_Low_Railing", 22.0, 36.0, 4.8, 1.5)
    for i, x in enumerate((26.0, 31.0, 35.5)):
        lv.block(
            f"Catwalk_Low_Strut{i}",
            (x - 0.15, 0.0, -2.0),
            (x + 0.15, 4.4, -1.7),
            "MetalPlate",
            extras={"collision": False},
        )
    # the elevator to the high catwalk
    elevator(lv, "Elevator_Hangar", 37.0, 40.0, 0.3, 8.7)
    lv.block("Elevator_Pit_Edge", (36.6, 0.0, -1.6), (37.0, 0.3, 1.6), "WarningStripes")
    lv.block("Catwalk_High", (40.0, 8.6, -2.0), (60.0, 9.0, 1.6), "Grating")
    railing(lv, "Catwalk_High_Railing", 40.0, 60.0, 9.0, 1.5)
    for i, x in enumerate((44.0, 52.0, 59.5)):
        lv.block(
            f"Catwalk_High_Strut{i}",
            (x - 0.15, 0.0, -2.0),
            (x + 0.15, 8.6, -1.7),
            "MetalPlate",
            extras={"collision": False},
        )
    lv.block("Ledge_Down", (60.0, 0.0, -2.8), (62.5, 4.5, 1.2), "MetalPlate")
    # the bay bulkhead and its blue door
    lv.block("Bulkhead", (65.6, 4.2, -3.0), (66.4, 16.0, 2.0), "Hull")
    door(lv, "Door_Blue", 66.0, 0.0, "blue", "DoorBlue", height=4.2)
    # the escape ship: an exit entity whose hull is its own geometry
    # it stands behind the play plane (z < 0), so the player walks up to its hatch
    ship = (76.0, 0.0, 0.0)
    node = lv.entity("EscapeShip", ship, {"entity": "exit", "next": ""})
    lv.block("EscapeShip_Hull", (70.0, 0.8, -2.9), (82.0, 4.0, -0.5), "Hull", parent=node, parent_origin=ship)
    lv.block("EscapeShip_Cockpit", (68.0, 1.6, -2.5), (70.0, 3.4, -0.9), "Hull", parent=node, parent_origin=ship)
    lv.block("EscapeShip_Fin", (78.0, 4.0, -2.0), (81.5, 6.0, -1.4), "Hull", parent=node, parent_origin=ship)
    lv.block(
        "EscapeShip_Hatch", (75.0, 0.8, -0.5), (77.0, 3.2, -0.4), "WarningStripes", parent=node, parent_origin=ship
    )
    for i, x in enumerate((72.0, 80.0)):
        lv.block(
            f"EscapeShip_Gear{i}",
            (x - 0.2, 0.0, -1.9),
            (x + 0.2, 0.8, -1.5),
            "MetalPlate",
            parent=node,
            parent_origin=ship,
        )
    lv.pipe("Pipe_Wall_Low", 0.0, 84.0, 3.0, -2.7, 0.2)
    lv.pipe("Pipe_Wall_High", 0.0, 65.6, 12.0, -2.6, 0.3)
    # entities
    lv.entity("PlayerStart", (2.0, 0.0, 0.0), {"entity": "player_start"})
    lv.entity("Checkpoint_Start", (2.0, 0.0, 0.0), {"entity": "checkpoint"})
    for i, (x, y) in enumerate(((9.0, 0.0), (10.2, 0.0), (9.6, 1.2), (50.0, 0.0), (51.2, 0.0))):
        crate(lv, f"Crate_{i}", x, y)
    lv.entity("Pickup_Ammo_Floor", (12.0, 0.5, 0.0), {"entity": "pickup", "item": "ammo", "amount": 20})
    lv.entity("Guard_Floor", (28.0, 0.0, 0.0), {"entity": "guard", "patrol": 6.0})
    lv.entity("Guard_Catwalk_Low", (29.0, 4.8, 0.0), {"entity": "guard", "patrol": 5.0, "facing": "right"})
    lv.entity("Pickup_Health_Catwalk", (24.0, 5.3, 0.0), {"entity": "pickup", "item": "health"})
    lv.entity("Pickup_Keycard_Blue", (34.5, 5.3, 0.0), {"entity": "pickup", "item": "keycard_blue"})
    lv.entity("Checkpoint_Elevator", (38.5, 0.3, 0.0), {"entity": "checkpoint"})
    lv.entity("Guard_Catwalk_High", (50.0, 9.0, 0.0), {"entity": "guard", "patrol": 7.0})
    lv.entity("Pickup_Ammo_High", (57.0, 9.5, 0.0), {"entity": "pickup", "item": "ammo", "amount": 20})
    lv.entity("Guard_Bay", (72.0, 0.0, 0.0), {"entity": "guard", "patrol": 3.0})
    # lights
    lv.light(
        "KeyLight",
        "directional",
        (40.0, 30.0, 15.0),
        (0.85, 0.9, 1.0),
        2.0,
        direction=(-0.3, -0.85, -0.45),
        shadow=True,
    )
    for i, x in enumerate((8.0, 29.0, 50.0)):
        lv.light(
            f"Spot_Roof_{i}",
            "spot",
            (x, 15.0, 1.0),
            (1.0, 0.95, 0.85),
            1500.0,
            direction=(0.0, -1.0, -0.15),
            cone_deg=35.0,
            range_m=20.0,
        )
    lv.light(
        "Spot_BlueDoor",
        "spot",
        (64.0, 8.0, 2.5),
        (0.4, 0.6, 1.0),
        600.0,
        direction=(0.25, -1.0, -0.4),
        cone_deg=30.0,
        range_m=12.0,
    )
    lv.light(
        "Spot_Ship",
        "spot",
        (76.0, 14.0, 3.0),
        (0.9, 1.0, 0.9),
        1500.0,
        direction=(0.0, -1.0, -0.3),
        cone_deg=40.0,
        range_m=20.0,
    )
    for i, (x, y) in enumerate(((18.0, 6.0), (45.0, 11.0), (62.0, 6.5))):
        lamp(lv, f"Lamp_{i}", x, y, colour=(1.0, 0.35, 0.2))
    lv.camera("MainCamera", (2.0, 3.0, 18.0), direction=(0.0, -0.1, -1.0))
    lv.camera("Overview", (42.0, 8.0, 40.0), orthographic=(44.0, 10.0))
    return lv


def main(argv: list[str] | None = None) -> None:
    import sys

    args = sys.argv[1:] if argv is None else argv
    if not args:
        raise SystemExit("usage: python assets_src/generate_levels.py OUT  (the shipped levels are .blend files)")
    for make in (cellblock, hangar):
        level = make()
        level.write(Path(args[0]) / "levels" / level.name)


if __name__ == "__main__":
    main()
