"""NRotElasticLinMesh: elastic repulsion of particles by a 2D line mesh
(ESyS NRotElasticLinMeshPrms(name, meshName, normalK); NRotElasticMesh2DPrms, the same law
under its deprecated 2.3.5 name, is registered too).

What ESyS 2.3.5 does (pis/mesh2d_pis_ne.hpp, Model/EEdge2DInteraction.cpp,
Model/ECorner2DInteraction.cpp, Geometry/AEdge.cpp, Geometry/Corner2D.cpp) and this module
reproduces, with the mesh geometry of engine/mesh.py (Mesh2D):

Interactions are made anew at every neighbour rebuild (moving the mesh does not force one):
  * edge:   every (edge, particle) with AEdge::sep(x) < r + verletDist, sep the distance to the
    segment p0-p1, end points included;
  * corner: every (node, particle) with |x - c| < r + verletDist.
Forces, every step, edges first (in edge order), then corners (in node order), with
k = normalK [force / length] (no scaling by radius):
  * edge: with v = p1 - p0, u = v / |v|, d = (x - p0) . u: if 0 < d, d^2 < |v|^2 and
    dist = |(x - p0) - d u| < r:  F = k (r - dist) n, n the edge's normal. dist is unsigned, so
    a particle behind the edge (on the side its normal points away from) is pushed along n
    too, through the edge -- as ESyS 2.3.5 does (measured, tests/data/esys/k_linmesh_elastic).
  * corner: only if x projects strictly into none of the node's edges (the test above); then if
    s = |x - c| < r:  F = k (r - s) (x - c) / s.
The mesh feels nothing (ESyS puts no force on the edges here). Forces act through the particle
centre: no torque (ESyS applies the edge force at x - dist n, which gives a RotSphere a torque of
round-off size only).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import check_name, check_positive
from engine.laws.registry import law


def mesh2d(sim, name: str, who: str):
    meshes = getattr(sim, "meshes2d", {})
    try:
        return meshes[name]
    except KeyError:
        raise ValueError(f"{who}: no 2D mesh named {name!r} (2D meshes: "
                         f"{', '.join(meshes) or 'none'})") from None


# ---------------------------------------------------------------- geometry (ESyS AEdge)
@njit(cache=True, error_model="numpy")
def edge_dist(x0, x1, x2, p0, p1, e):
    """(x projects strictly into edge e, perpendicular distance): ESyS AEdge::dist."""
    v0 = p1[e, 0] - p0[e, 0]
    v1 = p1[e, 1] - p0[e, 1]
    v2 = p1[e, 2] - p0[e, 2]
    vn = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    u0 = v0 / vn
    u1 = v1 / vn
    u2 = v2 / vn
    w0 = x0 - p0[e, 0]
    w1 = x1 - p0[e, 1]
    w2 = x2 - p0[e, 2]
    d = w0 * u0 + w1 * u1 + w2 * u2
    if d > 0.0 and d * d < v0 * v0 + v1 * v1 + v2 * v2:
        r0 = w0 - d * u0
        r1 = w1 - d * u1
        r2 = w2 - d * u2
        return True, np.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    return False, 0.0


@njit(cache=True, error_model="numpy")
def _pdist(x0, x1, x2, c0, c1, c2):
    d0 = x0 - c0
    d1 = x1 - c1
    d2 = x2 - c2
    return np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@njit(cache=True, error_model="numpy")
def edge_sep(x0, x1, x2, p0, p1, e):
    """ESyS AEdge::sep: distance to the segment, end points included."""
    inside, dist = edge_dist(x0, x1, x2, p0, p1, e)
    if inside:
        return dist
    d1 = _pdist(x0, x1, x2, p0[e, 0], p0[e, 1], p0[e, 2])
    d2 = _pdist(x0, x1, x2, p1[e, 0], p1[e, 1], p1[e, 2])
    return d1 if d1 < d2 else d2


# ---------------------------------------------------------------- candidates and forces
@njit(cache=True, error_model="numpy")
def linmesh_candidates(pos, rad, nodes, p0, p1, alpha):
    """(edge slots, edges, corner slots, nodes) of the interactions ESyS would make."""
    n = pos.shape[0]
    ne = p0.shape[0]
    nc = nodes.shape[0]
    ep = np.empty(n * ne, np.int64)
    ee = np.empty(n * ne, np.int64)
    m = 0
    for e in range(ne):
        for p in range(n):
            if edge_sep(pos[p, 0], pos[p, 1], pos[p, 2], p0, p1, e) < rad[p] + alpha:
                ep[m] = p
                ee[m] = e
                m += 1
    cp = np.empty(n * nc, np.int64)
    cc = np.empty(n * nc, np.int64)
    k = 0
    for c in range(nc):
        for p in range(n):
            if _pdist(nodes[c, 0], nodes[c, 1], nodes[c, 2], pos[p, 0], pos[p, 1],
                      pos[p, 2]) < rad[p] + alpha:
                cp[k] = p
                cc[k] = c
                k += 1
    return ep[:m].copy(), ee[:m].copy(), cp[:k].copy(), cc[:k].copy()


@njit(cache=True, error_model="numpy")
def linmesh_forces(pos, rad, nodes, p0, p1, normals, corner_start, corner_edges, ep, ee, cp, cc,
                   k, force, mesh_force):
    for c in range(ep.shape[0]):
        p = ep[c]
        e = ee[c]
        inside, dist = edge_dist(pos[p, 0], pos[p, 1], pos[p, 2], p0, p1, e)
        r = rad[p]
        if inside and dist < r:
            f = k * (r - dist)
            for a in range(3):
                force[p, a] += f * normals[e, a]
                mesh_force[a] += f * normals[e, a]
    for c in range(cp.shape[0]):
        p = cp[c]
        v = cc[c]
        x0, x1, x2 = pos[p, 0], pos[p, 1], pos[p, 2]
        valid = True
        for s in range(corner_start[v], corner_start[v + 1]):
            inside, _ = edge_dist(x0, x1, x2, p0, p1, corner_edges[s])
            if inside:
                valid = False
                break
        if not valid:
            continue
        sep = _pdist(nodes[v, 0], nodes[v, 1], nodes[v, 2], x0, x1, x2)
        r = rad[p]
        if sep < r and sep > 0.0:
            f = k * (r - sep)
            for a in range(3):
                g = f * ((pos[p, a] - nodes[v, a]) / sep)
                force[p, a] += g
                mesh_force[a] += g


class ElasticLinMeshGroup:
    """A 2D line mesh group: the law, its mesh and the current edge and corner interactions."""

    category = "pair"      # ESyS keeps the 2D mesh groups with the dynamic pair groups
    #: particle-slot arrays (each with the arrays that run parallel to it); engine/pairs.py
    slot_fields = {"edge_p": ("edge_e",), "corner_p": ("corner_c",)}

    def __init__(self, prms, sim):
        self.prms = prms
        self.name = prms.name
        self.mesh_name = prms.meshName
        self.mesh = mesh2d(sim, prms.meshName, type(prms).__name__)
        self.force = np.zeros(3)     # the force on the particles in the last force pass
        self.edge_p = np.zeros(0, np.int64)
        self.edge_e = np.zeros(0, np.int64)
        self.corner_p = np.zeros(0, np.int64)
        self.corner_c = np.zeros(0, np.int64)

    def on_rebuild(self, sim, old_keys) -> None:
        p, m, n = sim.particles, self.mesh, sim.n_owned
        self.edge_p, self.edge_e, self.corner_p, self.corner_c = linmesh_candidates(
            p.pos[:n], p.rad[:n], m.nodes, m.edge_p0, m.edge_p1, sim.neighbours.verlet_dist)

    def apply(self, sim) -> None:
        p, m = sim.particles, self.mesh
        self.force[:] = 0.0
        linmesh_forces(p.pos, p.rad, m.nodes, m.edge_p0, m.edge_p1, m.edge_normals,
                       m.corner_start, m.corner_edges, self.edge_p, self.edge_e, self.corner_p,
                       self.corner_c, self.prms.normalK, p.force, self.force)


def _check(prms, who: str) -> None:
    check_name(who, prms.name)
    if not isinstance(prms.meshName, str) or not prms.meshName:
        raise ValueError(f"{who}: meshName must be a non-empty string, got {prms.meshName!r}")
    object.__setattr__(prms, "normalK", check_positive(who, "normalK", prms.normalK))


@law("pair", group=ElasticLinMeshGroup)
@dataclass(frozen=True)
class NRotElasticLinMeshPrms:
    """ESyS NRotElasticLinMeshPrms(name, meshName, normalK): see the module docstring."""

    name: str
    meshName: str
    normalK: float

    def __post_init__(self):
        _check(self, type(self).__name__)


@law("pair", group=ElasticLinMeshGroup)
@dataclass(frozen=True)
class NRotElasticMesh2DPrms(NRotElasticLinMeshPrms):
    """ESyS NRotElasticMesh2DPrms(name, meshName, normalK): NRotElasticLinMeshPrms under the
    name ESyS 2.3.5 keeps for it ("DEPRECATED: Use NRotElasticLinMeshPrms instead")."""
