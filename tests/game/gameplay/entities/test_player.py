"""The player on hand-built worlds: moving and facing, jumps and landings, weapons, hits, death."""

from __future__ import annotations

import pytest

from game.engine.events import PlayerInput
from game.gameplay.entities import Projectile
from game.gameplay.entities.player import LIVES, RESPAWN_DELAY
from game.gameplay.inventory import WEAPONS
from game.physics.character import MoveTuning
from tests.game.gameplay.entities.helpers import kinds, make_world, put_player, record, run, wall

TUNING = MoveTuning()
FIRE = PlayerInput(fire=True, fire_pressed=True)
HOLD_FIRE = PlayerInput(fire=True)


def bullets(world) -> list[Projectile]:
    return world.of_kind(Projectile)


def test_the_player_faces_where_it_runs_and_walks_backward_while_aiming_behind() -> None:
    world = make_world()
    player = world.player
    run(world, PlayerInput(move=1.0), seconds=0.5)
    assert player.facing == 1 and player.body.velocity[0] == pytest.approx(TUNING.run_speed)
    run(world, PlayerInput(move=-1.0), seconds=0.5)
    assert player.facing == -1 and player.body.velocity[0] == pytest.approx(-TUNING.run_speed)
    run(world, PlayerInput(move=1.0, aim=-1), seconds=0.5)
    assert player.facing == -1 and player.body.velocity[0] == pytest.approx(TUNING.backward_speed)


def test_a_spawned_player_takes_the_facing_of_player_start() -> None:
    world = make_world(player=None)
    player = world.spawn_player(0.0, 0.0, {"facing": "left"})
    assert player.facing == -1 and player.lives == LIVES
    assert player.inventory.order == ["pistol"]


def test_a_jump_and_a_hard_landing_are_events() -> None:
    world = make_world()
    events = record(world)
    run(world, PlayerInput(jump=True, jump_held=True), steps=1)
    run(world, PlayerInput(jump_held=True), seconds=1.5)
    assert kinds(events).count("jump") == 1
    lands = [e for e in events if e.kind == "land"]
    assert len(lands) == 1 and lands[0].data["speed"] == pytest.approx(TUNING.jump_speed, rel=0.1)


def test_a_small_step_down_is_not_a_hard_landing() -> None:
    world = make_world(wall(-3.0, 3.0, height=0.2))
    events = record(world)
    put_player(world, 2.5, 0.2)
    run(world, PlayerInput(move=1.0), seconds=1.0)
    assert world.player.position[1] < 0.05 and "land" not in kinds(events)


def test_the_pistol_fires_once_per_press_and_no_faster_than_its_interval() -> None:
    world = make_world()
    inv = world.player.inventory
    pistol = WEAPONS["pistol"]
    run(world, FIRE, steps=1)
    assert world.player.shots_fired == 1 and inv.weapon.loaded == pistol.magazine - 1
    (bullet,) = bullets(world)
    assert bullet.team == "player" and bullet.owner is world.player and bullet.damage_amount == pistol.damage
    assert bullet.velocity[0] > 0.99 * pistol.bullet_speed
    run(world, HOLD_FIRE, seconds=1.0)  # held: the pistol is not automatic
    assert world.player.shots_fired == 1
    run(world, FIRE, steps=1)
    run(world, FIRE, steps=1)  # pressed again too soon
    assert world.player.shots_fired == 2


def test_the_rifle_fires_while_held() -> None:
    world = make_world()
    inv = world.player.inventory
    inv.add_weapon("rifle")
    rifle = WEAPONS["rifle"]
    run(world, HOLD_FIRE, seconds=1.0)
    expected = int(1.0 / rifle.fire_interval)
    assert expected - 1 <= world.player.shots_fired <= expected + 1
    assert inv.weapon.loaded == rifle.magazine - world.player.shots_fired


def test_an_empty_magazine_reloads_from_the_reserve() -> None:
    world = make_world()
    inv = world.player.inventory
    inv.add_weapon("rifle", reserve=40)
    rifle = WEAPONS["rifle"]
    inv.weapon.loaded = 0
    events = record(world)
    run(world, HOLD_FIRE, steps=1)
    assert "reload" in kinds(events) and world.player.shots_fired == 0
    run(world, seconds=rifle.reload_time - 0.1)
    assert inv.weapon.loaded == 0
    run(world, seconds=0.2)
    assert (inv.weapon.loaded, inv.weapon.reserve) == (rifle.magazine, 40 - rifle.magazine)


def test_the_pistol_never_runs_dry_but_an_empty_rifle_clicks() -> None:
    world = make_world()
    inv = world.player.inventory
    inv.weapon.loaded = 0
    run(world, PlayerInput(reload=True), steps=1)
    run(world, seconds=WEAPONS["pistol"].reload_time + 0.1)
    assert inv.weapon.loaded == WEAPONS["pistol"].magazine
    inv.add_weapon("rifle", reserve=0)
    inv.weapon.loaded = 0
    events = record(world)
    run(world, HOLD_FIRE, steps=1)
    assert kinds(events) == ["dry_fire"] and not bullets(world)


def test_switching_weapons_cycles_through_the_carried_ones() -> None:
    world = make_world()
    inv = world.player.inventory
    inv.add_weapon("rifle")
    run(world, PlayerInput(switch_weapon=True), steps=1)
    assert inv.current == "pistol"
    run(world, PlayerInput(switch_weapon=True), steps=1)
    assert inv.current == "rifle"


def test_a_hit_hurts_knocks_back_and_stuns() -> None:
    world = make_world()
    player = world.player
    events = record(world)
    player.damage(20.0, -1.0, None)  # hit from the right: knocked left
    assert player.health == 80.0 and player.stun > 0 and "hit" in kinds(events)
    run(world, PlayerInput(move=1.0), seconds=0.1)  # stunned: the input does nothing yet
    assert player.position[0] < 0.0
    run(world, PlayerInput(move=1.0), seconds=0.5)
    assert player.position[0] > 1.0


def test_falling_out_of_the_level_kills_and_the_player_respawns_at_the_checkpoint() -> None:
    world = make_world()
    player = world.player
    player.checkpoint = (5.0, 0.0)
    events = record(world)
    put_player(world, 0.0, world.kill_height - 1.0)
    run(world, steps=1)
    assert player.dead and "death" in kinds(events)
    run(world, seconds=RESPAWN_DELAY - 0.1)
    assert player.dead
    run(world, seconds=0.2)
    assert not player.dead and player.health == player.max_health and player.lives == LIVES - 1
    assert player.position[0] == pytest.approx(5.0) and "respawn" in kinds(events)


def test_the_last_life_lost_is_game_over() -> None:
    world = make_world()
    events = record(world)
    for _ in range(LIVES):
        world.player.damage(1000.0, 0.0, None)
        run(world, seconds=RESPAWN_DELAY + 0.1)
    assert world.state == "game_over" and kinds(events).count("game_over") == 1
