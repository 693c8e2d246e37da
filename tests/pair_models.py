"""Small models for the laws of tests/test_pair_laws.py (HertzMindlinVisco, LinearDashpot,
VWFriction, the elastic sphere body): spheres of unequal radius poured into a box and settling
under one law (its group is called "contacts"). Run as a script it is tests/mpi_driver.py with
these models added (``pair_models.py MODEL STEPS OUT.npz ...``)."""
from __future__ import annotations

import numpy as np


def _hertz_mindlin_visco(m, sim):
    sim.add_interaction(m.HertzMindlinViscoPrms("contacts", 1e4, 0.3, 0.4, 0.6))


def _linear_dashpot(m, sim):
    sim.add_interaction(m.NRotElasticPrms("elastic", 1e4, scaling=False))
    sim.add_interaction(m.LinearDashpotPrms("contacts", 2.0, 1.05))


def _vw_friction(m, sim):
    # as ESyS 2.3.5: the group's time step is 0 until set after the group exists
    sim.add_interaction(m.VWFrictionPrms("contacts", 1e4, 0.5, 5e3, 0.5))
    sim.set_dt(sim.dt)


def _vw_friction_weakening(m, sim):
    sim.add_interaction(m.VWFrictionPrms("contacts", 1e4, 0.5, 5e3, 0.5,
                                         velocity_weakening=True))


def _sphere_body(m, sim):
    sim.add_interaction(m.NRotElasticPrms("elastic", 1e4, scaling=False))
    sim.add_interaction(m.LinearDashpotPrms("dashpot", 2.0, 1.05))
    sim.add_sphere_body("ball", (0.3, 0.4, -0.2), 1.0)
    sim.add_interaction(m.NRotElasticSphereBodyPrms("contacts", "ball", 2000.0))


LAWS = {
    "HertzMindlinViscoPrms": (_hertz_mindlin_visco, "RotSphere"),
    "LinearDashpotPrms": (_linear_dashpot, "NRotSphere"),
    "VWFrictionPrms": (_vw_friction, "NRotSphere"),
    "VWFrictionPrms-weakening": (_vw_friction_weakening, "NRotSphere"),
    "NRotElasticSphereBodyPrms": (_sphere_body, "NRotSphere"),
}


def build(law: str):
    """About 150 spheres poured into a box (walls, gravity, light damping) with one law."""
    import engine
    from engine import Domain, GravityPrms, LinDampingPrms, NRotElasticWallPrms, Simulation
    from engine.geometry import random_box_pack
    from engine.savers import Saver, Schedule
    add, particle_type = LAWS[law]
    pos, rad = random_box_pack((-2, 0.5, -2), (2, 4, 2), 0.25, 0.5, max_insert_fails=300,
                               seed=5)
    if law == "NRotElasticSphereBodyPrms":    # room for the body
        keep = np.linalg.norm(pos - (0.3, 0.4, -0.2), axis=1) > 1.0 + rad
        pos, rad = pos[keep], rad[keep]
    sim = Simulation(Domain((-5, -2, -5), (5, 7, 5)), 1.5, 0.1, 1e-3, particle_type)
    rng = np.random.default_rng(1)
    sim.add_particles(pos, rad, vel=rng.normal(0, 0.5, (len(rad), 3)),
                      angvel=rng.normal(0, 2.0, (len(rad), 3)))
    add(engine, sim)
    for name, o, n in (("floor", (0, 0, 0), (0, 1, 0)), ("left", (-2, 0, 0), (1, 0, 0)),
                       ("right", (2, 0, 0), (-1, 0, 0)), ("back", (0, 0, -2), (0, 0, 1)),
                       ("front", (0, 0, 2), (0, 0, -1))):
        sim.add_wall(name, o, n)
        sim.add_interaction(NRotElasticWallPrms(name + "_repel", name, 2000.0))
    sim.add_interaction(GravityPrms("gravity", (0, -9.81, 0)))
    sim.add_interaction(LinDampingPrms("damping", 0.2, 50))
    specs = [("ekin", {"kind": "particle_scalar", "field": "e_kin"}),
             ("floor_force", {"kind": "wall_vector", "walls": ["floor"], "field": "Force"})]
    if law != "NRotElasticSphereBodyPrms":
        specs.append(("count", {"kind": "interaction_scalar", "group": "contacts",
                                "field": "count"}))
    for name, spec in specs:
        sim.savers.append(Saver(name, spec, Schedule(0, 10 ** 9, 10), None))
    return sim


if __name__ == "__main__":
    from functools import partial

    import mpi_driver
    for law in LAWS:
        mpi_driver.EXTRA["pair-" + law] = partial(build, law)
    mpi_driver.main()
