"""Neighbour search: a cell grid (cells of the longest reach, 2 maxRadius + verletDist) and a
Verlet pair list with skin ``verletDist``.

A pair (i, j), i < j, enters the list when |x_i - x_j| <= r_i + r_j + verletDist at a rebuild. The
list is rebuilt only when some particle has moved more than verletDist / 2 since the last rebuild
(so no contact can be missed between rebuilds). The list has a fixed capacity; a kernel never
resizes it but reports how many pairs it needed, and the caller grows the buffers and retries.
Pair histories are carried across rebuilds by the ids of the two particles, never by slot.
"""
from __future__ import annotations

import numpy as np
from numba import njit

ID_LIMIT = 1 << 31  # particle ids must be below this to form 64-bit pair keys


@njit(cache=True, error_model="numpy")
def min_image(dx: float, periodic_x: bool, lx: float) -> float:
    """x component of a separation under the periodic-x minimum-image convention."""
    if periodic_x:
        dx -= lx * np.floor(dx / lx + 0.5)
    return dx


@njit(cache=True, error_model="numpy")
def _bin_particles(pos, lo, inv_cell, nc):
    n = pos.shape[0]
    ncell = nc[0] * nc[1] * nc[2]
    cell_of = np.empty(n, np.int64)
    start = np.zeros(ncell + 1, np.int64)
    for p in range(n):
        cid = 0
        for k in range(2, -1, -1):
            v = int(np.floor((pos[p, k] - lo[k]) * inv_cell[k]))
            if v < 0:
                v = 0
            elif v >= nc[k]:
                v = nc[k] - 1
            cid = cid * nc[k] + v
        cell_of[p] = cid
        start[cid + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, np.int64)
    for p in range(n):
        cid = cell_of[p]
        order[fill[cid]] = p
        fill[cid] += 1
    return cell_of, start, order


@njit(cache=True, error_model="numpy")
def _neighbour_offsets(n_cells: int, periodic: bool):
    """Distinct cell offsets -1, 0, +1 along one axis (fewer when the axis has < 3 cells)."""
    if n_cells == 1:
        return np.zeros(1, np.int64)
    if n_cells == 2 and periodic:
        out = np.zeros(2, np.int64)
        out[1] = 1
        return out
    out = np.empty(3, np.int64)
    out[0] = -1
    out[1] = 0
    out[2] = 1
    return out


@njit(cache=True, error_model="numpy")
def build_pairs(pos, rad, lo, inv_cell, nc, periodic_x, lx, skin, out_i, out_j):
    """Fill out_i/out_j with all pairs i < j closer than r_i + r_j + skin.

    Returns the number of pairs found; if it exceeds the buffers' length only the first
    len(out_i) were written and the caller must retry with larger buffers."""
    n = pos.shape[0]
    cap = out_i.shape[0]
    cell_of, start, order = _bin_particles(pos, lo, inv_cell, nc)
    # positions and radii in cell order: the inner loop then reads each cell contiguously
    cpos = np.empty((n, 3))
    crad = np.empty(n)
    for s in range(n):
        q = order[s]
        cpos[s, 0] = pos[q, 0]
        cpos[s, 1] = pos[q, 1]
        cpos[s, 2] = pos[q, 2]
        crad[s] = rad[q]
    offx = _neighbour_offsets(nc[0], periodic_x)
    offy = _neighbour_offsets(nc[1], False)
    offz = _neighbour_offsets(nc[2], False)
    count = 0
    for i in range(n):
        cid = cell_of[i]
        xi, yi, zi, ri = pos[i, 0], pos[i, 1], pos[i, 2], rad[i]
        cx = cid % nc[0]
        cy = (cid // nc[0]) % nc[1]
        cz = cid // (nc[0] * nc[1])
        for oz in offz:
            z = cz + oz
            if z < 0 or z >= nc[2]:
                continue
            for oy in offy:
                y = cy + oy
                if y < 0 or y >= nc[1]:
                    continue
                for ox in offx:
                    x = cx + ox
                    if periodic_x:
                        x = x % nc[0]
                    elif x < 0 or x >= nc[0]:
                        continue
                    c = (z * nc[1] + y) * nc[0] + x
                    for s in range(start[c], start[c + 1]):
                        j = order[s]
                        if j <= i:
                            continue
                        dx = min_image(xi - cpos[s, 0], periodic_x, lx)
                        dy = yi - cpos[s, 1]
                        dz = zi - cpos[s, 2]
                        cut = ri + crad[s] + skin
                        if dx * dx + dy * dy + dz * dz <= cut * cut:
                            if count < cap:
                                out_i[count] = i
                                out_j[count] = j
                            count += 1
    return count


@njit(cache=True, error_model="numpy")
def max_displacement_sq(pos, pos_rebuild):
    """Largest squared displacement of any particle since the last rebuild."""
    best = 0.0
    for p in range(pos.shape[0]):
        d = 0.0
        for k in range(3):
            e = pos[p, k] - pos_rebuild[p, k]
            d += e * e
        if d > best:
            best = d
    return best


@njit(cache=True, error_model="numpy")
def pair_keys(pi, pj, ids):
    """64-bit key (min id, max id) of each pair, independent of storage slots."""
    keys = np.empty(pi.shape[0], np.int64)
    for k in range(pi.shape[0]):
        a = ids[pi[k]]
        b = ids[pj[k]]
        if a > b:
            a, b = b, a
        keys[k] = a * 2147483648 + b
    return keys


def id_keys(id1: np.ndarray, id2: np.ndarray) -> np.ndarray:
    """The same 64-bit keys (min id, max id) from two arrays of particle ids."""
    id1 = np.asarray(id1, np.int64)
    id2 = np.asarray(id2, np.int64)
    return np.minimum(id1, id2) * ID_LIMIT + np.maximum(id1, id2)


def slots_of_ids(ids: np.ndarray, wanted: np.ndarray) -> np.ndarray:
    """Slots (indices into ``ids``, which may be in any order) of the particle ids ``wanted``;
    -1 where an id is not there."""
    wanted = np.asarray(wanted, np.int64)
    if not ids.shape[0]:
        return np.full(wanted.shape, -1, np.int64)
    order = np.argsort(ids, kind="stable")
    sorted_ids = ids[order]
    where = np.minimum(np.searchsorted(sorted_ids, wanted), ids.shape[0] - 1)
    return np.where(sorted_ids[where] == wanted, order[where], -1).astype(np.int64)


def min_image_rows(d: np.ndarray, domain) -> np.ndarray:
    """Separation vectors (rows) under the periodic-x minimum image, in place; returns ``d``."""
    if domain.periodic_x:
        lx = domain.length_x
        d[:, 0] -= lx * np.floor(d[:, 0] / lx + 0.5)
    return d


@njit(cache=True, error_model="numpy")
def remap_rows(old_keys, old_rows, new_keys, new_rows):
    """Copy each history row of old_rows to the new pair with the same key; others stay zero."""
    order = np.argsort(old_keys)
    sorted_keys = old_keys[order]
    m = sorted_keys.shape[0]
    for k in range(new_keys.shape[0]):
        pos = np.searchsorted(sorted_keys, new_keys[k])
        if pos < m and sorted_keys[pos] == new_keys[k]:
            src = order[pos]
            for c in range(old_rows.shape[1]):
                new_rows[k, c] = old_rows[src, c]


@njit(cache=True, error_model="numpy")
def wrap_periodic_x(pos, pos0, circ_shift, lo_x, lx):
    """Bring x back into [lo_x, lo_x + lx); the initial position moves with the particle."""
    hi_x = lo_x + lx
    for p in range(pos.shape[0]):
        while pos[p, 0] >= hi_x:
            pos[p, 0] -= lx
            pos0[p, 0] -= lx
            circ_shift[p, 0] -= lx
        while pos[p, 0] < lo_x:
            pos[p, 0] += lx
            pos0[p, 0] += lx
            circ_shift[p, 0] += lx


class NeighbourList:
    """Verlet list of candidate pairs (ESyS initNeighbourSearch(gridSpacing, verletDist))."""

    def __init__(self, grid_spacing: float, verlet_dist: float):
        if not grid_spacing > 0:
            raise ValueError(f"gridSpacing must be > 0, got {grid_spacing!r}")
        if not verlet_dist > 0:
            raise ValueError(f"verletDist must be > 0, got {verlet_dist!r}")
        self.grid_spacing = float(grid_spacing)
        self.verlet_dist = float(verlet_dist)
        self.pair_i = np.zeros(0, np.int64)
        self.pair_j = np.zeros(0, np.int64)
        self.keys = np.zeros(0, np.int64)
        self._cap = 1024
        self.n_builds = 0

    @property
    def n_pairs(self) -> int:
        return self.pair_i.shape[0]

    def needs_rebuild(self, pos: np.ndarray, pos_rebuild: np.ndarray) -> bool:
        half = 0.5 * self.verlet_dist
        return pos.shape[0] > 0 and max_displacement_sq(pos, pos_rebuild) > half * half

    def build(self, pos, rad, ids, domain) -> None:
        """Rebuild the pair list for the current positions."""
        rmax = float(rad.max()) if rad.shape[0] else 0.0
        # search cells as small as the longest reach, 2 maxRadius + verletDist (ESyS's
        # gridSpacing, often much larger, would make every cell hold dozens of particles), but
        # never more cells than about 8 per particle in a sparse packing
        cell = 2.0 * rmax + self.verlet_dist
        # the grid covers the particles' bounding box (the periodic x direction: the whole domain)
        lo = pos.min(axis=0) if pos.shape[0] else np.zeros(3)
        hi = pos.max(axis=0) if pos.shape[0] else np.zeros(3)
        if domain.periodic_x:
            lo[0], hi[0] = domain.lo[0], domain.hi[0]
        ext = hi - lo
        nc = np.maximum(1, np.floor(ext / cell)).astype(np.int64)
        while int(np.prod(nc)) > 8 * pos.shape[0] + 1000:
            cell *= 1.25
            nc = np.maximum(1, np.floor(ext / cell)).astype(np.int64)
        inv_cell = np.where(ext > 0, nc / np.where(ext > 0, ext, 1.0), 0.0)
        lx = domain.length_x
        if domain.periodic_x and lx < 2.0 * (2.0 * rmax + self.verlet_dist):
            raise ValueError(
                f"periodic x length {lx} must be at least twice the interaction range "
                f"2*maxRadius + verletDist = {2.0 * rmax + self.verlet_dist}")
        while True:
            out_i = np.empty(self._cap, np.int64)
            out_j = np.empty(self._cap, np.int64)
            count = build_pairs(pos, rad, lo, inv_cell, nc, domain.periodic_x, lx,
                                self.verlet_dist, out_i, out_j)
            if count <= self._cap:
                break
            self._cap = int(count * 1.25) + 16
        self.pair_i = out_i[:count].copy()
        self.pair_j = out_j[:count].copy()
        self.keys = pair_keys(self.pair_i, self.pair_j, ids)
        self.n_builds += 1
