"""Native wall loaders, run as pre-step runnables (no Python per particle).

WallLoader reproduces the tutorial's WallLoaderRunnable (WallLoader.py): on its Nt-th call
(Nt from 0), once Nt >= startTime, the wall moves by f vPlate dt with f = (Nt - startTime) /
rampTime during the ramp and 1 after it.

ServoWallLoader reproduces ServoWallLoaderRunnable (ServoWallLoader.py): once Nt > startTime it
calls applyForceToWall(interactionName, f force) with the same ramp factor f.
"""
from __future__ import annotations

import numpy as np


def _check_steps(kind: str, start_time, ramp_time) -> None:
    for name, v in (("startTime", start_time), ("rampTime", ramp_time)):
        if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < 0:
            raise ValueError(f"{kind}: {name} must be an integer >= 0 (steps), got {v!r}")
    if ramp_time == 0:
        raise ValueError(f"{kind}: rampTime must be >= 1 step, got 0")


def _vector(kind: str, name: str, v) -> np.ndarray:
    a = np.asarray([float(x) for x in v], dtype=np.float64)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{kind}: {name} must be 3 finite numbers, got {v!r}")
    return a


class WallLoader:
    """Moves wall ``wall_name`` with velocity ``velocity`` ramped up over rampTime steps."""

    def __init__(self, sim, wall_name: str, velocity, start_time: int = 0, ramp_time: int = 200):
        _check_steps("WallLoader", start_time, ramp_time)
        self.sim = sim
        self.wall = sim.wall(wall_name)
        self.velocity = _vector("WallLoader", "vPlate", velocity)
        self._v = tuple(float(c) for c in self.velocity)
        self.start_time = int(start_time)
        self.ramp_time = int(ramp_time)
        self.calls = 0  # ESyS's Nt

    def ramp_factor(self) -> float:
        nt = self.calls
        if nt < self.start_time + self.ramp_time:
            return float(nt - self.start_time) / float(self.ramp_time)
        return 1.0

    def run(self) -> None:
        if self.calls >= self.start_time:
            f = self.ramp_factor()
            dt = self.sim.dt
            vx, vy, vz = self._v
            self.sim.move_wall_by(self.wall.name, (f * vx * dt, f * vy * dt, f * vz * dt))
        self.calls += 1

    def state(self) -> dict:
        return {"calls": self.calls}


class ServoWallLoader:
    """Holds a force on the wall of interaction group ``group_name``, ramped over rampTime."""

    def __init__(self, sim, group_name: str, force, start_time: int = 0, ramp_time: int = 200):
        _check_steps("ServoWallLoader", start_time, ramp_time)
        self.sim = sim
        self.group_name = group_name
        sim.wall_group(group_name)  # validates the name
        self.force = _vector("ServoWallLoader", "force", force)
        self.start_time = int(start_time)
        self.ramp_time = int(ramp_time)
        self.calls = 0

    def run(self) -> None:
        nt = self.calls
        if nt > self.start_time:
            if nt < self.start_time + self.ramp_time:
                f = float(nt - self.start_time) / float(self.ramp_time)
            else:
                f = 1.0
            self.sim.apply_force_to_wall(self.group_name, np.array(
                [f * self.force[0], f * self.force[1], f * self.force[2]]))
        self.calls += 1

    def state(self) -> dict:
        return {"calls": self.calls}
