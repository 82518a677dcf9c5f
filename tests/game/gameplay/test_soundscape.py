"""The world's events reach the audio system as sounds (silent backend records them)."""

from __future__ import annotations

from game.anim.model import load_model
from game.assets.level import load_level
from game.gameplay.bot import Bot
from game.gameplay.soundscape import Soundscape
from game.gameplay.view import FollowCamera
from game.gameplay.world import GameWorld


def test_a_played_level_sounds_like_one(built_assets):
    from game.engine.audio import AudioSystem, SilentBackend, load_sound_dir

    backend = SilentBackend()
    audio = AudioSystem(backend, load_sound_dir(built_assets / "sounds"))
    models = {n: load_model(built_assets / "models" / f"{n}.swpak") for n in ("soldier", "guard")}
    world = GameWorld(load_level(built_assets / "levels" / "cellblock.swpak"), models, level_name="cellblock")
    scape = Soundscape(audio)
    scape.attach(world)
    bot, camera = Bot(world), FollowCamera()
    for _ in range(60 * 8):
        world.step(bot.next_input(1 / 60))
        camera.update(*world.player.position, 1 / 60)
        scape.step(1 / 60, camera)
    played = {record.name for record in backend.plays}
    assert scape.music_started
    assert {"pistol_shot", "explosion"} <= played
    assert any(name.startswith("footstep") for name in played)
    assert any(name in played for name in ("guard_shot", "hit_flesh", "impact_metal"))
