"""Native wall loaders do exactly what the tutorial's Python runnables (WallLoader.py,
ServoWallLoader.py) do through the ESyS API: same wall positions and particles, bit for bit."""
import numpy as np

from engine import (
    Domain,
    LinDampingPrms,
    NRotBondedWallPrms,
    NRotFrictionPrms,
    ServoWallLoader,
    Simulation,
    WallLoader,
)
from engine.geometry import random_box_pack


class PyWallLoader:
    """The tutorial's WallLoaderRunnable logic, as a Python pre-step runnable."""

    def __init__(self, sim, wall, v, start, ramp):
        self.sim, self.wall, self.v, self.start, self.ramp, self.nt = sim, wall, v, start, ramp, 0

    def run(self):
        if self.nt >= self.start:
            f = (self.nt - self.start) / self.ramp if self.nt < self.start + self.ramp else 1.0
            dt = self.sim.dt
            self.sim.move_wall_by(self.wall, [f * self.v[0] * dt, f * self.v[1] * dt,
                                              f * self.v[2] * dt])
        self.nt += 1


class PyServo:
    """The tutorial's ServoWallLoaderRunnable logic."""

    def __init__(self, sim, group, force, start, ramp):
        self.sim, self.group, self.force, self.start, self.ramp, self.nt = (
            sim, group, force, start, ramp, 0)

    def run(self):
        if self.nt > self.start:
            f = (self.nt - self.start) / self.ramp if self.nt < self.start + self.ramp else 1.0
            self.sim.apply_force_to_wall(self.group, [f * c for c in self.force])
        self.nt += 1


def _cell(native: bool) -> Simulation:
    pos, rad = random_box_pack((0, 0, 0), (8, 6, 0), 0.2, 0.4, max_insert_fails=300, seed=3,
                               periodic_x=True)
    sim = Simulation(Domain((0, 0, 0), (8, 6, 0), periodic_x=True, two_d=True), 2.0, 0.2, 0.001)
    tags = np.where(pos[:, 1] < 0.8, 2, np.where(pos[:, 1] > 5.2, 3, 1))
    sim.add_particles(pos, rad, tags=tags)
    for t in (1, 2, 3):
        sim.set_density(t, -1, 100.0)
    sim.add_wall("bottom", (0, 0, 0), (0, 1, 0))
    sim.add_wall("top", (0, 6, 0), (0, -1, 0))
    sim.add_interaction(NRotFrictionPrms("pp", 1000.0, 0.6, 100.0, True))
    sim.add_interaction(NRotBondedWallPrms("bbonds", "bottom", 1000.0, 2))
    sim.add_interaction(NRotBondedWallPrms("tbonds", "top", 1000.0, 3))
    sim.add_interaction(LinDampingPrms("damping", 1.0, 100))
    if native:
        sim.pre_step.append(ServoWallLoader(sim, "tbonds", (0, -200.0, 0), 0, 300))
        sim.pre_step.append(WallLoader(sim, "bottom", (0.5, 0, 0), 200, 100))
    else:
        sim.pre_step.append(PyServo(sim, "tbonds", (0, -200.0, 0), 0, 300))
        sim.pre_step.append(PyWallLoader(sim, "bottom", (0.5, 0, 0), 200, 100))
    return sim


def test_native_loaders_equal_python_runnables():
    a, b = _cell(True), _cell(False)
    a.run(700)
    b.run(700)
    assert np.array_equal(a.walls["top"].origin, b.walls["top"].origin)
    assert np.array_equal(a.walls["bottom"].origin, b.walls["bottom"].origin)
    assert np.array_equal(a.particles.pos, b.particles.pos)
    # the loaders did act: the bottom wall sheared, the top wall came down onto the grains
    assert a.walls["bottom"].origin[0] > 0.1
    assert a.walls["top"].origin[1] < 6.0
    # servo holds the ramped force: the top wall pushes the grains with about 200 in -y
    assert abs(a.walls["top"].force[1] + 200.0) < 20.0
