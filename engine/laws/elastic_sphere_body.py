"""NRotElasticSphereBody: elastic repulsion of particles by a spherical body (ESyS
NRotElasticSphereBodyPrms(name, sphereName, normalK), with LsmMpi.createSphereBody).

For a candidate particle at x, radius r, and the body's centre c and radius R, with
u = (x - c) / |x - c| and dist = |x - c| - R (the gap from the body's surface to the centre):
    if dist < r:  F = k_eff (r - dist) u,  k_eff = PI r normalK in 3D, normalK in 2D
on the particle, at its centre (no torque); PI is ESyS's literal 3.141592654 (as for the
elastic wall). The body is solid: a particle whose centre is inside it is pushed out along u.
``body.force`` accumulates F (the force on the particles, the walls' sign: ESyS
getSphereBodyForce); the body itself does not move. Candidates are the particles with
|dist| < gridSpacing at the last neighbour rebuild (and when the group is created), as ESyS's
getParticlesNearSphere; on MPI ranks, the rank's own particles.
Sphere body groups act in the wall pass, after the planar walls' groups (ESyS: its wall groups,
then its sphere body groups, each by name). Parameters (ESyS names): sphereName, the body's
name; normalK, the spring constant (force / length^2 in 3D: it is scaled by PI r; force /
length in 2D). Measured against ESyS 2.3.5: tests/data/esys/j_sphere_body, j_sphere_body_2d.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import check_name, check_positive
from engine.laws.elastic_wall import wall_stiffness
from engine.laws.registry import law


@njit(cache=True, error_model="numpy")
def sphere_body_candidates(pos, centre, radius, reach):
    """Slots of the particles whose centre is within ``reach`` of the body's surface."""
    n = pos.shape[0]
    out = np.empty(n, np.int64)
    m = 0
    for p in range(n):
        x = pos[p, 0] - centre[0]
        y = pos[p, 1] - centre[1]
        z = pos[p, 2] - centre[2]
        if abs(np.sqrt(x * x + y * y + z * z) - radius) < reach:
            out[m] = p
            m += 1
    return out[:m].copy()


@njit(cache=True, error_model="numpy")
def elastic_sphere_body_forces(pos, rad, cand, centre, radius, k, two_d, force, body_force):
    for c in range(cand.shape[0]):
        p = cand[c]
        x = pos[p, 0] - centre[0]
        y = pos[p, 1] - centre[1]
        z = pos[p, 2] - centre[2]
        norm = np.sqrt(x * x + y * y + z * z)
        dist = norm - radius
        r = rad[p]
        if dist < r:
            f = wall_stiffness(k, r, two_d) * (r - dist)
            fx, fy, fz = f * (x / norm), f * (y / norm), f * (z / norm)
            force[p, 0] += fx
            force[p, 1] += fy
            force[p, 2] += fz
            body_force[0] += fx
            body_force[1] += fy
            body_force[2] += fz


class ElasticSphereBodyGroup:
    """A sphere body interaction group: the law, its body and the current candidate slots.
    The body is the group's ``wall`` (what the wall pass sums over the ranks)."""

    category = "wall"
    #: particle-slot arrays (each with the arrays that run parallel to it); engine/pairs.py
    slot_fields = {"candidates": ()}

    def __init__(self, prms, sim):
        self.prms = prms
        self.name = prms.name
        self.wall = sim.sphere_body(prms.sphereName)
        self.candidates = np.zeros(0, np.int64)

    def on_rebuild(self, sim, old_keys) -> None:
        b = self.wall
        self.candidates = sphere_body_candidates(sim.particles.pos[:sim.n_owned], b.centre,
                                                 b.radius, sim.neighbours.grid_spacing)

    def apply(self, sim) -> None:
        p, b = sim.particles, self.wall
        elastic_sphere_body_forces(p.pos, p.rad, self.candidates, b.centre, b.radius,
                                   self.prms.normalK, sim.ctx.two_d, p.force, b.force)


@law("wall", group=ElasticSphereBodyGroup, order=1)
@dataclass(frozen=True)
class NRotElasticSphereBodyPrms:
    """ESyS NRotElasticSphereBodyPrms(name, sphereName, normalK); see the module docstring."""

    name: str
    sphereName: str
    normalK: float

    def __post_init__(self):
        who = "NRotElasticSphereBodyPrms"
        check_name(who, self.name)
        if not isinstance(self.sphereName, str) or not self.sphereName:
            raise ValueError(f"{who}: sphereName must be a non-empty string, got "
                             f"{self.sphereName!r}")
        object.__setattr__(self, "normalK", check_positive(who, "normalK", self.normalK))
