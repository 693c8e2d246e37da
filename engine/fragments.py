"""Fragments and cracks of a bonded assembly, on plain arrays (ESyS's grainextract / fracextract).

Both work on one state: particle ``ids`` (any integers, unique), positions, radii, masses, and
the bond list as ``(m, 2)`` particle-id pairs with, per bond, whether it is broken (a boolean
mask, or the step of breaking with -1 for intact bonds). Nothing here reads files: the
CheckPointer-file tools (engine/compat/esys_tools.py) and the job analysis
(dembatch/analysis/ucs.py) bring the arrays.

Fragments (grainextract, seed tutorial section 3.3.2): the connected components of the graph
whose vertices are the particles and whose edges are the intact bonds; a particle with no
intact bond is a fragment of its own. Bonds naming a particle that is not in ``ids`` are
ignored (as grainextract does for particles outside its tag range). Fragments are numbered as
grainextract numbers them: in the order of their smallest particle id (fragment 0 holds the
smallest id). Per fragment: particle count, mass (sum of the particle masses, the unit of the
input) and volume (sum of the particle volumes 4/3 pi r^3; grainextract reports no volume).

Cracks (fracextract, section 3.3.3): one per broken bond, for particles 1 (first id of the
pair) and 2 with centres x1, x2 and radii r1, r2::

    normal   n = (x2 - x1) / |x2 - x1|                  (unit vector between the centres)
    position p = x1 + (r1 * |x2 - x1| / (r1 + r2)) * n  (the point dividing the centre line
                                                         in the ratio r1 : r2; the mid-point
                                                         for equal radii)
    size     s = (r1 + r2) / 2
    distance d = |x2 - x1|

and the step at which it broke. fracextract evaluates these on the particle positions of the
snapshot in which the bond is first missing (or, with ``-ip``, the initial positions); it keeps
radii in single precision (the tool does the float32 rounding, not this function).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Cracks", "Fragments", "find_cracks", "find_fragments"]


@dataclass(frozen=True)
class Fragments:
    """Connected components of the intact-bond graph.

    ``label[k]``: fragment of particle ``ids[k]`` (0 .. n-1, numbered by smallest id);
    ``count``, ``mass``, ``volume``: per fragment (length n); ``particle_mass``: per particle.
    """

    ids: np.ndarray
    label: np.ndarray
    count: np.ndarray
    mass: np.ndarray
    volume: np.ndarray
    particle_mass: np.ndarray

    @property
    def n(self) -> int:
        return int(self.count.shape[0])

    @property
    def total_mass(self) -> float:
        return float(self.mass.sum())

    def largest_fraction(self) -> float:
        """Mass of the heaviest fragment over the total mass (NaN without particles or mass;
        count fraction when every mass is 0)."""
        if self.n == 0:
            return float("nan")
        tot = self.mass.sum()
        if tot > 0:
            return float(self.mass.max() / tot)
        return float(self.count.max() / self.count.sum())

    def centre(self, pos) -> np.ndarray:
        """Mass-weighted centre of each fragment, ``(n, 3)`` (sums in id order, as
        grainextract -ocp; a fragment of zero mass gets the origin)."""
        pos = np.asarray(pos, dtype=np.float64).reshape(-1, 3)
        w = np.zeros((self.n, 3))
        pm = self.particle_mass
        order = np.argsort(self.ids, kind="stable")
        np.add.at(w, self.label[order], pos[order] * pm[order, None])
        out = np.zeros((self.n, 3))
        ok = self.mass > 0
        out[ok] = w[ok] / self.mass[ok, None]
        return out


def _as_pairs(bonds) -> np.ndarray:
    b = np.asarray(bonds, dtype=np.int64)
    if b.size == 0:
        return np.zeros((0, 2), dtype=np.int64)
    if b.ndim != 2 or b.shape[1] < 2:
        raise ValueError(f"bonds must be an (m, 2) array of particle-id pairs, got shape "
                         f"{b.shape}")
    return b[:, :2]


def _intact_mask(n_bonds: int, broken) -> np.ndarray:
    if broken is None:
        return np.ones(n_bonds, dtype=bool)
    br = np.asarray(broken).reshape(-1)
    if br.shape[0] != n_bonds:
        raise ValueError(f"broken has {br.shape[0]} entries for {n_bonds} bonds")
    if br.dtype == bool:
        return ~br
    return br < 0  # steps of breaking, -1 = intact


def find_fragments(ids, bonds, masses=None, radii=None, broken=None) -> Fragments:
    """The fragments of particles ``ids`` joined by the intact ``bonds``.

    ``bonds``: (m, 2) particle-id pairs (extra columns, e.g. a bond tag, are ignored);
    ``broken``: None (all intact), a boolean mask or per-bond breaking steps (-1 = intact);
    ``masses`` / ``radii``: per particle (default 0: no mass / volume).
    Uses scipy.sparse.csgraph.connected_components."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    ids = np.asarray(ids, dtype=np.int64).reshape(-1)
    n = ids.shape[0]
    if np.unique(ids).shape[0] != n:
        raise ValueError("particle ids must be unique")
    masses = np.zeros(n) if masses is None else np.asarray(masses, np.float64).reshape(-1)
    radii = np.zeros(n) if radii is None else np.asarray(radii, np.float64).reshape(-1)
    if masses.shape[0] != n or radii.shape[0] != n:
        raise ValueError(f"masses and radii need one value per particle ({n})")
    pairs = _as_pairs(bonds)
    pairs = pairs[_intact_mask(pairs.shape[0], broken)]
    order = np.argsort(ids, kind="stable")
    sorted_ids = ids[order]
    # particle index of each bond end, in id order; bonds to unknown ids are dropped
    i1 = np.searchsorted(sorted_ids, pairs[:, 0])
    i2 = np.searchsorted(sorted_ids, pairs[:, 1])
    i1c, i2c = np.minimum(i1, n - 1), np.minimum(i2, n - 1)
    ok = (n > 0) & (i1 < n) & (i2 < n)
    ok &= (sorted_ids[i1c] == pairs[:, 0]) & (sorted_ids[i2c] == pairs[:, 1]) if n else ok
    i1, i2 = i1[ok], i2[ok]
    graph = coo_matrix((np.ones(i1.shape[0], dtype=np.int8), (i1, i2)), shape=(n, n))
    if n == 0:
        labels_sorted = np.zeros(0, dtype=np.int64)
        k = 0
    else:
        k, labels_sorted = connected_components(graph, directed=False)
        # renumber by smallest id: first appearance in id order
        _, first = np.unique(labels_sorted, return_index=True)
        rank = np.empty(k, dtype=np.int64)
        rank[np.argsort(first, kind="stable")] = np.arange(k)
        labels_sorted = rank[labels_sorted]
    label = np.empty(n, dtype=np.int64)
    label[order] = labels_sorted
    count = np.bincount(label, minlength=k).astype(np.int64)
    mass = np.zeros(k)
    vol = np.zeros(k)
    np.add.at(mass, label[order], masses[order])  # summed in id order, as grainextract
    np.add.at(vol, label[order], (4.0 / 3.0) * np.pi * radii[order] ** 3)
    return Fragments(ids=ids, label=label, count=count, mass=mass, volume=vol,
                     particle_mass=masses)


@dataclass(frozen=True)
class Cracks:
    """Broken bonds as cracks (module docstring): per crack ``position`` (k, 3), ``normal``
    (k, 3), ``size``, ``distance``, ``step``, ``id1``, ``id2``, ``tag`` (-1 when not given)."""

    position: np.ndarray
    normal: np.ndarray
    size: np.ndarray
    distance: np.ndarray
    step: np.ndarray
    id1: np.ndarray
    id2: np.ndarray
    tag: np.ndarray

    @property
    def n(self) -> int:
        return int(self.step.shape[0])


def find_cracks(ids, pos, radii, bonds, broken_step, tags=None) -> Cracks:
    """The cracks of the broken bonds (``broken_step[b] >= 0``: the step at which bond ``b``
    broke; -1 = intact) evaluated on positions ``pos`` (n, 3) and ``radii`` of particles
    ``ids``. A broken bond naming a particle not in ``ids`` is left out (fracextract: particle
    gone). Cracks come in the order of the bonds given."""
    ids = np.asarray(ids, dtype=np.int64).reshape(-1)
    pos = np.asarray(pos, dtype=np.float64).reshape(-1, 3)
    radii = np.asarray(radii, dtype=np.float64).reshape(-1)
    n = ids.shape[0]
    if pos.shape[0] != n or radii.shape[0] != n:
        raise ValueError(f"pos and radii need one row per particle ({n})")
    pairs = _as_pairs(bonds)
    steps = np.asarray(broken_step, dtype=np.int64).reshape(-1)
    if steps.shape[0] != pairs.shape[0]:
        raise ValueError(f"broken_step has {steps.shape[0]} entries for {pairs.shape[0]} bonds")
    tags = (np.full(pairs.shape[0], -1, dtype=np.int64) if tags is None
            else np.asarray(tags, dtype=np.int64).reshape(-1))
    order = np.argsort(ids, kind="stable")
    sorted_ids = ids[order]
    i1 = np.searchsorted(sorted_ids, pairs[:, 0])
    i2 = np.searchsorted(sorted_ids, pairs[:, 1])
    sel = steps >= 0
    if n:
        i1c, i2c = np.minimum(i1, n - 1), np.minimum(i2, n - 1)
        sel &= (i1 < n) & (i2 < n) & (sorted_ids[i1c] == pairs[:, 0])
        sel &= sorted_ids[i2c] == pairs[:, 1]
    else:
        sel[:] = False
    k1, k2 = order[i1[sel]], order[i2[sel]]
    x1, x2 = pos[k1], pos[k2]
    r1, r2 = radii[k1], radii[k2]
    d = x2 - x1
    dist = np.sqrt(np.sum(d * d, axis=1)) if d.size else np.zeros(0)
    with np.errstate(invalid="ignore", divide="ignore"):
        normal = d / dist[:, None]
        compr = dist / (r1 + r2)
    position = x1 + (r1 * compr)[:, None] * normal
    return Cracks(position=position, normal=normal, size=0.5 * (r1 + r2), distance=dist,
                  step=steps[sel], id1=pairs[sel, 0].copy(), id2=pairs[sel, 1].copy(),
                  tag=tags[sel])
