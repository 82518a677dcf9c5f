"""Bullets on hand-built worlds: they hit what they should, damage it, and never pass walls."""

from __future__ import annotations

import numpy as np
import pytest

from game.engine.events import PlayerInput
from game.gameplay.entities import Crate, Door, Guard, Projectile
from game.gameplay.entities.projectile import LIFETIME
from game.gameplay.inventory import WEAPONS
from game.gameplay.world import GameWorld
from tests.game.gameplay.entities.helpers import kinds, make_world, record, run, wall

FIRE = PlayerInput(fire=True, fire_pressed=True)


def guard(world: GameWorld, x: float, facing: str = "left") -> Guard:
    g = world.add(Guard(world, f"Guard_{x:g}", x, 0.0, {"patrol": 0.0, "facing": facing}))
    run(world, steps=1)
    return g


def shoot(world: GameWorld, owner, x: float, y: float, vx: float, team: str, damage: float = 10.0) -> Projectile:
    return world.add(Projectile(world, "bullet", x, y, vx, 0.0, damage, owner, team))


def test_a_player_bullet_hits_a_guard_for_the_weapons_damage_and_knocks_it_back() -> None:
    world = make_world()
    g = guard(world, 6.0, facing="right")  # looking away: it does not shoot first
    events = record(world)
    run(world, FIRE, steps=1)
    run(world, steps=10)
    assert g.health == pytest.approx(60.0 - WEAPONS["pistol"].damage)
    assert "impact_flesh" in kinds(events) and not world.of_kind(Projectile)
    impact = next(e for e in events if e.kind == "impact_flesh")
    assert impact.data["position"][0] == pytest.approx(6.0 - g.body.radius, abs=0.05)  # on the guard's front
    assert g.position[0] > 6.0  # pushed away from the shooter
    assert g.state == "alert"


def test_a_bullet_stops_at_a_wall_and_spares_whoever_is_behind_it() -> None:
    world = make_world(wall(3.0, 3.5))
    g = guard(world, 6.0, facing="right")
    events = record(world)
    run(world, FIRE, steps=1)
    run(world, steps=10)
    assert g.health == 60.0
    (impact,) = [e for e in events if e.kind == "impact"]
    assert impact.data["position"][0] == pytest.approx(3.0 - 0.02, abs=1e-6)
    assert impact.data["normal"] == pytest.approx((-1.0, 0.0))
    assert not world.of_kind(Projectile)


def test_a_fast_bullet_does_not_tunnel_through_a_thin_wall() -> None:
    world = make_world()
    world.physics.add_static_polylines([np.array([(3.0, 0.0), (3.0, 4.0)])], closed=False)
    g = guard(world, 6.0, facing="right")
    for offset in np.linspace(0.0, 1.0, 7):  # a rifle bullet moves 1 m a step: try every phase
        shoot(world, world.player, 1.0 + offset, 1.4, WEAPONS["rifle"].bullet_speed, "player")
        run(world, steps=10)
    assert g.health == 60.0


def test_guards_do_not_shoot_each_other_and_the_player_cannot_shoot_himself() -> None:
    world = make_world()
    shooter = guard(world, 8.0, facing="right")  # both look away from the player: no shots of their own
    between = guard(world, 4.0, facing="right")
    shoot(world, shooter, 7.3, 1.4, -30.0, "guards")
    run(world, steps=20)
    assert between.health == 60.0 and world.player.health == 90.0  # through the guard, into the player
    shoot(world, world.player, -2.0, 1.0, 30.0, "player")  # from behind, through the player
    run(world, steps=20)
    assert world.player.health == 90.0 and between.health == 50.0


def test_bullets_pass_over_the_dead() -> None:
    world = make_world()
    corpse = guard(world, 3.0)
    corpse.damage(1000.0, 0.0, None)
    living = guard(world, 6.0, facing="right")
    run(world, steps=30)  # the corpse settles
    run(world, FIRE, steps=1)
    run(world, steps=10)
    assert living.health < 60.0


def test_a_bullet_pushes_a_crate() -> None:
    world = make_world()
    box = world.add(Crate(world, "Crate", 3.0, 0.6, {"mass": 20.0}))
    run(world, steps=30)
    x = box.position[0]
    events = record(world)
    shoot(world, world.player, 1.0, 0.8, 45.0, "player", damage=25.0)
    run(world, steps=20)
    assert "impact" in kinds(events) and box.position[0] > x + 0.05


def test_a_bullet_into_the_open_is_gone_after_its_lifetime() -> None:
    world = make_world()
    bullet = shoot(world, world.player, 0.0, 30.0, 10.0, "player")
    t = LIFETIME - 0.1
    run(world, seconds=t)
    assert bullet.alive and bullet.position[0] == pytest.approx(10.0 * t, abs=0.2)
    assert 30.0 - bullet.position[1] == pytest.approx(0.05 * 25.0 * t * t / 2, rel=0.1)  # 5% of gravity
    run(world, seconds=0.2)
    assert not bullet.alive and not world.of_kind(Projectile)


def test_a_guard_right_in_front_of_the_muzzle_is_hit() -> None:
    world = make_world()
    g = guard(world, 0.65, facing="right")  # the capsules touch; the muzzle is inside the guard
    run(world, FIRE, steps=1)
    run(world, steps=5)
    assert g.health == pytest.approx(60.0 - WEAPONS["pistol"].damage)


def test_standing_against_a_locked_door_does_not_let_shots_through() -> None:
    """The muzzle is 0.62 m ahead of the body: pressed to a 0.4 m door it pokes out the other side."""
    world = make_world()
    world.add(Door(world, "Door_Red", 3.0, 0.0, {"key": "red", "open_height": 2.5}))
    g = guard(world, 5.0, facing="right")
    run(world, PlayerInput(move=1.0), seconds=1.5)  # pressed against the door
    assert world.player.muzzle()[0] > 3.2  # past the door's far face
    events = record(world)
    for _ in range(3):
        run(world, PlayerInput(move=1.0, fire=True, fire_pressed=True), steps=1)
        run(world, PlayerInput(move=1.0), seconds=0.3)
    assert world.player.shots_fired == 3 and g.health == 60.0
    assert kinds(events).count("impact") == 3


def test_standing_against_a_thin_wall_does_not_let_shots_through() -> None:
    world = make_world(wall(3.0, 3.3))
    g = guard(world, 5.0, facing="right")
    run(world, PlayerInput(move=1.0), seconds=1.5)
    assert world.player.muzzle()[0] > 3.3
    run(world, PlayerInput(move=1.0, fire=True, fire_pressed=True), steps=1)
    run(world, PlayerInput(move=1.0), steps=10)
    assert world.player.shots_fired == 1 and g.health == 60.0
