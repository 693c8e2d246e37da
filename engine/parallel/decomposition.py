"""Spatial domain decomposition: which rank owns which part of space.

The domain is cut into ``dims = (dx, dy, dz)`` boxes, one per rank (dx * dy * dz = ranks), by
planes at least one cell apart, a cell being as wide as the halo (the longest reach:
max(2 maxRadius + verletDist, longest bond)); an axis of the domain holds as many boxes as it
holds whole cells at most. Cuts are nested, as in a k-d tree: the x cuts split the particles
into dx slabs of equal counts (each plane half-way between two particles), each slab's y cuts
split its particles into dy equal parts, and so on — so each rank holds about the same number
of particles even in a non-uniform packing. The outermost boxes extend to infinity, so every
position has an owner. ESyS's mpiDimList fixes dims; a 0 entry is chosen.

Ranks are numbered x-slab major: rank = (ix * dy + iy) * dz + iz.
"""
from __future__ import annotations

import itertools
import json

import numpy as np


class DecompositionError(ValueError):
    """A rank count or mpiDimList that the domain cannot be split into."""


def _cells(domain, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """(grid origin, number of whole cells) per axis of the grid-aligned domain."""
    lo, hi = domain.grid_bounds(cell)
    ext = np.asarray(hi) - np.asarray(lo)
    n = np.maximum(1, np.floor(ext / cell + 1e-9)).astype(np.int64)
    if domain.two_d:
        n[2] = 1
    return np.asarray(lo, float), n


def choose_dims(ranks: int, ncells: np.ndarray, extent: np.ndarray, wanted=None,
                cell: float = 0.0) -> tuple:
    """dims for ``ranks``: ``wanted`` (ESyS mpiDimList, 0 = free) completed, else the
    factorisation with the least cut area that fits the cells."""
    wanted = [0, 0, 0] if wanted is None else [int(v) for v in wanted]
    if len(wanted) != 3 or any(v < 0 for v in wanted):
        raise DecompositionError(f"mpiDimList must be 3 integers >= 0, got {wanted}")
    fixed = int(np.prod([v for v in wanted if v > 0])) if any(wanted) else 1
    if all(v > 0 for v in wanted) and fixed != ranks:
        raise DecompositionError(f"mpiDimList {wanted} has {fixed} box"
                                 f"{'es' if fixed != 1 else ''} but the run has {ranks} ranks; "
                                 f"their product must equal the number of ranks")
    if ranks % fixed:
        raise DecompositionError(f"mpiDimList {wanted}: {ranks} ranks cannot be split with "
                                 f"{fixed} boxes along the fixed axes")
    best = None
    for d in itertools.product(range(1, ranks + 1), repeat=3):
        if d[0] * d[1] * d[2] != ranks or any(w and w != v for w, v in zip(wanted, d)):
            continue
        if any(d[k] > ncells[k] for k in range(3)):
            continue
        area = sum((d[k] - 1) * np.prod([max(extent[j], 1e-12) for j in range(3) if j != k])
                   for k in range(3))
        key = (area, d[::-1])
        if best is None or key < best[0]:
            best = (key, d)
    if best is None:
        raise DecompositionError(
            f"{ranks} ranks cannot split a domain of {ncells[0]} x {ncells[1]} x {ncells[2]} "
            f"cells of the halo width {cell:g} (max(2 maxRadius + verletDist, longest bond)); "
            f"every rank needs at least one cell along each cut axis: use fewer ranks"
            + (f" (mpiDimList {wanted})" if any(wanted) else ""))
    return best[1]


def _quantile_cuts(values: np.ndarray, parts: int, lo: float, hi: float,
                   cell: float) -> list[float]:
    """parts - 1 cut planes in (lo, hi) that split ``values`` into equal counts (each plane
    half-way between two neighbouring values), every part at least one ``cell`` wide."""
    v = np.sort(values)
    n = v.shape[0]
    cuts = []
    prev = lo
    for k in range(1, parts):
        if n >= 2:
            i = min(max((k * n) // parts, 1), n - 1)
            x = 0.5 * (v[i - 1] + v[i])
        else:
            x = lo + k * (hi - lo) / parts
        x = min(max(x, prev + cell), hi - (parts - k) * cell)
        cuts.append(float(x))
        prev = x
    return cuts


class Decomposition:
    """Boxes [lo, hi) per rank; ``owner(pos)`` and ``near(rank, pos, halo)``."""

    def __init__(self, dims, lo: np.ndarray, hi: np.ndarray, periodic_x: bool, length_x: float,
                 domain_lo_x: float):
        self.dims = tuple(int(d) for d in dims)
        self.lo = np.asarray(lo, float)
        self.hi = np.asarray(hi, float)
        self.periodic_x = bool(periodic_x)
        self.length_x = float(length_x)
        self.domain_lo_x = float(domain_lo_x)

    @property
    def size(self) -> int:
        return self.lo.shape[0]

    @classmethod
    def build(cls, pos: np.ndarray, domain, cell: float, ranks: int, wanted=None):
        origin, ncells = _cells(domain, cell)
        extent = ncells * cell
        dims = choose_dims(ranks, ncells, extent, wanted, cell)
        lo = np.full((ranks, 3), -np.inf)
        hi = np.full((ranks, 3), np.inf)
        if domain.periodic_x:
            lo[:, 0], hi[:, 0] = domain.lo[0], domain.hi[0]
            origin[0] = domain.lo[0]

        def split(axis, sel, ranks_here):
            """Cut the particles ``sel`` (mask) of the box shared by ``ranks_here`` along
            ``axis`` and recurse into the next axis."""
            if axis == 3:
                return
            parts = dims[axis]
            per = len(ranks_here) // parts
            if parts > 1:
                cuts = _quantile_cuts(pos[sel, axis], parts, origin[axis],
                                      origin[axis] + ncells[axis] * cell, cell)
            else:
                cuts = []
            edges = [lo[ranks_here[0], axis]] + cuts + [hi[ranks_here[0], axis]]
            for k in range(parts):
                rs = ranks_here[k * per:(k + 1) * per]
                lo[rs, axis], hi[rs, axis] = edges[k], edges[k + 1]
                inside = sel & (pos[:, axis] >= edges[k]) & (pos[:, axis] < edges[k + 1])
                if k == parts - 1 and np.isfinite(edges[k + 1]):
                    inside |= sel & (pos[:, axis] >= edges[k + 1])  # periodic top edge
                split(axis + 1, inside, rs)

        split(0, np.ones(pos.shape[0], bool), list(range(ranks)))
        return cls(dims, lo, hi, domain.periodic_x, domain.length_x, domain.lo[0])

    # ---------------------------------------------------------------- queries
    def owner(self, pos: np.ndarray) -> np.ndarray:
        """Rank owning each position (positions are wrapped into the periodic x range)."""
        out = np.full(pos.shape[0], -1, np.int64)
        lo, hi = self.lo.copy(), self.hi.copy()
        if self.periodic_x:  # the boxes at the ends of a periodic x take what is past them
            lo[lo[:, 0] <= self.domain_lo_x, 0] = -np.inf
            hi[hi[:, 0] >= self.domain_lo_x + self.length_x, 0] = np.inf
        for r in range(self.size):
            inside = np.all((pos >= lo[r]) & (pos < hi[r]), axis=1) & (out < 0)
            out[inside] = r
        return out

    def distance_sq(self, rank: int, pos: np.ndarray) -> np.ndarray:
        """Squared distance of each position from box ``rank`` (periodic x: the shorter way
        round)."""
        lo, hi = self.lo[rank], self.hi[rank]
        d = np.maximum(np.maximum(lo - pos, pos - hi), 0.0)
        if self.periodic_x and np.isfinite(lo[0]):
            L = self.length_x
            x = pos[:, 0]
            a = np.mod(lo[0] - x, L)
            b = np.mod(x - hi[0], L)
            inside = (x >= lo[0]) & (x < hi[0])
            d[:, 0] = np.where(inside, 0.0, np.minimum(a, b))
            if hi[0] - lo[0] >= L:
                d[:, 0] = 0.0
        d = np.where(np.isfinite(d), d, 0.0)
        return (d * d).sum(axis=1)

    def near(self, rank: int, pos: np.ndarray, halo: float) -> np.ndarray:
        """Mask of positions within ``halo`` of box ``rank``."""
        return self.distance_sq(rank, pos) <= halo * halo

    # ---------------------------------------------------------------- storage
    def to_json(self) -> str:
        return json.dumps({"dims": self.dims, "lo": self.lo.tolist(), "hi": self.hi.tolist(),
                           "periodic_x": self.periodic_x, "length_x": self.length_x,
                           "domain_lo_x": self.domain_lo_x})

    @classmethod
    def from_json(cls, text: str):
        d = json.loads(text)
        return cls(d["dims"], np.array(d["lo"], float), np.array(d["hi"], float),
                   d["periodic_x"], d["length_x"], d["domain_lo_x"])

    def describe(self) -> str:
        return f"{self.size} ranks as {self.dims[0]} x {self.dims[1]} x {self.dims[2]} boxes"
