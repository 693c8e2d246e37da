"""Run one of the small models of resume_scenarios.py (or scenario-ucs, scenario-shearcell,
scenario-hopper: the standard scenarios at test_scenarios.SMALL's size) on however many ranks
this was launched with (``mpiexec -n N python tests/mpi_driver.py ...``, or plainly for one
process):

    mpi_driver.py MODEL STEPS OUT.npz [--checkpoint STEP PATH] [--resume PATH] [--dims X,Y,Z]

Writes the whole state at the end (gathered on rank 0, by particle id), the recorded series
and, with --checkpoint, a checkpoint at STEP. --resume continues from a checkpoint instead of
building the model.
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np

# run as a script, this file's directory (tests/) is sys.path[0]
from resume_scenarios import SCENARIOS, STATE_FIELDS
from test_scenarios import SMALL

from engine.checkpoint import load_checkpoint, save_checkpoint
from engine.parallel import make_parallel, world


def mixed_rot():
    """RotSpheres: NRotBond in the lower half, RotFriction elsewhere (excluded where bonded),
    the two halves pushed into each other; gravity, walls, a loader, both dampings."""
    from engine import (
        Domain,
        GravityPrms,
        LinDampingPrms,
        NRotElasticWallPrms,
        RotDampingPrms,
        RotFrictionPrms,
        Simulation,
        WallLoader,
    )
    from engine.geometry import find_connections, random_box_pack
    from engine.laws.nrot_bond import NRotBondPrms
    from engine.savers import Saver, Schedule
    pos, rad = random_box_pack((-3, 0, -3), (3, 6, 3), 0.3, 0.6, max_insert_fails=300, seed=7)
    sim = Simulation(Domain((-10, -10, -10), (10, 12, 10)), 2.0, 0.05, 1e-4, "RotSphere")
    sim.add_particles(pos, rad, vel=np.column_stack([np.zeros(len(rad)), -np.sign(
        pos[:, 1] - 3.0), np.zeros(len(rad))]) * 0.5)
    id1, id2 = find_connections(pos, rad, sim.particles.id, 0.01)
    low = (pos[id1, 1] < 3.0) & (pos[id2, 1] < 3.0)
    sim.add_connections(id1[low], id2[low], 1)
    sim.add_wall("floor", (0, -1, 0), (0, 1, 0))
    sim.add_wall("top", (0, 7, 0), (0, -1, 0))
    sim.add_interaction(NRotBondPrms("bonds", 1e4, 0.02, 1))
    sim.add_interaction(RotFrictionPrms("fric", 1e4, 0.4, 0.6, 1e4))
    sim.create_exclusion("bonds", "fric")
    sim.add_interaction(NRotElasticWallPrms("floor_repel", "floor", 1e4))
    sim.add_interaction(NRotElasticWallPrms("top_repel", "top", 1e4))
    sim.add_interaction(GravityPrms("gravity", (0, -9.81, 0)))
    sim.add_interaction(LinDampingPrms("lin", 0.01, 50))
    sim.add_interaction(RotDampingPrms("rot", 0.01, 50))
    sim.pre_step.append(WallLoader(sim, "top", (0, -1.0, 0), 0, 100))
    for name, spec in (("nbonds", {"kind": "interaction_scalar", "group": "bonds",
                                   "field": "count"}),
                       ("epot", {"kind": "interaction_scalar", "group": "bonds",
                                 "field": "potential_energy"}),
                       ("touching", {"kind": "interaction_scalar", "group": "fric",
                                     "field": "count"}),
                       ("ekin", {"kind": "particle_scalar", "field": "e_kin"}),
                       ("walls", {"kind": "wall_vector", "walls": ["floor", "top"],
                                  "field": "Force"})):
        sim.savers.append(Saver(name, spec, Schedule(0, 10 ** 9, 5), None))
    return sim


def elastic2d():
    """2D NRotElastic discs poured onto a floor between two walls, not periodic."""
    from engine import (
        Domain,
        GravityPrms,
        LinDampingPrms,
        NRotElasticPrms,
        NRotElasticWallPrms,
        Simulation,
    )
    from engine.geometry import random_box_pack
    from engine.savers import Saver, Schedule
    pos, rad = random_box_pack((0, 1, 0), (12, 7, 0), 0.2, 0.4, max_insert_fails=300, seed=11)
    sim = Simulation(Domain((-1, -1, 0), (13, 9, 0), two_d=True), 1.0, 0.1, 1e-3)
    sim.add_particles(pos, rad)
    sim.set_density(0, -1, 10.0)
    for name, o, n in (("floor", (0, 0, 0), (0, 1, 0)), ("left", (0, 0, 0), (1, 0, 0)),
                       ("right", (12, 0, 0), (-1, 0, 0))):
        sim.add_wall(name, o, n)
        sim.add_interaction(NRotElasticWallPrms(name + "_repel", name, 1e3))
    sim.add_interaction(NRotElasticPrms("elastic", 1e3))
    sim.add_interaction(GravityPrms("gravity", (0, -9.81, 0)))
    sim.add_interaction(LinDampingPrms("lin", 0.05, 50))
    sim.savers.append(Saver("ekin", {"kind": "particle_scalar", "field": "e_kin"},
                            Schedule(0, 10 ** 9, 5), None))
    sim.savers.append(Saver("count", {"kind": "interaction_scalar", "group": "elastic",
                                      "field": "count"}, Schedule(0, 10 ** 9, 5), None))
    return sim


def plugin_walton_braun():
    """A law registered by the tests themselves (tests/plugin_law.py)."""
    import plugin_law
    return plugin_law.build()


EXTRA = {"mixed_rot": mixed_rot, "elastic2d": elastic2d, "plugin_walton_braun": plugin_walton_braun}


class Recorder:
    def __init__(self):
        self.rows = []

    def write(self, step, value):
        self.rows.append(np.concatenate([[step], np.atleast_1d(value)]))


def whole(sim):
    return sim.global_simulation() if sim.comm is not None else sim


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("model")
    ap.add_argument("steps", type=int)
    ap.add_argument("out")
    ap.add_argument("--checkpoint", nargs=2)
    ap.add_argument("--resume")
    ap.add_argument("--dims")
    ap.add_argument("--perturb", type=float, default=0.0,
                    help="move the first particle by this much in x (chaos reference)")
    a = ap.parse_args()
    comm = world()
    if a.resume:
        sim = load_checkpoint(a.resume)
    elif a.model.startswith("scenario-"):       # the standard scenarios, small
        from engine.scenarios import SCENARIOS as STANDARD
        from engine.scenarios import resolve
        name = a.model[len("scenario-"):]
        sim = STANDARD[name].build(resolve(name, dict(SMALL[name], **{"time.steps": a.steps})))
    elif a.model in EXTRA:
        sim = EXTRA[a.model]()
    else:
        sim = SCENARIOS[a.model]()
    if a.perturb:
        sim.particles.pos[0, 0] += a.perturb
    recs = {}
    for s in sim.savers:
        recs[s.name] = s.sink = Recorder()
    dims = [int(v) for v in a.dims.split(",")] if a.dims else None
    sim = make_parallel(sim, comm, dims)
    ck_step = int(a.checkpoint[0]) if a.checkpoint else -1
    sim.start()
    sim_n0 = whole(sim).particles.n if sim.comm is None or sim.rank == 0 else 0
    if sim.comm is not None and sim.rank != 0:
        whole(sim)
    bond_counts = []
    trace = []
    while sim.step < a.steps:
        sim.step_once()
        if sim.step == ck_step:
            g = whole(sim)
            if g is not None:
                save_checkpoint(g, a.checkpoint[1])
        if os.environ.get("DRIVER_TRACE"):
            g = whole(sim)
            if g is not None:
                trace.append(g.particles.pos.copy() if g.particles.n == sim_n0 else
                             np.full((sim_n0, 3), np.nan))
        if sim.bond_groups:
            n = sum(sim.reduce_sum(b.s1[sim.counted_here(b.s1, b.s2)].shape[0])
                    for b in sim.bond_groups)
            bond_counts.append(n)
    if os.environ.get("DRIVER_DEBUG") and sim.comm is not None:
        print(f"rank {sim.rank}: owned {sim.n_owned} local {sim.particles.n} dims "
              f"{sim.decomposition.dims} builds {sim.neighbours.n_builds} rebalances "
              f"{sim.n_rebalances}", file=sys.stderr)
    g = whole(sim)
    if g is None:
        return
    out = {f: getattr(g.particles, f) for f in STATE_FIELDS}
    for name, r in recs.items():
        out["series_" + name] = np.array(r.rows)
    out["bonds"] = np.array(bond_counts)
    out["n_removed"] = g.n_removed
    out["walls"] = np.array([w.origin for w in g.walls.values()])
    out["sphere_bodies"] = np.array([np.concatenate([b.centre, b.force])
                                     for b in getattr(g, "sphere_bodies", {}).values()])
    out["comm_seconds"] = sim.comm_timer.seconds if sim.comm is not None else 0.0
    if trace:
        out["trace"] = np.array(trace)
    out["ranks"] = 1 if comm is None else comm.Get_size()
    np.savez(a.out, **out)


if __name__ == "__main__":
    main()
