"""Distance-based bond finder reproducing ESyS-Particle's ``ConnectionFinder``.

ESyS ``ConnectionFinder(maxDist, bondTag, pList)`` (Python/esys/lsm/geometry/DistConnectionsPy.cpp
-> Geometry/DistConnections.hpp ``DistConnections::create``) connects particles ``p1``, ``p2``
(``p1.id < p2.id``, each pair once) when::

    |x1 - x2|**2 <= (maxDist + r1 + r2)**2

i.e. when the surface gap ``|x1 - x2| - r1 - r2`` is ``<= maxDist`` (an absolute distance, not
relative to the radii; overlapping pairs are connected too).  Its neighbour table inserts each
particle in every cell its bounding box touches and queries ``pos +- (r + maxDist)``, so the
candidate set is complete and the criterion above is exact.  Connections are kept in a
``std::set`` ordered by ``(id1, id2, tag)``, so they come out sorted by ``(id1, id2)``.  The
Python ConnectionFinder has no periodic dimensions; ``periodic_x`` here is an extension
(minimum-image distance along x with period ``lx``).

The search uses a numba cell grid (cell size >= 2 max(r) + max_dist) and runs in well under a
second for 1e5 particles.
"""

from __future__ import annotations

import math
import numbers

import numpy as np
from numba import njit

from engine.geometry.random_packer import _cell_range  # the same 3-cell stencil

__all__ = ["find_connections"]


@njit(cache=True, error_model="numpy")
def _pair_kernel(pos, rad, cell, start, order, dims, max_dist, periodic, lx, out_i, out_j, fill):
    """Count (fill=False) or store (fill=True) pairs i < j with gap <= max_dist.

    cell[p] is the (cx, cy, cz) cell of particle p; particles of scalar cell s are
    order[start[s]:start[s + 1]].  Returns the number of pairs.
    """
    n = pos.shape[0]
    nx, ny, nz = dims[0], dims[1], dims[2]
    cnt = 0
    for i in range(n):
        cx, cy, cz = cell[i, 0], cell[i, 1], cell[i, 2]
        ax, bx = _cell_range(cx, nx, periodic)
        ay, by = _cell_range(cy, ny, False)
        az, bz = _cell_range(cz, nz, False)
        xi, yi, zi, ri = pos[i, 0], pos[i, 1], pos[i, 2], rad[i]
        for dix in range(ax, bx + 1):
            ix = cx + dix
            if periodic:
                ix = ix % nx
            for diy in range(ay, by + 1):
                iy = cy + diy
                for diz in range(az, bz + 1):
                    iz = cz + diz
                    s = (ix * ny + iy) * nz + iz
                    for q in range(start[s], start[s + 1]):
                        j = order[q]
                        if j <= i:
                            continue
                        dx = pos[j, 0] - xi
                        if periodic:
                            dx -= lx * math.floor(dx / lx + 0.5)
                        dy = pos[j, 1] - yi
                        dz = pos[j, 2] - zi
                        rs = max_dist + ri + rad[j]
                        if dx * dx + dy * dy + dz * dz <= rs * rs:
                            if fill:
                                out_i[cnt] = i
                                out_j[cnt] = j
                            cnt += 1
    return cnt


def _grid(pos, cutoff, periodic_x, lx):
    """Cell assignment: returns (cell (n,3) int64, start, order, dims)."""
    n = pos.shape[0]
    lo = pos.min(axis=0)
    hi = pos.max(axis=0)
    ext = hi - lo
    if periodic_x:
        ext[0] = lx
    cs = cutoff if cutoff > 0.0 else 1.0
    # keep the number of cells O(n)
    while True:
        dims = np.maximum(1, np.floor(ext / cs)).astype(np.int64)
        if int(np.prod(dims)) <= 4 * n + 64:
            break
        cs *= 1.25
    size = np.where(dims > 1, ext / dims, 1.0)  # actual cell edge (>= cs when dims > 1)
    rel = pos - lo
    if periodic_x:
        rel[:, 0] = rel[:, 0] - lx * np.floor(rel[:, 0] / lx)
    cell = np.floor(rel / size).astype(np.int64)
    cell = np.clip(cell, 0, dims - 1)
    scalar = (cell[:, 0] * dims[1] + cell[:, 1]) * dims[2] + cell[:, 2]
    order = np.argsort(scalar, kind="stable").astype(np.int64)
    counts = np.bincount(scalar, minlength=int(np.prod(dims)))
    start = np.zeros(counts.size + 1, dtype=np.int64)
    np.cumsum(counts, out=start[1:])
    return np.ascontiguousarray(cell), start, order, dims


def find_connections(pos, rad, ids, max_dist, periodic_x=False, lx=0.0):
    """ESyS ``ConnectionFinder(maxDist, bondTag, pList)`` on arrays.

    Parameters
    ----------
    pos, rad, ids : (n, 3), (n,), (n,) arrays -- centres, radii and (unique) particle ids.
    max_dist : float >= 0 -- maximum surface gap ``|xi - xj| - ri - rj`` of a connection.
    periodic_x, lx : minimum-image distances along x with period ``lx`` (extension; needs
        ``lx > 2 (2 max(r) + max_dist)``).

    Returns
    -------
    (id1, id2) : int64 arrays of the connected pairs' ids, ``id1 < id2``, sorted by
    ``(id1, id2)``, each pair once.
    """
    try:
        p = np.ascontiguousarray(pos, dtype=np.float64)
        r = np.ascontiguousarray(rad, dtype=np.float64)
        pid = np.asarray(ids)
    except (TypeError, ValueError):
        raise ValueError("pos, rad and ids must be numeric arrays") from None
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"pos must have shape (n, 3), got {p.shape}")
    n = p.shape[0]
    if r.shape != (n,):
        raise ValueError(f"rad must have shape ({n},), got {r.shape}")
    if pid.shape != (n,):
        raise ValueError(f"ids must have shape ({n},), got {pid.shape}")
    if n and not np.issubdtype(pid.dtype, np.integer):
        raise ValueError(f"ids must be integers, got dtype {pid.dtype}")
    pid = pid.astype(np.int64)
    if not np.all(np.isfinite(p)):
        raise ValueError("pos must be finite")
    if not (np.all(np.isfinite(r)) and np.all(r >= 0.0)):
        raise ValueError("rad must be finite and >= 0")
    if np.unique(pid).size != n:
        raise ValueError("ids must be unique")
    if isinstance(max_dist, bool) or not isinstance(max_dist, numbers.Real):
        raise ValueError(f"max_dist must be a finite number >= 0, got {max_dist!r}")
    md = float(max_dist)
    if not (math.isfinite(md) and md >= 0.0):
        raise ValueError(f"max_dist must be a finite number >= 0, got {max_dist!r}")
    if not isinstance(periodic_x, (bool, np.bool_)):
        raise ValueError(f"periodic_x must be True or False, got {periodic_x!r}")
    periodic = bool(periodic_x)

    empty = np.zeros(0, dtype=np.int64)
    if n < 2:
        return empty, empty.copy()

    cutoff = 2.0 * float(r.max()) + md
    lxf = 0.0
    if periodic:
        if isinstance(lx, bool) or not isinstance(lx, numbers.Real) or not math.isfinite(lx):
            raise ValueError(f"lx must be a finite number > 0, got {lx!r}")
        lxf = float(lx)
        if not lxf > 2.0 * cutoff:
            raise ValueError(
                f"lx must be > 2*(2*max(rad) + max_dist) = {2.0 * cutoff!r} with periodic_x, "
                f"got {lx!r}")

    cell, start, order, dims = _grid(p, cutoff, periodic, lxf)
    dummy = np.zeros(0, dtype=np.int64)
    k = _pair_kernel(p, r, cell, start, order, dims, md, periodic, lxf, dummy, dummy, False)
    out_i = np.empty(k, dtype=np.int64)
    out_j = np.empty(k, dtype=np.int64)
    _pair_kernel(p, r, cell, start, order, dims, md, periodic, lxf, out_i, out_j, True)

    a = pid[out_i]
    b = pid[out_j]
    id1 = np.minimum(a, b)
    id2 = np.maximum(a, b)
    srt = np.lexsort((id2, id1))
    return id1[srt], id2[srt]
