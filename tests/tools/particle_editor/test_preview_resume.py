"""An edit resumes the effect at its loop position, at a cost that does not grow with the
preview's time (issue 17 item 2); the simulation keeps to its share of the time."""

from __future__ import annotations

import pytest

from game.particles.player import EffectPlayer
from tools.particle_editor.document import PRESETS, EffectDocument
from tools.particle_editor.preview import Simulation, loop_of, resume_time

DT = 1 / 60


@pytest.mark.parametrize("preset", PRESETS)
def test_resume_time_is_bounded_and_keeps_the_loop_position(preset: str) -> None:
    effect = EffectDocument.from_preset(preset).effect
    settle, period = loop_of(effect, DT)
    for t in (0.5, 1.0, 7.3, 600.0, 3600.25):
        r = resume_time(effect, t, DT)
        assert r <= settle + (period or 0.0) + DT
        if period is None:
            assert r == pytest.approx(min(t, settle))
        elif t < settle + period:
            assert r == pytest.approx(t)
        else:
            phase = (round(t / DT) - round(r / DT)) % round(period / DT)
            assert phase == 0  # the same position in the loop


def test_loop_of_combines_emitters() -> None:
    doc = EffectDocument.from_preset("fire")  # two looping emitters of 1 s, embers live up to 1.8 s
    settle, period = loop_of(doc.effect, DT)
    assert period == pytest.approx(1.0) and settle == pytest.approx(1.8)
    doc.set("emitters[1]", "emission.duration", 1.5)
    assert loop_of(doc.effect, DT)[1] == pytest.approx(3.0)  # common period of 1 s and 1.5 s
    explosion = EffectDocument.from_preset("explosion").effect  # nothing loops: it ends
    settle, period = loop_of(explosion, DT)
    assert period is None and 2.0 < settle < 10.0


def _steps_for_an_edit(t: float) -> int:
    """Steps the preview's simulation takes to show an edited fire when it was at ``t``."""
    doc = EffectDocument.from_preset("fire")
    sim = Simulation(threaded=False)
    sim.set_effect(doc.compiled())
    sim.settle()
    sim.player.system.step_index = round(t / DT)  # as if it had played that long (stepping 600 s takes minutes)
    doc.set("emitters[0]", "emission.rate", 50.0)
    counted = []
    step = EffectPlayer.step

    def counting(self, steps: int = 1) -> None:
        counted.append(steps)
        assert sum(counted) < 2000, "the edit replays the effect from 0"
        step(self, steps)

    EffectPlayer.step = counting
    try:
        sim.set_effect(doc.compiled())
        sim.settle()
    finally:
        EffectPlayer.step = step
    assert sim.player.compiled.effect.emitters[0].emission.rate.keys == [(0.0, 50.0)]
    return sum(counted)


def test_an_edit_costs_the_same_at_1_s_and_at_600_s() -> None:
    early, late = _steps_for_an_edit(2.0), _steps_for_an_edit(600.0)
    assert late <= early + 1 and late <= 3 * 60  # at most settle + one loop: 2.8 s of steps
    assert _steps_for_an_edit(3600.0) <= early + 1


def test_edits_during_a_catch_up_do_not_restart_it() -> None:
    """A drag edits every frame: the running catch-up finishes, then one more starts for
    the latest edit (never one per keystroke)."""
    import time

    doc = EffectDocument.from_preset("fire")
    sim = Simulation(threaded=False)
    sim.set_effect(doc.compiled())
    sim.settle()
    sim.player.system.step_index = 6000
    started = []
    original = sim._start_job
    sim._start_job = lambda t: (started.append(t), original(t))[1]
    step = EffectPlayer.step

    def slow(self: EffectPlayer, steps: int = 1) -> None:
        time.sleep(0.001 * steps)  # 1 ms a step: the catch-up (~170 steps) outlasts a frame's budget
        step(self, steps)

    EffectPlayer.step = slow  # type: ignore[method-assign]
    try:
        for rate in (50.0, 51.0, 52.0, 53.0):
            doc.set("emitters[0]", "emission.rate", rate, merge="drag")
            sim.set_effect(doc.compiled())
            sim.work()
    finally:
        EffectPlayer.step = step  # type: ignore[method-assign]
    sim.settle()
    assert len(started) == 2
    assert sim.player.compiled.effect.emitters[0].emission.rate.keys == [(0.0, 53.0)]


def test_the_simulation_keeps_to_its_share_of_the_time() -> None:
    import time

    doc = EffectDocument.from_preset("sparks")
    sim = Simulation(threaded=False)
    sim.set_effect(doc.compiled())
    sim.settle()
    slow = sim.player.step

    def expensive(steps: int = 1) -> None:
        time.sleep(0.02 * steps)  # a step costing 20 ms: more than real time allows at 60 steps/s
        slow(steps)

    sim.player.step = expensive
    sim.share = 0.3
    t0, busy = time.perf_counter(), 0.0
    while time.perf_counter() - t0 < 1.5:
        w0 = time.perf_counter()
        sim.work()
        busy += time.perf_counter() - w0
        time.sleep(0.01)  # the rest of a UI frame
    assert busy / (time.perf_counter() - t0) < 0.45  # about its share, not all the time
    assert sim.stats.sim_rate < 0.6  # slow motion instead
