"""A 5167-particle ESyS run replayed: ESyS-Particle 2.3.5 ran the tutorial's
slope_friction_floor.py (random block, NRotFriction, bonded floor, gravity, LinDamping);
we start from its t=0 snapshot and compare with its t=1000 snapshot. The snapshot stores 9
significant digits, so the start differs from ESyS's by ~1e-9 and the granular pack amplifies
that; the measured deviation after 1000 steps is 3.4e-7 in position (1.3e-5 in velocity).
"""
from pathlib import Path

import numpy as np

from engine import (
    Domain,
    GravityPrms,
    LinDampingPrms,
    NRotBondedWallPrms,
    NRotFrictionPrms,
    Simulation,
)
from engine.compat.snapshot import read_snapshot

DATA = Path(__file__).parent / "data" / "esys_replay"


def test_slope_friction_floor_replay_matches_esys():
    s0 = read_snapshot(DATA / "slope_friction_floor_t=0_1.txt.gz")
    ref = read_snapshot(DATA / "slope_friction_floor_t=1000_1.txt.gz")
    sim = Simulation(Domain((-20, -20, -20), (20, 20, 20)), 2.5, 0.1, 1e-4)
    sim.add_particles(s0["pos"], s0["rad"], mass=s0["mass"], ids=s0["id"], tags=s0["tag"],
                      vel=s0["vel"])
    sim.add_wall("floor", (0, 0, 0), (0, 1, 0))
    sim.add_interaction(NRotFrictionPrms("friction", 1000.0, 0.6, 100.0, True))
    sim.add_interaction(NRotBondedWallPrms("floor_bonds", "floor", 10000.0, 12321))
    sim.add_interaction(GravityPrms("gravity", (0, -9.81, 0)))
    sim.add_interaction(LinDampingPrms("viscosity", 0.1, 100))
    sim.run(1000)
    p = sim.particles
    o, q = np.argsort(ref["id"]), np.argsort(p.id)
    assert np.array_equal(ref["id"][o], p.id[q])
    dx = np.abs(ref["pos"][o] - p.pos[q]).max()
    dv = np.abs(ref["vel"][o] - p.vel[q]).max()
    moved = np.abs(ref["pos"][o] - s0["pos"][np.argsort(s0["id"])]).max()
    assert moved > 1e-3  # the block really moved
    assert dx < 2e-6, dx
    assert dv < 1e-4, dv
