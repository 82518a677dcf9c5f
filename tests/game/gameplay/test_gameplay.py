"""Gameplay on the real levels, with scripted input: exit, guards, keys, pickups, lifts."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from game.anim.model import load_model
from game.assets.level import load_level
from game.engine.events import PlayerInput
from game.gameplay.bot import Bot
from game.gameplay.entities import Guard
from game.gameplay.world import GameWorld


@pytest.fixture(scope="module")
def models(built_assets):
    return {n: load_model(built_assets / "models" / f"{n}.swpak") for n in ("soldier", "guard")}


def make_world(built_assets, models, name="cellblock", seed=1) -> GameWorld:
    return GameWorld(load_level(built_assets / "levels" / f"{name}.swpak"), models, seed=seed, level_name=name)


def run(world: GameWorld, inputs, seconds: float) -> None:
    for _ in range(int(seconds * 60)):
        world.step(inputs() if callable(inputs) else inputs)
        if world.state != "playing":
            break


@pytest.mark.parametrize("name", ["cellblock", "hangar"])
def test_bot_reaches_the_exit(built_assets, models, name):
    world = make_world(built_assets, models, name)
    bot = Bot(world)
    run(world, lambda: bot.next_input(1 / 60), 90)
    assert world.state == "complete", (world.player.position, bot.index)
    if name == "cellblock":
        assert world.next_level == "hangar"
        assert "red" in world.player.inventory.keys


def trace(world: GameWorld, steps: int) -> str:
    bot = Bot(world)
    digest = hashlib.sha256()
    for _ in range(steps):
        world.step(bot.next_input(1 / 60))
        for entity in world.entities:
            digest.update(np.asarray(entity.position, dtype=np.float64).tobytes())
        digest.update(np.float64(world.player.health).tobytes())
    return digest.hexdigest()


def test_same_seed_and_inputs_same_run(built_assets, models):
    a = trace(make_world(built_assets, models, seed=5), 900)
    b = trace(make_world(built_assets, models, seed=5), 900)
    assert a == b


def test_guard_that_sees_the_player_fires(built_assets, models):
    world = make_world(built_assets, models)
    guard = world.find("Guard_Corridor")
    gx, gy = guard.position
    guard.facing = -1
    world.player.body.teleport(gx - 6.0, gy + 0.02)
    world.find("Door_Cell").open()
    run(world, PlayerInput(), 3.0)
    assert guard.state in ("attack", "advance", "cover")
    assert guard.shots_fired > 0
    assert world.player.health < 100


def test_guard_does_not_see_through_walls(built_assets, models):
    world = make_world(built_assets, models)
    guard = world.find("Guard_Corridor")
    world.player.body.teleport(2.5, 0.02)  # inside the closed cell
    world.intro_done = True  # no event: the cell door stays shut
    run(world, PlayerInput(), 3.0)
    assert guard.shots_fired == 0 and guard.state == "patrol"


def test_keycard_opens_its_door(built_assets, models):
    world = make_world(built_assets, models)
    door = world.find("Door_Red")
    calm(world)
    dx, dy = door.base
    world.player.body.teleport(dx - 1.0, dy + 0.02)
    events = []
    world.listeners.append(lambda e: events.append(e.kind))
    run(world, PlayerInput(), 1.5)
    assert "locked" in events and not door.opening and not door.is_open
    card = world.find("Pickup_Keycard_Red")
    world.player.body.teleport(card.position[0], 0.02)
    run(world, PlayerInput(), 0.3)
    assert "red" in world.player.inventory.keys and not card.alive
    world.player.body.teleport(dx - 1.0, dy + 0.02)
    run(world, PlayerInput(), 2.0)
    assert door.is_open


def test_pickups_add_to_the_inventory(built_assets, models):
    world = make_world(built_assets, models)
    inv = world.player.inventory
    ammo = world.find("Pickup_Ammo_Corridor")
    rifle = world.find("Pickup_Rifle")
    world.player.body.teleport(ammo.position[0], 0.02)
    run(world, PlayerInput(), 0.2)
    assert not ammo.alive
    world.player.body.teleport(rifle.position[0], rifle.position[1] - 0.4)
    run(world, PlayerInput(), 0.3)
    assert "rifle" in inv.weapons and inv.current == "rifle"
    assert inv.weapons["rifle"].loaded == 30
    world.player.health = 50
    health = world.find("Pickup_Health_Cell")
    world.player.body.teleport(health.position[0], 0.02)
    run(world, PlayerInput(), 0.2)
    assert world.player.health == 90 and not health.alive


def test_elevator_carries_the_player(built_assets, models):
    world = make_world(built_assets, models)
    lift = world.find("Elevator_Shaft")
    x, y = lift.position
    world.player.body.teleport(x, lift.top + 0.02)
    start = world.player.position[1]
    run(world, PlayerInput(), 5.0)
    assert lift.trips >= 1 and lift.at_top
    assert world.player.position[1] > start + lift.travel - 0.3


def calm(world: GameWorld) -> None:
    """No guards: tests of movement and animation need no bullets flying."""
    for guard in world.of_kind(Guard):
        guard.health = 0
        guard.die()


def test_run_and_fire_mix_plays(built_assets, models):
    world = make_world(built_assets, models)
    calm(world)
    world.find("Door_Cell").open()
    run(world, PlayerInput(move=1.0), 1.2)
    player = world.player
    player.inventory.weapon.loaded = 12
    run(world, PlayerInput(move=1.0, fire=True, fire_pressed=True), 0.1)
    animator = player.animator
    assert animator.is_playing("run") and animator.is_playing("fire")
    fire = models["soldier"].clip("fire")
    mixed = animator.model_matrices()
    fire_inst = animator.instance("fire")
    animator.stop("fire", immediate=True)
    run_only = animator.model_matrices()
    legs = [models["soldier"].skeleton.index(n) for n in ("l_shin", "r_foot", "hips")]
    arms = [models["soldier"].skeleton.index(n) for n in ("r_hand", "weapon")]
    np.testing.assert_allclose(mixed[legs], run_only[legs], atol=1e-5)  # legs keep running
    assert np.abs(mixed[arms] - run_only[arms]).max() > 1e-3  # the arms fire
    assert not fire.prioritized[legs].any() and fire_inst is not None


def test_player_dies_respawns_then_game_over(built_assets, models):
    world = make_world(built_assets, models)
    player = world.player
    player.checkpoint = (3.0, 0.0)
    for _ in range(3):
        player.damage(1000.0, 0.0, None)
        run(world, PlayerInput(), 3.0)
    assert world.state == "game_over"


def test_crate_can_be_pushed(built_assets, models):
    world = make_world(built_assets, models)
    world.find("Door_Cell").open()
    crate = world.find("Crate_Corridor")
    calm(world)
    x0 = crate.position[0]
    world.player.body.teleport(x0 - 1.5, 0.02)
    run(world, PlayerInput(move=1.0), 1.0)
    assert crate.position[0] > x0 + 0.3
