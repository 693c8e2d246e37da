"""Triangle meshes (ESyS readMesh(fileName, meshName)) and their ``.msh`` reader.

File format (ESyS Parallel/MeshReader.cpp, Model/MeshData.cpp; tutorial section 3.1.3)::

    Triangle
    3D-Nodes N
    id dummy tag x y z        (N lines; ``dummy`` is read and ignored, as ESyS does)
    Tri3 M
    id tag n0 n1 n2           (M lines; n0 n1 n2 are node *ids*, not positions in the list)

ESyS reads the file as a stream of whitespace-separated tokens and skips anything before
``3D-Nodes``; ``read_msh`` is stricter: the first non-blank line must be ``Triangle``, each node and
triangle must be on one line with exactly 6 / 5 fields, node ids and triangle ids must be unique,
every referenced node id must exist (ESyS would silently take node 0 for an unknown id), a
triangle must not be degenerate (ESyS throws TriangleError) and nothing but blank lines may
follow the M triangles. Every problem is a ``ValueError`` of one line
``<file>: line <n>: <what>``; nothing is returned for a bad file.

Geometry, as ESyS's Geometry/Triangle.cpp and Model/TriMesh.cpp build it:
  * triangle normal n = unit((v2 - v0) x (v1 - v0)) from the vertex order (floorMesh.msh's
    triangles face +y);
  * edges: one per distinct node-id pair, in ascending (smaller id, larger id) order (ESyS keeps
    them in a std::map); the edge runs from the node with the smaller id to the other one; each
    edge knows its first and second triangle in file order (-1 if none). An edge shared by more
    than two triangles is dropped (ESyS logs "Edge contained in k triangles ??" and skips it);
  * corners: one per node, in file order, knowing the triangles that use it. (ESyS's 3D TriMesh
    never registers the edges with the corners -- only the 2D Mesh2D does -- which matters for the
    contact rules in engine/laws/trimesh_wall.py.)

``force`` is the total force the mesh exerted ON the particles in the last force pass (the sign of
``Wall.force``); ``triangle_force`` holds, per triangle, ESyS's Triangle::getForce: the force ON
the triangle (minus the force on the particles), an edge contact split half/half between its two
triangles and a corner contact equally between the corner's triangles.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

_INT = re.compile(r"[+-]?\d+\Z")
_FLOAT = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\Z")


class TriMesh:
    """A triangle mesh wall.

    Attributes (n nodes, m triangles, k edges):
      name            str
      nodes           float64 (n,3)  node positions
      node_ids, node_tags  int64 (n,)
      triangles       int64 (m,3)   node *indices* (rows of ``nodes``) in vertex order
      tri_ids, tri_tags    int64 (m,)
      normals         float64 (m,3) unit normals from the vertex order (see module docstring)
      edges           int64 (k,2)   node indices, ESyS's order
      edge_triangles  int64 (k,2)   adjacent triangles (-1: none)
      corner_start, corner_triangles  int64: CSR lists of the triangles using each node
      force           float64 (3,)  force on the particles in the last force pass
      triangle_force  float64 (m,3) force on each triangle (ESyS's sign)
      nodes_rebuild   float64 (n,3) node positions at the last ``reset_displacement``
    """

    def __init__(self, name: str, nodes, triangles, node_ids=None, node_tags=None,
                 tri_ids=None, tri_tags=None):
        if not isinstance(name, str) or not name:
            raise ValueError(f"mesh name must be a non-empty string, got {name!r}")
        nodes = np.array(nodes, dtype=np.float64, copy=True)
        if nodes.size == 0:
            nodes = nodes.reshape(0, 3)
        if nodes.ndim != 2 or nodes.shape[1] != 3 or not np.all(np.isfinite(nodes)):
            raise ValueError(f"mesh {name!r}: node positions must be finite (x, y, z) rows")
        n = nodes.shape[0]
        tris = np.array(triangles, dtype=np.int64, copy=True)
        if tris.size == 0:
            tris = tris.reshape(0, 3)
        if tris.ndim != 2 or tris.shape[1] != 3:
            raise ValueError(f"mesh {name!r}: triangles must be rows of 3 node indices")
        m = tris.shape[0]
        if m and (tris.min() < 0 or tris.max() >= n):
            bad = int(np.argmax((tris < 0).any(axis=1) | (tris >= n).any(axis=1)))
            raise ValueError(f"mesh {name!r}: triangle {bad} refers to a node index outside "
                             f"0..{n - 1}: {tris[bad].tolist()}")

        def ints(v, count, what):
            if v is None:
                return np.arange(count, dtype=np.int64)
            a = np.array(v, dtype=np.int64, copy=True).reshape(-1)
            if a.shape[0] != count:
                raise ValueError(f"mesh {name!r}: {what} must have {count} entries, "
                                 f"got {a.shape[0]}")
            return a

        self.name = name
        self.nodes = nodes
        self.node_ids = ints(node_ids, n, "node ids")
        self.node_tags = ints(node_tags, n, "node tags") if node_tags is not None \
            else np.zeros(n, np.int64)
        self.triangles = tris
        self.tri_ids = ints(tri_ids, m, "triangle ids")
        self.tri_tags = ints(tri_tags, m, "triangle tags") if tri_tags is not None \
            else np.zeros(m, np.int64)
        if np.unique(self.node_ids).shape[0] != n:
            raise ValueError(f"mesh {name!r}: node ids must be unique")
        if np.unique(self.tri_ids).shape[0] != m:
            raise ValueError(f"mesh {name!r}: triangle ids must be unique")
        self.normals = np.zeros((m, 3))
        for t in range(m):
            v0, v1, v2 = nodes[tris[t]]
            c = np.cross(v2 - v0, v1 - v0)
            length = float(np.sqrt(c @ c))
            scale = max(float(np.abs(v1 - v0).max()), float(np.abs(v2 - v0).max()), 1e-300)
            if not length > 1e-12 * scale * scale:
                raise ValueError(f"mesh {name!r}: triangle id {int(self.tri_ids[t])} is "
                                 f"degenerate (its corners are collinear)")
            self.normals[t] = c / length
        self._build_topology()
        self.force = np.zeros(3)
        self.triangle_force = np.zeros((m, 3))
        self.nodes_rebuild = self.nodes.copy()

    def _build_topology(self) -> None:
        ids = self.node_ids
        edge_tris: dict[tuple[int, int], list[int]] = {}
        for t, (a, b, c) in enumerate(self.triangles.tolist()):
            for i, j in ((a, b), (b, c), (a, c)):
                key = (i, j) if ids[i] < ids[j] else (j, i)
                edge_tris.setdefault(key, []).append(t)
        keys = sorted((k for k, v in edge_tris.items() if len(v) <= 2),
                      key=lambda k: (int(ids[k[0]]), int(ids[k[1]])))
        self.edges = np.array(keys, dtype=np.int64).reshape(-1, 2)
        et = np.full((len(keys), 2), -1, np.int64)
        for e, k in enumerate(keys):
            for s, t in enumerate(edge_tris[k]):
                et[e, s] = t
        self.edge_triangles = et
        n = self.nodes.shape[0]
        counts = np.zeros(n + 1, np.int64)
        for row in self.triangles:
            for v in row:
                counts[v + 1] += 1
        self.corner_start = np.cumsum(counts)
        fill = self.corner_start[:-1].copy()
        self.corner_triangles = np.zeros(int(self.corner_start[-1]), np.int64)
        for t, row in enumerate(self.triangles):
            for v in row:
                self.corner_triangles[fill[v]] = t
                fill[v] += 1

    # ------------------------------------------------------------------ motion
    @property
    def n_nodes(self) -> int:
        return self.nodes.shape[0]

    @property
    def n_triangles(self) -> int:
        return self.triangles.shape[0]

    def move_by(self, d) -> None:
        """Translate the whole mesh by ``d`` (ESyS translateMeshBy); normals are unchanged."""
        self.nodes += _displacement(self.name, d)

    def node_index(self, node_id: int) -> int:
        k = np.flatnonzero(self.node_ids == int(node_id))
        if not k.size:
            raise ValueError(f"mesh {self.name!r} has no node with id {node_id}")
        return int(k[0])

    def move_node(self, node_id: int, d) -> None:
        """Move one node by ``d`` (ESyS moveSingleMeshNodeBy): the normals of its triangles
        are recomputed from the new corners (ESyS Triangle::moveNode); a triangle that becomes
        degenerate is a ValueError and nothing moves."""
        k = self.node_index(node_id)
        d = _displacement(self.name, d)
        tris = np.flatnonzero((self.triangles == k).any(axis=1))
        nodes = self.nodes.copy()
        nodes[k] += d
        normals = self.normals.copy()
        for t in tris:
            v0, v1, v2 = nodes[self.triangles[t]]
            c = np.cross(v2 - v0, v1 - v0)
            length = float(np.sqrt(c @ c))
            if not length > 0.0:
                raise ValueError(f"mesh {self.name!r}: moving node {node_id} by {d.tolist()} "
                                 f"makes triangle id {int(self.tri_ids[t])} degenerate")
            normals[t] = c / length
        self.nodes[k] = nodes[k]
        self.normals[:] = normals

    def has_moved_by(self, dist: float, since=None) -> bool:
        """ESyS TriMesh::hasMovedBy: some node moved by at least ``dist`` since the last
        ``reset_displacement`` (or since the node positions ``since``)."""
        ref = self.nodes_rebuild if since is None else since
        if self.nodes.shape[0] == 0:
            return False
        d2 = ((self.nodes - ref) ** 2).sum(axis=1)
        return bool(np.sqrt(d2.max()) >= dist)

    def reset_displacement(self) -> None:
        self.nodes_rebuild = self.nodes.copy()

    def zero_forces(self) -> None:
        self.force[:] = 0.0
        self.triangle_force[:] = 0.0

    def __repr__(self) -> str:
        return (f"TriMesh({self.name!r}, {self.n_nodes} nodes, {self.n_triangles} triangles, "
                f"{self.edges.shape[0]} edges)")


def _displacement(name: str, d) -> np.ndarray:
    d = np.asarray(d, dtype=np.float64).reshape(-1)
    if d.shape != (3,) or not np.all(np.isfinite(d)):
        raise ValueError(f"mesh {name!r}: displacement must be 3 finite numbers, "
                         f"got {d.tolist()}")
    return d


class Mesh2D:
    """A 2D line mesh (ESyS readMesh2D(fileName, meshName, tag)): edges between nodes in the
    x-y plane. As ESyS's Mesh2D::LoadMesh, only the nodes some edge uses are kept, in file
    order; the laws of engine/laws/linmesh.py and bonded_linmesh.py act on it.

    Geometry, as ESyS's Geometry/Edge2D.cpp and Model/Mesh2D.cpp build it: each edge keeps its
    own copy of its two end points (``edge_p0``, ``edge_p1``: the node of the line's first and
    second node id) and its normal n = unit((0, 0, 1) x (p1 - p0)) (the left of the direction
    p0 -> p1); the nodes are ESyS's corners, each knowing the edges that use it
    (``corner_start``, ``corner_edges``, in edge order). translateMeshBy moves the corners
    only, not the edges (as ESyS 2.3.5 does); moveSingleMeshNodeBy moves one corner and the
    ends of its edges, whose normals are made anew. ``edge_force`` is the force on each edge in
    the last force pass (ESyS Edge2D::getForce: minus the bonded particles' forces; the
    elastic law puts none there).

    Attributes (n nodes, m edges): name, nodes float64 (n,3) (z = 0), node_ids, node_tags
    int64 (n,), edges int64 (m,2) node indices (rows of ``nodes``), edge_ids, edge_tags int64
    (m,), edge_p0, edge_p1, edge_normals, edge_force float64 (m,3), corner_start (n+1,),
    corner_edges int64."""

    def __init__(self, name: str, nodes, edges, node_ids, node_tags, edge_ids, edge_tags):
        if not isinstance(name, str) or not name:
            raise ValueError(f"mesh name must be a non-empty string, got {name!r}")
        self.name = name
        self.nodes = np.array(nodes, dtype=np.float64).reshape(-1, 3)
        self.nodes[:, 2] = 0.0
        self.node_ids = np.array(node_ids, dtype=np.int64).reshape(-1)
        self.node_tags = np.array(node_tags, dtype=np.int64).reshape(-1)
        self.edges = np.array(edges, dtype=np.int64).reshape(-1, 2)
        self.edge_ids = np.array(edge_ids, dtype=np.int64).reshape(-1)
        self.edge_tags = np.array(edge_tags, dtype=np.int64).reshape(-1)
        m = self.edges.shape[0]
        self.edge_p0 = self.nodes[self.edges[:, 0]].copy() if m else np.zeros((0, 3))
        self.edge_p1 = self.nodes[self.edges[:, 1]].copy() if m else np.zeros((0, 3))
        self.edge_normals = np.zeros((m, 3))
        for e in range(m):
            self._edge_normal(e)
        self.edge_force = np.zeros((m, 3))
        n = self.nodes.shape[0]
        counts = np.zeros(n + 1, np.int64)
        for row in self.edges:
            for v in row:
                counts[v + 1] += 1
        self.corner_start = np.cumsum(counts)
        fill = self.corner_start[:-1].copy()
        self.corner_edges = np.zeros(int(self.corner_start[-1]), np.int64)
        for e, row in enumerate(self.edges):
            for v in row:
                self.corner_edges[fill[v]] = e
                fill[v] += 1

    def _edge_normal(self, e: int) -> None:
        """ESyS Edge2D: n = ((0, 0, 1) x (p1 - p0)).unit()."""
        b = self.edge_p1[e] - self.edge_p0[e]
        c = np.array([0.0 * b[2] - 1.0 * b[1], 1.0 * b[0] - 0.0 * b[2], 0.0 * b[1] - 0.0 * b[0]])
        length = float(np.sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]))
        if not length > 0.0:
            raise ValueError(f"mesh {self.name!r}: edge id {int(self.edge_ids[e])} has no "
                             f"length")
        self.edge_normals[e] = c / length

    @property
    def n_nodes(self) -> int:
        return self.nodes.shape[0]

    def move_by(self, d) -> None:
        """ESyS translateMeshBy: the corners (nodes) move, the edges do NOT (ESyS 2.3.5's
        Mesh2D::translateBy moves only its corners; measured, tests/data/esys/k_linmesh_*)."""
        d = _displacement(self.name, d)
        d[2] = 0.0
        self.nodes += d

    def node_index(self, node_id: int) -> int:
        k = np.flatnonzero(self.node_ids == int(node_id))
        if not k.size:
            raise ValueError(f"mesh {self.name!r} has no node with id {node_id}")
        return int(k[0])

    def move_node(self, node_id: int, d) -> None:
        """ESyS moveSingleMeshNodeBy: the corner and the ends of its edges move; their normals
        are made anew."""
        k = self.node_index(node_id)
        d = _displacement(self.name, d)
        self.nodes[k] += d
        self.nodes[k, 2] = 0.0
        for e in self.corner_edges[self.corner_start[k]:self.corner_start[k + 1]]:
            if self.edges[e, 0] == k:
                self.edge_p0[e] += d
            if self.edges[e, 1] == k:
                self.edge_p1[e] += d
            self._edge_normal(e)

    def zero_forces(self) -> None:
        self.edge_force[:] = 0.0

    def __repr__(self) -> str:
        return f"Mesh2D({self.name!r}, {self.n_nodes} nodes, {self.edges.shape[0]} edges)"


def read_mesh2d(path, name: str, tag: int) -> Mesh2D:
    """Read an ESyS 2D mesh file: ``2D-Nodes N`` then N lines ``id dummy tag x y``, then
    ``Line2 M`` then M lines ``id tag n0 n1`` (node ids). As ESyS (Parallel/Mesh2DReader.cpp)
    anything before ``2D-Nodes`` is skipped and only the edges whose tag equals ``tag`` are
    kept; every problem is a one-line ``ValueError`` ``<file>: line <n>: <what>``."""
    spath = str(path)
    try:
        text = Path(path).read_text()
    except OSError as e:
        raise ValueError(f"{spath}: cannot open mesh file ({e.strerror})") from None
    except UnicodeDecodeError:
        raise ValueError(f"{spath}: not a text file (invalid UTF-8)") from None
    lines = _Lines(spath, text)
    while True:
        line, toks = lines.next("'2D-Nodes <count>'")
        if toks[0] == "2D-Nodes":
            lines.pos -= 1
            break
    n_nodes = _count(lines, "2D-Nodes")
    nodes = np.zeros((n_nodes, 3))
    node_ids = np.zeros(n_nodes, np.int64)
    node_tags = np.zeros(n_nodes, np.int64)
    index_of: dict[int, int] = {}
    for k in range(n_nodes):
        line, toks = lines.next(f"node {k + 1} of {n_nodes} ('id dummy tag x y')")
        if len(toks) != 5:
            raise lines.error(line, f"a 2D node line needs 5 fields 'id dummy tag x y', "
                                    f"got {len(toks)}")
        nid = _int(lines, line, toks[0], "node id")
        _int(lines, line, toks[1], "node dummy field")
        node_tags[k] = _int(lines, line, toks[2], "node tag")
        nodes[k, 0] = _float(lines, line, toks[3], "x")
        nodes[k, 1] = _float(lines, line, toks[4], "y")
        if nid in index_of:
            raise lines.error(line, f"duplicate node id {nid}")
        index_of[nid] = k
        node_ids[k] = nid
    while True:
        line, toks = lines.next("'Line2 <count>'")
        if toks[0] == "Line2":
            lines.pos -= 1
            break
    n_edges = _count(lines, "Line2")
    rows = []
    for k in range(n_edges):
        line, toks = lines.next(f"edge {k + 1} of {n_edges} ('id tag n0 n1')")
        if len(toks) != 4:
            raise lines.error(line, f"an edge line needs 4 fields 'id tag n0 n1', got {len(toks)}")
        eid = _int(lines, line, toks[0], "edge id")
        etag = _int(lines, line, toks[1], "edge tag")
        ends = []
        for a in range(2):
            nid = _int(lines, line, toks[2 + a], f"node {a}")
            if nid not in index_of:
                raise lines.error(line, f"edge {eid} refers to node id {nid}, which is not "
                                        f"among the {n_nodes} nodes")
            ends.append(index_of[nid])
        if ends[0] == ends[1]:
            raise lines.error(line, f"edge {eid} joins node {toks[2]} to itself")
        if etag == int(tag):
            rows.append((eid, etag, ends[0], ends[1]))
    used = sorted({e for r in rows for e in r[2:]})
    new_index = {old: k for k, old in enumerate(used)}
    return Mesh2D(name, nodes[used], [(new_index[r[2]], new_index[r[3]]) for r in rows],
                  node_ids[used], node_tags[used], [r[0] for r in rows], [r[1] for r in rows])


def add_mesh2d(sim, mesh: Mesh2D) -> Mesh2D:
    if mesh.name in sim.meshes or mesh.name in sim.meshes2d:
        raise ValueError(f"a mesh named {mesh.name!r} already exists")
    sim.meshes2d[mesh.name] = mesh
    return mesh


def add_mesh(sim, mesh: TriMesh) -> TriMesh:
    """Register ``mesh`` with the simulation under its name (ESyS readMesh's meshName)."""
    if not isinstance(mesh, TriMesh):
        raise ValueError(f"add_mesh needs a TriMesh, got {type(mesh).__name__}")
    if mesh.name in sim.meshes or mesh.name in getattr(sim, "meshes2d", {}):
        raise ValueError(f"a mesh named {mesh.name!r} already exists")
    sim.meshes[mesh.name] = mesh
    return mesh


# ---------------------------------------------------------------------- reader
class _Lines:
    """The non-blank lines of a file, with their 1-based numbers."""

    def __init__(self, path: str, text: str):
        self.path = path
        self.items = [(i + 1, ln.split()) for i, ln in enumerate(text.splitlines()) if ln.strip()]
        self.pos = 0
        self.last_line = len(text.splitlines())

    def error(self, line: int, msg: str) -> ValueError:
        return ValueError(f"{self.path}: line {line}: {msg}")

    def next(self, expecting: str):
        if self.pos >= len(self.items):
            raise self.error(self.last_line + 1, f"unexpected end of file, expected {expecting}")
        item = self.items[self.pos]
        self.pos += 1
        return item


def _int(lines: _Lines, line: int, tok: str, what: str) -> int:
    if not _INT.match(tok):
        raise lines.error(line, f"{what} must be an integer, got {tok!r}")
    return int(tok)


def _float(lines: _Lines, line: int, tok: str, what: str) -> float:
    if not _FLOAT.match(tok):
        raise lines.error(line, f"{what} must be a finite number, got {tok!r}")
    v = float(tok)
    if not np.isfinite(v):
        raise lines.error(line, f"{what} must be a finite number, got {tok!r}")
    return v


def _count(lines: _Lines, keyword: str) -> int:
    line, toks = lines.next(f"'{keyword} <count>'")
    if toks[0] != keyword:
        raise lines.error(line, f"expected '{keyword} <count>', got {' '.join(toks)!r}")
    if len(toks) != 2:
        raise lines.error(line, f"expected '{keyword} <count>', got {' '.join(toks)!r}")
    n = _int(lines, line, toks[1], f"the {keyword} count")
    if n < 0:
        raise lines.error(line, f"the {keyword} count must be >= 0, got {n}")
    return n


def read_msh(path, name: str | None = None, tag: int | None = None) -> TriMesh:
    """Read an ESyS ``.msh`` triangle mesh; ``name`` defaults to the file's stem. With
    ``tag`` (ESyS readMesh(fileName, meshName, tag)) only the triangles of that tag are kept
    (every node is, as in ESyS)."""
    p = Path(path)
    spath = str(path)
    try:
        raw = p.read_bytes()
    except OSError as e:
        raise ValueError(f"{spath}: cannot open mesh file ({e.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        line = raw[:e.start].count(b"\n") + 1
        raise ValueError(f"{spath}: line {line}: not a text file (invalid UTF-8)") from None
    lines = _Lines(spath, text)

    line, toks = lines.next("the header 'Triangle'")
    if toks != ["Triangle"]:
        raise lines.error(line, f"unknown header {' '.join(toks)!r}, expected 'Triangle'")

    n_nodes = _count(lines, "3D-Nodes")
    nodes = np.zeros((n_nodes, 3))
    node_ids = np.zeros(n_nodes, np.int64)
    node_tags = np.zeros(n_nodes, np.int64)
    index_of: dict[int, int] = {}
    for k in range(n_nodes):
        line, toks = lines.next(f"node {k + 1} of {n_nodes} ('id dummy tag x y z')")
        if toks[0] == "Tri3":
            raise lines.error(line, f"'Tri3' after {k} of the {n_nodes} nodes")
        if len(toks) != 6:
            raise lines.error(line, f"a node line needs 6 fields 'id dummy tag x y z', "
                                    f"got {len(toks)}")
        nid = _int(lines, line, toks[0], "node id")
        _int(lines, line, toks[1], "node dummy field")
        node_tags[k] = _int(lines, line, toks[2], "node tag")
        for a in range(3):
            nodes[k, a] = _float(lines, line, toks[3 + a], "xyz"[a])
        if nid in index_of:
            raise lines.error(line, f"duplicate node id {nid}")
        index_of[nid] = k
        node_ids[k] = nid

    n_tris = _count(lines, "Tri3")
    tris = np.zeros((n_tris, 3), np.int64)
    tri_ids = np.zeros(n_tris, np.int64)
    tri_tags = np.zeros(n_tris, np.int64)
    seen: set[int] = set()
    for k in range(n_tris):
        line, toks = lines.next(f"triangle {k + 1} of {n_tris} ('id tag n0 n1 n2')")
        if len(toks) != 5:
            raise lines.error(line, f"a triangle line needs 5 fields 'id tag n0 n1 n2', "
                                    f"got {len(toks)}")
        tid = _int(lines, line, toks[0], "triangle id")
        tri_tags[k] = _int(lines, line, toks[1], "triangle tag")
        for a in range(3):
            nid = _int(lines, line, toks[2 + a], f"node {a}")
            if nid not in index_of:
                raise lines.error(line, f"triangle {tid} refers to node id {nid}, which is not "
                                        f"among the {n_nodes} nodes")
            tris[k, a] = index_of[nid]
        if tid in seen:
            raise lines.error(line, f"duplicate triangle id {tid}")
        seen.add(tid)
        tri_ids[k] = tid
        v0, v1, v2 = nodes[tris[k]]
        c = np.cross(v2 - v0, v1 - v0)
        scale = max(float(np.abs(v1 - v0).max()), float(np.abs(v2 - v0).max()))
        if len(set(tris[k].tolist())) < 3 or not np.sqrt(c @ c) > 1e-12 * scale * scale:
            raise lines.error(line, f"triangle {tid} is degenerate (its corners are collinear)")

    if lines.pos < len(lines.items):
        line, toks = lines.items[lines.pos]
        raise lines.error(line, f"unexpected content after the {n_tris} triangles: "
                                f"{' '.join(toks)!r}")
    if tag is not None:
        keep = tri_tags == int(tag)
        tris, tri_ids, tri_tags = tris[keep], tri_ids[keep], tri_tags[keep]
    return TriMesh(p.stem if name is None else name, nodes, tris, node_ids=node_ids,
                   node_tags=node_tags, tri_ids=tri_ids, tri_tags=tri_tags)
