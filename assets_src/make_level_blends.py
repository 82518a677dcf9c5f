"""Build the shipped levels as .blend sources, through the Sweet Water add-on, in headless bpy.

    python assets_src/make_level_blends.py        # writes assets_src/levels/<name>/<name>.blend

The layout is generate_levels.py's (the same boxes, pipes, entities, lights and cameras,
by the same functions); here each piece becomes a Blender object the way a level
designer makes it: meshes with Principled materials whose images are the files in
assets_src/textures/ (height maps through a Bump node, so Blender shows the relief the
game bakes from them), entities and flags set with the add-on's operators and typed
fields. The compiler bakes the .blend files directly (tools/asset_compiler/level/blend.py).
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path
from typing import Any

import bpy
from mathutils import Vector

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))

from tools.blender_addon import sweetwater_level as addon  # noqa: E402

_spec = importlib.util.spec_from_file_location("generate_levels", HERE / "generate_levels.py")
gen = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(gen)


def to_blender(v: Any) -> tuple[float, float, float]:
    """glTF / game frame (x right, y up, z to the viewer) -> Blender's (x, -z, y)."""
    return (float(v[0]), float(-v[2]), float(v[1]))


class BlendLevel:
    """generate_levels.GltfLevel's interface, making Blender objects in the open scene."""

    def __init__(self, name: str, textures: Path) -> None:
        self.name = name
        self.textures = textures
        self.materials: dict[str, Any] = {}
        self.collection = bpy.context.scene.collection

    # -- materials
    def _image(self, name: str, colour: bool) -> Any:
        path = self.textures / f"{name}.png"
        image = bpy.data.images.load(str(path), check_existing=True)
        image.colorspace_settings.name = "sRGB" if colour else "Non-Color"
        return image

    def _material(self, name: str) -> Any:
        if name in self.materials:
            return self.materials[name]
        colour, height, factor, metallic, roughness, emissive = gen.MATERIALS[name]
        mat = bpy.data.materials.new(name)
        mat.use_nodes = True
        mat.use_backface_culling = False  # glTF doubleSided
        nodes, links = mat.node_tree.nodes, mat.node_tree.links
        bsdf = nodes["Principled BSDF"]
        bsdf.inputs["Metallic"].default_value = metallic
        bsdf.inputs["Roughness"].default_value = roughness
        if colour:
            tex = nodes.new("ShaderNodeTexImage")
            tex.image = self._image(colour, True)
            tex.location = (-700, 300)
            if tuple(factor) != (1.0, 1.0, 1.0, 1.0):
                mix = nodes.new("ShaderNodeMix")
                mix.data_type, mix.blend_type = "RGBA", "MULTIPLY"
                mix.inputs["Factor"].default_value = 1.0
                mix.inputs[7].default_value = factor  # B (colour)
                mix.location = (-350, 300)
                links.new(tex.outputs["Color"], mix.inputs[6])  # A (colour)
                links.new(mix.outputs[2], bsdf.inputs["Base Color"])
            else:
                links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
        else:
            bsdf.inputs["Base Color"].default_value = factor
        if height:
            tex = nodes.new("ShaderNodeTexImage")
            tex.image = self._image(height, False)
            tex.location = (-700, -200)
            bump = nodes.new("ShaderNodeBump")
            bump.inputs["Distance"].default_value = 0.02
            bump.location = (-350, -200)
            links.new(tex.outputs["Color"], bump.inputs["Height"])
            links.new(bump.outputs["Normal"], bsdf.inputs["Normal"])
        if emissive:
            bsdf.inputs["Emission Color"].default_value = (*emissive, 1.0)
            bsdf.inputs["Emission Strength"].default_value = 1.0
        self.materials[name] = mat
        return mat

    # -- objects
    def _mesh_object(self, name: str, shape: dict, material: str, location: Any, parent: Any, smooth: bool) -> Any:
        positions = [to_blender(p) for p in shape["POSITION"]]
        normals = [to_blender(n) for n in shape["NORMAL"]]
        uvs = shape["TEXCOORD_0"]
        tris = shape["indices"].reshape(-1, 3).tolist()
        mesh = bpy.data.meshes.new(f"{name}_mesh")
        mesh.from_pydata(positions, [], tris)
        layer = mesh.uv_layers.new(name="UVMap")
        for loop in mesh.loops:
            u, v = uvs[loop.vertex_index]
            layer.data[loop.index].uv = (float(u), 1.0 - float(v))  # glTF's v runs down
        for poly in mesh.polygons:
            poly.use_smooth = smooth
        mesh.normals_split_custom_set_from_vertices(normals)
        mesh.materials.append(self._material(material))
        mesh.validate()
        obj = bpy.data.objects.new(name, mesh)
        self.collection.objects.link(obj)
        obj.parent = parent
        obj.location = to_blender(location)
        return obj

    def block(self, name, low, high, material, parent=None, parent_origin=(0.0, 0.0, 0.0), extras=None) -> Any:
        low_v, high_v = Vector(low), Vector(high)
        centre = (low_v + high_v) / 2.0
        shape = gen.box(tuple(high_v - low_v), gen.np.asarray(centre))
        obj = self._mesh_object(name, shape, material, centre - Vector(parent_origin), parent, smooth=False)
        self._flags(obj, extras or {})
        return obj

    def pipe(self, name, x0, x1, y, z, radius) -> Any:
        shape = gen.cylinder_x(radius, x1 - x0)
        obj = self._mesh_object(name, shape, "MetalPlate", ((x0 + x1) / 2.0, y, z), None, smooth=True)
        self._flags(obj, {"collision": False})
        return obj

    def _flags(self, obj: Any, extras: dict) -> None:
        """Decoration flags through the add-on's fields (Sweet Water panel: Collision, Visible)."""
        if extras.get("collision") is False:
            obj.sw_collision = False
        if extras.get("visible") is False:
            obj.sw_visible = False

    def entity(self, name, position, extras) -> Any:
        """The add-on's Mark as Entity on nothing selected: an Empty at the 3D cursor."""
        bpy.context.scene.cursor.location = to_blender(position)
        for obj in bpy.context.selected_objects:
            obj.select_set(False)
        bpy.ops.sweetwater.mark_entity(entity_type=extras["entity"])
        obj = bpy.context.active_object
        obj.name = name
        for key, value in extras.items():
            if key != "entity":
                setattr(obj, addon.field_prop_name(extras["entity"], key), value)
        return obj

    def light(
        self,
        name,
        kind,
        position,
        colour,
        power,
        direction=(0.0, -1.0, 0.0),
        cone_deg=30.0,
        blend=0.15,
        shadow=False,
        range_m=None,
    ) -> Any:
        data = bpy.data.lights.new(f"{name}_data", {"directional": "SUN", "point": "POINT", "spot": "SPOT"}[kind])
        data.color = colour
        data.energy = power  # W (point, spot) or W/m2 (sun): the exporter's units, as the docs say
        if kind == "spot":
            data.spot_size = 2.0 * math.radians(cone_deg)
            data.spot_blend = blend
        if range_m is not None:
            data.use_custom_distance = True
            data.cutoff_distance = range_m
        obj = bpy.data.objects.new(name, data)
        self.collection.objects.link(obj)
        obj.location = to_blender(position)
        obj.rotation_mode = "QUATERNION"
        obj.rotation_quaternion = Vector(to_blender(direction)).to_track_quat("-Z", "Y")
        obj.sw_shadow = bool(shadow)
        if not shadow:
            del obj["shadow"]  # the compiler's default; the viewport's use_shadow stays off
        return obj

    def camera(self, name, position, direction=(0.0, 0.0, -1.0), yfov_deg=40.0, orthographic=None) -> Any:
        data = bpy.data.cameras.new(f"{name}_data")
        data.clip_start, data.clip_end = 0.1, 200.0
        data.sensor_fit = "VERTICAL"
        if orthographic:
            data.type = "ORTHO"
            data.ortho_scale = 2.0 * max(orthographic)
        else:
            data.angle_y = math.radians(yfov_deg)
        obj = bpy.data.objects.new(name, data)
        self.collection.objects.link(obj)
        obj.location = to_blender(position)
        obj.rotation_mode = "QUATERNION"
        obj.rotation_quaternion = Vector(to_blender(direction)).to_track_quat("-Z", "Y")
        return obj

    def save(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        scene = bpy.context.scene
        scene.sweetwater.level_name = self.name
        scene.render.resolution_x, scene.render.resolution_y = 1280, 720
        bpy.ops.sweetwater.gameplay_camera()
        bpy.ops.wm.save_as_mainfile(filepath=str(path), compress=True, relative_remap=True)


def empty_scene() -> None:
    bpy.ops.wm.read_homefile(use_empty=True)
    for block in (bpy.data.objects, bpy.data.meshes, bpy.data.materials, bpy.data.images, bpy.data.lights):
        for item in list(block):
            block.remove(item)


def make(name: str, out_root: Path = HERE) -> Path:
    """One level's .blend under ``out_root``/levels/<name>/ (textures from assets_src/textures)."""
    empty_scene()
    level = BlendLevel(name, HERE / "textures")
    getattr(gen, name)(level)
    path = out_root / "levels" / name / f"{name}.blend"
    level.save(path)
    return path


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    out_root = Path(args[0]) if args else HERE
    if not hasattr(bpy.types.Scene, "sweetwater"):
        addon.register()
    for name in ("cellblock", "hangar"):
        print(make(name, out_root))
    return 0


if __name__ == "__main__":
    sys.exit(main())
