"""NRotBondedLinMesh: particles bonded to the edges of a 2D line mesh by linear springs that
break (ESyS NRotBondedLinMeshPrms(name, meshName, normalK, breakDistance, buildPrms) with
buildPrms MeshTagBuildPrms(tag, mask) or MeshGapBuildPrms(maxDistance)).

What ESyS 2.3.5 does (Model/BEdge2DInteraction.cpp, pis/mesh2d_pis_eb.hpp, Geometry/Edge2D.cpp)
and this module reproduces, with the mesh geometry of engine/mesh.py (Mesh2D):

Bonds are made once, when the group is created (Mesh2D_PIS_EB::buildFromPPATagged /
buildFromPPAByGap): for each edge in the mesh's order, the particles with AEdge::sep(x) <
r + verletDist (engine/laws/linmesh.py) that are not bonded yet and that project strictly into
the edge (0 < d, d^2 < |p1 - p0|^2) are bonded to it when
  * MeshTagBuildPrms(tag, mask): (particle tag & mask) == (tag & mask);
  * MeshGapBuildPrms(maxDistance): |dist - r| < maxDistance, dist the (unsigned) perpendicular
    distance to the edge's line.
A particle is bonded to at most one edge of a mesh: the first that takes it.

The bond keeps the particle's position in the edge's frame at creation, the anchor
(a, b) = (((x - p0) . (p1 - p0)) / |p1 - p0|^2, (x - p0) . n), and its break length
breakDistance r. Every step, with the edge as it is now (moveSingleMeshNodeBy moves its ends
and turns its normal; translateMeshBy does not move ESyS's edges, engine/mesh.py):
    D = p0 + (p1 - p0) a + n b - x,   F = normalK D   (on the particle; no scaling) [force]
and at the start of the next step a bond with |D| > breakDistance r breaks, for good. The edge
gets -F (``mesh.edge_force``, read by LsmMpi.visitRefStressPairs2d). Forces act through the
particle centre (no torque).

Order, and parallel runs: as NRotBondedTriMesh (engine/laws/bonded_trimesh.py): a "pair" group
of order 1, the bond list the same on every rank, broken bonds agreed at each rebuild.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.bonded_trimesh import MeshBondGroup, build_selector, check_bond_prms
from engine.laws.linmesh import edge_dist, edge_sep, mesh2d
from engine.laws.registry import law


@njit(cache=True, error_model="numpy")
def edge_to_local(p0, p1, normals, e, x0, x1, x2):
    """ESyS Edge2D::toLocal: (((x - p0) . v) / |v|^2, (x - p0) . n), v = p1 - p0."""
    v0 = p1[e, 0] - p0[e, 0]
    v1 = p1[e, 1] - p0[e, 1]
    v2 = p1[e, 2] - p0[e, 2]
    w0 = x0 - p0[e, 0]
    w1 = x1 - p0[e, 1]
    w2 = x2 - p0[e, 2]
    a = (w0 * v0 + w1 * v1 + w2 * v2) / (v0 * v0 + v1 * v1 + v2 * v2)
    b = w0 * normals[e, 0] + w1 * normals[e, 1] + w2 * normals[e, 2]
    return a, b


@njit(cache=True, error_model="numpy")
def build_linmesh_bonds(pos, rad, tag, p0, p1, normals, alpha, mode, btag, bmask, gmax):
    """(particle slots, edges, anchors (k,2)) of the bonds ESyS would make."""
    n = pos.shape[0]
    taken = np.zeros(n, np.bool_)
    cap = max(16, n)
    bp = np.empty(cap, np.int64)
    be = np.empty(cap, np.int64)
    ba = np.empty((cap, 2))
    k = 0
    for e in range(p0.shape[0]):
        for p in range(n):
            if taken[p]:
                continue
            x0, x1, x2 = pos[p, 0], pos[p, 1], pos[p, 2]
            if not edge_sep(x0, x1, x2, p0, p1, e) < rad[p] + alpha:
                continue
            inside, dist = edge_dist(x0, x1, x2, p0, p1, e)
            if not inside:
                continue
            if mode == 0:
                ok = (tag[p] & bmask) == (btag & bmask)
            else:
                ok = abs(dist - rad[p]) < gmax
            if ok:
                taken[p] = True
                bp[k] = p
                be[k] = e
                ba[k, 0], ba[k, 1] = edge_to_local(p0, p1, normals, e, x0, x1, x2)
                k += 1
    return bp[:k].copy(), be[:k].copy(), ba[:k].copy()


@njit(cache=True, error_model="numpy")
def bonded_linmesh_forces(pos, slots, rows, dist, b_edge, b_anchor, p0, p1, normals, k, force,
                          mesh_force, edge_force):
    for c in range(slots.shape[0]):
        p = slots[c]
        r = rows[c]
        e = b_edge[r]
        a = b_anchor[r, 0]
        b = b_anchor[r, 1]
        d = np.empty(3)
        for i in range(3):
            d[i] = ((p0[e, i] + (p1[e, i] - p0[e, i]) * a) + normals[e, i] * b) - pos[p, i]
        dist[c] = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        for i in range(3):
            f = d[i] * k
            force[p, i] += f
            mesh_force[i] += f
            edge_force[e, i] -= f


class BondedLinMeshGroup(MeshBondGroup):
    def __init__(self, prms, sim):
        self.prms = prms
        self.name = prms.name
        self.mesh_name = prms.meshName
        self.mesh = mesh2d(sim, prms.meshName, type(prms).__name__)
        self.force = np.zeros(3)     # the force on the particles in the last force pass
        p, m, n = sim.particles, self.mesh, sim.n_owned
        mode, tag, mask, gmax = build_selector(prms.buildPrms)
        slots, edges, anchors = build_linmesh_bonds(
            p.pos[:n], p.rad[:n], p.tag[:n], m.edge_p0, m.edge_p1, m.edge_normals,
            sim.neighbours.verlet_dist, mode, tag, mask, gmax)
        self._init_bonds(sim, slots, edges, anchors)

    def apply(self, sim) -> None:
        p, m = sim.particles, self.mesh
        self._break()
        if self._first_user_of_mesh(sim):
            m.zero_forces()
        self.force[:] = 0.0
        bonded_linmesh_forces(p.pos, self.slots, self.rows, self.dist, self.b_elem,
                              self.b_anchor, m.edge_p0, m.edge_p1, m.edge_normals,
                              self.prms.normalK, p.force, self.force, m.edge_force)


@law("pair", group=BondedLinMeshGroup, order=1)
@dataclass(frozen=True)
class NRotBondedLinMeshPrms:
    """ESyS NRotBondedLinMeshPrms(name, meshName, normalK, breakDistance, buildPrms): see the
    module docstring."""

    name: str
    meshName: str
    normalK: float
    breakDistance: float
    buildPrms: object

    def __post_init__(self):
        check_bond_prms(self, "NRotBondedLinMeshPrms")

    def getName(self):
        return self.name

    def getMeshName(self):
        return self.meshName
