"""NRotBondedTriMesh: particles bonded to the triangles of a mesh wall by linear springs that
break (ESyS NRotBondedTriMeshPrms(name, meshName, normalK, breakDistance, buildPrms) with
buildPrms MeshTagBuildPrms(tag, mask) or MeshGapBuildPrms(maxDistance)).

What ESyS 2.3.5 does (Model/BTriangleInteraction.cpp, pis/trimesh_pis_eb.hpp) and this module
reproduces:

Bonds are made once, when the group is created (TriMesh_PIS_EB::buildFromPPATagged /
buildFromPPAByGap): for each triangle in the mesh's order, the particles with
Triangle::sep(x) < r + verletDist (engine/laws/trimesh_wall.py) that are not bonded yet and whose
centre projects into the triangle (local coordinates a, b >= 0, a + b <= 1) are bonded to it when
  * MeshTagBuildPrms(tag, mask): (particle tag & mask) == (tag & mask);
  * MeshGapBuildPrms(maxDistance): |dist - r| < maxDistance, dist = (x - v0) . n the signed
    distance to the triangle's plane (n from the vertex order, engine/mesh.py).
So a particle is bonded to at most one triangle of a mesh: the first that takes it. No bond is
made later.

The bond keeps the particle's position in the triangle's frame at creation, the anchor
A = M^-1 (x - v0) with M = [v1 - v0, v2 - v0, n] (columns), and its break length
breakDistance r (relative to the particle's radius). Every step, with the triangle as it is now
(moved by translateMeshBy, deformed by moveSingleMeshNodeBy: M is made from its current corners
and normal):
    D = v0 + M A - x,   F = normalK D   (on the particle; no scaling by radius) [force]
    |D| is kept; at the start of the next step (ESyS updateInteractions) a bond with
    |D| > breakDistance r breaks, for good.
The triangle gets -F (``mesh.triangle_force``); ``mesh.force`` adds F (the ``Wall.force``
sign). The forces act through the particle centre (no torque).

Order: ESyS adds these forces after the unbonded pair groups, with the bonded groups, in the
order of the names; here the group is a "pair" group of order 1: after every unbonded pair
group and before the particle-pair bond groups (NRotBond, ...), in name order among the mesh
bond groups (a difference of round-off only). In a step where any bond broke, ESyS also finds
its wall groups' candidates anew (TSubLattice::updateInteractions); dembatch does that only at
neighbour rebuilds, for these bonds as for NRotBond's.

Parallel runs: the bond list (particle id, triangle, anchor, break length, broken) is the same
on every rank; each rank computes the bonds of the particles it owns, and at each neighbour
rebuild the ranks agree on which bonds broke (one sum over the ranks) before each takes the
bonds of the particles it owns then.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import check_name, check_positive
from engine.laws.registry import law
from engine.laws.trimesh_wall import _mesh, triangle_sep
from engine.neighbours import slots_of_ids


# ---------------------------------------------------------------- build parameters
@dataclass(frozen=True)
class MeshTagBuildPrms:
    """ESyS MeshTagBuildPrms(tag, mask): bond the particles with (tag & mask) equal to
    (their tag & mask)."""

    tag: int
    mask: int

    def __post_init__(self):
        for k in ("tag", "mask"):
            v = getattr(self, k)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool):
                raise ValueError(f"MeshTagBuildPrms: {k} must be an integer, got {v!r}")
            object.__setattr__(self, k, int(v))


@dataclass(frozen=True)
class MeshGapBuildPrms:
    """ESyS MeshGapBuildPrms(maxDistance): bond the particles whose gap to the mesh,
    |distance to the element - radius|, is smaller than maxDistance."""

    maxDistance: float

    def __post_init__(self):
        object.__setattr__(self, "maxDistance",
                           check_positive("MeshGapBuildPrms", "maxDistance", self.maxDistance))


def build_prms(who: str, value):
    """A MeshTagBuildPrms / MeshGapBuildPrms (or its dict, as a checkpoint stores it)."""
    if isinstance(value, dict):
        if set(value) == {"tag", "mask"}:
            return MeshTagBuildPrms(**value)
        if set(value) == {"maxDistance"}:
            return MeshGapBuildPrms(**value)
    if isinstance(value, (MeshTagBuildPrms, MeshGapBuildPrms)):
        return value
    raise ValueError(f"{who}: buildPrms must be MeshTagBuildPrms(tag, mask) or "
                     f"MeshGapBuildPrms(maxDistance), got {value!r}")


def check_bond_prms(prms, who: str) -> None:
    check_name(who, prms.name)
    if not isinstance(prms.meshName, str) or not prms.meshName:
        raise ValueError(f"{who}: meshName must be a non-empty string, got {prms.meshName!r}")
    object.__setattr__(prms, "normalK", check_positive(who, "normalK", prms.normalK))
    object.__setattr__(prms, "breakDistance",
                       check_positive(who, "breakDistance", prms.breakDistance))
    object.__setattr__(prms, "buildPrms", build_prms(who, prms.buildPrms))


def build_selector(b):
    """(mode, tag, mask, max gap) of a build record for the kernels: mode 0 by tag, 1 by gap."""
    if isinstance(b, MeshTagBuildPrms):
        return 0, b.tag, b.mask, 0.0
    return 1, 0, 0, b.maxDistance


# ---------------------------------------------------------------- triangle frames
@njit(cache=True, error_model="numpy")
def _frame(nodes, tris, normals, t):
    """Corner v0 and the matrix M = [v1 - v0, v2 - v0, n] (m[i][j]: row i, column j)."""
    a = tris[t, 0]
    b = tris[t, 1]
    c = tris[t, 2]
    m = np.empty((3, 3))
    for i in range(3):
        m[i, 0] = nodes[b, i] - nodes[a, i]
        m[i, 1] = nodes[c, i] - nodes[a, i]
        m[i, 2] = normals[t, i]
    return nodes[a], m


@njit(cache=True, error_model="numpy")
def to_local(nodes, tris, normals, t, x0, x1, x2):
    """M^-1 (x - v0), as ESyS Triangle::toLocal computes it (Matrix3::inv holds the cofactors
    over the determinant; the row vector x - v0 times it)."""
    v0, m = _frame(nodes, tris, normals, t)
    det = (m[0, 0] * (m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1])
           + m[0, 1] * (m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2])
           + m[0, 2] * (m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]))
    c = np.empty((3, 3))
    c[0, 0] = (m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]) / det
    c[0, 1] = (m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2]) / det
    c[0, 2] = (m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]) / det
    c[1, 0] = (m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2]) / det
    c[1, 1] = (m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0]) / det
    c[1, 2] = (m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1]) / det
    c[2, 0] = (m[1, 2] * m[0, 1] - m[1, 1] * m[0, 2]) / det
    c[2, 1] = (m[1, 0] * m[0, 2] - m[1, 2] * m[0, 0]) / det
    c[2, 2] = (m[1, 1] * m[0, 0] - m[1, 0] * m[0, 1]) / det
    d0 = x0 - v0[0]
    d1 = x1 - v0[1]
    d2 = x2 - v0[2]
    return (c[0, 0] * d0 + c[1, 0] * d1 + c[2, 0] * d2,
            c[0, 1] * d0 + c[1, 1] * d1 + c[2, 1] * d2,
            c[0, 2] * d0 + c[1, 2] * d1 + c[2, 2] * d2)


@njit(cache=True, error_model="numpy")
def to_global(nodes, tris, normals, t, a0, a1, a2):
    """v0 + M a (ESyS Triangle::toGlobal)."""
    v0, m = _frame(nodes, tris, normals, t)
    return (v0[0] + (m[0, 0] * a0 + m[0, 1] * a1 + m[0, 2] * a2),
            v0[1] + (m[1, 0] * a0 + m[1, 1] * a1 + m[1, 2] * a2),
            v0[2] + (m[2, 0] * a0 + m[2, 1] * a1 + m[2, 2] * a2))


# ---------------------------------------------------------------- kernels
@njit(cache=True, error_model="numpy")
def build_trimesh_bonds(pos, rad, tag, nodes, tris, normals, alpha, mode, btag, bmask, gmax):
    """(particle slots, triangles, anchors (k,3)) of the bonds ESyS would make."""
    n = pos.shape[0]
    taken = np.zeros(n, np.bool_)
    cap = max(16, n)
    bp = np.empty(cap, np.int64)
    bt = np.empty(cap, np.int64)
    ba = np.empty((cap, 3))
    k = 0
    for t in range(tris.shape[0]):
        for p in range(n):
            if taken[p]:
                continue
            x0, x1, x2 = pos[p, 0], pos[p, 1], pos[p, 2]
            if not triangle_sep(x0, x1, x2, nodes, tris, normals, t) < rad[p] + alpha:
                continue
            a0, a1, a2 = to_local(nodes, tris, normals, t, x0, x1, x2)
            if not (a0 >= 0.0 and a1 >= 0.0 and a0 + a1 <= 1.0):
                continue
            if mode == 0:
                ok = (tag[p] & bmask) == (btag & bmask)
            else:
                v = tris[t, 0]
                dist = ((x0 - nodes[v, 0]) * normals[t, 0] + (x1 - nodes[v, 1]) * normals[t, 1]
                        + (x2 - nodes[v, 2]) * normals[t, 2])
                ok = abs(dist - rad[p]) < gmax
            if ok:
                taken[p] = True
                bp[k] = p
                bt[k] = t
                ba[k, 0] = a0
                ba[k, 1] = a1
                ba[k, 2] = a2
                k += 1
    return bp[:k].copy(), bt[:k].copy(), ba[:k].copy()


@njit(cache=True, error_model="numpy")
def bonded_trimesh_forces(pos, slots, rows, dist, b_tri, b_anchor, nodes, tris, normals, k,
                          force, mesh_force, tri_force):
    for c in range(slots.shape[0]):
        p = slots[c]
        r = rows[c]
        t = b_tri[r]
        g0, g1, g2 = to_global(nodes, tris, normals, t, b_anchor[r, 0], b_anchor[r, 1],
                               b_anchor[r, 2])
        d0 = g0 - pos[p, 0]
        d1 = g1 - pos[p, 1]
        d2 = g2 - pos[p, 2]
        dist[c] = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        f0 = d0 * k
        f1 = d1 * k
        f2 = d2 * k
        force[p, 0] += f0
        force[p, 1] += f1
        force[p, 2] += f2
        mesh_force[0] += f0
        mesh_force[1] += f1
        mesh_force[2] += f2
        tri_force[t, 0] -= f0
        tri_force[t, 1] -= f1
        tri_force[t, 2] -= f2


# ---------------------------------------------------------------- the group
class MeshBondGroup:
    """Bonds of particles to the elements of a mesh (shared by the triangle and the 2D line
    mesh laws): the global bond list (``b_*``, the same on every rank) and this rank's bonds
    (``slots``, with their rows in the list and their last length ``dist``)."""

    category = "pair"
    #: particle-slot arrays (each with the arrays that run parallel to it); engine/pairs.py
    slot_fields = {"slots": ("rows", "dist")}

    def _init_bonds(self, sim, slots, elements, anchors):
        """The bond list from this process's new bonds (gathered over the ranks when the group
        is made during a parallel run), ordered by (element, particle id)."""
        p = sim.particles
        ids, brk = p.id[slots], self.prms.breakDistance * p.rad[slots]
        if sim.comm is not None:
            parts = sim.comm.allgather((ids, elements, anchors, brk))
            ids = np.concatenate([q[0] for q in parts])
            elements = np.concatenate([q[1] for q in parts])
            anchors = np.concatenate([q[2] for q in parts])
            brk = np.concatenate([q[3] for q in parts])
        order = np.lexsort((ids, elements))
        self.b_pid = np.ascontiguousarray(ids[order], dtype=np.int64)
        self.b_elem = np.ascontiguousarray(elements[order], dtype=np.int64)
        self.b_anchor = np.ascontiguousarray(anchors[order].reshape(-1, anchors.shape[1]))
        self.b_break = np.ascontiguousarray(brk[order])
        self.b_broken = np.zeros(self.b_pid.shape[0], np.int8)
        self._select(sim)

    @property
    def n_bonds(self) -> int:
        """Bonds not broken (of all ranks)."""
        return int((self.b_broken == 0).sum())

    def _select(self, sim) -> None:
        """This rank's bonds: those not broken whose particle it owns, in list order."""
        n = sim.n_owned
        s = slots_of_ids(sim.particles.id[:n], self.b_pid)
        live = (s >= 0) & (self.b_broken == 0)
        self.rows = np.flatnonzero(live).astype(np.int64)
        self.slots = s[live].astype(np.int64)
        self.dist = np.zeros(self.rows.shape[0])

    def _break(self) -> None:
        """ESyS updateInteractions: the bonds longer than their break length at the last force
        pass break."""
        gone = self.dist > self.b_break[self.rows]
        if gone.any():
            self.b_broken[self.rows[gone]] = 1
            keep = ~gone
            self.rows, self.slots, self.dist = self.rows[keep], self.slots[keep], self.dist[keep]

    def on_rebuild(self, sim, old_keys) -> None:
        self._break()
        if sim.comm is not None:       # every rank learns of the bonds broken elsewhere
            self.b_broken = (sim.reduce_sum(self.b_broken.astype(np.float64)) > 0).astype(
                np.int8)
        self._select(sim)

    def on_slots_changed(self, sim) -> None:
        """Cut to a rank's particles (nothing to do), or gathered into one process (then the
        slot arrays hold every live bond: the others broke, perhaps on another rank)."""
        if sim.comm is None:
            broken = np.ones(self.b_pid.shape[0], np.int8)
            broken[self.rows] = 0
            self.b_broken = broken

    def _first_user_of_mesh(self, sim) -> bool:
        for g in list(sim.pair_groups) + list(sim.bond_groups):
            if getattr(g, "mesh", None) is self.mesh:
                return g is self
        return True


class BondedTriMeshGroup(MeshBondGroup):
    def __init__(self, prms, sim):
        self.prms = prms
        self.name = prms.name
        self.mesh_name = prms.meshName
        self.mesh = _mesh(sim, prms.meshName, type(prms).__name__)
        p, m, n = sim.particles, self.mesh, sim.n_owned
        mode, tag, mask, gmax = build_selector(prms.buildPrms)
        slots, tris, anchors = build_trimesh_bonds(
            p.pos[:n], p.rad[:n], p.tag[:n], m.nodes, m.triangles, m.normals,
            sim.neighbours.verlet_dist, mode, tag, mask, gmax)
        self._init_bonds(sim, slots, tris, anchors)

    def apply(self, sim) -> None:
        p, m = sim.particles, self.mesh
        self._break()
        if self._first_user_of_mesh(sim):
            m.zero_forces()
        bonded_trimesh_forces(p.pos, self.slots, self.rows, self.dist, self.b_elem,
                              self.b_anchor, m.nodes, m.triangles, m.normals, self.prms.normalK,
                              p.force, m.force, m.triangle_force)


@law("pair", group=BondedTriMeshGroup, order=1)
@dataclass(frozen=True)
class NRotBondedTriMeshPrms:
    """ESyS NRotBondedTriMeshPrms(name, meshName, normalK, breakDistance, buildPrms): see the
    module docstring."""

    name: str
    meshName: str
    normalK: float
    breakDistance: float
    buildPrms: object

    def __post_init__(self):
        check_bond_prms(self, "NRotBondedTriMeshPrms")

    def getName(self):
        return self.name

    def getMeshName(self):
        return self.meshName

