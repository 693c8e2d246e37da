"""Small models for the damping and body-force laws of engine/laws/local_damping.py (and the
others of tests/test_damping_laws.py), run serially, through a checkpoint and on two MPI ranks
(through tests/mpi_driver.py: ``MODELS`` is added to its models)."""
from __future__ import annotations

import numpy as np


def local_damping():
    """RotSpheres with friction and spin falling into a box onto a floor; gravity,
    LocalDamping and RotLocalDamping."""
    from engine import (
        Domain,
        GravityPrms,
        LocalDampingPrms,
        NRotElasticWallPrms,
        RotFrictionPrms,
        RotLocalDampingPrms,
        Simulation,
    )
    from engine.geometry import random_box_pack
    from engine.savers import Saver, Schedule
    pos, rad = random_box_pack((-3, 0.5, -3), (3, 5, 3), 0.25, 0.5, max_insert_fails=300,
                               seed=5)
    sim = Simulation(Domain((-6, -2, -6), (6, 8, 6)), 1.5, 0.1, 5e-4, "RotSphere")
    rng = np.random.default_rng(2)
    sim.add_particles(pos, rad, vel=rng.normal(0.0, 0.5, (len(rad), 3)),
                      angvel=rng.normal(0.0, 2.0, (len(rad), 3)))
    for name, o, n in (("floor", (0, 0, 0), (0, 1, 0)), ("left", (-3, 0, 0), (1, 0, 0)),
                       ("right", (3, 0, 0), (-1, 0, 0)), ("back", (0, 0, -3), (0, 0, 1)),
                       ("front", (0, 0, 3), (0, 0, -1))):
        sim.add_wall(name, o, n)
        sim.add_interaction(NRotElasticWallPrms(name + "_repel", name, 5000.0))
    sim.add_interaction(RotFrictionPrms("fric", 5000.0, 0.4, 0.6, 2000.0))
    sim.add_interaction(GravityPrms("gravity", (0, -9.81, 0)))
    sim.add_interaction(LocalDampingPrms("local", 0.3))
    sim.add_interaction(RotLocalDampingPrms("rotlocal", 0.3))
    sim.savers.append(Saver("ekin", {"kind": "particle_scalar", "field": "e_kin"},
                            Schedule(0, 10 ** 9, 10), None))
    return sim


def abc_damping():
    """Spheres falling into a box onto a floor, damped by an absorbing boundary at the left
    wall (strongly near it, little far from it); gravity, NRotElastic contacts."""
    from engine import (
        ABCDampingPrms,
        Domain,
        GravityPrms,
        NRotElasticPrms,
        NRotElasticWallPrms,
        Simulation,
    )
    from engine.geometry import random_box_pack
    from engine.savers import Saver, Schedule
    pos, rad = random_box_pack((-3, 0.5, -3), (3, 5, 3), 0.25, 0.5, max_insert_fails=300,
                               seed=6)
    sim = Simulation(Domain((-6, -2, -6), (6, 8, 6)), 1.5, 0.1, 5e-4)
    rng = np.random.default_rng(3)
    sim.add_particles(pos, rad, vel=rng.normal(0.0, 0.5, (len(rad), 3)))
    for name, o, n in (("floor", (0, 0, 0), (0, 1, 0)), ("left", (-3, 0, 0), (1, 0, 0)),
                       ("right", (3, 0, 0), (-1, 0, 0)), ("back", (0, 0, -3), (0, 0, 1)),
                       ("front", (0, 0, 3), (0, 0, -1))):
        sim.add_wall(name, o, n)
        sim.add_interaction(NRotElasticWallPrms(name + "_repel", name, 5000.0))
    sim.add_interaction(NRotElasticPrms("elastic", 5000.0))
    sim.add_interaction(GravityPrms("gravity", (0, -9.81, 0)))
    sim.add_interaction(ABCDampingPrms("ABCDamping", "abc", 5.0, 100, (0, 0, 0), (-3, 0, 0),
                                       (1, 0, 0), 0.5))
    sim.savers.append(Saver("ekin", {"kind": "particle_scalar", "field": "e_kin"},
                            Schedule(0, 10 ** 9, 10), None))
    return sim


def buoyancy():
    """The abc_damping box with LinDamping instead, half filled with a fluid: buoyancy."""
    from engine import BuoyancyPrms, LinDampingPrms
    sim = abc_damping()
    sim.add_interaction(BuoyancyPrms("buoy", (0, -9.81, 0), 0.15, 2.0))
    sim.add_interaction(LinDampingPrms("lin", 0.05, 100))
    return sim


MODELS = {"local_damping": local_damping, "abc_damping": abc_damping, "buoyancy": buoyancy}
