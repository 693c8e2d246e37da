"""NRotElasticTriMesh: elastic repulsion of particles by a triangle mesh wall
(ESyS NRotElasticTriMeshPrms(name, meshName, normalK)).

What ESyS 2.3.5 does, and what this module reproduces (sources in the ESyS tree):

Interactions (pis/trimesh_pis_ne.hpp, TriMesh_PIS_NE::update). At every neighbour rebuild all
interactions are dropped and made anew, of three independent kinds:
  * triangle: every (triangle, particle) with Triangle::sep(x) < r + verletDist;
  * edge:     every (edge, particle) with AEdge::sep(x) < r + verletDist (distance to the segment,
    endpoints included);
  * corner:   every (node, particle) with |x - c| < r + verletDist
(ppa NeighborTable::getParticlesNearTriangle / NearEdge / NearPoint). Triangle::sep is |signed
distance| when x projects into the triangle, else the smallest perpendicular distance to an edge
whose span x projects into, else the smallest corner distance (Geometry/Triangle.cpp).
A triangle interaction stores the triangle's normal m when it is made. The 2.3.5 source turns
m towards the particle (Model/ETriangleInteraction.cpp: flipped if (x - v0) . n < 0), but
Debian's 2.3.5 binary does not (measured: a particle above a triangle whose vertex order makes
its normal point down is pushed down through it, tests/data/esys_api/cases/mesh_api), so here m
is the triangle's normal as its vertex order (tutorial Fig. 3.5) makes it: a mesh pushes along
its normal, from both sides (``TURN_NORMAL`` is the source's behaviour).

Forces, every step, in the order triangles, edges, corners (TriMesh_PIS_NE::calcForces), with
k_eff = r normalK in 3D, normalK in 2D (measured on ESyS-Particle 2.3.5's Debian binary, whose
mesh contacts have no pi factor although the 2.3.5 source reads pi r normalK; drops onto faces,
interior and boundary edges and a boundary corner agree bit for bit, tests/data/esys/j_*; a
particle exactly above an interior node gets one more k_eff contribution in ESyS than here):
  * triangle (ETriangleInteraction::calcForces): if x projects into the triangle (local
    coordinates a, b >= 0, a + b <= 1, inclusive) and pdist = ((x - v0) . n)(n . m) < r, where m is
    the stored normal: F = k_eff (r - pdist) m. pdist may be negative (a particle pushed past the
    plane is pushed back harder).
  * edge (EEdgeInteraction::calcForces): only if x projects into *neither* of the edge's
    triangles (Edge::isValidContact); then if x projects strictly inside the edge (0 < d < L) and
    its perpendicular distance dist < r: F = k_eff (r - dist) u, u the unit vector from the line
    to x.
  * corner (ECornerInteraction::calcForces): only if x projects into none of the triangles that
    use the node (Corner::isValidContact). ESyS's 3D TriMesh never gives its corners their edges
    (Model/TriMesh.cpp LoadMesh calls Corner::addTriangle but not Corner::addEdge), so an edge
    contact does NOT suppress the corner contact: near a mesh border a particle can feel an edge
    and a corner force at once. If |x - c| < r: F = k_eff (r - |x - c|) (x - c)/|x - c|.
Consequences kept as ESyS has them: a particle over the shared edge of two coplanar triangles
projects into both and gets two face forces (twice the planar-wall force); at a node shared by
k triangles, k face forces. Every force acts through the particle centre's normal line, so there
is no torque. A particle exactly on an edge line or a node (zero distance) gets no force from
it here (ESyS would divide by zero).

``mesh.force`` is the total force on the particles (the ``Wall.force`` sign) and
``mesh.triangle_force`` the force on each triangle (ESyS Triangle::getForce; edge forces split
half/half, corner forces equally among the node's triangles). They are zeroed at the start of each
force pass by the first group (in apply order) that uses the mesh. ESyS sums the mesh reaction
only over particles of the worker's inner cells; here every particle counts.

Mesh motion: ESyS rebuilds when a mesh node moved by >= verletDist/2 since the last rebuild
(TriMesh::hasMovedBy). The group refreshes its own interactions when its mesh has moved that far
since it last made them, before computing forces.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import check_name, check_positive
from engine.laws.elastic_wall import wall_stiffness
from engine.laws.registry import law

# Measured on ESyS-Particle 2.3.5 (Debian): mesh contacts have k_eff = r normalK in 3D, without
# the pi of the planar wall (the source reads pi r normalK). See docs/conventions.md.
MESH_PI = 1.0
#: the 2.3.5 source turns a triangle interaction's normal towards the particle; Debian's binary
#: does not (module docstring), and we follow the binary
TURN_NORMAL = False


# ---------------------------------------------------------------- geometry kernels
@njit(cache=True, error_model="numpy")
def tri_project(x, y, z, nodes, tris, normals, t):
    """(x projects into triangle t, signed distance along its normal)."""
    a = tris[t, 0]
    b = tris[t, 1]
    c = tris[t, 2]
    w0 = x - nodes[a, 0]
    w1 = y - nodes[a, 1]
    w2 = z - nodes[a, 2]
    e10 = nodes[b, 0] - nodes[a, 0]
    e11 = nodes[b, 1] - nodes[a, 1]
    e12 = nodes[b, 2] - nodes[a, 2]
    e20 = nodes[c, 0] - nodes[a, 0]
    e21 = nodes[c, 1] - nodes[a, 1]
    e22 = nodes[c, 2] - nodes[a, 2]
    g11 = e10 * e10 + e11 * e11 + e12 * e12
    g12 = e10 * e20 + e11 * e21 + e12 * e22
    g22 = e20 * e20 + e21 * e21 + e22 * e22
    b1 = w0 * e10 + w1 * e11 + w2 * e12
    b2 = w0 * e20 + w1 * e21 + w2 * e22
    det = g11 * g22 - g12 * g12
    al = (g22 * b1 - g12 * b2) / det
    be = (g11 * b2 - g12 * b1) / det
    inside = al >= 0.0 and be >= 0.0 and al + be <= 1.0
    dist = w0 * normals[t, 0] + w1 * normals[t, 1] + w2 * normals[t, 2]
    return inside, dist


@njit(cache=True, error_model="numpy")
def line_dist(x, y, z, nodes, i, j):
    """(x projects strictly inside segment i-j, perpendicular distance, unit vector from the
    line to x) as ESyS AEdge::dist / Edge::getDirectionFromPoint."""
    v0 = nodes[j, 0] - nodes[i, 0]
    v1 = nodes[j, 1] - nodes[i, 1]
    v2 = nodes[j, 2] - nodes[i, 2]
    length2 = v0 * v0 + v1 * v1 + v2 * v2
    inv = 1.0 / np.sqrt(length2)
    u0 = v0 * inv
    u1 = v1 * inv
    u2 = v2 * inv
    w0 = x - nodes[i, 0]
    w1 = y - nodes[i, 1]
    w2 = z - nodes[i, 2]
    d = w0 * u0 + w1 * u1 + w2 * u2
    r0 = w0 - d * u0
    r1 = w1 - d * u1
    r2 = w2 - d * u2
    dist = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    inside = d > 0.0 and d * d < length2
    if dist > 0.0:
        r0 /= dist
        r1 /= dist
        r2 /= dist
    return inside, dist, r0, r1, r2


@njit(cache=True, error_model="numpy")
def point_dist(x, y, z, nodes, i):
    d0 = x - nodes[i, 0]
    d1 = y - nodes[i, 1]
    d2 = z - nodes[i, 2]
    return np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@njit(cache=True, error_model="numpy")
def segment_sep(x, y, z, nodes, i, j):
    """ESyS AEdge::sep: distance to the segment, endpoints included."""
    inside, dist, _, _, _ = line_dist(x, y, z, nodes, i, j)
    if inside:
        return dist
    return min(point_dist(x, y, z, nodes, i), point_dist(x, y, z, nodes, j))


@njit(cache=True, error_model="numpy")
def triangle_sep(x, y, z, nodes, tris, normals, t):
    """ESyS Triangle::sep (used only to choose candidates)."""
    inside, dist = tri_project(x, y, z, nodes, tris, normals, t)
    if inside:
        return abs(dist)
    best = -1.0
    for k in range(3):
        i = tris[t, 0] if k < 2 else tris[t, 1]
        j = tris[t, 1] if k == 0 else tris[t, 2]
        ein, edist, _, _, _ = line_dist(x, y, z, nodes, i, j)
        if ein and edist > 0.0 and (best < 0.0 or edist < best):
            best = edist
    if best < 0.0:
        for k in range(3):
            d = point_dist(x, y, z, nodes, tris[t, k])
            if best < 0.0 or d < best:
                best = d
    return best


# ---------------------------------------------------------------- candidates
@njit(cache=True, error_model="numpy")
def _near_box(pos, p, lo, hi, reach):
    for a in range(3):
        if pos[p, a] < lo[a] - reach or pos[p, a] > hi[a] + reach:
            return False
    return True


@njit(cache=True, error_model="numpy")
def triangle_candidates(pos, rad, nodes, tris, normals, alpha):
    """(particle slots, triangles, stored normals) with Triangle::sep < r + alpha; the stored
    normal is the triangle's (turned to face the particle only with TURN_NORMAL)."""
    n = pos.shape[0]
    rmax = rad.max() if n else 0.0
    cap = 16
    cp = np.empty(cap, np.int64)
    ct = np.empty(cap, np.int64)
    cn = np.empty((cap, 3))
    m = 0
    lo = np.empty(3)
    hi = np.empty(3)
    for t in range(tris.shape[0]):
        for a in range(3):
            lo[a] = min(nodes[tris[t, 0], a], nodes[tris[t, 1], a], nodes[tris[t, 2], a])
            hi[a] = max(nodes[tris[t, 0], a], nodes[tris[t, 1], a], nodes[tris[t, 2], a])
        for p in range(n):
            if not _near_box(pos, p, lo, hi, rmax + alpha):
                continue
            x, y, z = pos[p, 0], pos[p, 1], pos[p, 2]
            if triangle_sep(x, y, z, nodes, tris, normals, t) < rad[p] + alpha:
                if m == cap:
                    cap *= 2
                    cp2 = np.empty(cap, np.int64)
                    ct2 = np.empty(cap, np.int64)
                    cn2 = np.empty((cap, 3))
                    cp2[:m] = cp[:m]
                    ct2[:m] = ct[:m]
                    cn2[:m] = cn[:m]
                    cp, ct, cn = cp2, ct2, cn2
                s = 1.0
                if TURN_NORMAL:
                    v = tris[t, 0]
                    side = ((x - nodes[v, 0]) * normals[t, 0] + (y - nodes[v, 1]) * normals[t, 1]
                            + (z - nodes[v, 2]) * normals[t, 2])
                    s = -1.0 if side < 0.0 else 1.0
                cp[m] = p
                ct[m] = t
                for a in range(3):
                    cn[m, a] = s * normals[t, a]
                m += 1
    return cp[:m].copy(), ct[:m].copy(), cn[:m].copy()


@njit(cache=True, error_model="numpy")
def edge_candidates(pos, rad, nodes, edges, alpha):
    n = pos.shape[0]
    rmax = rad.max() if n else 0.0
    cap = 16
    cp = np.empty(cap, np.int64)
    ce = np.empty(cap, np.int64)
    m = 0
    lo = np.empty(3)
    hi = np.empty(3)
    for e in range(edges.shape[0]):
        i = edges[e, 0]
        j = edges[e, 1]
        for a in range(3):
            lo[a] = min(nodes[i, a], nodes[j, a])
            hi[a] = max(nodes[i, a], nodes[j, a])
        for p in range(n):
            if not _near_box(pos, p, lo, hi, rmax + alpha):
                continue
            if segment_sep(pos[p, 0], pos[p, 1], pos[p, 2], nodes, i, j) < rad[p] + alpha:
                if m == cap:
                    cap *= 2
                    cp2 = np.empty(cap, np.int64)
                    ce2 = np.empty(cap, np.int64)
                    cp2[:m] = cp[:m]
                    ce2[:m] = ce[:m]
                    cp, ce = cp2, ce2
                cp[m] = p
                ce[m] = e
                m += 1
    return cp[:m].copy(), ce[:m].copy()


@njit(cache=True, error_model="numpy")
def corner_candidates(pos, rad, nodes, alpha):
    n = pos.shape[0]
    cap = 16
    cp = np.empty(cap, np.int64)
    cc = np.empty(cap, np.int64)
    m = 0
    for c in range(nodes.shape[0]):
        for p in range(n):
            if point_dist(pos[p, 0], pos[p, 1], pos[p, 2], nodes, c) < rad[p] + alpha:
                if m == cap:
                    cap *= 2
                    cp2 = np.empty(cap, np.int64)
                    cc2 = np.empty(cap, np.int64)
                    cp2[:m] = cp[:m]
                    cc2[:m] = cc[:m]
                    cp, cc = cp2, cc2
                cp[m] = p
                cc[m] = c
                m += 1
    return cp[:m].copy(), cc[:m].copy()


# ---------------------------------------------------------------- forces
@njit(cache=True, error_model="numpy")
def _add(force, p, mesh_force, tri_force, t, f0, f1, f2, share):
    force[p, 0] += f0
    force[p, 1] += f1
    force[p, 2] += f2
    mesh_force[0] += f0
    mesh_force[1] += f1
    mesh_force[2] += f2
    tri_force[t, 0] -= share * f0
    tri_force[t, 1] -= share * f1
    tri_force[t, 2] -= share * f2


@njit(cache=True, error_model="numpy")
def trimesh_forces(pos, rad, nodes, tris, normals, edges, edge_tris, corner_start, corner_tris,
                   tc_p, tc_t, tc_n, ec_p, ec_e, cc_p, cc_c, k, two_d,
                   force, mesh_force, tri_force):
    # triangles
    for c in range(tc_p.shape[0]):
        p = tc_p[c]
        t = tc_t[c]
        x, y, z = pos[p, 0], pos[p, 1], pos[p, 2]
        inside, dist = tri_project(x, y, z, nodes, tris, normals, t)
        if not inside:
            continue
        pdist = dist * (normals[t, 0] * tc_n[c, 0] + normals[t, 1] * tc_n[c, 1]
                        + normals[t, 2] * tc_n[c, 2])
        r = rad[p]
        if pdist < r:
            f = wall_stiffness(k, r, two_d, MESH_PI) * (r - pdist)
            _add(force, p, mesh_force, tri_force, t, f * tc_n[c, 0], f * tc_n[c, 1],
                 f * tc_n[c, 2], 1.0)
    # edges: only where neither adjacent triangle has the particle over it
    for c in range(ec_p.shape[0]):
        p = ec_p[c]
        e = ec_e[c]
        x, y, z = pos[p, 0], pos[p, 1], pos[p, 2]
        valid = True
        for s in range(2):
            t = edge_tris[e, s]
            if t >= 0:
                over, _ = tri_project(x, y, z, nodes, tris, normals, t)
                if over:
                    valid = False
        if not valid:
            continue
        inside, dist, u0, u1, u2 = line_dist(x, y, z, nodes, edges[e, 0], edges[e, 1])
        r = rad[p]
        if inside and dist < r and dist > 0.0:
            f = wall_stiffness(k, r, two_d, MESH_PI) * (r - dist)
            t0 = edge_tris[e, 0]
            t1 = edge_tris[e, 1]
            if t0 >= 0 and t1 >= 0:
                _add(force, p, mesh_force, tri_force, t0, f * u0, f * u1, f * u2, 0.5)
                tri_force[t1, 0] -= 0.5 * f * u0
                tri_force[t1, 1] -= 0.5 * f * u1
                tri_force[t1, 2] -= 0.5 * f * u2
            else:
                _add(force, p, mesh_force, tri_force, max(t0, t1), f * u0, f * u1, f * u2, 1.0)
    # corners: only where none of the node's triangles has the particle over it
    for c in range(cc_p.shape[0]):
        p = cc_p[c]
        v = cc_c[c]
        x, y, z = pos[p, 0], pos[p, 1], pos[p, 2]
        valid = True
        for s in range(corner_start[v], corner_start[v + 1]):
            over, _ = tri_project(x, y, z, nodes, tris, normals, corner_tris[s])
            if over:
                valid = False
                break
        if not valid:
            continue
        sep = point_dist(x, y, z, nodes, v)
        r = rad[p]
        if sep < r and sep > 0.0:
            f = wall_stiffness(k, r, two_d, MESH_PI) * (r - sep) / sep
            f0 = f * (x - nodes[v, 0])
            f1 = f * (y - nodes[v, 1])
            f2 = f * (z - nodes[v, 2])
            nt = corner_start[v + 1] - corner_start[v]
            force[p, 0] += f0
            force[p, 1] += f1
            force[p, 2] += f2
            mesh_force[0] += f0
            mesh_force[1] += f1
            mesh_force[2] += f2
            for s in range(corner_start[v], corner_start[v + 1]):
                t = corner_tris[s]
                tri_force[t, 0] -= f0 / nt
                tri_force[t, 1] -= f1 / nt
                tri_force[t, 2] -= f2 / nt


# ---------------------------------------------------------------- group and parameters
def _mesh(sim, name: str, who: str):
    meshes = getattr(sim, "meshes", {})
    try:
        return meshes[name]
    except KeyError:
        raise ValueError(f"{who}: no mesh named {name!r} (meshes: "
                         f"{', '.join(meshes) or 'none'})") from None


class ElasticTriMeshGroup:
    """A tri-mesh interaction group: the law, its mesh and the current interactions
    (triangle, edge and corner candidates)."""

    category = "pair"  # ESyS keeps tri-mesh groups with the dynamic pair groups
    #: particle-slot arrays (each with the arrays that run parallel to it); engine/pairs.py
    slot_fields = {"tri_p": ("tri_t", "tri_n"), "edge_p": ("edge_e",), "corner_p": ("corner_c",)}

    def __init__(self, prms, sim):
        self.prms = prms
        self.name = prms.name
        self.mesh_name = prms.meshName
        self.mesh = _mesh(sim, prms.meshName, type(prms).__name__)
        self.tri_p = np.zeros(0, np.int64)
        self.tri_t = np.zeros(0, np.int64)
        self.tri_n = np.zeros((0, 3))
        self.edge_p = np.zeros(0, np.int64)
        self.edge_e = np.zeros(0, np.int64)
        self.corner_p = np.zeros(0, np.int64)
        self.corner_c = np.zeros(0, np.int64)
        self._nodes_at_build = None
        self._n_at_build = -1

    @property
    def n_interactions(self) -> tuple[int, int, int]:
        """(triangle, edge, corner) interactions, as ESyS's Update log line reports them."""
        return self.tri_p.shape[0], self.edge_p.shape[0], self.corner_p.shape[0]

    def on_rebuild(self, sim, old_keys) -> None:
        p, m, n = sim.particles, self.mesh, sim.n_owned
        pos, rad = p.pos[:n], p.rad[:n]
        alpha = sim.neighbours.verlet_dist
        self.tri_p, self.tri_t, self.tri_n = triangle_candidates(
            pos, rad, m.nodes, m.triangles, m.normals, alpha)
        self.edge_p, self.edge_e = edge_candidates(pos, rad, m.nodes, m.edges, alpha)
        self.corner_p, self.corner_c = corner_candidates(pos, rad, m.nodes, alpha)
        self._nodes_at_build = m.nodes.copy()
        self._n_at_build = n

    def on_slots_changed(self, sim) -> None:
        """The slot lists were cut to a rank's particles or gathered: they are as fresh as
        before, so no refresh is due."""
        self._n_at_build = sim.n_owned

    def _first_user_of_mesh(self, sim) -> bool:
        for g in list(sim.pair_groups) + list(sim.bond_groups):
            if getattr(g, "mesh", None) is self.mesh:
                return g is self
        return True

    def apply(self, sim) -> None:
        p, m = sim.particles, self.mesh
        if (self._nodes_at_build is None or sim.n_owned != self._n_at_build
                or m.has_moved_by(0.5 * sim.neighbours.verlet_dist, since=self._nodes_at_build)):
            self.on_rebuild(sim, None)
        if self._first_user_of_mesh(sim):
            m.zero_forces()
        trimesh_forces(p.pos, p.rad, m.nodes, m.triangles, m.normals, m.edges, m.edge_triangles,
                       m.corner_start, m.corner_triangles, self.tri_p, self.tri_t, self.tri_n,
                       self.edge_p, self.edge_e, self.corner_p, self.corner_c,
                       self.prms.normalK, sim.ctx.two_d, p.force, m.force, m.triangle_force)


@law("pair", group=ElasticTriMeshGroup)
@dataclass(frozen=True)
class NRotElasticTriMeshPrms:
    """ESyS NRotElasticTriMeshPrms(name, meshName, normalK)."""

    name: str
    meshName: str
    normalK: float

    def __post_init__(self):
        who = "NRotElasticTriMeshPrms"
        check_name(who, self.name)
        if not isinstance(self.meshName, str) or not self.meshName:
            raise ValueError(f"{who}: meshName must be a non-empty string, "
                             f"got {self.meshName!r}")
        object.__setattr__(self, "normalK", check_positive(who, "normalK", self.normalK))
