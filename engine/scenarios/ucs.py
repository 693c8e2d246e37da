"""Scenario ucs: the tutorial's uniaxial compression test (rot_compress.py, seed section 3.2).

A RandomBoxPacker block of RotSpheres (box width x height x depth, radii min..max, packing seed)
bonded by BrittleBeams between particles closer than packing.connect_distance, with
FrictionPrms between unbonded (and broken) pairs, squeezed between two elastic walls that a
WallLoader each drives towards the middle (speed ramped over walls.ramp_steps), with linear and
rotational damping. Recorded every time.save_every steps (SERIES): the two walls' positions and
forces, the bond count, the kinetic energy and the bonds' potential energy.
Units as the tutorial's (unit-free; E and cohesion in force per area).
"""
from __future__ import annotations

from engine import (
    Domain,
    FrictionPrms,
    LinDampingPrms,
    NRotElasticWallPrms,
    RotDampingPrms,
    Simulation,
    WallLoader,
)
from engine.geometry import find_connections, random_box_pack
from engine.laws.brittle_beam import BrittleBeamPrms
from engine.savers import Saver, Schedule
from engine.scenarios.laws import LawSlot
from engine.scenarios.schema import Param

SCHEMA = {
    "sample.width": Param(10.0, float, 0, None, "x extent of the sample", True),
    "sample.height": Param(20.0, float, 0, None, "y extent (loading direction)", True),
    "sample.depth": Param(10.0, float, 0, None, "z extent", True),
    "packing.min_radius": Param(0.4, float, 0, None, "RandomBoxPacker minRadius", True),
    "packing.max_radius": Param(2.0, float, 0, None, "RandomBoxPacker maxRadius", True),
    "packing.max_insert_fails": Param(5000, int, 1, None, "RandomBoxPacker maxInsertFails"),
    "packing.seed": Param(0, int, 0, None, "packing random seed"),
    "packing.connect_distance": Param(0.005, float, 0, None, "ConnectionFinder maxDist"),
    "bond.youngs_modulus": Param(1e5, float, 0, None, "BrittleBeam youngsModulus", True),
    "bond.poissons_ratio": Param(0.25, float, -0.999, 0.499, "BrittleBeam poissonsRatio"),
    "bond.cohesion": Param(100.0, float, 0, None, "BrittleBeam cohesion", True),
    "bond.tan_angle": Param(1.0, float, 0, None, "BrittleBeam tanAngle", True),
    "friction.youngs_modulus": Param(1e5, float, 0, None, "FrictionPrms youngsModulus", True),
    "friction.poissons_ratio": Param(0.25, float, -0.999, 0.499, "FrictionPrms poissonsRatio"),
    "friction.dynamic_mu": Param(0.4, float, 0, None, "FrictionPrms dynamicMu"),
    "friction.static_mu": Param(0.6, float, 0, None, "FrictionPrms staticMu"),
    "walls.normal_k": Param(1e5, float, 0, None, "NRotElasticWall normalK", True),
    "walls.speed": Param(0.125, float, 0, None, "speed of each wall (WallLoader vPlate)", True),
    "walls.ramp_steps": Param(50000, int, 1, None, "WallLoader rampTime (steps)"),
    "damping.viscosity": Param(0.002, float, 0, None, "LinDamping viscosity", True),
    "damping.rot_viscosity": Param(0.002, float, 0, None, "RotDamping viscosity", True),
    "damping.max_iterations": Param(50, int, 1, None, "damping maxIterations"),
    "time.dt": Param(1e-6, float, 0, None, "time step", True),
    "time.steps": Param(250000, int, 1, None, "number of steps"),
    "time.save_every": Param(10, int, 1, None, "series interval (steps)"),
    "neighbours.grid_spacing": Param(5.0, float, 0, None, "gridSpacing", True),
    "neighbours.verlet_dist": Param(0.08, float, 0, None, "verletDist", True),
}

#: laws users may replace by ESyS name (engine/scenarios/laws.py); a bond law gets tag 1 (the
#: connections of the packing)
LAWS = {"bond": LawSlot("bond", "bond", "BrittleBeamPrms", group="pp_bonds", fixed={"tag": 1},
                        rotational=True),
        "friction": LawSlot("friction", "pair", "FrictionPrms", group="friction",
                            rotational=True)}

#: snapshots per run by default (a job's [run] snapshot_every: max(1, time.steps // SNAPSHOTS);
#: engine/snapshots.py): ucs_sweep (120000 steps) every 3000 steps, 40 frames of the loading
#: up to and past failure
SNAPSHOTS = 40

#: the particle type, walls and interaction groups (name: ESyS law) build() makes (a [record]
#: entry may name them; LAWS may replace a group's law)
PARTICLE_TYPE = "RotSphere"
WALLS = ("bottom_wall", "top_wall")
GROUPS = {"pp_bonds": "BrittleBeamPrms", "friction": "FrictionPrms",
          "bottom_wall_repel": "NRotElasticWallPrms", "top_wall_repel": "NRotElasticWallPrms",
          "damping1": "LinDampingPrms", "damping2": "RotDampingPrms"}

#: series recorded (name: columns)
SERIES = {
    "wall_position": "bottom x y z, top x y z",
    "wall_force": "bottom x y z, top x y z (force on the particles)",
    "bond_count": "bonds left",
    "kinetic_energy": "e_kin of the particles",
    "bond_potential_energy": "potential energy of the bonds",
}


def check(p: dict) -> None:
    """Checks between parameters (one line naming them)."""
    if p["packing.max_radius"] < p["packing.min_radius"]:
        raise ValueError(f"packing.max_radius ({p['packing.max_radius']}) must be >= "
                         f"packing.min_radius ({p['packing.min_radius']})")
    if p["friction.static_mu"] < p["friction.dynamic_mu"]:
        raise ValueError(f"friction.static_mu ({p['friction.static_mu']}) must be >= "
                         f"friction.dynamic_mu ({p['friction.dynamic_mu']})")
    if 2 * p["packing.max_radius"] > min(p["sample.width"], p["sample.height"],
                                         p["sample.depth"]):
        raise ValueError("packing.max_radius must be at most half the smallest sample size")


def build(p: dict) -> Simulation:
    w, h, d = p["sample.width"], p["sample.height"], p["sample.depth"]
    lo, hi = (-w / 2, 0.0, -d / 2), (w / 2, h, d / 2)
    pos, rad = random_box_pack(lo, hi, p["packing.min_radius"], p["packing.max_radius"],
                               max_insert_fails=p["packing.max_insert_fails"],
                               seed=p["packing.seed"])
    margin = max(w, h, d)
    sim = Simulation(Domain((-w / 2 - margin, -margin, -d / 2 - margin),
                            (w / 2 + margin, h + margin, d / 2 + margin)),
                     p["neighbours.grid_spacing"], p["neighbours.verlet_dist"], p["time.dt"],
                     "RotSphere")
    sim.add_particles(pos, rad)
    id1, id2 = find_connections(pos, rad, sim.particles.id, p["packing.connect_distance"])
    sim.add_connections(id1, id2, 1)
    _load_sample(sim, p)
    every = Schedule(0, p["time.steps"], p["time.save_every"])
    walls = ["bottom_wall", "top_wall"]
    for name, spec in (
            ("wall_position", {"kind": "wall_vector", "walls": walls, "field": "Position"}),
            ("wall_force", {"kind": "wall_vector", "walls": walls, "field": "Force"}),
            ("bond_count", {"kind": "interaction_scalar", "group": "pp_bonds", "field": "count"}),
            ("kinetic_energy", {"kind": "particle_scalar", "field": "e_kin"}),
            ("bond_potential_energy", {"kind": "interaction_scalar", "group": "pp_bonds",
                                       "field": "potential_energy"})):
        sim.savers.append(Saver(name, spec, every, None))
    return sim


def _load_sample(sim: Simulation, p: dict) -> None:
    """rot_compress.py's walls, laws and loaders around the particles and connections (tag 1)
    already in ``sim``."""
    h = p["sample.height"]
    sim.add_wall("bottom_wall", (0, 0, 0), (0, 1, 0))
    sim.add_wall("top_wall", (0, h, 0), (0, -1, 0))
    sim.add_interaction(LAWS["bond"].make(p, lambda: BrittleBeamPrms(
        "pp_bonds", p["bond.youngs_modulus"], p["bond.poissons_ratio"], p["bond.cohesion"],
        p["bond.tan_angle"], 1)))
    sim.add_interaction(LAWS["friction"].make(p, lambda: FrictionPrms(
        "friction", p["friction.youngs_modulus"], p["friction.poissons_ratio"],
        p["friction.dynamic_mu"], p["friction.static_mu"])))
    sim.create_exclusion("pp_bonds", "friction")
    sim.add_interaction(NRotElasticWallPrms("bottom_wall_repel", "bottom_wall",
                                            p["walls.normal_k"]))
    sim.add_interaction(NRotElasticWallPrms("top_wall_repel", "top_wall", p["walls.normal_k"]))
    sim.add_interaction(LinDampingPrms("damping1", p["damping.viscosity"],
                                       p["damping.max_iterations"]))
    sim.add_interaction(RotDampingPrms("damping2", p["damping.rot_viscosity"],
                                       p["damping.max_iterations"]))
    v = p["walls.speed"]
    sim.pre_step.append(WallLoader(sim, "top_wall", (0, -v, 0), 0, p["walls.ramp_steps"]))
    sim.pre_step.append(WallLoader(sim, "bottom_wall", (0, v, 0), 0, p["walls.ramp_steps"]))


def replay(snapshot: dict, p: dict | None = None,
           domain: tuple = ((-20.0, -20.0, -20.0), (20.0, 20.0, 20.0))) -> Simulation:
    """rot_compress.py around the particles and bonds of an ESyS snapshot
    (engine.compat.snapshot.read_snapshot: masses, ids and tags as ESyS had them), to replay an
    ESyS run: ``p`` the resolved parameters (default: this scenario's defaults, the tutorial's
    values), ``domain`` rot_compress.py's spatial domain. No series are recorded."""
    if p is None:
        p = {k: v.default for k, v in SCHEMA.items()}
    sim = Simulation(Domain(*domain), p["neighbours.grid_spacing"], p["neighbours.verlet_dist"],
                     p["time.dt"], "RotSphere")
    sim.add_particles(snapshot["pos"], snapshot["rad"], mass=snapshot["mass"],
                      ids=snapshot["id"], tags=snapshot["tag"])
    _, bonds = snapshot["bonds"][0]
    sim.add_connections(bonds[:, 0], bonds[:, 1], bonds[:, 2])
    _load_sample(sim, p)
    return sim


def sample_geometry(p: dict) -> dict:
    """What the analysis needs: initial height and cross-section (area) of the sample."""
    return {"height": p["sample.height"], "area": p["sample.width"] * p["sample.depth"]}


__all__ = ["SCHEMA", "SERIES", "build", "check", "replay", "sample_geometry"]
