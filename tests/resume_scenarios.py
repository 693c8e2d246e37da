"""Three small models for the checkpoint/resume tests, and a command line to run the second
half of a run in a fresh process:

    python tests/resume_scenarios.py resume CHECKPOINT SERIES N_TOTAL OUT.npz

(a) ucs:       a bonded RotSphere block crushed between two walls until bonds break
(b) shear2d:   a 2D periodic frictional cell, bonded walls, servo on top, sheared bottom
(c) hopper:    a block falling through the outlet of a triangle-mesh floor; particles leave
               the domain and are removed
"""
from __future__ import annotations

import sys

import numpy as np

from engine import (
    Domain,
    FrictionPrms,
    GravityPrms,
    LinDampingPrms,
    NRotBondedWallPrms,
    NRotElasticWallPrms,
    NRotFrictionPrms,
    RotDampingPrms,
    ServoWallLoader,
    Simulation,
    WallLoader,
)
from engine.checkpoint import load_checkpoint
from engine.geometry import find_connections, random_box_pack
from engine.laws.brittle_beam import BrittleBeamPrms
from engine.laws.trimesh_wall import NRotElasticTriMeshPrms
from engine.mesh import TriMesh, add_mesh
from engine.savers import Saver, Schedule
from engine.series import SeriesFile, attach

STATE_FIELDS = ("id", "pos", "vel", "force", "angvel", "torque", "quat", "pos0", "pos_rebuild")


def ucs() -> Simulation:
    pos, rad = random_box_pack((-2, 0, -2), (2, 6, 2), 0.3, 0.6, max_insert_fails=300, seed=1)
    sim = Simulation(Domain((-10, -10, -10), (10, 10, 10)), 2.0, 0.05, 2e-5, "RotSphere")
    sim.add_particles(pos, rad)
    id1, id2 = find_connections(pos, rad, sim.particles.id, 0.001)
    sim.add_connections(id1, id2, 1)
    sim.add_wall("bottom", (0, 0, 0), (0, 1, 0))
    sim.add_wall("top", (0, 6, 0), (0, -1, 0))
    sim.add_interaction(BrittleBeamPrms("bonds", 1e5, 0.25, 100.0, 1.0, 1))
    sim.add_interaction(FrictionPrms("friction", 1e5, 0.25, 0.4, 0.6))
    sim.create_exclusion("bonds", "friction")
    sim.add_interaction(NRotElasticWallPrms("bottom_repel", "bottom", 1e5))
    sim.add_interaction(NRotElasticWallPrms("top_repel", "top", 1e5))
    sim.add_interaction(LinDampingPrms("lin", 0.002, 50))
    sim.add_interaction(RotDampingPrms("rot", 0.002, 50))
    sim.pre_step.append(WallLoader(sim, "top", (0, -0.5, 0), 0, 200))
    sim.pre_step.append(WallLoader(sim, "bottom", (0, 0.5, 0), 0, 200))
    for name, spec in (("nbonds", {"kind": "interaction_scalar", "group": "bonds",
                                   "field": "count"}),
                       ("epot", {"kind": "interaction_scalar", "group": "bonds",
                                 "field": "potential_energy"}),
                       ("ekin", {"kind": "particle_scalar", "field": "e_kin"}),
                       ("wall_force", {"kind": "wall_vector", "walls": ["bottom", "top"],
                                       "field": "Force"})):
        sim.savers.append(Saver(name, spec, Schedule(0, 10 ** 9, 1), None))
    return sim


def shear2d() -> Simulation:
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
    sim.pre_step.append(ServoWallLoader(sim, "tbonds", (0, -200.0, 0), 0, 300))
    sim.pre_step.append(WallLoader(sim, "bottom", (2.0, 0, 0), 100, 100))
    sim.savers.append(Saver("walls", {"kind": "wall_vector", "walls": ["bottom", "top"],
                                      "field": "Position"}, Schedule(0, 10 ** 9, 1), None))
    sim.savers.append(Saver("ekin", {"kind": "particle_scalar", "field": "e_kin"},
                            Schedule(0, 10 ** 9, 5), None))
    return sim


def hopper() -> Simulation:
    pos, rad = random_box_pack((-2, 0.05, -2), (2, 3, 2), 0.15, 0.3, max_insert_fails=300, seed=5)
    sim = Simulation(Domain((-3, -1, -3), (3, 4, 3)), 1.25, 0.05, 2e-4)
    sim.add_particles(pos, rad)
    nodes = np.array([[-2, 0, 0], [-2, 0, 2], [0, 0, -2], [0, 0, 0], [2, 0, -2], [2, 0, 2.0]])
    tris = np.array([[0, 3, 1], [1, 3, 5], [5, 3, 4], [3, 2, 4]])  # no floor at x<0, z<0
    add_mesh(sim, TriMesh("floor", nodes, tris))
    for name, o, n in (("left", (-2, 0, 0), (1, 0, 0)), ("right", (2, 0, 0), (-1, 0, 0)),
                       ("back", (0, 0, -2), (0, 0, 1)), ("front", (0, 0, 2), (0, 0, -1))):
        sim.add_wall(name, o, n)
        sim.add_interaction(NRotElasticWallPrms(name + "_repel", name, 1e4))
    sim.add_interaction(NRotFrictionPrms("friction", 1000.0, 0.6, 100.0, True))
    sim.add_interaction(NRotElasticTriMeshPrms("floor_repel", "floor", 1e4))
    sim.add_interaction(GravityPrms("gravity", (0, -98.1, 0)))
    sim.add_interaction(LinDampingPrms("viscosity", 0.1, 100))
    sim.savers.append(Saver("ekin", {"kind": "particle_scalar", "field": "e_kin"},
                            Schedule(0, 10 ** 9, 1), None))
    return sim


SCENARIOS = {"ucs": ucs, "shear2d": shear2d, "hopper": hopper}


def state(sim) -> dict:
    return {f: getattr(sim.particles, f).copy() for f in STATE_FIELDS}


def resume(checkpoint: str, series_path: str, n_total: int, out: str) -> None:
    sim = load_checkpoint(checkpoint)
    series = SeriesFile(series_path)
    series.truncate_after(sim.step)
    attach(sim, series)
    sim.run(n_total - sim.step)
    series.close()
    np.savez(out, **state(sim), step=sim.step)


if __name__ == "__main__":
    if sys.argv[1] == "resume":
        resume(sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5])
