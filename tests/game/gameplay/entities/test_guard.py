"""Guards on hand-built worlds: what they see, where they patrol, when and how they shoot."""

from __future__ import annotations

from itertools import pairwise

import pytest

from game.engine.events import PlayerInput
from game.gameplay.entities import Door, Guard
from game.gameplay.entities.guard import (
    ADVANCE_BEYOND,
    BURST,
    GIVE_UP,
    GUARD_DAMAGE,
    REACTION,
    SIGHT_HEIGHT,
    SIGHT_RANGE,
)
from game.gameplay.world import GameWorld
from tests.game.gameplay.entities.helpers import kinds, make_world, put_player, record, run, wall


def guard(world: GameWorld, x: float = 0.0, facing: str = "right", patrol: float = 4.0, y: float = 0.0) -> Guard:
    """A guard with the properties the compiler bakes; it joins the world at once."""
    g = world.add(Guard(world, "Guard", x, y, {"patrol": patrol, "facing": facing, "weapon": "rifle"}))
    run(world, steps=1)
    return g


def calm_world(*solids, player: tuple[float, float] = (-30.0, 0.0)) -> GameWorld:
    """The player far away behind a wall, so guards see no one until a test moves them."""
    return make_world(wall(-25.0, -24.0, height=8.0), *solids, player=player)


# -- perception ---------------------------------------------------------------------
@pytest.mark.parametrize("dx, sees", [(2.0, True), (6.0, True), (SIGHT_RANGE - 0.5, True), (SIGHT_RANGE + 0.5, False)])
def test_a_guard_sees_the_player_in_front_within_range(dx: float, sees: bool) -> None:
    world = calm_world()
    g = guard(world, facing="right")
    put_player(world, dx)
    assert g.sees_player() is sees


def test_a_patrolling_guard_does_not_see_behind_but_an_alert_one_does() -> None:
    world = calm_world()
    g = guard(world, facing="left")
    put_player(world, 5.0)
    assert not g.sees_player()
    g.set_state("alert")
    assert g.sees_player()


@pytest.mark.parametrize("height, sees", [(2.0, True), (SIGHT_HEIGHT - 0.3, True), (SIGHT_HEIGHT + 0.5, False)])
def test_a_guard_looks_only_so_far_up(height: float, sees: bool) -> None:
    world = calm_world(wall(5.0, 9.0, height=height))
    g = guard(world)
    put_player(world, 5.5, height)
    assert g.sees_player() is sees


def test_walls_and_closed_doors_block_a_guards_sight() -> None:
    world = calm_world(wall(4.0, 4.5, height=3.0))
    g = guard(world)
    put_player(world, 6.0)
    assert not g.sees_player()
    world = calm_world()
    door = world.add(Door(world, "Door", 3.0, 0.0, {"key": "red", "open_height": 2.5}))
    g = guard(world)
    put_player(world, 6.0)
    assert not g.sees_player()
    door.open()
    run(world, seconds=1.0)
    assert g.sees_player()


def test_a_low_wall_does_not_hide_a_standing_player() -> None:
    world = calm_world(wall(3.0, 3.5, height=0.6))
    g = guard(world)
    put_player(world, 6.0)
    assert g.sees_player()


def test_a_dead_player_is_not_seen() -> None:
    world = calm_world()
    g = guard(world)
    put_player(world, 4.0)
    world.player.health = 0.0
    assert not g.sees_player()


# -- patrol -------------------------------------------------------------------------
def patrol_trace(world: GameWorld, g: Guard, seconds: float) -> list[float]:
    xs = []
    for _ in range(round(seconds * 60)):
        world.step(PlayerInput())
        xs.append(g.position[0])
    return xs


def test_a_guard_patrols_its_span_at_walking_speed() -> None:
    world = calm_world()
    g = guard(world, x=2.0, patrol=4.0)
    xs = patrol_trace(world, g, 12.0)
    assert 0.0 - 0.1 < min(xs) < 0.0 + 0.1 and 4.0 - 0.1 < max(xs) < 4.0 + 0.1  # out to both ends, no further
    turns = sum(1 for a, b, c in zip(xs, xs[1:], xs[2:], strict=False) if (b - a) * (c - b) < 0)
    assert turns >= 4  # 4 m at 1.6 m/s: a turn every 2.5 s
    steps = [abs(b - a) * 60 for a, b in pairwise(xs)]
    assert max(steps) == pytest.approx(g.body.tuning.walk_speed, abs=1e-6)
    assert g.state == "patrol" and g.shots_fired == 0


def test_a_guard_turns_at_a_wall_inside_its_span() -> None:
    world = calm_world(wall(1.0, 1.5))
    g = guard(world, x=0.0, patrol=6.0)
    xs = patrol_trace(world, g, 8.0)
    assert max(xs) < 1.0 - 0.3 + 0.2  # stopped at the wall (see test_character for the soft contact)
    assert min(xs) < -2.9  # and walked back to the other end


def test_a_sentry_stands_still_facing_its_way() -> None:
    """patrol 0 is a sentry: it used to turn on the spot every step, and so saw behind itself."""
    world = calm_world()
    g = guard(world, x=3.0, facing="right", patrol=0.0)
    put_player(world, -2.0)  # behind it
    xs = []
    for _ in range(180):
        world.step(PlayerInput())
        xs.append(g.position[0])
        assert g.facing == 1
    assert max(xs) - min(xs) < 1e-3
    assert g.state == "patrol" and g.shots_fired == 0


# -- shooting -----------------------------------------------------------------------
def test_a_guard_that_sees_the_player_aims_then_shoots_in_bursts() -> None:
    world = calm_world()
    g = guard(world, facing="right", patrol=0.0)
    events = record(world)
    put_player(world, 6.0)
    run(world, seconds=3.0)
    states = [e.data["state"] for e in events if e.kind == "guard_state"]
    assert states[:2] == ["alert", "attack"]
    alert = next(e.time for e in events if e.kind == "alert")
    shots = [e.time for e in events if e.kind == "shot" and e.source is g]
    assert shots and shots[0] - alert >= REACTION
    assert g.shots_fired == len(shots) >= 2 * BURST
    gaps = [b - a for a, b in pairwise(shots)]
    assert max(gaps) > 1.0 and min(gaps) < 0.2  # bursts and the pauses between them
    hits = [e for e in events if e.kind == "hit" and e.source is world.player]
    assert hits and all(e.data["amount"] == GUARD_DAMAGE for e in hits)
    assert world.player.health == pytest.approx(100.0 - GUARD_DAMAGE * len(hits))
    assert len(hits) >= len(shots) // 2  # it aims at the chest: most shots land


def test_a_guard_does_not_shoot_at_a_player_behind_a_wall() -> None:
    world = calm_world(wall(3.0, 3.5, height=3.0))
    g = guard(world, patrol=0.0)
    put_player(world, 6.0)
    run(world, seconds=3.0)
    assert g.state == "patrol" and g.shots_fired == 0 and world.player.health == 100.0


def test_a_guard_shot_from_behind_turns_and_fights_back() -> None:
    world = calm_world()
    g = guard(world, x=5.0, facing="right", patrol=0.0)
    put_player(world, 0.0)
    world.player.facing = 1
    assert not g.sees_player()
    run(world, PlayerInput(fire=True, fire_pressed=True), steps=1)
    run(world, steps=10)
    assert g.health == pytest.approx(60.0 - 25.0)
    assert g.state in ("alert", "attack") and g.facing == -1
    run(world, seconds=2.0)
    assert g.shots_fired > 0 and world.player.health < 100.0


def test_a_guard_gives_up_after_losing_sight_of_the_player() -> None:
    world = calm_world()
    g = guard(world, patrol=0.0)
    put_player(world, 6.0)
    run(world, seconds=1.0)
    assert g.state == "attack"
    put_player(world, -30.0)  # gone behind the far wall
    run(world, seconds=GIVE_UP - 0.2)
    assert g.state != "patrol"
    run(world, seconds=0.5)
    assert g.state == "patrol"


def test_a_hurt_guard_falls_back_to_cover() -> None:
    world = calm_world()
    g = guard(world, x=0.0, patrol=0.0)
    put_player(world, 6.0)
    run(world, seconds=1.0)
    g.health = 30.0
    x = g.position[0]
    events = record(world)
    run(world, seconds=1.0)
    assert "cover" in [e.data["state"] for e in events if e.kind == "guard_state"]
    assert g.position[0] < x - 1.0  # backing away from the player


def test_a_guard_advances_on_a_far_player() -> None:
    world = calm_world()
    g = guard(world, x=0.0, patrol=0.0)
    put_player(world, ADVANCE_BEYOND + 3.0)
    events = record(world)
    run(world, seconds=2.5)
    assert "advance" in [e.data["state"] for e in events if e.kind == "guard_state"]
    assert g.position[0] > 1.5


def test_a_dead_guard_stops_shooting_and_stops_blocking() -> None:
    world = calm_world()
    g = guard(world, x=3.0, patrol=0.0)
    put_player(world, 0.0)
    events = record(world)
    g.damage(1000.0, 1.0, world.player)
    assert g.dead and g.state == "dead" and "death" in kinds(events)
    run(world, PlayerInput(move=1.0), seconds=1.5)
    assert g.shots_fired == 0
    assert world.player.position[0] > 5.0  # walked over the body
    assert abs(g.position[1]) < 0.05  # which still lies on the floor
