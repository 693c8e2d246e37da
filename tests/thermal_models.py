"""Small models of the thermal family (tests/test_thermal_laws.py): RotThermalSpheres of unequal
radius and temperature poured into a box under RotThermalFriction, or a bonded block
(RotThermalBond) that falls and breaks up among free spheres (RotThermalElastic), both with
dembatch's optional heat step (conduction, frictional heating, thermal expansion). Run as a
script: ``thermal_models.py MODEL STEPS OUT.npz`` (under mpiexec -n N on N ranks) writes the
whole state at the end, in id order."""
from __future__ import annotations

import sys

import numpy as np

FIELDS = ("id", "pos", "vel", "angvel", "angvel_t", "quat", "rad", "temperature",
          "heat_frict", "heat_trans")


def _box(sim):
    from engine import NRotElasticWallPrms
    for name, o, n in (("floor", (0, 0, 0), (0, 1, 0)), ("left", (-2, 0, 0), (1, 0, 0)),
                       ("right", (2, 0, 0), (-1, 0, 0)), ("back", (0, 0, -2), (0, 0, 1)),
                       ("front", (0, 0, 2), (0, 0, -1))):
        sim.add_wall(name, o, n)
        sim.add_interaction(NRotElasticWallPrms(name + "_repel", name, 2000.0))


#: break forces of the bonded model: some bonds break as the block lands, most hold
BRK = 400.0


def build(model: str):
    from engine import (
        Domain,
        GravityPrms,
        RotThermalBondPrms,
        RotThermalElasticPrms,
        RotThermalFrictionPrms,
        Simulation,
    )
    from engine.geometry import find_connections, random_box_pack
    pos, rad = random_box_pack((-2, 0.5, -2), (2, 4, 2), 0.25, 0.5, max_insert_fails=300,
                               seed=5)
    n = len(rad)
    rng = np.random.default_rng(2)
    sim = Simulation(Domain((-5, -2, -5), (5, 7, 5)), 1.5, 0.1, 1e-3, "RotThermalSphere")
    temperature = rng.uniform(10.0, 50.0, n)
    thermal = {"temperature": temperature, "temperature_ini": temperature,
               "heat_capacity": rng.uniform(0.5, 2.0, n),
               "expansion": np.column_stack([np.zeros(n), rng.uniform(0, 1e-3, n),
                                             np.zeros(n)])}
    sim.add_particles(pos, rad, vel=rng.normal(0, 0.5, (n, 3)),
                      angvel=rng.normal(0, 2.0, (n, 3)), thermal=thermal)
    if model == "thermal-friction":
        sim.add_interaction(RotThermalFrictionPrms("contacts", 1e4, 0.4, 0.6, 5e3, 0.05))
    elif model == "thermal-bonded":
        id1, id2 = find_connections(pos, rad, sim.particles.id, 0.05)
        low = (pos[id1, 1] < 2.5) & (pos[id2, 1] < 2.5)
        sim.add_connections(id1[low], id2[low], 1)
        sim.add_interaction(RotThermalBondPrms("bonds", 1e4, 5e3, 50.0, 50.0, BRK, BRK, BRK / 4,
                                               BRK / 4, 0.05, 1))
        sim.add_interaction(RotThermalElasticPrms("contacts", 1e4, 0.05))
        sim.create_exclusion("bonds", "contacts")
    else:
        raise ValueError(f"unknown model {model!r}")
    _box(sim)
    sim.add_interaction(GravityPrms("gravity", (0, -9.81, 0)))
    sim.set_dt(1e-3)                 # after the groups: the thermal friction law gets dt
    sim.heat_step = True
    return sim


def main() -> None:
    from engine.parallel import make_parallel, world
    model, steps, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    sim = make_parallel(build(model), world())
    sim.run(steps)
    g = sim.global_simulation()
    if g is None:
        return
    res = {f: getattr(g.particles, f) for f in FIELDS}
    res["ranks"] = np.array(sim.n_ranks)
    res["bonds"] = np.array(sum(b.n for b in g.bond_groups))
    np.savez(out, **res)


if __name__ == "__main__":
    main()
