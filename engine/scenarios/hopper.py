"""Scenario hopper: the tutorial's quarter-symmetry hopper (hopper_flow.py, seed section 3.1).

A RandomBoxPacker block (block.width x block.height x block.width, radii min..max, seed) of
frictional NRotSpheres stands on a triangle-mesh floor at y = 0 with a square outlet in the
corner at x, z < -block.width/2 + outlet.size/2 (a quarter of a full hopper whose outlet is
outlet.size wide; the walls at x = -w/2 and z = -w/2 are the symmetry planes), inside four
planar walls; gravity pulls it down and out. LinDamping. Recorded every time.save_every steps:
"discharge" = (number, mass) of the particles that have passed below the floor, including those
that have since left the domain and been removed; its HDF5 group carries initial_mass,
initial_volume (the block's) and initial_count, so the analysis knows the bulk density.
"""
from __future__ import annotations

import numpy as np

from engine import (
    Domain,
    GravityPrms,
    LinDampingPrms,
    NRotElasticWallPrms,
    NRotFrictionPrms,
    Simulation,
)
from engine.geometry import random_box_pack
from engine.laws.trimesh_wall import NRotElasticTriMeshPrms
from engine.mesh import TriMesh, add_mesh
from engine.savers import Saver, Schedule
from engine.scenarios.laws import LawSlot
from engine.scenarios.schema import Param

SCHEMA = {
    "block.width": Param(10.0, float, 0, None, "width of the (quarter) hopper", True),
    "block.height": Param(10.0, float, 0, None, "height of the particle block", True),
    "outlet.size": Param(10.0, float, 0, None, "outlet width of the full hopper (the quarter "
                                               "model's outlet side is half of it)", True),
    "packing.min_radius": Param(0.2, float, 0, None, "RandomBoxPacker minRadius", True),
    "packing.max_radius": Param(0.5, float, 0, None, "RandomBoxPacker maxRadius", True),
    "packing.max_insert_fails": Param(1000, int, 1, None, "RandomBoxPacker maxInsertFails"),
    "packing.seed": Param(0, int, 0, None, "packing random seed"),
    "friction.normal_k": Param(1000.0, float, 0, None, "NRotFriction normalK", True),
    "friction.shear_k": Param(100.0, float, 0, None, "NRotFriction shearK"),
    "friction.dynamic_mu": Param(0.6, float, 0, None, "NRotFriction dynamicMu"),
    "walls.normal_k": Param(1e4, float, 0, None, "wall and mesh normalK", True),
    "gravity": Param(9.81, float, 0, None, "gravitational acceleration (down -y)", True),
    "damping.viscosity": Param(0.1, float, 0, None, "LinDamping viscosity", True),
    "damping.max_iterations": Param(100, int, 1, None, "LinDamping maxIterations"),
    "time.dt": Param(1e-4, float, 0, None, "time step", True),
    "time.steps": Param(100000, int, 1, None, "number of steps"),
    "time.save_every": Param(100, int, 1, None, "series interval (steps)"),
    "neighbours.grid_spacing": Param(2.5, float, 0, None, "gridSpacing", True),
    "neighbours.verlet_dist": Param(0.1, float, 0, None, "verletDist", True),
    "symmetry": Param(4, int, 1, 4, "the model is 1/symmetry of the hopper (analysis scales "
                                    "the discharge rate by it)"),
}

#: laws users may replace by ESyS name (engine/scenarios/laws.py)
LAWS = {"friction": LawSlot("friction", "pair", "NRotFrictionPrms", group="friction")}

#: snapshots per run by default (a job's [run] snapshot_every: max(1, time.steps // SNAPSHOTS);
#: engine/snapshots.py): hopper_sweep (40000 steps): every 1000 steps, the discharge in 40 frames
SNAPSHOTS = 40

#: the particle type, walls and interaction groups (name: ESyS law) build() makes (a [record]
#: entry may name them; LAWS may replace a group's law)
PARTICLE_TYPE = "NRotSphere"
WALLS = ("left_wall", "right_wall", "back_wall", "front_wall")
GROUPS = {**{f"{w}_repell": "NRotElasticWallPrms" for w in WALLS},
          "friction": "NRotFrictionPrms", "floorWall_repell": "NRotElasticTriMeshPrms",
          "gravity": "GravityPrms", "viscosity": "LinDampingPrms"}

SERIES = {"discharge": "number, mass of particles below the floor (removed ones included)"}


def check(p: dict) -> None:
    if p["packing.max_radius"] < p["packing.min_radius"]:
        raise ValueError(f"packing.max_radius ({p['packing.max_radius']}) must be >= "
                         f"packing.min_radius ({p['packing.min_radius']})")
    if p["outlet.size"] / 2 > p["block.width"]:
        raise ValueError(f"outlet.size ({p['outlet.size']}) must be at most twice block.width "
                         f"({p['block.width']})")


def floor_mesh(width: float, outlet_side: float) -> TriMesh:
    """The floor y = 0 over [-w/2, w/2]^2 (x, z) without the corner square of side
    ``outlet_side`` at (-w/2, -w/2): two rectangles, two triangles each."""
    a, b = -width / 2, width / 2
    c = a + outlet_side
    nodes = np.array([[c, 0, a], [b, 0, a], [b, 0, b], [c, 0, b],      # x in [c, b], all z
                      [a, 0, c], [c, 0, c], [a, 0, b]])                # x in [a, c], z in [c, b]
    tris = [[0, 2, 1], [0, 3, 2]]
    if outlet_side > 0:
        tris += [[4, 3, 5], [4, 6, 3]]
    return TriMesh("floor", nodes, np.array(tris, dtype=np.int64))


def build(p: dict) -> Simulation:
    w, hb = p["block.width"], p["block.height"]
    pos, rad = random_box_pack((-w / 2, 0, -w / 2), (w / 2, hb, w / 2), p["packing.min_radius"],
                               p["packing.max_radius"],
                               max_insert_fails=p["packing.max_insert_fails"],
                               seed=p["packing.seed"])
    m = 2 * max(w, hb)
    sim = Simulation(Domain((-m, -m, -m), (m, m, m)), p["neighbours.grid_spacing"],
                     p["neighbours.verlet_dist"], p["time.dt"])
    sim.add_particles(pos, rad)
    add_mesh(sim, floor_mesh(w, p["outlet.size"] / 2))
    for name, o, n in (("left_wall", (-w / 2, 0, 0), (1, 0, 0)),
                       ("right_wall", (w / 2, 0, 0), (-1, 0, 0)),
                       ("back_wall", (0, 0, -w / 2), (0, 0, 1)),
                       ("front_wall", (0, 0, w / 2), (0, 0, -1))):
        sim.add_wall(name, o, n)
        sim.add_interaction(NRotElasticWallPrms(name + "_repell", name, p["walls.normal_k"]))
    sim.add_interaction(LAWS["friction"].make(p, lambda: NRotFrictionPrms(
        "friction", p["friction.normal_k"], p["friction.dynamic_mu"], p["friction.shear_k"],
        True)))
    sim.add_interaction(NRotElasticTriMeshPrms("floorWall_repell", "floor",
                                               p["walls.normal_k"]))
    sim.add_interaction(GravityPrms("gravity", (0.0, -p["gravity"], 0.0)))
    sim.add_interaction(LinDampingPrms("viscosity", p["damping.viscosity"],
                                       p["damping.max_iterations"]))
    attrs = {"initial_mass": float(sim.particles.mass.sum()),
             "initial_volume": float(w * hb * w), "initial_count": int(sim.particles.n)}
    sim.savers.append(Saver("discharge", {"kind": "discharge", "y": 0.0, "attrs": attrs},
                            Schedule(0, p["time.steps"], p["time.save_every"]), None))
    return sim
