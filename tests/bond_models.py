"""Small bonded models for the bond laws RotBondPrms, NRotShortBondPrms and CappedNRotBondPrms
(tests/test_bond_laws.py): a bonded block of spheres of unequal radius squeezed by a wall
loader, some bonds breaking, the broken pairs then meeting through an unbonded group (excluded
where bonded). Run as a script it is tests/mpi_driver.py with these models added
(``bond_models.py MODEL STEPS OUT.npz ...``)."""
from __future__ import annotations

import numpy as np

#: law -> (particle type, bond parameters, unbonded parameters) built from the engine module
LAWS = {
    "RotBondPrms": ("RotSphere",
                    lambda m: m.RotBondPrms("bonds", 2e4, 8e3, 8e3, 2e4, 150.0, 150.0, 150.0,
                                            150.0, 1),
                    lambda m: m.RotFrictionPrms("contacts", 1e4, 0.4, 0.6, 1e4)),
    "NRotShortBondPrms": ("NRotSphere",
                          lambda m: m.NRotShortBondPrms("bonds", 1e4, 0.002, 1),
                          lambda m: m.NRotElasticPrms("contacts", 1e4)),
    "CappedNRotBondPrms": ("NRotSphere",
                           lambda m: m.CappedNRotBondPrms("bonds", 1e4, 0.002, 0.001, 1),
                           lambda m: m.NRotElasticPrms("contacts", 1e4)),
}


def build(law: str):
    """About 100 spheres in a block, bonded where within 0.002 of touching, squeezed from the
    top; gravity, light damping; the bond count and energy recorded."""
    import engine
    from engine import (
        Domain,
        GravityPrms,
        LinDampingPrms,
        NRotElasticWallPrms,
        Simulation,
        WallLoader,
    )
    from engine.geometry import find_connections, random_box_pack
    from engine.savers import Saver, Schedule
    ptype, bond, contact = LAWS[law]
    pos, rad = random_box_pack((-2, 0, -2), (2, 4, 2), 0.3, 0.6, max_insert_fails=300, seed=11)
    sim = Simulation(Domain((-8, -8, -8), (8, 10, 8)), 2.0, 0.05, 1e-4, ptype)
    rng = np.random.default_rng(3)
    kw = {"angvel": rng.normal(0, 0.5, (len(rad), 3))} if ptype == "RotSphere" else {}
    sim.add_particles(pos, rad, vel=rng.normal(0, 0.05, (len(rad), 3)), **kw)
    id1, id2 = find_connections(pos, rad, sim.particles.id, 0.002)
    sim.add_connections(id1, id2, 1)
    sim.add_wall("floor", (0, -0.1, 0), (0, 1, 0))
    sim.add_wall("top", (0, 4.1, 0), (0, -1, 0))
    sim.add_interaction(bond(engine))
    sim.add_interaction(contact(engine))
    sim.create_exclusion("bonds", "contacts")
    sim.add_interaction(NRotElasticWallPrms("floor_repel", "floor", 1e4))
    sim.add_interaction(NRotElasticWallPrms("top_repel", "top", 1e4))
    sim.add_interaction(GravityPrms("gravity", (0, -9.81, 0)))
    sim.add_interaction(LinDampingPrms("lin", 0.02, 50))
    sim.pre_step.append(WallLoader(sim, "top", (0, -5.0, 0), 0, 100))
    for name, spec in (("nbonds", {"kind": "interaction_scalar", "group": "bonds",
                                   "field": "count"}),
                       ("epot", {"kind": "interaction_scalar", "group": "bonds",
                                 "field": "potential_energy"}),
                       ("ekin", {"kind": "particle_scalar", "field": "e_kin"})):
        sim.savers.append(Saver(name, spec, Schedule(0, 10 ** 9, 10), None))
    return sim


if __name__ == "__main__":
    from functools import partial

    import mpi_driver
    for law in LAWS:
        mpi_driver.EXTRA["bond-" + law] = partial(build, law)
    mpi_driver.main()
