"""Run inside one headless bpy process by test_addon.py: every add-on check, results as JSON.

    python blender_session.py ADDON_ZIP PROJECT_ROOT RESULTS_JSON

Installs the zip as an extension (and as a legacy add-on), builds a small level through
the add-on's operators, breaks it once per validation rule, exports, bakes and saves it.
Each check records what it saw; the pytest side asserts on it, so one Blender start
serves them all.
"""

from __future__ import annotations

import json
import sys
import time
import traceback
from pathlib import Path
from typing import Any

import bpy

ZIP, ROOT, RESULTS = (Path(a) for a in sys.argv[1:4])
results: dict[str, Any] = {"timings": {}}


def check(name: str):
    def wrap(fn):
        started = time.perf_counter()
        try:
            results[name] = fn()
        except Exception:  # noqa: BLE001 - the pytest side shows it
            results[name] = {"error": traceback.format_exc()}
        results["timings"][name] = round(time.perf_counter() - started, 3)
        return fn

    return wrap


def clear_scene() -> None:
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)


def select(*objects) -> None:
    for obj in bpy.context.view_layer.objects:
        obj.select_set(False)
    for obj in objects:
        obj.select_set(True)
    if objects:
        bpy.context.view_layer.objects.active = objects[-1]


def add_entity(kind: str, name: str, x: float, z: float) -> Any:
    select()
    bpy.context.scene.cursor.location = (x, 0.0, z)
    bpy.ops.sweetwater.mark_entity(entity_type=kind)
    obj = bpy.context.active_object
    obj.name = name
    return obj


def add_box(name: str, location, scale) -> Any:
    bpy.ops.mesh.primitive_cube_add(location=location, scale=scale)
    obj = bpy.context.active_object
    obj.name = name
    mat = bpy.data.materials.get("Concrete") or bpy.data.materials.new("Concrete")
    mat.use_nodes = True
    if not any(n.type == "TEX_IMAGE" for n in mat.node_tree.nodes):
        tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
        tex.image = bpy.data.images.load(str(ROOT / "assets_src" / "textures" / "concrete.png"))
        mat.node_tree.links.new(tex.outputs["Color"], mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
    obj.data.materials.append(mat)
    return obj


def problems() -> list[str]:
    bpy.ops.sweetwater.validate()
    return [p.message for p in bpy.context.scene.sweetwater.problems]


@check("install")
def _install() -> dict:
    bpy.ops.extensions.package_install_files(filepath=str(ZIP), repo="user_default", enable_on_install=True)
    module = "bl_ext.user_default.sweetwater_level"
    info = {
        "extension_enabled": module in bpy.context.preferences.addons,
        "operators": sorted(op for op in dir(bpy.ops.sweetwater) if not op.startswith("_")),
        "panels": sorted(p for p in ("SWEETWATER_PT_level", "SWEETWATER_PT_object") if hasattr(bpy.types, p)),
    }
    addon = sys.modules[module]
    info["bundled_schema"] = addon.schema.__file__.startswith(str(Path(bpy.utils.user_resource("EXTENSIONS"))))
    info["draw_handlers"] = len(addon.GUIDES_HANDLE)
    # the same zip as a legacy add-on (Add-ons > Install): bl_info
    bpy.ops.preferences.addon_disable(module=module)
    bpy.ops.preferences.addon_install(filepath=str(ZIP), overwrite=True)
    bpy.ops.preferences.addon_enable(module="sweetwater_level")
    info["legacy_enabled"] = "sweetwater_level" in bpy.context.preferences.addons
    info["legacy_bl_info"] = list(sys.modules["sweetwater_level"].bl_info["blender"])
    bpy.ops.preferences.addon_disable(module="sweetwater_level")
    bpy.ops.preferences.addon_enable(module=module)
    info["re_enabled"] = hasattr(bpy.types.Scene, "sweetwater")
    return info


@check("build")
def _build() -> dict:
    clear_scene()
    floor = add_box("Floor", (8.0, 0.0, -0.5), (10.0, 2.0, 0.5))
    deco = add_box("BackWall", (8.0, 3.0, 2.0), (10.0, 0.2, 2.0))
    select(deco)
    deco.sw_collision = False
    start = add_entity("player_start", "PlayerStart", 0.0, 0.0)
    guard = add_entity("guard", "Guard", 8.0, 0.0)
    guard.sw_guard_patrol = 3.0
    guard.sw_guard_facing = "right"
    key = add_entity("pickup", "Keycard", 5.0, 0.5)
    key.sw_pickup_item = "keycard_red"
    ammo = add_entity("pickup", "Ammo", 6.0, 0.5)
    ammo.sw_pickup_amount = 5000  # the field's range clamps it
    door = add_entity("door", "Door", 12.0, 0.0)
    door.sw_door_key = "red"
    lift = add_entity("elevator", "Lift", 15.0, 0.0)
    lift.sw_elevator_travel = 4.0
    add_entity("exit", "Exit", 17.0, 0.0)
    bpy.ops.object.light_add(type="SUN", location=(5.0, -10.0, 10.0))
    sun = bpy.context.active_object
    sun.name = "Sun"
    sun.sw_shadow = True
    bpy.ops.sweetwater.gameplay_camera()
    camera = bpy.context.scene.objects["GameplayCamera"]
    addon = sys.modules["bl_ext.user_default.sweetwater_level"]
    return {
        "floor_extras": addon.object_extras(floor),
        "deco_extras": addon.object_extras(deco),
        "start_extras": addon.object_extras(start),
        "guard_extras": addon.object_extras(guard),
        "key_extras": addon.object_extras(key),
        "ammo_amount": ammo["amount"],
        "door_extras": addon.object_extras(door),
        "lift_extras": addon.object_extras(lift),
        "sun_extras": addon.object_extras(sun),
        "sun_use_shadow": sun.data.use_shadow,
        "guides": [[list(a), list(b), kind] for a, b, kind in addon.guide_segments(bpy.context.scene)],
        "camera": {
            "location": list(camera.matrix_world.translation),
            "angle_y": camera.data.angle_y,
            "active": bpy.context.scene.camera == camera,
        },
        "valid": problems(),
    }


@check("validation")
def _validation() -> dict:
    scene = bpy.context.scene
    out = {}
    start = scene.objects["PlayerStart"]
    del start["entity"]  # no player start
    out["no_start"] = problems()
    start["entity"] = "player_start"
    second = add_entity("player_start", "PlayerStart2", 2.0, 0.0)
    out["two_starts"] = problems()
    bpy.data.objects.remove(second)
    key = scene.objects["Keycard"]
    key.sw_pickup_item = "keycard_blue"
    out["key_nobody_gives"] = problems()
    key.sw_pickup_item = "keycard_red"
    guard = scene.objects["Guard"]
    guard.location.y = 0.75
    out["off_plane"] = problems()
    select(guard)
    bpy.ops.sweetwater.snap_to_plane()
    out["snapped_y"] = guard.location.y
    guard["patroll"] = 2
    out["unknown_property"] = problems()
    # clicking the entry selects the object
    select(scene.objects["Floor"])
    scene.sweetwater.problem_index = 0
    out["selected_after_click"] = [o.name for o in bpy.context.selected_objects]
    out["active_after_click"] = bpy.context.view_layer.objects.active.name
    del guard["patroll"]
    floor = scene.objects["Floor"]
    floor.location.y = -5.0
    out["nothing_at_z0"] = problems()
    floor.location.y = 0.0
    out["fixed"] = problems()
    return out


@check("export")
def _export() -> dict:
    settings = bpy.context.scene.sweetwater
    settings.project_root = str(ROOT)
    settings.level_name = "designed"
    settings.python = sys.executable
    out = {}
    guard = bpy.context.scene.objects["Guard"]
    guard["patroll"] = 2  # the compiler refuses it: the panel shows its line
    try:  # an operator that reports an error raises it in background mode
        out["bad_result"] = sorted(bpy.ops.sweetwater.export_level(play=False))
    except RuntimeError as exc:
        out["bad_result"], out["bad_report"] = ["CANCELLED"], str(exc).strip()
    out["bad_problems"] = [p.message for p in settings.problems]
    del guard["patroll"]
    started = time.perf_counter()
    out["result"] = sorted(bpy.ops.sweetwater.export_level(play=False))
    out["seconds"] = round(time.perf_counter() - started, 2)
    out["log"] = settings.build_log
    out["problems"] = [p.message for p in settings.problems]
    addon = sys.modules["bl_ext.user_default.sweetwater_level"]
    out["play_command"] = addon.play_command(ROOT, bpy.context, "designed")
    # the same scene saved as a .blend source of another level
    blend = ROOT / "assets_src" / "levels" / "from_blend" / "from_blend.blend"
    blend.parent.mkdir(parents=True, exist_ok=True)
    bpy.ops.wm.save_as_mainfile(filepath=str(blend), relative_remap=True)
    settings.level_name = "from_blend"
    out["blend_result"] = sorted(bpy.ops.sweetwater.export_level(play=False))  # saves, no glTF beside it
    out["blend_folder"] = sorted(p.name for p in blend.parent.iterdir() if p.suffix != ".blend1")  # backups
    return out


RESULTS.write_text(json.dumps(results, indent=1, default=str))
