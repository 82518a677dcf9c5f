"""The Blender add-on with real Blender (the bpy module): install, operators, validation,
export and bake, and the level played in the game headless. One bpy process runs every
Blender-side check (blender_session.py); these tests read what it saw."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from tools.asset_compiler.level import schema
from tools.blender_addon.build import build_zip

REPO = Path(__file__).resolve().parents[3]
HERE = Path(__file__).resolve().parent


def test_zip_bundles_the_schema_byte_for_byte(tmp_path: Path) -> None:
    path = build_zip(tmp_path)
    with zipfile.ZipFile(path) as archive:
        names = sorted(archive.namelist())
        bundled = archive.read("sweetwater_level/schema.py")
    assert names == [
        f"sweetwater_level/{n}" for n in ("__init__.py", "blender_manifest.toml", "export.py", "schema.py")
    ]
    assert bundled == (REPO / "tools" / "asset_compiler" / "level" / "schema.py").read_bytes()
    assert build_zip(tmp_path / "again").read_bytes() == path.read_bytes()  # deterministic


@pytest.fixture(scope="module")
def session(tmp_path_factory) -> dict:
    """Run blender_session.py once in a headless bpy process (about 15-30 s)."""
    if importlib.util.find_spec("bpy") is None:  # never imported here: bpy runs in its own process
        pytest.skip("Blender's bpy module is not installed (the 'blender' extra)")
    tmp = tmp_path_factory.mktemp("blender")
    root = tmp / "project"
    (root / "assets_src" / "levels").mkdir(parents=True)
    (root / "assets_src" / "textures").symlink_to(REPO / "assets_src" / "textures")
    addon_zip = build_zip(tmp / "zip")
    results = tmp / "results.json"
    env = dict(os.environ)
    env["BLENDER_USER_RESOURCES"] = str(tmp / "blender_user")  # keep the real user's Blender untouched
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), *filter(None, [env.get("PYTHONPATH")])])
    proc = subprocess.run(
        [sys.executable, str(HERE / "blender_session.py"), str(addon_zip), str(root), str(results)],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert results.is_file(), proc.stdout[-3000:] + proc.stderr[-3000:]
    data = json.loads(results.read_text())
    data["root"] = str(root)
    return data


def _ok(session: dict, name: str) -> dict:
    result = session[name]
    assert "error" not in result, result.get("error")
    return result


def test_installs_as_extension_and_as_legacy_addon(session) -> None:
    info = _ok(session, "install")
    assert info["extension_enabled"] and info["legacy_enabled"] and info["re_enabled"]
    assert info["bundled_schema"], "the installed add-on must use the zip's schema copy"
    assert {"mark_entity", "validate", "export_level", "gameplay_camera", "snap_to_plane"} <= set(info["operators"])
    assert info["panels"] == ["SWEETWATER_PT_level", "SWEETWATER_PT_object"]
    assert info["draw_handlers"] == 1 and info["legacy_bl_info"] == [4, 2, 0]


def test_operators_write_the_extras_the_compiler_reads(session) -> None:
    built = _ok(session, "build")
    assert built["floor_extras"] == {}
    assert built["deco_extras"] == {"collision": False}
    assert built["start_extras"] == {"entity": "player_start", "facing": "right"}
    assert built["guard_extras"] == {"entity": "guard", "patrol": 3.0, "facing": "right", "weapon": "rifle"}
    assert built["key_extras"] == {"entity": "pickup", "item": "keycard_red", "amount": 1}
    assert built["ammo_amount"] == 999  # the field's range, from the schema's maximum
    assert built["door_extras"] == {"entity": "door", "key": "red", "open_height": 2.5}
    assert built["lift_extras"]["travel"] == 4.0
    assert built["sun_extras"] == {"shadow": True} and built["sun_use_shadow"] is True
    assert built["valid"] == []


def test_viewport_guides_and_gameplay_camera(session) -> None:
    built = _ok(session, "build")
    guides = sorted(built["guides"], key=lambda g: g[2])
    (patrol_a, patrol_b, _), (lift_a, lift_b, _) = guides
    assert patrol_a[0] == pytest.approx(5.0) and patrol_b[0] == pytest.approx(11.0)  # Guard at x 8, patrol 3
    assert lift_b[2] - lift_a[2] == pytest.approx(4.0)  # the elevator's travel, up Blender's Z
    camera = built["camera"]
    view = schema.GAMEPLAY_CAMERA
    assert camera["active"] and camera["location"] == pytest.approx(
        [0.0, -view["distance"], view["aim"] + view["height"]]
    )
    assert camera["angle_y"] == pytest.approx(view["fov_y"] * 3.141592653589793 / 180, abs=1e-5)


RULE_MESSAGES = {
    "no_start": "no player_start: a level needs exactly one (Sweet Water panel: Player Start)",
    "two_starts": "node PlayerStart2: a second player_start (the first is PlayerStart); a level needs exactly one",
    "key_nobody_gives": "node Door: door key 'red': no pickup gives keycard_red, so it never opens",
    "off_plane": "node Guard: off the play plane by -0.75 m (entities stand at the game's z = 0, Blender's Y = 0)",
    "unknown_property": "node Guard: guard has no property 'patroll' (allowed: patrol, facing, weapon)",
    "nothing_at_z0": "no collision geometry crosses the play plane z = 0 (Blender's Y = 0): nothing to stand on",
}


@pytest.mark.parametrize("rule", sorted(RULE_MESSAGES))
def test_validate_lists_each_rule_with_the_compilers_text(session, rule: str) -> None:
    assert _ok(session, "validation")[rule] == [RULE_MESSAGES[rule]]


def test_clicking_a_problem_selects_its_object_and_fixes_clear_the_list(session) -> None:
    checks = _ok(session, "validation")
    assert checks["selected_after_click"] == ["Guard"] and checks["active_after_click"] == "Guard"
    assert checks["snapped_y"] == 0.0 and checks["fixed"] == []


def test_export_bakes_and_the_panel_shows_the_command_lines_error(session) -> None:
    export = _ok(session, "export")
    root = Path(session["root"])
    gltf = root / "assets_src" / "levels" / "designed" / "designed.gltf"
    assert export["bad_result"] == ["CANCELLED"]
    assert export["bad_problems"][0] == (
        f"{gltf.relative_to(root)}: node Guard: guard has no property 'patroll' (allowed: patrol, facing, weapon)"
    )
    assert export["result"] == ["FINISHED"], export["log"]
    assert export["problems"] == []
    assert (root / "build" / "assets" / "levels" / "designed.swpak").is_file()
    assert export["play_command"][-4:] == ["--assets", "build/assets", "--level", "designed"]
    assert export["blend_result"] == ["FINISHED"] and export["blend_folder"] == ["from_blend.blend"]


def test_the_designed_level_loads_and_plays_headless(session, built_assets) -> None:
    """Both sources (the exported glTF and the saved .blend) bake to the same level, and
    the game runs it: the player stands on the floor."""
    from game.anim.model import load_model
    from game.engine.events import PlayerInput
    from game.gameplay.level import load_level
    from game.gameplay.world import GameWorld
    from tools.asset_compiler.build import build

    _ok(session, "export")
    root = Path(session["root"])
    out = root / "build" / "assets"
    levels = {name: load_level(out / "levels" / f"{name}.swpak") for name in ("designed", "from_blend")}
    a, b = levels["designed"].meta, levels["from_blend"].meta
    assert a["entities"] == b["entities"] and a["collision"] == b["collision"] and b["source"] == "from_blend.blend"
    assert {e["name"]: e["type"] for e in a["entities"]}["Lift"] == "elevator"
    assert a["materials"][0]["base_color_texture"] == "textures/concrete.swpak"
    report = build(root / "assets_src", out, jobs=1)  # cached by content: the .blend is not exported again
    status = {r.job.output: r.status for r in report.results}
    assert report.ok and status["levels/from_blend.swpak"] == "up-to-date"
    models = {n: load_model(built_assets / "models" / f"{n}.swpak") for n in ("soldier", "guard")}
    world = GameWorld(levels["from_blend"], models, seed=1, level_name="from_blend")
    for _ in range(120):
        world.step(PlayerInput())
    assert world.state == "playing"
    assert world.player.position[1] == pytest.approx(0.0, abs=0.05)  # on the floor's top, y = 0
    assert world.player.position[0] == pytest.approx(0.0, abs=0.5)
