# ruff: noqa: SIM118  - Blender IDs have keys() but are not iterable like a dict
"""Sweet Water level tools for Blender 4.2+: a sidebar panel (View3D > N > Sweet Water).

Mark objects as the game's entities with typed fields, see guards' patrols and
elevators' travel in the viewport, set collision, visibility and shadow flags, place the
gameplay camera, run the compiler's level checks, and export, bake and play the level.

Every value is stored as a plain custom property on the object, which the glTF exporter
writes as the node's ``extras``: exactly what docs/levels.md describes and the compiler
reads. The typed fields are views of those properties (getters and setters), so a level
never depends on the add-on being installed. What is valid comes from ``schema`` (a copy
of tools/asset_compiler/level/schema.py that build.py puts into the zip).
"""

import shlex
import subprocess
from pathlib import Path
from typing import Any

import bpy
from bpy.props import (
    BoolProperty,
    CollectionProperty,
    EnumProperty,
    FloatProperty,
    IntProperty,
    PointerProperty,
    StringProperty,
)

try:
    from . import schema  # type: ignore[attr-defined]  # only the add-on's zip carries a copy; see below
except ImportError:  # running from the repository: the zip's copy is not there
    from tools.asset_compiler.level import schema

bl_info = {
    "name": "Sweet Water Level Tools",
    "author": "Sweet Water",
    "version": (1, 0, 0),
    "blender": (4, 2, 0),
    "location": "View3D > Sidebar > Sweet Water",
    "description": "Entities, flags, validation and export & play for Sweet Water levels",
    "category": "Game Engine",
}

PROP_PREFIX = "sw_"
GUIDES_HANDLE: list[Any] = []  # the viewport draw handler, while registered


# ---------------------------------------------------------------- frames and extras


def game_position(matrix_world: Any) -> tuple[float, float, float]:
    """An object's world position in the game's frame (glTF's: Blender x, z, -y)."""
    t = matrix_world.translation
    return (float(t.x), float(t.z), float(-t.y))


def object_extras(obj: Any) -> dict[str, Any]:
    """The object's custom properties as the glTF exporter writes them (its extras)."""
    out: dict[str, Any] = {}
    for key in obj.keys():
        if key.startswith("_") or key == "cycles":
            continue
        value = obj[key]
        if hasattr(value, "to_dict"):
            value = value.to_dict()
        elif hasattr(value, "to_list"):
            value = value.to_list()
        out[key] = value
    return out


def inherited_flag(obj: Any, name: str) -> bool:
    """A geometry flag as the compiler resolves it: the nearest ancestor that sets it."""
    while obj is not None:
        if name in obj.keys():
            return bool(obj[name])
        obj = obj.parent
    return True


def owning_entity(obj: Any) -> Any:
    """The entity an object belongs to (itself or an ancestor), or None."""
    while obj is not None:
        if "entity" in obj.keys():
            return obj
        obj = obj.parent
    return None


def crosses_play_plane(obj: Any, tolerance: float = 1e-4) -> bool:
    """Whether a mesh object's world box spans Blender's Y = 0 (the game's z = 0)."""
    ys = [(obj.matrix_world @ _vector(corner)).y for corner in obj.bound_box]
    return min(ys) <= tolerance and max(ys) >= -tolerance


def _vector(values: Any) -> Any:
    from mathutils import Vector

    return Vector(values)


# ---------------------------------------------------------------- validation


def level_problems(scene: Any) -> list[tuple[str | None, str]]:
    """Every problem the compiler's checks would find, as (object name, message)."""
    problems: list[tuple[str | None, str]] = []
    entities = []
    crosses = False
    for obj in sorted(scene.objects, key=lambda o: o.name):
        extras = object_extras(obj)
        entity, found = schema.entity_from_extras(extras)
        problems += [(obj.name, message) for message in found]
        if entity is not None:
            entities.append((obj.name, entity["type"], entity["properties"], game_position(obj.matrix_world)))
        if (
            obj.type == "MESH"
            and owning_entity(obj) is None
            and inherited_flag(obj, "collision")
            and crosses_play_plane(obj)
        ):
            crosses = True
    problems += schema.level_problems(entities, crosses)
    return problems


# ---------------------------------------------------------------- typed fields over custom properties


def _field_prop(entity_type: str, f: Any) -> Any:
    """An RNA property that reads and writes the custom property ``f.name``."""
    key = f.name

    def get_value(self: Any) -> Any:
        value = self.get(key, f.default)
        if f.kind == "choice":
            return f.choices.index(value) if value in f.choices else 0
        if f.kind == "text":
            return value if isinstance(value, str) else ""
        if value is None or isinstance(value, (str, bool)):
            return 0 if f.kind == "count" else 0.0
        return int(value) if f.kind == "count" else float(value)

    def set_value(self: Any, value: Any) -> None:
        if f.kind == "choice":
            value = f.choices[value]
        elif f.kind != "text":  # RNA leaves the range to a setter: keep to the schema's
            value = max(f.minimum, value)
            if f.maximum is not None:
                value = min(f.maximum, value)
            if isinstance(value, float):
                value = round(value, 5)  # RNA floats are single precision: store 2.6, not 2.5999999
        self[key] = value

    common = {"name": key.replace("_", " ").title(), "description": f.help, "get": get_value, "set": set_value}
    if f.kind == "choice":
        items = [(c, c.replace("_", " ").title(), f"{key} = {c}") for c in f.choices]
        return EnumProperty(items=items, **common)
    if f.kind == "text":
        return StringProperty(**common)
    hard_max = f.maximum if f.maximum is not None else 1e6
    soft_max = f.soft_max if f.soft_max is not None else hard_max
    if f.kind == "count":
        return IntProperty(min=int(f.minimum), max=int(hard_max), soft_max=int(soft_max), **common)
    unit = "LENGTH" if f.unit == "metres" else "NONE"
    return FloatProperty(min=f.minimum, max=hard_max, soft_max=soft_max, unit=unit, precision=2, **common)


def _flag_prop(flag: Any) -> Any:
    key = flag.name

    def get_flag(self: Any) -> bool:
        if key == "shadow" and key not in self.keys():
            return bool(self.type == "LIGHT" and self.data.type == "SUN")
        return bool(self.get(key, True))

    def set_flag(self: Any, value: bool) -> None:
        if key == "shadow":
            self[key] = bool(value)
            if self.type == "LIGHT":
                self.data.use_shadow = bool(value)
        elif value:
            if key in self.keys():
                del self[key]  # the default: leave no extras behind
        else:
            self[key] = False

    return BoolProperty(name=key.title(), description=flag.help.replace("`", ""), get=get_flag, set=set_flag)


def field_prop_name(entity_type: str, field_name: str) -> str:
    return f"{PROP_PREFIX}{entity_type}_{field_name}"


def _object_props() -> dict[str, Any]:
    props = {}
    for spec in schema.ENTITY_LIST:
        for f in spec.fields:
            props[field_prop_name(spec.name, f.name)] = _field_prop(spec.name, f)
    for flag in schema.FLAGS:
        props[f"{PROP_PREFIX}{flag.name}"] = _flag_prop(flag)
    return props


# ---------------------------------------------------------------- scene settings


def _select_problem(self: Any, context: Any) -> None:
    """Clicking a problem selects its object (and makes it active)."""
    if not 0 <= self.problem_index < len(self.problems):
        return
    name = self.problems[self.problem_index].object_name
    obj = context.scene.objects.get(name) if name else None
    if obj is None:
        return
    for other in context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj


class SWEETWATER_PG_problem(bpy.types.PropertyGroup):
    __annotations__ = {}  # Blender's properties (pyflakes misreads string arguments in annotations)
    __annotations__["object_name"] = StringProperty(name="Object")
    __annotations__["message"] = StringProperty(name="Problem")


class SWEETWATER_PG_settings(bpy.types.PropertyGroup):
    __annotations__ = {}  # Blender's properties (pyflakes misreads string arguments in annotations)
    __annotations__["project_root"] = StringProperty(
        name="Project",
        description="The Sweet Water checkout (holds assets_src/); empty: found from this .blend's folder",
        subtype="DIR_PATH",
    )
    __annotations__["level_name"] = StringProperty(
        name="Level", description="assets_src/levels/<name>/ (empty: this .blend's name)", default=""
    )
    __annotations__["python"] = StringProperty(
        name="Python",
        description="The project's Python (empty: <project>/.venv/bin/python, else python3)",
        subtype="FILE_PATH",
    )
    __annotations__["play_after_export"] = BoolProperty(
        name="Play", description="Start the game at this level after the build"
    )
    __annotations__["show_guides"] = BoolProperty(name="Show Patrols and Travel", default=True)
    __annotations__["problems"] = CollectionProperty(type=SWEETWATER_PG_problem)
    __annotations__["problem_index"] = IntProperty(default=-1, update=_select_problem)
    __annotations__["validated"] = BoolProperty(default=False)
    __annotations__["build_log"] = StringProperty(name="Build output")


# ---------------------------------------------------------------- project paths and the compiler


def project_root(context: Any) -> Path | None:
    settings = context.scene.sweetwater
    if settings.project_root:
        return Path(bpy.path.abspath(settings.project_root)).resolve()
    if bpy.data.filepath:
        for folder in Path(bpy.data.filepath).resolve().parents:
            if (folder / "assets_src").is_dir():
                return folder
    return None


def level_name(context: Any) -> str:
    name = context.scene.sweetwater.level_name.strip()
    if not name and bpy.data.filepath:
        name = Path(bpy.data.filepath).stem
    return name


def project_python(root: Path, context: Any) -> str:
    chosen = context.scene.sweetwater.python
    if chosen:
        return bpy.path.abspath(chosen)
    venv = root / ".venv" / "bin" / "python"
    return str(venv) if venv.exists() else "python3"


def build_command(root: Path, context: Any) -> list[str]:
    python = project_python(root, context)
    return [python, "-m", "tools.asset_compiler.cli", "build", "assets_src", "-o", "build/assets"]


def play_command(root: Path, context: Any, name: str) -> list[str]:
    python = project_python(root, context)
    return [python, "-m", "game.app.cli", "--assets", "build/assets", "--level", name]


def _set_problems(settings: Any, problems: list[tuple[str | None, str]]) -> None:
    settings.problems.clear()
    for name, message in problems:
        item = settings.problems.add()
        item.object_name = name or ""
        item.message = schema.problem_line(name, message)
    settings.problem_index = -1
    settings.validated = True


# ---------------------------------------------------------------- operators


class SWEETWATER_OT_mark_entity(bpy.types.Operator):
    """Make the selected objects entities of this type (an Empty at the 3D cursor if none is selected)"""

    __annotations__ = {}  # Blender reads operator properties here

    bl_idname = "sweetwater.mark_entity"
    bl_label = "Mark as Entity"
    bl_options = {"REGISTER", "UNDO"}

    __annotations__["entity_type"] = EnumProperty(
        name="Type", items=[(e.name, e.label or e.name, e.help.replace("`", "")) for e in schema.ENTITY_LIST]
    )

    def execute(self, context: Any) -> set[str]:
        targets = list(context.selected_objects)
        if not targets:
            cursor = context.scene.cursor.location
            bpy.ops.object.empty_add(type="SINGLE_ARROW", location=(cursor.x, 0.0, cursor.z))
            empty = context.active_object
            empty.name = self.entity_type.replace("_", " ").title().replace(" ", "")
            empty.empty_display_size = 0.5
            targets = [empty]
        spec = schema.ENTITIES[self.entity_type]
        for obj in targets:
            mark_entity(obj, spec)
        self.report({"INFO"}, f"{len(targets)} object(s) marked as {self.entity_type}")
        return {"FINISHED"}


def mark_entity(obj: Any, spec: Any) -> None:
    """Set ``entity`` and the type's defaults; drop properties no type of ours knows here."""
    known = {f.name for f in spec.fields} | set(schema.FLAG_NAMES) | {"entity"}
    stale = [k for k in obj.keys() if not k.startswith("_") and k not in known and _is_entity_key(k)]
    for key in stale:
        del obj[key]
    obj["entity"] = spec.name
    for name, value in spec.defaults().items():
        if name not in obj.keys() or spec.field(name).check(obj[name]) is not None:
            obj[name] = value
    for f in spec.fields:
        if f.required and f.name not in obj.keys():
            obj[f.name] = f.choices[0] if f.kind == "choice" else (1.0 if f.kind != "text" else "")
        ui_data = _ui_data(obj, f)
        if ui_data is not None:
            ui_data.update(description=f.help)


def _is_entity_key(key: str) -> bool:
    return any(e.field(key) for e in schema.ENTITY_LIST)


def _ui_data(obj: Any, f: Any) -> Any:
    try:
        return obj.id_properties_ui(f.name)
    except TypeError:
        return None


class SWEETWATER_OT_clear_entity(bpy.types.Operator):
    """Make the selected objects plain geometry again (removes entity and its properties)"""

    bl_idname = "sweetwater.clear_entity"
    bl_label = "Clear Entity"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context: Any) -> set[str]:
        for obj in context.selected_objects:
            for key in [k for k in obj.keys() if k == "entity" or _is_entity_key(k)]:
                del obj[key]
        return {"FINISHED"}


class SWEETWATER_OT_snap_to_plane(bpy.types.Operator):
    """Move the selected objects onto the play plane (Blender's Y = 0, the game's z = 0)"""

    bl_idname = "sweetwater.snap_to_plane"
    bl_label = "Snap to Play Plane"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context: Any) -> set[str]:
        for obj in context.selected_objects:
            world = obj.matrix_world.copy()
            world.translation.y = 0.0
            obj.matrix_world = world
        return {"FINISHED"}


class SWEETWATER_OT_gameplay_camera(bpy.types.Operator):
    """Add (or move) the camera "GameplayCamera" where the game's follow camera looks at the player start"""

    bl_idname = "sweetwater.gameplay_camera"
    bl_label = "Gameplay Camera"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context: Any) -> set[str]:
        scene = context.scene
        start = next((o for o in scene.objects if o.get("entity") == "player_start"), None)
        x, z = (start.matrix_world.translation.x, start.matrix_world.translation.z) if start else (0.0, 0.0)
        cam = scene.objects.get("GameplayCamera")
        if cam is None or cam.type != "CAMERA":
            data = bpy.data.cameras.new("GameplayCamera")
            cam = bpy.data.objects.new("GameplayCamera", data)
            scene.collection.objects.link(cam)
        place_gameplay_camera(cam, x, z)
        scene.camera = cam
        return {"FINISHED"}


def place_gameplay_camera(cam: Any, x: float, z: float) -> None:
    """The game's framing (schema.GAMEPLAY_CAMERA): eye in front of the play plane, a slight look down."""
    import math

    from mathutils import Matrix, Vector

    view = schema.GAMEPLAY_CAMERA
    aim = Vector((x, 0.0, z + view["aim"]))
    eye = Vector((x, -view["distance"], z + view["aim"] + view["height"]))
    forward = (aim - eye).normalized()
    rotation = forward.to_track_quat("-Z", "Y")
    cam.matrix_world = Matrix.Translation(eye) @ rotation.to_matrix().to_4x4()
    cam.data.type = "PERSP"
    cam.data.sensor_fit = "VERTICAL"
    cam.data.angle_y = math.radians(view["fov_y"])
    cam.data.clip_start, cam.data.clip_end = view["near"], view["far"]
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = 1280, 720


class SWEETWATER_OT_validate(bpy.types.Operator):
    """Run the compiler's level checks; click a problem to select its object"""

    bl_idname = "sweetwater.validate"
    bl_label = "Validate Level"

    def execute(self, context: Any) -> set[str]:
        problems = level_problems(context.scene)
        _set_problems(context.scene.sweetwater, problems)
        if problems:
            self.report({"WARNING"}, f"{len(problems)} problem(s): {schema.problem_line(*problems[0])}")
        else:
            self.report({"INFO"}, "the level meets every rule")
        return {"FINISHED"}


class SWEETWATER_OT_select_problem(bpy.types.Operator):
    """Select the object this problem is about"""

    __annotations__ = {}  # Blender reads operator properties here

    bl_idname = "sweetwater.select_problem"
    bl_label = "Select"

    __annotations__["index"] = IntProperty()

    def execute(self, context: Any) -> set[str]:
        context.scene.sweetwater.problem_index = self.index
        return {"FINISHED"}


class SWEETWATER_OT_export_level(bpy.types.Operator):
    """Export the level into assets_src/levels/<name>/, bake it with the compiler, and optionally play it"""

    __annotations__ = {}  # Blender reads operator properties here

    bl_idname = "sweetwater.export_level"
    bl_label = "Export & Bake"

    __annotations__["play"] = BoolProperty(name="Play", description="Start the game at this level afterwards")

    def execute(self, context: Any) -> set[str]:
        settings = context.scene.sweetwater
        root, name = project_root(context), level_name(context)
        if root is None or not (root / "assets_src").is_dir():
            self.report({"ERROR"}, "set the Sweet Water project folder (the one with assets_src/)")
            return {"CANCELLED"}
        if not name or not name.replace("_", "").isalnum():
            self.report({"ERROR"}, f"level name {name!r}: use letters, digits and _")
            return {"CANCELLED"}
        try:
            source = export_level(root, name)
        except (OSError, RuntimeError) as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        result = subprocess.run(build_command(root, context), cwd=root, capture_output=True, text=True, check=False)
        settings.build_log = (result.stdout + result.stderr).strip()
        errors = [line for line in settings.build_log.splitlines() if line.strip() and "warning:" not in line]
        if result.returncode != 0:
            failing = [line for line in errors if not line.endswith(" s") or " failed in " not in line]
            _set_problems(settings, [(None, line) for line in failing] or [(None, settings.build_log)])
            self.report({"ERROR"}, failing[0] if failing else "the build failed")
            return {"CANCELLED"}
        _set_problems(settings, [])
        self.report({"INFO"}, f"{source.relative_to(root)} baked to build/assets/levels/{name}.swpak")
        if self.play or settings.play_after_export:
            command = play_command(root, context, name)
            subprocess.Popen(command, cwd=root)  # the game runs beside Blender
            self.report({"INFO"}, "started: " + shlex.join(command))
        return {"FINISHED"}


def export_level(root: Path, name: str) -> Path:
    """Write the level's source into assets_src/levels/<name>/: this .blend itself when
    it lives there, else a glTF export. Returns the source file."""
    from .export import export_level_gltf

    folder = root / "assets_src" / "levels" / name
    blend = folder / f"{name}.blend"
    if bpy.data.filepath and Path(bpy.data.filepath).resolve() == blend.resolve():
        bpy.ops.wm.save_mainfile()
        return blend
    if blend.exists():
        raise RuntimeError(f"{blend} is the level's source: open it, or pick another level name")
    gltf = folder / f"{name}.gltf"
    export_level_gltf(str(gltf))
    return gltf


# ---------------------------------------------------------------- viewport guides


def guide_segments(scene: Any) -> list[tuple[tuple[float, float, float], tuple[float, float, float], str]]:
    """(start, end, what) in Blender's world frame: each guard's patrol span along x and
    each elevator's travel up z, from where it stands."""
    out = []
    for obj in scene.objects:
        kind = obj.get("entity")
        t = obj.matrix_world.translation
        if kind == "guard":
            patrol = obj.get("patrol", schema.ENTITIES["guard"].field("patrol").default)
            if isinstance(patrol, (int, float)):
                out.append(((t.x - patrol, t.y, t.z + 0.05), (t.x + patrol, t.y, t.z + 0.05), "patrol"))
        elif kind == "elevator":
            travel = obj.get("travel")
            if isinstance(travel, (int, float)):
                out.append(((t.x, t.y, t.z), (t.x, t.y, t.z + travel), "travel"))
    return out


GUIDE_COLOURS = {"patrol": (1.0, 0.35, 0.2, 1.0), "travel": (0.3, 0.8, 1.0, 1.0)}


def draw_guides() -> None:
    """The POST_VIEW draw handler: patrol spans and elevator travel as lines with end ticks."""
    context = bpy.context
    if context.scene is None or not context.scene.sweetwater.show_guides:
        return
    import gpu
    from gpu_extras.batch import batch_for_shader

    segments = guide_segments(context.scene)
    if not segments:
        return
    shader = gpu.shader.from_builtin("UNIFORM_COLOR")
    gpu.state.line_width_set(3.0)
    gpu.state.depth_test_set("NONE")
    for what, colour in GUIDE_COLOURS.items():
        coords = []
        for a, b, kind in segments:
            if kind != what:
                continue
            coords += [a, b]
            for end in (a, b):  # ticks across the line at both ends
                if kind == "patrol":
                    coords += [(end[0], end[1], end[2] - 0.3), (end[0], end[1], end[2] + 0.3)]
                else:
                    coords += [(end[0] - 0.3, end[1], end[2]), (end[0] + 0.3, end[1], end[2])]
        if coords:
            batch = batch_for_shader(shader, "LINES", {"pos": coords})
            shader.uniform_float("color", colour)
            batch.draw(shader)
    gpu.state.line_width_set(1.0)


# ---------------------------------------------------------------- the panel


class SWEETWATER_UL_problems(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index=0):  # noqa: ANN001
        layout.label(text=item.message, icon="ERROR")


class SWEETWATER_PT_object(bpy.types.Panel):
    bl_label = "Object"
    bl_idname = "SWEETWATER_PT_object"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Sweet Water"

    def draw(self, context: Any) -> None:
        layout = self.layout
        obj = context.active_object
        col = layout.column(align=True)
        col.label(text="Mark as entity:")
        grid = col.grid_flow(columns=2, align=True)
        for spec in schema.ENTITY_LIST:
            grid.operator(SWEETWATER_OT_mark_entity.bl_idname, text=spec.label).entity_type = spec.name
        if obj is None:
            layout.label(text="Select an object")
            return
        kind = obj.get("entity")
        box = layout.box()
        if isinstance(kind, str) and kind in schema.ENTITIES:
            spec = schema.ENTITIES[kind]
            box.label(text=f"{obj.name}: {spec.label}", icon="EMPTY_ARROWS")
            box.label(text=spec.help.replace("`", ""))
            for f in spec.fields:
                box.prop(obj, field_prop_name(kind, f.name))
            row = box.row(align=True)
            row.operator(SWEETWATER_OT_snap_to_plane.bl_idname, icon="SNAP_ON")
            row.operator(SWEETWATER_OT_clear_entity.bl_idname, icon="X")
        elif kind is not None:
            box.label(text=f"entity = {kind!r} is not a known type", icon="ERROR")
            box.operator(SWEETWATER_OT_clear_entity.bl_idname, icon="X")
        else:
            box.label(text=f"{obj.name}: geometry" if obj.type == "MESH" else obj.name)
        flags = layout.box()
        if obj.type == "LIGHT":
            flags.prop(obj, f"{PROP_PREFIX}shadow")
        else:
            row = flags.row()
            row.prop(obj, f"{PROP_PREFIX}collision")
            row.prop(obj, f"{PROP_PREFIX}visible")


class SWEETWATER_PT_level(bpy.types.Panel):
    bl_label = "Level"
    bl_idname = "SWEETWATER_PT_level"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Sweet Water"

    def draw(self, context: Any) -> None:
        layout = self.layout
        settings = context.scene.sweetwater
        layout.prop(settings, "show_guides")
        layout.operator(SWEETWATER_OT_gameplay_camera.bl_idname, icon="CAMERA_DATA")
        layout.operator(SWEETWATER_OT_validate.bl_idname, icon="CHECKMARK")
        if settings.validated and not settings.problems:
            layout.label(text="No problems", icon="CHECKMARK")
        if settings.problems:
            layout.template_list("SWEETWATER_UL_problems", "", settings, "problems", settings, "problem_index", rows=4)
        box = layout.box()
        box.prop(settings, "project_root")
        box.prop(settings, "level_name")
        box.prop(settings, "python")
        row = box.row(align=True)
        row.operator(SWEETWATER_OT_export_level.bl_idname, icon="EXPORT").play = False
        row.operator(SWEETWATER_OT_export_level.bl_idname, text="Export & Play", icon="PLAY").play = True


CLASSES = (
    SWEETWATER_PG_problem,
    SWEETWATER_PG_settings,
    SWEETWATER_OT_mark_entity,
    SWEETWATER_OT_clear_entity,
    SWEETWATER_OT_snap_to_plane,
    SWEETWATER_OT_gameplay_camera,
    SWEETWATER_OT_validate,
    SWEETWATER_OT_select_problem,
    SWEETWATER_OT_export_level,
    SWEETWATER_UL_problems,
    SWEETWATER_PT_level,
    SWEETWATER_PT_object,
)


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.sweetwater = PointerProperty(type=SWEETWATER_PG_settings)
    for name, prop in _object_props().items():
        setattr(bpy.types.Object, name, prop)
    GUIDES_HANDLE.append(bpy.types.SpaceView3D.draw_handler_add(draw_guides, (), "WINDOW", "POST_VIEW"))


def unregister() -> None:
    while GUIDES_HANDLE:
        bpy.types.SpaceView3D.draw_handler_remove(GUIDES_HANDLE.pop(), "WINDOW")
    for name in _object_props():
        if hasattr(bpy.types.Object, name):
            delattr(bpy.types.Object, name)
    del bpy.types.Scene.sweetwater
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
