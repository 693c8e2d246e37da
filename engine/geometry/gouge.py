"""ESyS-Particle 2.3.5's GougeConfig layout: the standard shear-cell specimen of a fault gouge
between two rough blocks (Geometry/GougeConfig.hpp; learned from it, written anew).

Along the layering axis (y for ESyS's Python GougeConfigPrms, whose orientation is always XZ)
the box of height H holds, from the bottom: a regular block (a close packing of spheres of
``padRadius``), a rough block of random spheres (``rndBlockPrms``: size f, radii), the gouge
layer (``rndGougePrms``: size g, grains), the upper rough block and the upper regular block.

* The box is first snapped to the sphere box of a close-packing lattice of the largest radius
  (:func:`engine.geometry.fit_packer.grid_sphere_bbox`).
* Slabs are cut about the centre of the layering axis; each cut is snapped to the lattice of
  the largest radius (ESyS ``cutFromCentre``).
* Regular blocks exist only when H - (g + 2f) > 2 padRadius; a rough block reaches padRadius
  into its regular block; the gouge region reaches one largest rough-block radius into each
  rough block.
* Fit planes: the faces of each region except those normal to the layering axis (so the rough
  blocks' inner faces are rough, and the gouge fits against them) and except periodic
  dimensions.
* All regions share one space: the regular blocks are made first (lattice only), then the rough
  blocks (lattice seeds of their largest radius, then fitted insertion), then the gouge (grains
  seeded on a lattice of the largest grain radius, then fitted grains).
* With a periodic x, the period is the box's x size less the largest radius (less twice that
  when the box's z size is at least 4 largest radii), measured from the box's minimum.
"""
from __future__ import annotations

import numpy as np

from engine.geometry.fit_packer import grid_sphere_bbox

__all__ = ["gouge_layout"]

_AXIS = 1      # ESyS's Python GougeConfigPrms always uses the XZ orientation: layers along y


def _cut_from_centre(lo, hi, d1, d2, max_r, tol):
    """ESyS cutFromCentre(d1, d2): the slab between centre + d1 and centre + d2 along the
    layering axis, its ends snapped to the lattice of the largest radius."""
    a = _AXIS
    mid = 0.5 * (hi[a] + lo[a])
    c1, c2 = d1 + mid, d2 + mid
    mn, mx = lo.copy(), hi.copy()
    mn[a] = min(c1, c2)
    mx[a] = max(c1, c2)
    tmp = mx.copy()
    tmp[a] = mn[a]
    if (tmp - lo)[a] > tol:
        _lo, low_hi = grid_sphere_bbox(lo, tmp, max_r)
        start = mn.copy()
        start[a] = low_hi[a]
    else:
        start = lo.copy()
    _lo2, top = grid_sphere_bbox(lo, mx, max_r)
    return start, top


def _planes(lo, hi, periodic, two_d):
    out = []
    if not periodic[0]:
        out += [((1.0, 0.0, 0.0), lo), ((-1.0, 0.0, 0.0), hi)]
    if not two_d and not periodic[2]:
        out += [((0.0, 0.0, 1.0), lo), ((0.0, 0.0, -1.0), hi)]
    return out


def gouge_layout(bbox_lo, bbox_hi, pad_radius, fault_size, fault_rmin, fault_rmax,
                 gouge_size, gouge_pmin, gouge_pmax, periodic=(False, False, False),
                 tolerance=1e-3) -> dict:
    """The regions of an ESyS GougeConfig.

    Returns a dict: ``bbox`` (the snapped box), ``table`` (ESyS's neighbour-table box: the
    domain, whose x extent is the period when x is periodic), ``two_d``, ``max_radius``,
    ``min_radius`` and the regions ``regular`` [(lo, hi)], ``fault`` [(lo, hi, planes)] and
    ``gouge`` [(lo, hi, planes)], with planes as [(inward normal, point on plane)]."""
    periodic = tuple(bool(p) for p in periodic)
    if periodic[1] or periodic[2]:
        raise ValueError("a GougeConfig can only be periodic in x (the engine's only periodic "
                         "dimension)")
    max_r = max(pad_radius, fault_rmax, gouge_pmax)
    min_r = min(pad_radius, fault_rmin, gouge_pmin)
    lo, hi = grid_sphere_bbox(np.asarray(bbox_lo, float), np.asarray(bbox_hi, float), max_r)
    two_d = bool(hi[2] - lo[2] == 0.0)
    a = _AXIS
    height = hi[a] - lo[a]
    g, f, p = float(gouge_size), float(fault_size), float(pad_radius)
    regular = []
    if height - (g + 2.0 * f) > 2.0 * p:
        regular.append(_cut_from_centre(lo, hi, -(g / 2.0 + f), -height / 2.0, max_r, tolerance))
        regular.append(_cut_from_centre(lo, hi, g / 2.0 + f, height / 2.0, max_r, tolerance))
    fault = []
    if f > 0.0:
        if not height - (g + 2.0 * f) > 0.0:
            raise ValueError(f"GougeConfig: roughness size plus gouge size is greater than the "
                             f"block size: 2*{f} + {g} > {height}")
        over = np.zeros(3)
        over[a] = p
        b1 = _cut_from_centre(lo, hi, -g / 2.0, -(g / 2.0 + f), max_r, tolerance)
        b2 = _cut_from_centre(lo, hi, g / 2.0, g / 2.0 + f, max_r, tolerance)
        for blo, bhi in ((b1[0] - over, b1[1]), (b2[0], b2[1] + over)):
            fault.append((blo, bhi, _planes(blo, bhi, periodic, two_d)))
    gouge = []
    if g > 0.0:
        over = np.zeros(3)
        over[a] = fault_rmax
        glo, ghi = _cut_from_centre(lo, hi, g / 2.0, -g / 2.0, max_r, tolerance)
        glo, ghi = glo - over, ghi + over
        gouge.append((glo, ghi, _planes(glo, ghi, periodic, two_d)))
    adjust = np.array([max_r if periodic[i] else 0.0 for i in range(3)])
    if hi[2] - lo[2] >= 4.0 * max_r:
        adjust[0] += max_r
    return {"bbox": (lo, hi), "table": (lo.copy(), hi - adjust), "two_d": two_d,
            "max_radius": float(max_r), "min_radius": float(min_r), "regular": regular,
            "fault": fault, "gouge": gouge, "periodic": periodic}
