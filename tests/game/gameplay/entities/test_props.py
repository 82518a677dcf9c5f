"""Level props on hand-built worlds: pickups, doors, elevators, checkpoints, the exit and crates."""

from __future__ import annotations

import pytest

from game.engine.events import PlayerInput
from game.gameplay.entities import Checkpoint, Crate, Door, Elevator, Exit, Pickup
from game.gameplay.entities.props import DOOR_OPEN_TIME, DOOR_WIDTH
from game.gameplay.inventory import HEALTH_PACK, MAX_HEALTH, WEAPONS
from game.gameplay.world import INTRO_RADIUS
from game.physics.world import Category
from tests.game.gameplay.entities.helpers import kinds, make_world, put_player, record, run, wall
from tools.asset_compiler.level.entities import ITEMS, SCHEMAS

RIGHT = PlayerInput(move=1.0)
LEFT = PlayerInput(move=-1.0)


def pickup(world, item: str, x: float = 0.0, y: float = 0.0, amount: int | None = None) -> Pickup:
    """A pickup with the properties the compiler bakes (every schema default filled in)."""
    props = {"item": item, "amount": SCHEMAS["pickup"]["amount"][1] if amount is None else amount}
    return world.add(Pickup(world, f"Pickup_{item}", x, y, props))


# -- pickups ------------------------------------------------------------------------
def test_a_health_pickup_heals_a_hurt_player_once() -> None:
    world = make_world()
    player = world.player
    player.health = 50.0
    events = record(world)
    item = pickup(world, "health")
    run(world, steps=2)
    assert player.health == 50.0 + HEALTH_PACK and player.inventory.health_packs == 0
    assert not item.alive and item not in world.entities
    assert kinds(events).count("pickup") == 1 and events[-1].data["item"] == "health"
    run(world, seconds=0.5)
    assert player.health == 50.0 + HEALTH_PACK  # taken once


def test_healing_stops_at_full_health() -> None:
    world = make_world()
    world.player.health = MAX_HEALTH - 10.0
    pickup(world, "health")
    run(world, steps=2)
    assert world.player.health == MAX_HEALTH


def test_a_health_pickup_at_full_health_is_kept_as_a_pack_for_later() -> None:
    world = make_world()
    player = world.player
    pickup(world, "health")
    run(world, steps=2)
    assert player.health == MAX_HEALTH and player.inventory.health_packs == 1
    player.health = 30.0
    run(world, PlayerInput(use_health=True), steps=1)
    assert player.health == 30.0 + HEALTH_PACK and player.inventory.health_packs == 0
    run(world, PlayerInput(use_health=True), steps=1)  # none left
    assert player.health == 30.0 + HEALTH_PACK


def test_ammo_goes_to_the_rifle_even_while_holding_the_pistol() -> None:
    world = make_world()
    inv = world.player.inventory
    inv.add_weapon("rifle")
    inv.select("pistol")
    reserve = inv.weapons["rifle"].reserve
    pickup(world, "ammo", amount=12)
    run(world, steps=2)
    assert inv.weapons["rifle"].reserve == reserve + 12 and inv.current == "pistol"


def test_ammo_without_a_rifle_is_still_taken() -> None:
    world = make_world()
    item = pickup(world, "ammo", amount=5)
    run(world, steps=2)
    assert not item.alive and world.player.inventory.weapons["pistol"].reserve == 5


def test_a_rifle_pickup_equips_a_loaded_rifle_and_a_second_gives_a_magazine() -> None:
    world = make_world()
    inv = world.player.inventory
    assert inv.order == ["pistol"]
    pickup(world, "rifle")
    run(world, steps=2)
    rifle = WEAPONS["rifle"]
    assert inv.current == "rifle" and inv.order == ["pistol", "rifle"]
    assert (inv.weapon.loaded, inv.weapon.reserve) == (rifle.magazine, 2 * rifle.magazine)
    inv.select("pistol")
    pickup(world, "rifle")
    run(world, steps=2)
    assert inv.weapons["rifle"].reserve == 3 * rifle.magazine and inv.current == "pistol"
    assert not world.of_kind(Pickup)


@pytest.mark.parametrize("colour", ["red", "blue", "yellow"])
def test_a_keycard_pickup_adds_its_key(colour: str) -> None:
    world = make_world()
    pickup(world, f"keycard_{colour}")
    run(world, steps=2)
    assert world.player.inventory.keys == {colour}


@pytest.mark.parametrize(
    "item",
    [
        pytest.param(
            item,
            marks=pytest.mark.xfail(
                strict=True, reason="docs/levels.md and the compiler accept a shotgun; the game has no shotgun"
            ),
        )
        if item == "shotgun"
        else item
        for item in ITEMS
    ],
)
def test_every_item_the_compiler_accepts_can_be_picked_up(item: str) -> None:
    world = make_world()
    world.player.health = 50.0
    before = world.player.inventory.to_dict(), world.player.health
    thing = pickup(world, item)
    run(world, steps=2)
    assert not thing.alive
    assert (world.player.inventory.to_dict(), world.player.health) != before


@pytest.mark.parametrize("where", [(2.0, 0.0), (-2.0, 0.0), (0.0, 3.0)])
def test_a_pickup_out_of_reach_stays(where: tuple[float, float]) -> None:
    world = make_world(wall(-1.0, 1.0, height=0.5, bottom=2.5))  # a shelf above the player
    item = pickup(world, "keycard_red", *where)
    run(world, seconds=0.5)
    assert item.alive and not world.player.inventory.keys


def test_walking_into_a_pickup_takes_it() -> None:
    world = make_world()
    item = pickup(world, "keycard_blue", x=4.0)
    steps = run(world, RIGHT, seconds=2.0, until=lambda: not item.alive)
    assert not item.alive and "blue" in world.player.inventory.keys
    assert world.player.position[0] == pytest.approx(4.0 - 0.9, abs=0.2)  # at the edge of its reach
    assert steps < 60


def test_a_dead_player_picks_nothing_up() -> None:
    world = make_world()
    world.player.health = 0.0
    item = pickup(world, "health")
    run(world, steps=10)
    assert item.alive


# -- doors --------------------------------------------------------------------------
def door(world, x: float, key: str = "red") -> Door:
    return world.add(Door(world, f"Door_{key}", x, 0.0, {"key": key, "open_height": SCHEMAS["door"]["open_height"][1]}))


def test_a_locked_door_blocks_the_player_without_its_key() -> None:
    world = make_world()
    shut = door(world, 4.0)
    events = record(world)
    run(world, RIGHT, seconds=3.0)
    face = 4.0 - DOOR_WIDTH / 2
    assert world.player.position[0] < face
    assert not shut.opening and not shut.is_open and shut.position == shut.base
    assert kinds(events).count("locked") == 2  # a notice on arrival, again 2 s later
    assert events[0].data["key"] == "red"


def test_the_key_opens_its_door_and_the_player_walks_through() -> None:
    world = make_world()
    world.player.inventory.keys.add("red")
    keyed = door(world, 4.0)
    events = record(world)
    steps = run(world, RIGHT, seconds=3.0, until=lambda: keyed.opening)
    assert keyed.opening and "door" in kinds(events) and "locked" not in kinds(events)
    assert world.player.position[0] < 4.0 - 1.0  # it opens as the player comes near
    run(world, seconds=DOOR_OPEN_TIME - 0.1)
    assert not keyed.is_open
    run(world, seconds=0.2)
    assert keyed.is_open and keyed.position[1] == pytest.approx(keyed.base[1] + keyed.open_height, abs=1e-3)
    run(world, RIGHT, seconds=1.5)
    assert world.player.position[0] > 6.0 and steps < 60


def test_a_door_opens_only_for_its_own_key() -> None:
    world = make_world()
    world.player.inventory.keys.add("blue")
    shut = door(world, 2.0, key="red")
    run(world, RIGHT, seconds=2.0)
    assert not shut.opening and world.player.position[0] < 2.0


def test_the_keycard_picked_up_on_the_way_opens_the_door() -> None:
    world = make_world()
    pickup(world, "keycard_yellow", x=2.0)
    keyed = door(world, 6.0, key="yellow")
    run(world, RIGHT, seconds=4.0)
    assert keyed.is_open and world.player.position[0] > 7.0


def test_a_closed_door_blocks_sight_and_an_open_one_does_not() -> None:
    world = make_world()
    keyed = door(world, 4.0)
    run(world, steps=1)
    eye, target = (1.0, 1.5), (8.0, 1.2)
    assert not world.physics.line_of_sight(eye, target)
    keyed.open()
    run(world, seconds=DOOR_OPEN_TIME + 0.1)
    assert world.physics.line_of_sight(eye, target)


def test_a_keyless_door_waits_for_the_intro_blast_which_opens_only_nearby_keyless_doors() -> None:
    world = make_world()
    cell = door(world, 3.0, key="none")
    far = door(world, INTRO_RADIUS + 3.0, key="none")
    keyed = door(world, -3.0, key="red")
    run(world, RIGHT, seconds=1.0)
    assert not cell.opening and world.player.position[0] < 3.0  # walking up to it does nothing
    events = record(world)
    world.intro_done = False  # the blast comes 1.5 s into the level
    run(world, seconds=1.5)
    assert "intro_event" in kinds(events)
    assert cell.is_open and not far.opening and not keyed.opening


# -- elevators ----------------------------------------------------------------------
TRAVEL = 5.0


def shaft_world():
    """An elevator at x = 10 whose top is flush with the floor, and a ledge at the top of its travel."""
    world = make_world(wall(11.0, 20.0, height=1.0, bottom=TRAVEL - 1.0))
    lift = world.add(Elevator(world, "Elevator", 10.0, 0.0, {"travel": TRAVEL, "speed": 2.0, "wait": 0.5}))
    run(world, steps=1)
    return world, lift


def ride(world, lift, inputs: PlayerInput, seconds: float) -> list[tuple[float, bool, bool]]:
    """(player height above the platform's top, player grounded, lift moving) for every step."""
    trace = []
    for _ in range(round(seconds * 60)):
        world.step(inputs)
        trace.append((world.player.position[1] - lift.top, world.player.body.grounded, lift.moving))
    return trace


def test_an_elevator_carries_its_rider_to_the_top_and_waits_for_them_to_leave() -> None:
    world, lift = shaft_world()
    put_player(world, 10.0, lift.top)
    events = record(world)
    trace = ride(world, lift, PlayerInput(), 0.45)
    assert not lift.moving and lift.top == 0.0  # the wait before it goes
    trace += ride(world, lift, PlayerInput(), TRAVEL / 2.0 + 0.3)
    assert lift.trips == 1 and lift.at_top and not lift.moving
    assert lift.top == pytest.approx(TRAVEL)
    assert kinds(events).count("elevator_start") == 1 and kinds(events).count("elevator_stop") == 1
    assert all(-0.03 < gap < 0.06 for gap, _, _ in trace)  # on it all the way, not through it at either end
    assert all(grounded for _, grounded, moving in trace if moving)  # (the stop lets the rider hop 4 cm)
    run(world, seconds=3.0)
    assert lift.at_top and not lift.moving and lift.trips == 1  # the rider stays: so does the lift
    assert world.player.position[1] == pytest.approx(TRAVEL, abs=0.03)


def test_an_elevator_takes_a_new_rider_back_down() -> None:
    world, lift = shaft_world()
    put_player(world, 10.0, lift.top)
    run(world, seconds=4.0)
    assert lift.at_top
    run(world, RIGHT, seconds=0.5)  # off onto the ledge...
    assert world.player.position[0] > 11.5 and world.player.body.grounded
    run(world, LEFT, seconds=1.0, until=lambda: world.player.position[0] < 10.4)
    assert lift.at_top and not lift.moving
    trace = ride(world, lift, PlayerInput(), TRAVEL / 2.0 + 1.0)  # ...and back on
    assert lift.trips == 2 and not lift.at_top and lift.top == pytest.approx(0.0, abs=1e-6)
    # Going down it starts one step before the rider knows (the player is updated first), so the
    # rider drops onto it from 9 cm and lands within 0.2 s; then it stays on to the bottom.
    descent = [(gap, grounded) for gap, grounded, moving in trace if moving]
    assert all(-0.05 < gap < 0.1 for gap, _, _ in trace)
    assert all(grounded for _, grounded in descent[12:])
    assert world.player.position[1] == pytest.approx(0.0, abs=0.03)


def test_an_elevator_comes_when_called_from_the_other_end() -> None:
    world, lift = shaft_world()
    put_player(world, 10.0, lift.top)
    run(world, seconds=4.0)
    assert lift.at_top
    put_player(world, 8.7, 0.0)  # waiting beside the shaft at the bottom
    run(world, seconds=0.4)
    assert lift.at_top  # it waits ``wait`` first
    run(world, seconds=TRAVEL / 2.0 + 0.5)
    assert not lift.at_top and lift.trips == 2 and lift.top == pytest.approx(0.0, abs=1e-6)


def test_an_empty_elevator_stays_put() -> None:
    world, lift = shaft_world()
    run(world, seconds=3.0)
    assert lift.trips == 0 and not lift.moving and lift.top == 0.0


# -- checkpoints and the exit -------------------------------------------------------
def test_a_checkpoint_is_reached_once_and_the_player_respawns_there() -> None:
    world = make_world()
    mark = world.add(Checkpoint(world, "Checkpoint", 5.0, 0.0, {}))
    events = record(world)
    run(world, RIGHT, seconds=1.5)
    assert mark.reached and world.player.checkpoint == (5.0, 0.0)
    assert kinds(events).count("checkpoint") == 1
    run(world, LEFT, seconds=1.5)
    run(world, RIGHT, seconds=1.0)  # back through it: no second save
    assert kinds(events).count("checkpoint") == 1
    put_player(world, -20.0)
    world.player.damage(1000.0, 0.0, None)
    run(world, seconds=3.0)
    assert world.player.lives == 2 and not world.player.dead
    assert world.player.position[0] == pytest.approx(5.0, abs=0.01)
    assert "respawn" in kinds(events)


def test_the_game_saves_progress_at_a_checkpoint(built_assets) -> None:
    """The flow writes progress when the world says a checkpoint was reached (the real cell block)."""
    from game.gameplay.flow import GameFlow
    from game.gameplay.progress import Progress

    saved: list[Progress] = []
    flow = GameFlow(built_assets, save_progress=lambda p: saved.append(Progress(**vars(p))))
    world = flow.new_game()
    mark = next(c for c in world.of_kind(Checkpoint))
    world.player.inventory.keys.add("red")
    put_player(world, mark.position[0], mark.position[1])
    flow.step(PlayerInput(), 1 / 60)
    assert mark.reached and saved
    assert saved[-1].checkpoint == mark.position and saved[-1].level == "cellblock"
    assert saved[-1].inventory["keys"] == ["red"] and saved[-1].lives == world.player.lives


def test_reaching_the_exit_completes_the_level_and_names_the_next() -> None:
    world = make_world()
    world.add(Exit(world, "Exit", 6.0, 0.0, {"next": "hangar"}))
    events = record(world)
    run(world, RIGHT, seconds=0.5)
    assert world.state == "playing" and world.player.position[0] < 6.0 - 1.3
    run(world, RIGHT, seconds=1.0)
    assert world.state == "complete" and world.next_level == "hangar"
    assert kinds(events).count("level_complete") == 1 and events[-1].data["next"] == "hangar"
    t = world.time
    run(world, RIGHT, seconds=1.0)
    assert world.time == t and kinds(events).count("level_complete") == 1  # the world stands still


def test_the_last_exit_has_no_next_level_and_a_dead_player_cannot_exit() -> None:
    world = make_world()
    world.add(Exit(world, "Exit", 0.0, 0.0, {"next": ""}))
    world.player.health = 0.0
    run(world, steps=10)
    assert world.state == "playing"
    world.player.health = 100.0
    run(world, steps=1)
    assert world.state == "complete" and not world.next_level


# -- crates -------------------------------------------------------------------------
def test_the_player_pushes_a_crate_and_can_stand_on_it() -> None:
    world = make_world()
    box = world.add(Crate(world, "Crate", 3.0, 0.6, {"mass": SCHEMAS["crate"]["mass"][1]}))
    run(world, steps=30)
    x0 = box.position[0]
    assert box.position[1] == pytest.approx(0.6, abs=0.05)  # resting on the floor
    run(world, RIGHT, seconds=1.5)
    assert box.position[0] > x0 + 1.0
    assert world.player.position[0] < box.position[0] - 0.6  # pushed, not walked through
    put_player(world, box.position[0], 1.3)
    run(world, seconds=0.5)
    assert world.player.body.grounded and world.player.position[1] == pytest.approx(1.2, abs=0.05)
    assert box.shape.filter.categories == Category.CRATE
