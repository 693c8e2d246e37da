"""Scenario shearcell: the tutorial's 2D annular shear cell (shearcell.py, seed section 3.4).

A 2D periodic-in-x cell (width x height) of frictional NRotSpheres (RandomBoxPacker, radii
min..max, seed) of high density (quasi-static conditions), with the particles within
walls.bond_layer of the bottom and top walls bonded to them (NRotBondedWall). A servo
(ServoWallLoader) holds the top wall at servo.normal_force, ramped over servo.ramp_steps; after
shear.start_steps the bottom wall moves in +x at shear.speed, ramped over shear.ramp_steps.
LinDamping. Recorded every time.save_every steps: both walls' positions and forces, and the
kinetic energy.
"""
from __future__ import annotations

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
from engine.savers import Saver, Schedule
from engine.scenarios.laws import LawSlot
from engine.scenarios.schema import Param

SCHEMA = {
    "cell.width": Param(10.0, float, 0, None, "periodic x length", True),
    "cell.height": Param(10.0, float, 0, None, "distance between the walls", True),
    "packing.min_radius": Param(0.1, float, 0, None, "RandomBoxPacker minRadius", True),
    "packing.max_radius": Param(0.5, float, 0, None, "RandomBoxPacker maxRadius", True),
    "packing.max_insert_fails": Param(1000, int, 1, None, "RandomBoxPacker maxInsertFails"),
    "packing.seed": Param(0, int, 0, None, "packing random seed"),
    "particles.density": Param(100.0, float, 0, None, "setParticleDensity Density", True),
    "friction.normal_k": Param(1000.0, float, 0, None, "NRotFriction normalK", True),
    "friction.shear_k": Param(100.0, float, 0, None, "NRotFriction shearK"),
    "friction.dynamic_mu": Param(0.6, float, 0, None, "NRotFriction dynamicMu"),
    "walls.bond_k": Param(1000.0, float, 0, None, "NRotBondedWall normalK", True),
    "walls.bond_layer": Param(1.0, float, 0, None, "thickness bonded to each wall", True),
    "servo.normal_force": Param(1000.0, float, 0, None, "force held on the top wall", True),
    "servo.ramp_steps": Param(5000, int, 1, None, "ServoWallLoader rampTime"),
    "shear.speed": Param(0.125, float, 0, None, "bottom wall speed (+x)"),
    "shear.start_steps": Param(30000, int, 0, None, "steps before the shear starts"),
    "shear.ramp_steps": Param(10000, int, 1, None, "WallLoader rampTime"),
    "damping.viscosity": Param(1.0, float, 0, None, "LinDamping viscosity", True),
    "damping.max_iterations": Param(100, int, 1, None, "LinDamping maxIterations"),
    "time.dt": Param(0.001, float, 0, None, "time step", True),
    "time.steps": Param(100000, int, 1, None, "number of steps"),
    "time.save_every": Param(10, int, 1, None, "series interval (steps)"),
    "neighbours.grid_spacing": Param(2.5, float, 0, None, "gridSpacing", True),
    "neighbours.verlet_dist": Param(0.5, float, 0, None, "verletDist", True),
}

#: laws users may replace by ESyS name (engine/scenarios/laws.py)
LAWS = {"friction": LawSlot("friction", "pair", "NRotFrictionPrms", group="pp_friction")}

#: snapshots per run by default (a job's [run] snapshot_every: max(1, time.steps // SNAPSHOTS);
#: engine/snapshots.py): shear_sweep (90000 steps) every 3000 steps, 30 frames of the servo
#: and shear phases
SNAPSHOTS = 30

#: the particle type, walls and interaction groups (name: ESyS law) build() makes (a [record]
#: entry may name them; LAWS may replace a group's law)
PARTICLE_TYPE = "NRotSphere"
WALLS = ("bottom_wall", "top_wall")
GROUPS = {"pp_friction": "NRotFrictionPrms", "bwall_bonds": "NRotBondedWallPrms",
          "twall_bonds": "NRotBondedWallPrms", "damping": "LinDampingPrms"}

SERIES = {
    "wall_position": "bottom x y z, top x y z",
    "wall_force": "bottom x y z, top x y z (force on the particles)",
    "kinetic_energy": "e_kin",
}


def check(p: dict) -> None:
    if p["packing.max_radius"] < p["packing.min_radius"]:
        raise ValueError(f"packing.max_radius ({p['packing.max_radius']}) must be >= "
                         f"packing.min_radius ({p['packing.min_radius']})")
    reach = 2 * p["packing.max_radius"] + p["neighbours.verlet_dist"]
    if p["cell.width"] < 2 * reach:
        raise ValueError(f"cell.width ({p['cell.width']}) must be at least twice "
                         f"2*packing.max_radius + neighbours.verlet_dist ({2 * reach})")
    if 2 * p["walls.bond_layer"] >= p["cell.height"]:
        raise ValueError("walls.bond_layer must be less than half of cell.height")


def build(p: dict) -> Simulation:
    w, h = p["cell.width"], p["cell.height"]
    pos, rad = random_box_pack((0, 0, 0), (w, h, 0), p["packing.min_radius"],
                               p["packing.max_radius"],
                               max_insert_fails=p["packing.max_insert_fails"],
                               seed=p["packing.seed"], periodic_x=True)
    layer = p["walls.bond_layer"]
    tags = np.where(pos[:, 1] < layer, 2, np.where(pos[:, 1] > h - layer, 3, 1))
    sim = Simulation(Domain((0, 0, 0), (w, h, 0), periodic_x=True, two_d=True),
                     p["neighbours.grid_spacing"], p["neighbours.verlet_dist"], p["time.dt"])
    sim.add_particles(pos, rad, tags=tags)
    for t in (1, 2, 3):
        sim.set_density(t, -1, p["particles.density"])
    sim.add_wall("bottom_wall", (0, 0, 0), (0, 1, 0))
    sim.add_wall("top_wall", (0, h, 0), (0, -1, 0))
    sim.add_interaction(LAWS["friction"].make(p, lambda: NRotFrictionPrms(
        "pp_friction", p["friction.normal_k"], p["friction.dynamic_mu"], p["friction.shear_k"],
        True)))
    sim.add_interaction(NRotBondedWallPrms("bwall_bonds", "bottom_wall", p["walls.bond_k"], 2))
    sim.add_interaction(NRotBondedWallPrms("twall_bonds", "top_wall", p["walls.bond_k"], 3))
    sim.add_interaction(LinDampingPrms("damping", p["damping.viscosity"],
                                       p["damping.max_iterations"]))
    sim.pre_step.append(ServoWallLoader(sim, "twall_bonds", (0, -p["servo.normal_force"], 0),
                                        0, p["servo.ramp_steps"]))
    sim.pre_step.append(WallLoader(sim, "bottom_wall", (p["shear.speed"], 0, 0),
                                   p["shear.start_steps"], p["shear.ramp_steps"]))
    every = Schedule(0, p["time.steps"], p["time.save_every"])
    walls = ["bottom_wall", "top_wall"]
    for name, spec in (
            ("wall_position", {"kind": "wall_vector", "walls": walls, "field": "Position"}),
            ("wall_force", {"kind": "wall_vector", "walls": walls, "field": "Force"}),
            ("kinetic_energy", {"kind": "particle_scalar", "field": "e_kin"})):
        sim.savers.append(Saver(name, spec, every, None))
    return sim
