"""One effect playing on its own, seekable to any time (the editor's timeline).

``seek(t)`` gives exactly the state that stepping from 0 to ``t`` gives: it
replays from the latest cached snapshot at or before ``t`` (snapshots are taken
every ``snapshot_every`` steps while stepping), never interpolates.
"""

from __future__ import annotations

import bisect

from game.particles.compiled import CompiledEffect
from game.particles.simulation import DEFAULT_DT, KernelChoice, ParticleSystem, RenderBatch


class EffectPlayer:
    def __init__(
        self,
        compiled: CompiledEffect,
        seed: int = 0,
        dt: float = DEFAULT_DT,
        position: tuple[float, float, float] = (0.0, 0.0, 0.0),
        snapshot_every: int = 30,
        max_snapshots: int = 64,
        kernels: KernelChoice = "auto",
    ) -> None:
        """kernels: which step code the system runs (see ParticleSystem)."""
        self.compiled, self.seed, self.position = compiled, seed, position
        self.system = ParticleSystem(dt, kernels=kernels)
        self.snapshot_every, self.max_snapshots = snapshot_every, max_snapshots
        self._snaps: dict[int, dict] = {}
        self.restart()

    def restart(self) -> None:
        """Back to time 0 (drops cached snapshots: the effect may have changed)."""
        self.system.clear()
        self.system.step_index = 0
        self.handle = self.system.play(self.compiled, self.position, self.seed)
        self._snaps = {0: self.system.snapshot()}

    @property
    def time(self) -> float:
        return self.system.time

    @property
    def step_index(self) -> int:
        return self.system.step_index

    def step(self, steps: int = 1) -> None:
        for _ in range(steps):
            self.system.step()
            s = self.system.step_index
            if s % self.snapshot_every == 0 and s not in self._snaps:
                if len(self._snaps) >= self.max_snapshots:
                    self._thin()
                self._snaps[s] = self.system.snapshot()

    def _thin(self) -> None:
        """Keep every other snapshot (step 0 always stays) so memory stays bounded."""
        keys = sorted(self._snaps)
        for k in keys[1::2]:
            del self._snaps[k]
        self.snapshot_every *= 2

    def seek(self, time: float) -> None:
        target = max(0, int(round(time / self.system.dt)))
        current = self.system.step_index
        if target < current or target - current > self.snapshot_every:
            keys = sorted(self._snaps)
            best = keys[bisect.bisect_right(keys, target) - 1]
            if not (current <= target and best <= current):
                self.system.restore(self._snaps[best])
        self.step(target - self.system.step_index)

    def batches(self, camera_position: tuple[float, float, float] | None = None) -> list[RenderBatch]:
        return self.system.render_batches(camera_position)
