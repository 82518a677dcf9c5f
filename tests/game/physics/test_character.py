"""The character controller on small hand-built worlds: run, slopes, jumps, walls, knocks, platforms."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pymunk
import pytest

from game.physics.character import CharacterBody, MoveTuning
from game.physics.world import GRAVITY, STEP, Category, PhysicsWorld, shape_filter

TUNING = MoveTuning()
RAMP_RUN = 10.0  # the ramp's horizontal length, metres


def flat_world(*extra: list[tuple[float, float]]) -> PhysicsWorld:
    """A long floor with its top at y = 0, plus any extra closed (counter-clockwise) solids."""
    world = PhysicsWorld()
    floor = [(-50.0, -2.0), (50.0, -2.0), (50.0, 0.0), (-50.0, 0.0)]
    world.add_static_polylines([np.array(p) for p in (floor, *extra)], closed=True)
    return world


def ramp_world(degrees: float) -> tuple[PhysicsWorld, Callable[[float], float]]:
    """Flat ground for x < 0, a ramp rising at ``degrees`` up to x = 10, then a flat top."""
    rise = RAMP_RUN * math.tan(math.radians(degrees))
    world = PhysicsWorld()
    solid = [(-30.0, -5.0), (40.0, -5.0), (40.0, rise), (RAMP_RUN, rise), (0.0, 0.0), (-30.0, 0.0)]
    world.add_static_polylines([np.array(solid)], closed=True)

    def ground(x: float) -> float:
        return min(max(x, 0.0), RAMP_RUN) * rise / RAMP_RUN

    return world, ground


def body_at(world: PhysicsWorld, x: float, y: float = 0.02) -> CharacterBody:
    """A character dropped at (x, y) and left to settle for 1.5 s (contacts at rest)."""
    body = CharacterBody(world, x, y, None, Category.PLAYER)
    run(world, body, 90)
    return body


def run(
    world: PhysicsWorld,
    body: CharacterBody,
    steps: int,
    move: float = 0.0,
    jump: bool = False,
    held: bool = False,
    speed: float | None = None,
) -> list[tuple[float, float, bool]]:
    """Step the controller and the world; (x, y, grounded) after each step.

    ``jump`` is a press on the first step only (as PlayerInput.jump is); ``held`` keeps it held.
    """
    trace = []
    for i in range(steps):
        body.control(STEP, move, jump and i == 0, held, speed)
        world.step()
        x, y = body.position
        trace.append((x, y, body.grounded))
    return trace


# -- flat ground ------------------------------------------------------------------
def test_runs_on_flat_ground_at_the_tuned_speed() -> None:
    world = flat_world()
    body = body_at(world, 0.0)
    rest_y = body.position[1]
    assert body.grounded and abs(rest_y) < 0.03
    trace = run(world, body, 60, move=1.0)
    steps_to_speed = math.ceil(TUNING.run_speed / (TUNING.ground_accel * STEP))
    assert body.velocity[0] == pytest.approx(TUNING.run_speed)
    x_before = trace[29][0]
    assert trace[59][0] - x_before == pytest.approx(TUNING.run_speed * 30 * STEP, abs=1e-6)  # steady 6 m/s
    assert trace[steps_to_speed][0] - trace[steps_to_speed - 1][0] == pytest.approx(TUNING.run_speed * STEP)
    assert all(g and abs(y - rest_y) < 1e-3 for _, y, g in trace)  # on the floor, no hopping


def test_move_scales_speed_and_speed_overrides_it() -> None:
    world = flat_world()
    body = body_at(world, 0.0)
    run(world, body, 30, move=-0.5)
    assert body.velocity[0] == pytest.approx(-0.5 * TUNING.run_speed)
    run(world, body, 30, move=1.0, speed=TUNING.walk_speed)
    assert body.velocity[0] == pytest.approx(TUNING.walk_speed)


def test_stops_within_the_ground_acceleration_and_stays_put() -> None:
    world = flat_world()
    body = body_at(world, 0.0)
    run(world, body, 30, move=1.0)
    stop_steps = math.ceil(TUNING.run_speed / (TUNING.ground_accel * STEP))
    run(world, body, stop_steps)
    x = body.position[0]
    run(world, body, 60)
    assert body.velocity[0] == 0.0 and body.position[0] == pytest.approx(x, abs=1e-9)


def test_air_control_is_weaker_than_ground_control() -> None:
    world = flat_world()
    body = body_at(world, 0.0)
    run(world, body, 1, jump=True, held=True)
    run(world, body, 4, move=1.0, held=True)
    assert not body.grounded
    assert body.velocity[0] == pytest.approx(4 * TUNING.air_accel * STEP)


# -- slopes -------------------------------------------------------------------------
@pytest.mark.parametrize("degrees", [20.0, 30.0, 40.0])
def test_climbs_a_ramp_without_leaving_it(degrees: float) -> None:
    world, ground = ramp_world(degrees)
    body = body_at(world, -3.0)
    trace = run(world, body, 200, move=1.0)
    x, y, grounded = trace[-1]
    assert x > RAMP_RUN + 5.0 and grounded and abs(y - ground(x)) < 0.03  # over the top, on the flat
    on_ramp = [(x, y, g) for x, y, g in trace if 1.0 < x < RAMP_RUN - 1.0]
    assert on_ramp and all(g for *_, g in on_ramp)  # no hops on the way up
    gaps = [y - ground(x) for x, y, _ in trace]
    assert min(gaps) > -0.05  # pressing into the foot of the ramp sinks in a centimetre or so, never through
    assert max(gaps) < 0.15  # over the crest: a few centimetres, not a launch
    assert abs(body.velocity[1]) < 1e-6


@pytest.mark.parametrize("degrees", [20.0, 30.0, 40.0])
def test_descends_a_ramp_and_follows_it_down(degrees: float) -> None:
    world, ground = ramp_world(degrees)
    body = body_at(world, RAMP_RUN + 5.0, ground(RAMP_RUN) + 0.02)
    trace = run(world, body, 240, move=-1.0)
    x, y, grounded = trace[-1]
    assert x < -5.0 and grounded and abs(y - ground(x)) < 0.03
    assert min(y - ground(x) for x, y, _ in trace) > -0.05  # landing on it sinks in a few cm, never through
    crest = next(i for i, (x, _, _) in enumerate(trace) if x < RAMP_RUN)
    landed = next(i for i, (x, _, g) in enumerate(trace) if i > crest and g)
    assert (landed - crest) * STEP < 0.5  # back on the ramp soon after the crest...
    assert all(g for x, _, g in trace[landed:] if x > 0.5)  # ...and on it all the way down


@pytest.mark.xfail(
    strict=True,
    reason="no ground snapping: running over a crest onto a down ramp is ballistic (0.18 m off a 20-degree "
    "ramp, 0.36 m off a 30-degree one)",
)
def test_running_over_a_crest_onto_a_down_ramp_keeps_contact() -> None:
    world, ground = ramp_world(20.0)
    body = body_at(world, RAMP_RUN + 5.0, ground(RAMP_RUN) + 0.02)
    trace = run(world, body, 150, move=-1.0)
    assert max(y - ground(x) for x, y, _ in trace) < 0.08


@pytest.mark.parametrize("degrees", [20.0, 30.0, 45.0])
def test_standing_on_a_ramp_does_not_slide(degrees: float) -> None:
    world, ground = ramp_world(degrees)
    body = body_at(world, RAMP_RUN / 2, ground(RAMP_RUN / 2) + 0.3)
    assert body.grounded
    start = body.position
    run(world, body, 180)  # three seconds idle
    assert np.hypot(*np.subtract(body.position, start)) < 1e-3
    assert body.grounded
    run(world, body, 20, move=1.0)  # a few steps up, then let go
    run(world, body, 10)
    stopped = body.position
    run(world, body, 120)
    assert np.hypot(*np.subtract(body.position, stopped)) < 1e-3


# -- jumps -------------------------------------------------------------------------
def apex(trace: list[tuple[float, float, bool]]) -> float:
    return max(y for _, y, _ in trace)


def test_a_held_jump_reaches_the_ballistic_height_and_lands() -> None:
    world = flat_world()
    body = body_at(world, 0.0)
    rest_y = body.position[1]
    body.control(STEP, 0.0, True, True)
    assert body.jumped and body.velocity[1] == TUNING.jump_speed
    world.step()
    trace = run(world, body, 90, held=True)
    expected = TUNING.jump_speed**2 / (2 * -GRAVITY)
    assert apex(trace) - rest_y == pytest.approx(expected, rel=0.05)
    assert trace[-1][2] and abs(trace[-1][1] - rest_y) < 0.01  # down again


def test_releasing_jump_early_gives_a_shorter_hop() -> None:
    world = flat_world()
    body = body_at(world, 0.0)
    rest_y = body.position[1]
    trace = run(world, body, 4, jump=True, held=True) + run(world, body, 60)
    full = TUNING.jump_speed**2 / (2 * -GRAVITY)
    assert 0.1 < apex(trace) - rest_y < 0.5 * full


def test_no_second_jump_in_the_air() -> None:
    world = flat_world()
    body = body_at(world, 0.0)
    run(world, body, 20, jump=True, held=True)
    vy = body.velocity[1]
    run(world, body, 1, jump=True, held=True)
    assert not body.jumped and body.velocity[1] < vy


def ledge_world() -> PhysicsWorld:
    """A 3 m high ledge ending at x = 0, with floor below it."""
    return flat_world([(-20.0, 0.0), (0.0, 0.0), (0.0, 3.0), (-20.0, 3.0)])


def steps_after_leaving_ledge(world: PhysicsWorld, body: CharacterBody, extra: int) -> None:
    """Run right until the body is airborne past the edge, then ``extra`` more steps (still running)."""
    for _ in range(120):
        run(world, body, 1, move=1.0)
        if not body.grounded and body.position[0] > 0.0:
            break
    assert not body.grounded and body.since_ground == STEP
    run(world, body, extra, move=1.0)


@pytest.mark.parametrize("airborne_step, jumps", [(1, True), (4, True), (6, True), (7, False), (20, False)])
def test_coyote_time_allows_a_late_jump_off_a_ledge(airborne_step: int, jumps: bool) -> None:
    """Jump pressed on the n-th step without ground: allowed while n steps <= coyote_time (0.1 s: 6)."""
    assert round(TUNING.coyote_time / STEP) == 6
    world = ledge_world()
    body = body_at(world, -2.0, 3.02)
    steps_after_leaving_ledge(world, body, airborne_step - 2)
    body.control(STEP, 1.0, True, True)
    assert body.jumped is jumps
    assert (body.velocity[1] == TUNING.jump_speed) is jumps


def fall_onto_floor(press_before_landing: int | None) -> tuple[int | None, CharacterBody]:
    """Drop from 3 m, pressing jump that many steps before the landing step; the step a jump started."""
    world = flat_world()
    body = CharacterBody(world, 0.0, 3.0, None, Category.PLAYER)
    landing = 30  # checked by the run without a press below; the run is deterministic
    jumped_at = None
    for step in range(80):
        press = press_before_landing is not None and step == landing - press_before_landing
        body.control(STEP, 0.0, press, True)
        if body.jumped and jumped_at is None:
            jumped_at = step
        world.step()
    return jumped_at, body


def test_the_drop_used_for_jump_buffering_lands_when_expected() -> None:
    world = flat_world()
    body = CharacterBody(world, 0.0, 3.0, None, Category.PLAYER)
    landed = []
    for step in range(80):
        body.control(STEP, 0.0, False, False)
        if body.landed:
            landed.append(step)
        world.step()
    assert landed == [30]
    # the speed it came down at, not what the contact left of it
    assert body.landing_speed == pytest.approx(math.sqrt(2 * -GRAVITY * 3.0), rel=0.05)


@pytest.mark.parametrize("early_steps, jumps", [(0, True), (2, True), (6, True), (8, False), (20, False)])
def test_a_jump_pressed_just_before_landing_is_buffered(early_steps: int, jumps: bool) -> None:
    assert 6 * STEP < TUNING.jump_buffer < 8 * STEP
    jumped_at, _ = fall_onto_floor(early_steps)
    assert jumped_at == (30 if jumps else None)


# -- walls, ceilings, fast falls ----------------------------------------------------
@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_running_into_a_wall_stops_at_it(direction: float) -> None:
    wall_x = 4.0 * direction
    near, far = sorted((wall_x, wall_x + direction))
    world = flat_world([(near, 0.0), (far, 0.0), (far, 5.0), (near, 5.0)])
    body = body_at(world, 0.0)
    trace = run(world, body, 120, move=direction)
    touching = abs(wall_x) - body.radius - 0.02  # the capsule against the wall's surface
    # Chipmunk's soft contact corrects 10% of an overlap per step, so pushing on at the ground
    # acceleration (1 m/s per step) holds the capsule about 0.17 m into the wall; never more.
    assert all(abs(x) < touching + 0.2 for x, _, _ in trace)
    assert abs(body.position[0]) > touching - 0.01
    assert body.wall == int(direction) and body.grounded
    assert abs(trace[-1][0] - trace[-31][0]) < 1e-3  # it stopped there


@pytest.mark.parametrize("speed", [TUNING.run_speed, 60.0])
def test_a_thin_single_sided_wall_holds(speed: float) -> None:
    world = flat_world()
    world.add_static_polylines([np.array([(2.0, 0.0), (2.0, 4.0)])], closed=False)
    body = body_at(world, 0.0)
    trace = run(world, body, 90, move=1.0, speed=speed)
    assert max(x for x, _, _ in trace) < 2.0 - body.radius + 0.2  # see the wall test above


def test_a_fall_is_capped_and_does_not_tunnel_through_a_thin_floor() -> None:
    world = PhysicsWorld()
    world.add_static_polylines([np.array([(-5.0, 0.0), (5.0, 0.0)])], closed=False)  # one segment
    body = CharacterBody(world, 0.0, 60.0, None, Category.PLAYER)
    lowest, fastest = 60.0, 0.0
    for _ in range(300):
        body.control(STEP, 0.0, False, False)
        fastest = min(fastest, body.velocity[1])
        world.step()
        lowest = min(lowest, body.position[1])
    assert fastest == -TUNING.max_fall  # capped (a 60 m fall would reach 55 m/s)
    assert body.grounded and abs(body.position[1]) < 0.03
    assert lowest > -0.3  # the landing step sinks in, but the floor holds
    assert body.landing_speed == pytest.approx(TUNING.max_fall)


def test_a_ceiling_stops_a_jump() -> None:
    world = flat_world([(-3.0, 2.5), (3.0, 2.5), (3.0, 3.0), (-3.0, 3.0)])
    body = body_at(world, 0.0)
    trace = run(world, body, 60, jump=True, held=True)
    assert apex(trace) + body.height < 2.5 + 0.2  # the head bumps it (soft contact), far below a jump's 2.2 m
    assert trace[-1][2] and abs(body.position[1]) < 0.03


# -- knocks -------------------------------------------------------------------------
def test_knock_is_an_impulse_the_controller_then_steers_out() -> None:
    world = flat_world()
    body = body_at(world, 0.0)
    body.knock(-400.0, 0.0)
    assert body.velocity == pytest.approx((-400.0 / body.body.mass, 0.0), abs=1e-9)
    trace = run(world, body, 30)
    assert trace[0][0] < -0.05  # pushed left...
    assert body.velocity[0] == 0.0 and trace[-1][0] == pytest.approx(trace[-2][0])  # ...then stopped
    x = body.position[0]
    body.knock(0.0, 400.0)  # up: leaves the ground, lands where it was
    assert body.velocity[1] == pytest.approx(400.0 / body.body.mass)
    trace = run(world, body, 60)
    assert not trace[2][2] and apex(trace) > body.position[1] + 0.05
    assert trace[-1][2] and body.position[0] == pytest.approx(x, abs=1e-6)


def test_a_hard_knock_into_a_wall_does_not_pass_it() -> None:
    world = flat_world([(1.0, 0.0), (1.5, 0.0), (1.5, 4.0), (1.0, 4.0)])
    body = body_at(world, 0.0)
    body.knock(2400.0, 0.0)  # 30 m/s, five times the run speed
    trace = run(world, body, 30)
    assert max(x for x, _, _ in trace) < 1.0


# -- moving platforms ---------------------------------------------------------------
def platform(world: PhysicsWorld, x: float, top: float, half_width: float = 1.0) -> pymunk.Body:
    """A kinematic platform like an elevator's, its top surface at ``top``."""
    body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    body.position = (x, top)
    shape = pymunk.Poly(body, [(-half_width, -0.3), (half_width, -0.3), (half_width, 0.0), (-half_width, 0.0)])
    shape.friction = 1.0
    shape.filter = shape_filter(Category.MOVER, Category.ALL)
    world.space.add(body, shape)
    return body


@pytest.mark.parametrize("speed", [2.0, 5.0, -2.0, -5.0])
def test_a_vertical_platform_carries_its_rider_and_stops_with_it(speed: float) -> None:
    world = PhysicsWorld()
    lift = platform(world, 0.0, 10.0)
    body = body_at(world, 0.0, 10.02)
    start_gap = body.position[1] - lift.position.y
    lift.velocity = (0.0, speed)
    trace = []
    for _ in range(90):  # 1.5 s of travel
        body.control(STEP, 0.0, False, False)
        world.step()
        trace.append((body.position[1] - lift.position.y, body.grounded))
    assert all(g for _, g in trace[1:])  # on the platform the whole way, up or down
    assert all(abs(gap - start_gap) < 0.02 for gap, _ in trace)
    lift.velocity = (0.0, 0.0)  # the end of the travel
    stop = []
    for _ in range(60):
        body.control(STEP, 0.0, False, False)
        world.step()
        stop.append(body.position[1] - lift.position.y)
    assert min(stop) > -0.05  # not through the platform (a hop off a fast stop lands back on it)...
    # ...nor thrown off it (an abrupt stop from 5 m/s up lets it hop 0.13 m) or left behind (going down)
    assert max(stop) < start_gap + 0.2
    assert body.grounded and stop[-1] == pytest.approx(start_gap, abs=0.01)


def test_a_sideways_platform_carries_its_rider_and_adds_to_a_run() -> None:
    world = PhysicsWorld()
    deck = platform(world, 0.0, 0.0, half_width=4.0)
    body = body_at(world, 0.0)
    deck.velocity = (1.5, 0.0)
    for _ in range(60):
        body.control(STEP, 0.0, False, False)
        world.step()
    assert body.grounded
    assert body.position[0] - deck.position.x == pytest.approx(0.0, abs=0.05)
    assert body.velocity[0] == pytest.approx(1.5, abs=1e-6)
    run(world, body, 30, move=1.0)
    assert body.velocity[0] == pytest.approx(TUNING.run_speed + 1.5, abs=1e-6)


def test_a_jump_from_a_rising_platform_adds_its_speed() -> None:
    world = PhysicsWorld()
    lift = platform(world, 0.0, 0.0)
    body = body_at(world, 0.0)
    lift.velocity = (0.0, 3.0)
    run(world, body, 10)
    body.control(STEP, 0.0, True, True)
    assert body.jumped and body.velocity[1] == pytest.approx(TUNING.jump_speed + 3.0)


# -- state helpers ------------------------------------------------------------------
def test_a_dead_body_lets_others_pass_but_still_lies_on_the_floor() -> None:
    world = flat_world()
    corpse = body_at(world, 2.0)
    walker = body_at(world, 0.0)
    corpse.set_collides(False)
    for _ in range(90):
        corpse.control(STEP, 0.0, False, False)
        walker.control(STEP, 1.0, False, False)
        world.step()
    assert walker.position[0] > 6.0
    assert corpse.grounded and abs(corpse.position[1]) < 0.03
    corpse.set_collides(True)  # respawned
    assert corpse.shape.filter.categories == Category.PLAYER


def test_teleport_moves_and_stops_the_body() -> None:
    world = flat_world()
    body = body_at(world, 0.0)
    run(world, body, 20, move=1.0)
    body.teleport(-7.0, 0.5)
    assert body.position == (-7.0, 0.5) and body.velocity == (0.0, 0.0)
    assert body.center() == (-7.0, 0.5 + body.height / 2)
    body.remove()
    body.remove()  # twice is harmless
    assert body.body not in world.space.bodies
