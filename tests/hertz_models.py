"""Small models for the Hertzian laws (tests/test_hertzian_laws.py): RotSpheres of unequal radius,
spinning, falling into a box and settling under one Hertzian contact law. Run as a script it is
tests/mpi_driver.py with these models added (``hertz_models.py MODEL STEPS OUT.npz ...``)."""
from __future__ import annotations

import numpy as np

LAWS = {
    "HertzianElasticPrms": lambda m: m.HertzianElasticPrms("contacts", 1e4, 0.3),
    "HertzianViscoElasticPrms": lambda m: m.HertzianViscoElasticPrms("contacts", 0.01, 1e4, 0.3),
    "HertzianViscoElasticFrictionPrms":
        lambda m: m.HertzianViscoElasticFrictionPrms("contacts", 0.01, 1e4, 0.3, 0.4, 500.0),
    "HertzMindlinPrms": lambda m: m.HertzMindlinPrms("contacts", 1e4, 0.3, 0.4),
}


def build(law: str):
    """About 150 spinning spheres poured into a box (walls, gravity, light damping)."""
    import engine
    from engine import Domain, GravityPrms, LinDampingPrms, NRotElasticWallPrms, Simulation
    from engine.geometry import random_box_pack
    from engine.savers import Saver, Schedule
    pos, rad = random_box_pack((-2, 0.5, -2), (2, 4, 2), 0.25, 0.5, max_insert_fails=300,
                               seed=5)
    sim = Simulation(Domain((-5, -2, -5), (5, 7, 5)), 1.5, 0.1, 1e-3, "RotSphere")
    rng = np.random.default_rng(1)
    sim.add_particles(pos, rad, vel=rng.normal(0, 0.5, (len(rad), 3)),
                      angvel=rng.normal(0, 2.0, (len(rad), 3)))
    sim.add_interaction(LAWS[law](engine))
    for name, o, n in (("floor", (0, 0, 0), (0, 1, 0)), ("left", (-2, 0, 0), (1, 0, 0)),
                       ("right", (2, 0, 0), (-1, 0, 0)), ("back", (0, 0, -2), (0, 0, 1)),
                       ("front", (0, 0, 2), (0, 0, -1))):
        sim.add_wall(name, o, n)
        sim.add_interaction(NRotElasticWallPrms(name + "_repel", name, 2000.0))
    sim.add_interaction(GravityPrms("gravity", (0, -9.81, 0)))
    sim.add_interaction(LinDampingPrms("damping", 0.2, 50))
    for name, spec in (("count", {"kind": "interaction_scalar", "group": "contacts",
                                  "field": "count"}),
                       ("ekin", {"kind": "particle_scalar", "field": "e_kin"})):
        sim.savers.append(Saver(name, spec, Schedule(0, 10 ** 9, 10), None))
    return sim


if __name__ == "__main__":
    from functools import partial

    import mpi_driver
    for law in LAWS:
        mpi_driver.EXTRA["hertz-" + law] = partial(build, law)
    mpi_driver.main()
