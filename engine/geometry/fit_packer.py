"""ESyS-Particle 2.3.5's space-filling packers, as one engine: a regular seed lattice, then
fitted random insertion, into a box (with fit planes and an optional periodic x) or a sphere.

This is the algorithm behind ESyS's ``CubicBoxPacker``, ``RandomSpherePacker``,
``GrainRandomBoxPacker`` and the regions of ``GougeConfig`` (Geometry/CubicBoxPacker.hpp,
RandomBoxPacker.hpp, RandomSpherePacker.hpp, GrainRandomBoxPacker.hpp, SphereFitter.h,
GridIterator.h in the 2.3.5 sources; learned from them, written anew here).

Seed lattice (:func:`grid_points`, ESyS ``GridIterator``)
    Centres of a close packing of spheres of radius ``R`` (the packer's ``cubicPackRadius``)
    fitted to the box: ``nx = rint((Lx - R/4) / 2R)``, ``ny = rint(Ly / (2R sqrt(2/3)))``,
    ``nz = rint(Lz / (R sqrt 3))`` (each at least 1; ``nx - 1`` when ``ny, nz > 1``), points
    ``x = x0 + R + 2R (i + (j%2)/2 + (k%2)/2)``, ``y = y0 + R + 2R sqrt(2/3) k``,
    ``z = z0 + R + R sqrt3 (j + (k%2)/3)`` visited ``i`` (x) outermost, then ``j``, then ``k``.
    In 2D (zero z extent): ``ny = rint(Ly / (R sqrt 3))``, ``x = x0 + R + 2R (i + (k%2)/2)``,
    ``y = y0 + R + R sqrt3 k``, ``z = 0``.  At every point a sphere is proposed (radius drawn
    uniformly in [minRadius, maxRadius], or the fixed radius of a CubicBoxPacker) and kept if it
    fits the container and overlaps no sphere by more than the tolerance.

Fitted insertion (ESyS ``FittedParticleIterator`` / ``SphereFittedPIterator``)
    An attempt draws a point uniformly in the container's box and a radius in
    [minRadius, maxRadius], takes the 4 spheres nearest to the point by surface distance
    ``|p - c| - r`` and the nearest fit plane, and tries in order:

    1. *move to surface*: if the trial sphere overlaps the nearest sphere, slide it along the
       centre line until it touches it;
    2. *k-sphere fit* (k = 4 in 3D, 3 in 2D): the sphere touching the k nearest spheres, when
       the nearest plane is farther than the k-th sphere (the point is first projected onto the
       nearest sphere's surface when it lies inside it);
    3. *plane fit* (box) -- the sphere touching k-1 spheres and the nearest plane, when that
       plane is nearer than the k-th sphere; or *container fit* (sphere) -- the sphere touching
       k-1 spheres and the inside of the bounding sphere, when its surface is nearer.

    Of the two tangent spheres a fit has, the smaller positive radius is taken (as ESyS does).
    A candidate is accepted if its radius is in [minRadius, maxRadius], it lies in the container
    (to within the tolerance; periodic dimensions are not tested) and it overlaps no sphere by
    more than the tolerance.  An insertion is the first accepted candidate of up to
    ``maxInsertFails`` attempts; packing stops at the first insertion that used them all.

Spheres sit in a cell grid (cell edge >= 2 x the largest radius that will ever be inserted),
so the 27 cells around a point hold every sphere a candidate could overlap.  With a periodic x
(period ``lx`` from ``x0``) distances use the minimum image and centres are wrapped into
``[x0, x0 + lx)``; the seed lattice and the random points still cover the container's box.
Random numbers come from ESyS's own generator (:func:`rng_state`, :func:`uniform`: mt19937,
one 32-bit word per uniform number) and are drawn in ESyS's order: a radius per lattice point,
then per attempt z, y, x of the point and the radius. Seeded as ``seedDefaultRng(n)`` seeds
ESyS, a packer therefore reproduces ESyS's packing of that seed sphere for sphere (checked for
RandomBoxPacker; same seed, same packing in any case).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from engine.geometry.random_packer import _solve_fit

__all__ = ["PackingSpace", "grid_points", "grid_sphere_bbox", "pack_grains", "rng_state",
           "uniform", "BOX", "SPHERE"]

BOX = 0
SPHERE = 1

# grid parameters  gp: [lo0, lo1, lo2, cs0, cs1, cs2, lx]   gi: [nx, ny, nz, periodic_x]
# region           rp: [lo0, lo1, lo2, hi0, hi1, hi2, rmin, rmax, tol, cx, cy, cz, R]
#                  ri: [container, two_d, max_fails, nplanes]
#                  planes: (6, 7) rows [n0, n1, n2, n . o, o0, o1, o2] (inward normals)
_BIG = 1e300


# ----------------------------------------------------------------------------------------------
# random numbers: ESyS's default generator (Foundation/Rng: boost::mt19937 behind
# boost::uniform_real<>(0, 1), one 32-bit word per number, u = word / 2**32), so that a seed
# gives the numbers ESyS draws. The state is an int64 array: [word index, 624 state words].
# ----------------------------------------------------------------------------------------------
_MT_N = 624
_MT_M = 397


@njit(cache=True, error_model="numpy")
def _mt_word(st):
    if st[0] >= _MT_N:
        for i in range(_MT_N):
            y = (st[1 + i] & 0x80000000) | (st[1 + (i + 1) % _MT_N] & 0x7FFFFFFF)
            w = st[1 + (i + _MT_M) % _MT_N] ^ (y >> 1)
            if y & 1:
                w ^= 0x9908B0DF
            st[1 + i] = w
        st[0] = 0
    y = st[1 + st[0]]
    st[0] += 1
    y ^= y >> 11
    y ^= (y << 7) & 0x9D2C5680
    y ^= (y << 15) & 0xEFC60000
    y ^= y >> 18
    return y


@njit(cache=True, error_model="numpy")
def uniform(st):
    """The next number in [0, 1) of the stream ``st`` (see :func:`rng_state`)."""
    while True:
        u = float(_mt_word(st)) * (1.0 / 4294967296.0)
        if u < 1.0:
            return u


# ----------------------------------------------------------------------------------------------
# grid
# ----------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def _cidx(v, lo, cs, n, per):
    i = int(math.floor((v - lo) / cs))
    if per:
        i = i % n
    elif i < 0:
        i = 0
    elif i >= n:
        i = n - 1
    return i


@njit(cache=True, error_model="numpy")
def _span(c, n, per):
    if per:
        if n >= 3:
            return -1, 1
        if n == 2:
            return 0, 1
        return 0, 0
    return (-1 if c > 0 else 0), (1 if c < n - 1 else 0)


@njit(cache=True, error_model="numpy")
def _wrap(x, gp, gi):
    if gi[3] != 0:
        lx = gp[6]
        x = gp[0] + (x - gp[0]) - lx * math.floor((x - gp[0]) / lx)
        if x >= gp[0] + lx:
            x = gp[0]
    return x


@njit(cache=True, error_model="numpy")
def _insert(j, x, y, z, r, pos, rad, nxt, head, gp, gi):
    pos[j, 0] = x
    pos[j, 1] = y
    pos[j, 2] = z
    rad[j] = r
    per = gi[3] != 0
    c = ((_cidx(x, gp[0], gp[3], gi[0], per) * gi[1] + _cidx(y, gp[1], gp[4], gi[1], False))
         * gi[2] + _cidx(z, gp[2], gp[5], gi[2], False))
    nxt[j] = head[c]
    head[c] = j


@njit(cache=True, error_model="numpy")
def _overlaps(x, y, z, r, tol, pos, rad, nxt, head, gp, gi):
    per = gi[3] != 0
    lx = gp[6]
    cx = _cidx(x, gp[0], gp[3], gi[0], per)
    cy = _cidx(y, gp[1], gp[4], gi[1], False)
    cz = _cidx(z, gp[2], gp[5], gi[2], False)
    ax, bx = _span(cx, gi[0], per)
    ay, by = _span(cy, gi[1], False)
    az, bz = _span(cz, gi[2], False)
    for dx_ in range(ax, bx + 1):
        ix = (cx + dx_) % gi[0] if per else cx + dx_
        for dy_ in range(ay, by + 1):
            for dz_ in range(az, bz + 1):
                j = head[(ix * gi[1] + cy + dy_) * gi[2] + cz + dz_]
                while j >= 0:
                    dx = pos[j, 0] - x
                    if per:
                        dx -= lx * math.floor(dx / lx + 0.5)
                    dy = pos[j, 1] - y
                    dz = pos[j, 2] - z
                    s = r + rad[j] - tol
                    if s > 0.0 and dx * dx + dy * dy + dz * dz < s * s:
                        return True
                    j = nxt[j]
    return False


# ----------------------------------------------------------------------------------------------
# ESyS's neighbour table, for choosing the "nearest" spheres as ESyS does
# ----------------------------------------------------------------------------------------------
# eg: [o0, o1, o2, g, lx]   ei: [d0, d1, d2, border cells, periodic_x]
# A sphere is listed in every cell of spacing g its bounding box touches (indices clamped to
# the table, so the last cell of a row takes the remainder); with a periodic x a sphere within
# the border cells of either x end is also listed as an image shifted by -+lx (ESyS's
# CircularNeighbourTable clones). A query returns every sphere listed in the cells that the
# query box touches.
@njit(cache=True, error_model="numpy")
def _eidx(v, o, g, d):
    i = int(math.floor((v - o) / g))
    if i < 0:
        return 0
    if i >= d:
        return d - 1
    return i


@njit(cache=True, error_model="numpy")
def _elist(j, code, x, y, z, r, eg, ei, ehead, enext, epid, ecode, ne):
    i0 = _eidx(x - r, eg[0], eg[3], ei[0])
    i1 = _eidx(x + r, eg[0], eg[3], ei[0])
    j0 = _eidx(y - r, eg[1], eg[3], ei[1])
    j1 = _eidx(y + r, eg[1], eg[3], ei[1])
    k0 = _eidx(z - r, eg[2], eg[3], ei[2])
    k1 = _eidx(z + r, eg[2], eg[3], ei[2])
    for a in range(i0, i1 + 1):
        for b in range(j0, j1 + 1):
            for c in range(k0, k1 + 1):
                cell = (a * ei[1] + b) * ei[2] + c
                epid[ne] = j
                ecode[ne] = code
                enext[ne] = ehead[cell]
                ehead[cell] = ne
                ne += 1
    return ne, i0, i1


@njit(cache=True, error_model="numpy")
def _einsert(j, x, y, z, r, eg, ei, ehead, enext, epid, ecode, ne):
    ne, i0, i1 = _elist(j, 0, x, y, z, r, eg, ei, ehead, enext, epid, ecode, ne)
    if ei[4] != 0:
        if i0 < ei[3]:
            ne, _a, _b = _elist(j, 1, x + eg[4], y, z, r, eg, ei, ehead, enext, epid, ecode, ne)
        if i1 > ei[0] - 1 - ei[3]:
            ne, _a, _b = _elist(j, 2, x - eg[4], y, z, r, eg, ei, ehead, enext, epid, ecode, ne)
    return ne


@njit(cache=True, error_model="numpy")
def _equery(x, y, z, s, k, pos, rad, eg, ei, ehead, enext, epid, ecode, stamp, qid,
            nb_pos, nb_r, nb_d):
    """The k nearest (by surface distance) of the spheres ESyS's table returns for the box
    p +- s; returns how many distinct spheres (images counted apart) the table returned."""
    i0 = _eidx(x - s, eg[0], eg[3], ei[0])
    i1 = _eidx(x + s, eg[0], eg[3], ei[0])
    j0 = _eidx(y - s, eg[1], eg[3], ei[1])
    j1 = _eidx(y + s, eg[1], eg[3], ei[1])
    k0 = _eidx(z - s, eg[2], eg[3], ei[2])
    k1 = _eidx(z + s, eg[2], eg[3], ei[2])
    found = 0
    m = 0
    for a in range(i0, i1 + 1):
        for b in range(j0, j1 + 1):
            for c in range(k0, k1 + 1):
                e = ehead[(a * ei[1] + b) * ei[2] + c]
                while e >= 0:
                    j = epid[e]
                    key = 3 * j + ecode[e]
                    if stamp[key] != qid:
                        stamp[key] = qid
                        found += 1
                        px = pos[j, 0]
                        if ecode[e] == 1:
                            px += eg[4]
                        elif ecode[e] == 2:
                            px -= eg[4]
                        dx = px - x
                        dy = pos[j, 1] - y
                        dz = pos[j, 2] - z
                        d = math.sqrt(dx * dx + dy * dy + dz * dz) - rad[j]
                        if m < k or d < nb_d[m - 1]:
                            q = m if m < k else k - 1
                            while q > 0 and nb_d[q - 1] > d:
                                nb_d[q] = nb_d[q - 1]
                                nb_r[q] = nb_r[q - 1]
                                nb_pos[q, 0] = nb_pos[q - 1, 0]
                                nb_pos[q, 1] = nb_pos[q - 1, 1]
                                nb_pos[q, 2] = nb_pos[q - 1, 2]
                                q -= 1
                            nb_d[q] = d
                            nb_r[q] = rad[j]
                            nb_pos[q, 0] = px
                            nb_pos[q, 1] = pos[j, 1]
                            nb_pos[q, 2] = pos[j, 2]
                            if m < k:
                                m += 1
                    e = enext[e]
    return found, m


# ----------------------------------------------------------------------------------------------
# candidates
# ----------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def _in_container(x, y, z, r, rp, ri, per):
    tol = rp[8]
    if ri[0] == SPHERE:
        dx = x - rp[9]
        dy = y - rp[10]
        dz = z - rp[11]
        lim = rp[12] - r + tol
        return lim >= 0.0 and dx * dx + dy * dy + dz * dz <= lim * lim
    if not per:
        if x - r < rp[0] - tol or x + r > rp[3] + tol:
            return False
    if y - r < rp[1] - tol or y + r > rp[4] + tol:
        return False
    if ri[1] == 0:
        if z - r < rp[2] - tol or z + r > rp[5] + tol:
            return False
    elif z < rp[2] - tol or z > rp[5] + tol:
        return False
    return True


@njit(cache=True, error_model="numpy")
def _accept(x, y, z, r, rp, ri, pos, rad, nxt, head, gp, gi, out):
    """Candidate test; on success out[0:4] = (wrapped x, y, z, r)."""
    if not (r >= rp[6] and r <= rp[7]):
        return False
    per = gi[3] != 0
    if not _in_container(x, y, z, r, rp, ri, per):
        return False
    xw = _wrap(x, gp, gi)
    if _overlaps(xw, y, z, r, rp[8], pos, rad, nxt, head, gp, gi):
        return False
    out[0] = xw
    out[1] = y
    out[2] = z
    out[3] = r
    return True


@njit(cache=True, error_model="numpy")
def _closest_plane(x, y, z, planes, nplanes, face):
    best = _BIG
    for p in range(nplanes):
        d = abs(planes[p, 0] * x + planes[p, 1] * y + planes[p, 2] * z - planes[p, 3])
        if d < best:
            best = d
            for a in range(7):
                face[a] = planes[p, a]
    return best


@njit(cache=True, error_model="numpy")
def _esys_fit4_fails(c, first):
    """ESyS's closed-form sphere through 4 spheres (Sphere3D::FillIn) divides, for each axis
    q, by (d2_q d3_q d4_q det(d2, d3, d4)) with d_k = centre_k - centre_1, so it finds nothing
    when another centre shares an x, y or z coordinate exactly with the first one, or the four
    are coplanar. Lattice seeds make that common, and it shapes ESyS's packings (fewer
    four-contact fits); reproduced here. ``first`` is the row of c that ESyS puts first.
    When such a coordinate difference is tiny but not 0, ESyS's formula loses that coordinate
    and the radius to rounding (its fit is then a smaller sphere, e.g. r = 0.5 where the exact
    tangent sphere has 0.51, shifted along that axis); here the fit stays exact, so a packing
    can part from ESyS's there (about once per rot_compress-sized packing, late; the count
    then differs by a few spheres)."""
    det = 0.0
    rows = np.empty((3, 3))
    q = 0
    for k in range(4):
        if k == first:
            continue
        for a in range(3):
            d = c[k, a] - c[first, a]
            if d == 0.0:
                return True
            rows[q, a] = d
        q += 1
    det = (rows[0, 0] * (rows[1, 1] * rows[2, 2] - rows[1, 2] * rows[2, 1])
           - rows[0, 1] * (rows[1, 0] * rows[2, 2] - rows[1, 2] * rows[2, 0])
           + rows[0, 2] * (rows[1, 0] * rows[2, 1] - rows[1, 1] * rows[2, 0]))
    return det == 0.0


@njit(cache=True, error_model="numpy")
def _esys_fitwp_fails(c, r, face):
    """ESyS's sphere through 3 spheres and a plane (Sphere3D::FillInWP) eliminates z with the
    xy cross product of (2 d_k + 2 (r_k - r_1) w), k = 2, 3 (w: the plane normal turned
    towards sphere 1); it finds nothing when that is exactly 0."""
    w0, w1, w2 = face[0], face[1], face[2]
    side = w0 * c[0, 0] + w1 * c[0, 1] + w2 * c[0, 2] - face[3]
    if side < 0.0:
        w0, w1 = -w0, -w1
    a12x = 2.0 * c[1, 0] - 2.0 * c[0, 0] + (2.0 * (r[1] - r[0])) * w0
    a12y = 2.0 * c[1, 1] - 2.0 * c[0, 1] + (2.0 * (r[1] - r[0])) * w1
    a13x = 2.0 * c[2, 0] - 2.0 * c[0, 0] + (2.0 * (r[2] - r[0])) * w0
    a13y = 2.0 * c[2, 1] - 2.0 * c[0, 1] + (2.0 * (r[2] - r[0])) * w1
    return a12y * a13x - a13y * a12x == 0.0


@njit(cache=True, error_model="numpy")
def _fit_accept(dim, nsph, use_face, nb_pos, nb_r, face, rp, ri, pos, rad, nxt, head, gp, gi,
                out, roots, centres):
    nr = _solve_fit(dim, nsph, use_face, nb_pos, nb_r, face, roots, centres)
    if nr == 0:
        return False
    # ESyS keeps the smaller positive root only
    return _accept(centres[0, 0], centres[0, 1], centres[0, 2], roots[0], rp, ri,
                   pos, rad, nxt, head, gp, gi, out)


@njit(cache=True, error_model="numpy")
def _attempts(pos, rad, nxt, head, gp, gi, rp, ri, planes, state, out, et):
    """Up to max_fails fitted-insertion attempts; returns (accepted, attempts used)."""
    eg, ei, ehead, enext, epid, ecode, stamp, ecount = et
    two_d = ri[1] != 0
    dim = 2 if two_d else 3
    k = dim + 1
    sphere = ri[0] == SPHERE
    nplanes = ri[3]
    maxf = ri[2]
    rmin, rmax = rp[6], rp[7]
    nb_pos = np.zeros((4, 3))
    nb_r = np.zeros(4)
    nb_d = np.zeros(4)
    fit_pos = np.zeros((4, 3))
    fit_r = np.zeros(4)
    face = np.zeros(7)
    roots = np.zeros(2)
    centres = np.zeros((2, 3))
    fails = 0
    while fails < maxf:
        fails += 1
        # ESyS's point is Vec3(random x, random y, random z): its build (g++) draws the
        # arguments last to first, z (even when the box is flat), then y, then x; then the radius
        z = rp[2] + (rp[5] - rp[2]) * uniform(state)
        y = rp[1] + (rp[4] - rp[1]) * uniform(state)
        x = rp[0] + (rp[3] - rp[0]) * uniform(state)
        if two_d:
            z = rp[2]
        r = rmin + (rmax - rmin) * uniform(state)
        # the 4 nearest of what ESyS's table returns: at the point, then within the trial
        # radius, then within the largest radius (box packers); within the largest radius
        # (sphere packer)
        s0 = rp[8] if ri[4] != 0 else rmax + rp[8]
        ecount[1] += 1
        found, m = _equery(x, y, z, s0, 4, pos, rad, eg, ei, ehead, enext, epid, ecode,
                           stamp, ecount[1], nb_pos, nb_r, nb_d)
        if found < 4 and ri[4] != 0:
            ecount[1] += 1
            found, m = _equery(x, y, z, r + rp[8], 4, pos, rad, eg, ei, ehead, enext, epid,
                               ecode, stamp, ecount[1], nb_pos, nb_r, nb_d)
            if found < 4:
                ecount[1] += 1
                found, m = _equery(x, y, z, rmax + rp[8], 4, pos, rad, eg, ei, ehead, enext,
                                   epid, ecode, stamp, ecount[1], nb_pos, nb_r, nb_d)
        # the fit plane nearest to the point (ESyS picks it once per attempt)
        dplane = _closest_plane(x, y, z, planes, nplanes, face)
        # 1. move to the surface of the nearest sphere
        qx, qy, qz = x, y, z
        d0 = 0.0
        if m > 0:
            ex = x - nb_pos[0, 0]
            ey = y - nb_pos[0, 1]
            ez = z - nb_pos[0, 2]
            d0 = math.sqrt(ex * ex + ey * ey + ez * ez)
            if d0 < r + nb_r[0] and d0 > 0.0:
                f = (r + nb_r[0]) / d0
                qx = nb_pos[0, 0] + ex * f
                qy = nb_pos[0, 1] + ey * f
                qz = nb_pos[0, 2] + ez * f
        if _accept(qx, qy, qz, r, rp, ri, pos, rad, nxt, head, gp, gi, out):
            return True, fails
        if m < k - 1 or not d0 > 0.0:
            continue
        # the point, projected onto the nearest sphere's surface when inside it
        sx, sy, sz = x, y, z
        if d0 < nb_r[0]:
            f = nb_r[0] / d0
            sx = nb_pos[0, 0] + (x - nb_pos[0, 0]) * f
            sy = nb_pos[0, 1] + (y - nb_pos[0, 1]) * f
            sz = nb_pos[0, 2] + (z - nb_pos[0, 2]) * f
        # 2. the sphere touching the k nearest spheres
        if m >= k:
            if sphere:
                fit_k = True
            else:
                ex = sx - nb_pos[k - 1, 0]
                ey = sy - nb_pos[k - 1, 1]
                ez = sz - nb_pos[k - 1, 2]
                dk = math.sqrt(ex * ex + ey * ey + ez * ez) - nb_r[k - 1]
                sep = _BIG
                if nplanes > 0:
                    sep = abs(face[0] * sx + face[1] * sy + face[2] * sz - face[3])
                fit_k = sep > dk
            if fit_k and dim == 3 and _esys_fit4_fails(nb_pos, 0):
                fit_k = False
            if fit_k and _fit_accept(dim, k, False, nb_pos, nb_r, face, rp, ri, pos, rad,
                                     nxt, head, gp, gi, out, roots, centres):
                return True, fails
        # 3. k-1 spheres and the nearest plane, or the inside of the bounding sphere
        if sphere:
            ex = x - rp[9]
            ey = y - rp[10]
            ez = z - rp[11]
            dsurf = abs(math.sqrt(ex * ex + ey * ey + ez * ez) - rp[12])
        elif nplanes > 0:
            dsurf = dplane
        else:
            continue
        use = m == k - 1
        if not use:
            ex = x - nb_pos[k - 1, 0]
            ey = y - nb_pos[k - 1, 1]
            ez = z - nb_pos[k - 1, 2]
            use = dsurf < math.sqrt(ex * ex + ey * ey + ez * ez) - nb_r[k - 1]
        if not use:
            continue
        if sphere:
            for q in range(k - 1):
                fit_r[q] = nb_r[q]
                for a in range(3):
                    fit_pos[q, a] = nb_pos[q, a]
            fit_r[k - 1] = -rp[12]      # internally tangent: radius -R
            fit_pos[k - 1, 0] = rp[9]
            fit_pos[k - 1, 1] = rp[10]
            fit_pos[k - 1, 2] = rp[11]
            if dim == 3 and _esys_fit4_fails(fit_pos, k - 1):   # ESyS puts the sphere first
                continue
            ok = _fit_accept(dim, k, False, fit_pos, fit_r, face, rp, ri, pos, rad, nxt, head,
                             gp, gi, out, roots, centres)
        else:
            if dim == 3 and _esys_fitwp_fails(nb_pos, nb_r, face):
                continue
            if dim == 2:
                # ESyS's 2D circle-circle-line fit (Sphere2D::FillInWP) takes the plane's
                # normal for the line's direction: the circle it fits touches the line through
                # the plane's point along the normal (on the side of the nearest circle), and
                # it fails when the two circles are on opposite sides of that line.
                ox, oy = face[4], face[5]
                mx, my = face[1], -face[0]
                s1 = mx * (nb_pos[0, 0] - ox) + my * (nb_pos[0, 1] - oy)
                s2 = mx * (nb_pos[1, 0] - ox) + my * (nb_pos[1, 1] - oy)
                if s1 * s2 < 0.0:
                    continue
                if s1 < 0.0:
                    mx, my = -mx, -my
                line = np.array([mx, my, 0.0, mx * ox + my * oy])
                ok = _fit_accept(dim, k - 1, True, nb_pos, nb_r, line, rp, ri, pos, rad, nxt,
                                 head, gp, gi, out, roots, centres)
                if ok:
                    return True, fails
                continue
            ok = _fit_accept(dim, k - 1, True, nb_pos, nb_r, face, rp, ri, pos, rad, nxt, head,
                             gp, gi, out, roots, centres)
        if ok:
            return True, fails
    return False, fails


@njit(cache=True, error_model="numpy")
def _put(j, x, y, z, r, pos, rad, nxt, head, gp, gi, et):
    eg, ei, ehead, enext, epid, ecode, stamp, ecount = et
    _insert(j, x, y, z, r, pos, rad, nxt, head, gp, gi)
    ecount[0] = _einsert(j, x, y, z, r, eg, ei, ehead, enext, epid, ecode, ecount[0])


@njit(cache=True, error_model="numpy")
def _room(n, rad, et):
    """Whether one more sphere fits the arrays."""
    eg, ei, ehead, enext, epid, ecode, stamp, ecount = et
    return n < rad.shape[0] and ecount[0] + ei[5] <= epid.shape[0]


@njit(cache=True, error_model="numpy")
def _fill(pos, rad, nxt, head, n, gp, gi, rp, ri, planes, state, et):
    """Fitted insertion until an insertion uses all attempts. Returns (n, done)."""
    out = np.zeros(4)
    while True:
        if not _room(n, rad, et):
            return n, False
        ok, used = _attempts(pos, rad, nxt, head, gp, gi, rp, ri, planes, state, out, et)
        if ok:
            _put(n, out[0], out[1], out[2], out[3], pos, rad, nxt, head, gp, gi, et)
            n += 1
        if not ok or used >= ri[2]:
            return n, True


@njit(cache=True, error_model="numpy")
def _seed(points, start, fixed_r, pos, rad, nxt, head, n, gp, gi, rp, ri, state, et):
    """Seed-lattice phase from points[start:]; a radius is drawn for every point unless
    fixed_r > 0. Returns (n, next point index)."""
    out = np.zeros(4)
    rmin, rmax = rp[6], rp[7]
    i = start
    while i < points.shape[0]:
        if not _room(n, rad, et):
            return n, i
        r = fixed_r if fixed_r > 0.0 else rmin + (rmax - rmin) * uniform(state)
        if _accept(points[i, 0], points[i, 1], points[i, 2], r, rp, ri, pos, rad, nxt, head,
                   gp, gi, out):
            _put(n, out[0], out[1], out[2], out[3], pos, rad, nxt, head, gp, gi, et)
            n += 1
        i += 1
    return n, i


@njit(cache=True, error_model="numpy")
def _test(x, y, z, r, pos, rad, nxt, head, gp, gi, rp, ri, out):
    return _accept(x, y, z, r, rp, ri, pos, rad, nxt, head, gp, gi, out)


@njit(cache=True, error_model="numpy")
def _insert_many(pts, rr, start, pos, rad, nxt, head, n, gp, gi, et):
    q = start
    while q < rr.shape[0]:
        if not _room(n, rad, et):
            return n, q
        _put(n, _wrap(pts[q, 0], gp, gi), pts[q, 1], pts[q, 2], rr[q], pos, rad, nxt, head,
             gp, gi, et)
        n += 1
        q += 1
    return n, q


@njit(cache=True, error_model="numpy")
def _contacts(pos, rad, nxt, head, n, gp, gi, gap):
    """Number of pairs with surface gap <= gap (each pair once) and per-particle counts."""
    per = gi[3] != 0
    lx = gp[6]
    cnt = np.zeros(n, dtype=np.int64)
    total = 0
    for i in range(n):
        x, y, z = pos[i, 0], pos[i, 1], pos[i, 2]
        cx = _cidx(x, gp[0], gp[3], gi[0], per)
        cy = _cidx(y, gp[1], gp[4], gi[1], False)
        cz = _cidx(z, gp[2], gp[5], gi[2], False)
        ax, bx = _span(cx, gi[0], per)
        ay, by = _span(cy, gi[1], False)
        az, bz = _span(cz, gi[2], False)
        for dx_ in range(ax, bx + 1):
            ix = (cx + dx_) % gi[0] if per else cx + dx_
            for dy_ in range(ay, by + 1):
                for dz_ in range(az, bz + 1):
                    j = head[(ix * gi[1] + cy + dy_) * gi[2] + cz + dz_]
                    while j >= 0:
                        if j > i:
                            dx = pos[j, 0] - x
                            if per:
                                dx -= lx * math.floor(dx / lx + 0.5)
                            dy = pos[j, 1] - y
                            dz = pos[j, 2] - z
                            s = rad[i] + rad[j] + gap
                            if dx * dx + dy * dy + dz * dz <= s * s:
                                cnt[i] += 1
                                cnt[j] += 1
                                total += 1
                        j = nxt[j]
    return total, cnt


# ----------------------------------------------------------------------------------------------
# seed lattice (ESyS GridIterator)
# ----------------------------------------------------------------------------------------------
def _lattice(lo, hi, r):
    """(counts (nx, ny, nz), centre-box minimum, centre-box extent, two_d) of ESyS's
    GridIterator(BoundingBox(lo, hi), r)."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    size = hi - lo
    s23 = math.sqrt(2.0 / 3.0)
    s3 = math.sqrt(3.0)
    nx = max(1, int(np.rint((size[0] - r / 4.0) / (2.0 * r))))
    ny = max(1, int(np.rint(size[1] / (2.0 * r * s23))))
    nz = max(1, int(np.rint(size[2] / (r * s3))))
    if nz > 1 and ny > 1:
        nx -= 1
    if size[2] > 0.0:
        cmin = lo + r
        ext = np.array([(nx - 1) * 2.0 * r + (r if nz > 1 else 0.0) + (r if ny > 1 else 0.0),
                        (ny - 1) * 2.0 * r * s23,
                        (nz - 1) * r * s3 + (r * s3 / 3.0 if ny > 1 else 0.0)])
        return (nx, ny, nz), cmin, ext, False
    nx = int(np.rint((size[0] - r / 4.0) / (2.0 * r)))
    ny = int(np.rint(size[1] / (r * s3)))
    cmin = lo + r
    cmin[2] = lo[2]
    ext = np.array([(nx - 1) * 2.0 * r + (r if ny > 1 else 0.0), (ny - 1) * r * s3, hi[2]])
    return (nx, ny, 0), cmin, ext, True


def grid_points(lo, hi, r) -> np.ndarray:
    """ESyS GridIterator's points for the box (lo, hi) and radius r, in its order."""
    (nx, ny, nz), cmin, _ext, two_d = _lattice(lo, hi, r)
    if nx <= 0 or ny <= 0:
        return np.zeros((0, 3))
    if two_d:
        i, k = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
        i = i.ravel()
        k = k.ravel()
        pts = np.empty((i.size, 3))
        pts[:, 0] = cmin[0] + (i + 0.5 * (k % 2)) * r * 2.0
        pts[:, 1] = cmin[1] + k * math.sqrt(3.0) * r
        pts[:, 2] = 0.0
        return pts
    i, j, k = np.meshgrid(np.arange(nx), np.arange(nz), np.arange(ny), indexing="ij")
    i = i.ravel()
    j = j.ravel()
    k = k.ravel()
    pts = np.empty((i.size, 3))
    pts[:, 0] = cmin[0] + (i + 0.5 * (j % 2) + 0.5 * (k % 2)) * r * 2.0
    pts[:, 1] = cmin[1] + (k * 2.0 * math.sqrt(2.0 / 3.0)) * r
    pts[:, 2] = cmin[2] + ((j + (k % 2) / 3.0) * math.sqrt(3.0)) * r
    return pts


def grid_sphere_bbox(lo, hi, r) -> tuple[np.ndarray, np.ndarray]:
    """ESyS GridIterator(BoundingBox(lo, hi), r).getSphereBBox(): the box the lattice's
    spheres fill (GougeConfig snaps its regions to it)."""
    _n, cmin, ext, two_d = _lattice(lo, hi, r)
    cmax = cmin + ext
    pad = np.array([r, r, 0.0 if two_d else r])
    return cmin - pad, cmax + pad


# ----------------------------------------------------------------------------------------------
# Python driver
# ----------------------------------------------------------------------------------------------
class PackingSpace:
    """Spheres being packed (growing arrays in insertion order = ESyS id order) in the box
    (lo, hi): a cell grid whose cells hold every sphere up to ``max_radius`` (for the overlap
    tests) and ESyS's own neighbour table of spacing ``table_spacing`` (for choosing the
    nearest spheres of an insertion attempt exactly as ESyS does; ESyS uses 8 x the smallest
    radius for its packers, 4 x for GougeConfig).

    ``periodic_x``: x is periodic with period ``hi[0] - lo[0]``; the table then also lists
    images of the spheres within ``border_width`` of either end. The packers (:meth:`seed`,
    :meth:`fill`, :meth:`attempt`) work on one region at a time and every sphere inserted so
    far is an obstacle to the next ones (GougeConfig's regions share a space, as they share
    ESyS's neighbour table)."""

    def __init__(self, lo, hi, max_radius, periodic_x=False, table_spacing=None,
                 border_width=None, capacity=256):
        lo = np.asarray(lo, float).copy()
        hi = np.asarray(hi, float).copy()
        if not max_radius > 0.0:
            raise ValueError(f"max_radius must be > 0, got {max_radius!r}")
        self.periodic_x = bool(periodic_x)
        ext = hi - lo
        lx = float(ext[0]) if self.periodic_x else 0.0
        if self.periodic_x and not lx > 0.0:
            raise ValueError(f"the period along x must be > 0, got {lx}")
        self.lo, self.hi, self.lx = lo, hi, lx
        self.max_radius = float(max_radius)
        cell = 2.0 * float(max_radius)
        while True:
            nc = [max(1, int(math.floor(e / cell))) if e > 0 else 1 for e in ext]
            if float(nc[0]) * nc[1] * nc[2] <= 4e7:
                break
            cell *= 1.5
        cs = [ext[a] / nc[a] if ext[a] > 0 else 1.0 for a in range(3)]
        self.gp = np.array([lo[0], lo[1], lo[2], cs[0], cs[1], cs[2], lx], dtype=np.float64)
        self.gi = np.array([nc[0], nc[1], nc[2], int(self.periodic_x)], dtype=np.int64)
        g = float(table_spacing) if table_spacing else 4.0 * float(max_radius)
        while True:
            nd = [max(1, int(math.floor(e / g))) for e in ext]
            if float(nd[0]) * nd[1] * nd[2] <= 4e7:
                break
            g *= 1.5
        bw = float(border_width) if border_width else g
        border = int(math.ceil(bw / g))
        per_sphere = 3 * (int(2.0 * max_radius / g) + 2) ** 3
        self.eg = np.array([lo[0], lo[1], lo[2], g, lx], dtype=np.float64)
        self.ei = np.array([nd[0], nd[1], nd[2], border, int(self.periodic_x), per_sphere],
                           dtype=np.int64)
        cap = max(int(capacity), 16)
        self.pos = np.zeros((cap, 3))
        self.rad = np.zeros(cap)
        self.nxt = np.full(cap, -1, dtype=np.int64)
        self.head = np.full(nc[0] * nc[1] * nc[2], -1, dtype=np.int64)
        self.ehead = np.full(nd[0] * nd[1] * nd[2], -1, dtype=np.int64)
        ecap = cap * 8 + per_sphere
        self.enext = np.full(ecap, -1, dtype=np.int64)
        self.epid = np.zeros(ecap, dtype=np.int64)
        self.ecode = np.zeros(ecap, dtype=np.int64)
        self.stamp = np.zeros(3 * cap, dtype=np.int64)
        self.ecount = np.zeros(2, dtype=np.int64)      # [entries used, query counter]
        self.n = 0

    # --------------------------------------------------------------- arrays
    @property
    def _et(self):
        return (self.eg, self.ei, self.ehead, self.enext, self.epid, self.ecode, self.stamp,
                self.ecount)

    def _grow(self, need=0):
        if self.n + max(need, 1) > self.rad.shape[0]:
            new = max(2 * self.rad.shape[0], self.n + need + 16)
            add = new - self.rad.shape[0]
            self.pos = np.concatenate([self.pos, np.zeros((add, 3))])
            self.rad = np.concatenate([self.rad, np.zeros(add)])
            self.nxt = np.concatenate([self.nxt, np.full(add, -1, dtype=np.int64)])
            self.stamp = np.concatenate([self.stamp, np.zeros(3 * add, dtype=np.int64)])
        need_e = int(self.ecount[0]) + self.ei[5] * (max(need, 1) + 1)
        if need_e > self.epid.shape[0]:
            add = max(self.epid.shape[0], need_e - self.epid.shape[0])
            self.enext = np.concatenate([self.enext, np.full(add, -1, dtype=np.int64)])
            self.epid = np.concatenate([self.epid, np.zeros(add, dtype=np.int64)])
            self.ecode = np.concatenate([self.ecode, np.zeros(add, dtype=np.int64)])

    def positions(self) -> np.ndarray:
        return self.pos[:self.n].copy()

    def radii(self) -> np.ndarray:
        return self.rad[:self.n].copy()

    def region(self, lo, hi, rmin, rmax, tol, max_fails, planes=(), two_d=False,
               sphere=None):
        """A packing region: random points and the container test in the box (lo, hi) (the
        bounding sphere ``sphere=(centre, R)`` instead, if given), radii [rmin, rmax], the fit
        planes ``[(inward normal, point on plane), ...]``."""
        c, big_r = (np.zeros(3), 0.0) if sphere is None else (np.asarray(sphere[0], float),
                                                              float(sphere[1]))
        if float(rmax) > self.max_radius * (1.0 + 1e-12):
            raise ValueError(f"radius {rmax} exceeds the space's max_radius {self.max_radius}")
        rp = np.array([*np.asarray(lo, float), *np.asarray(hi, float), float(rmin), float(rmax),
                       float(tol), c[0], c[1], c[2], big_r], dtype=np.float64)
        pl = np.zeros((6, 7))
        for q, (nrm, pt) in enumerate(planes):
            nrm = np.asarray(nrm, float)
            pl[q, :3] = nrm
            pl[q, 3] = float(nrm @ np.asarray(pt, float))
            pl[q, 4:] = np.asarray(pt, float)
        ri = np.array([SPHERE if sphere is not None else BOX, int(bool(two_d)), int(max_fails),
                       len(planes), int(sphere is None)], dtype=np.int64)
        return rp, ri, pl

    # --------------------------------------------------------------- phases
    def seed(self, reg, points, state, fixed_radius=0.0) -> int:
        """Seed-lattice phase over ``points``; returns how many spheres it inserted."""
        rp, ri, _pl = reg
        pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
        n0 = self.n
        i = 0
        while True:
            self.n, i = _seed(pts, i, float(fixed_radius), self.pos, self.rad, self.nxt,
                              self.head, self.n, self.gp, self.gi, rp, ri, state, self._et)
            if i >= pts.shape[0]:
                return self.n - n0
            self._grow()

    def fill(self, reg, state) -> int:
        """Fitted-insertion phase; returns how many spheres it inserted."""
        rp, ri, pl = reg
        n0 = self.n
        while True:
            self.n, done = _fill(self.pos, self.rad, self.nxt, self.head, self.n, self.gp,
                                 self.gi, rp, ri, pl, state, self._et)
            if done:
                return self.n - n0
            self._grow()

    def attempt(self, reg, state):
        """One fitted insertion without inserting it: ((x, y, z), r, attempts used) or
        (None, None, attempts used)."""
        rp, ri, pl = reg
        out = np.zeros(4)
        ok, used = _attempts(self.pos, self.rad, self.nxt, self.head, self.gp, self.gi, rp, ri,
                             pl, state, out, self._et)
        if not ok:
            return None, None, int(used)
        return (float(out[0]), float(out[1]), float(out[2])), float(out[3]), int(used)

    def test(self, reg, x, y, z, r):
        """Container and overlap test of one sphere: the (wrapped) centre if it fits, else
        None."""
        rp, ri, _pl = reg
        out = np.zeros(4)
        if _test(float(x), float(y), float(z), float(r), self.pos, self.rad, self.nxt,
                 self.head, self.gp, self.gi, rp, ri, out):
            return float(out[0]), float(out[1]), float(out[2])
        return None

    def insert(self, pos, rad) -> None:
        """Insert spheres as given (x wrapped when periodic), no tests."""
        p = np.ascontiguousarray(pos, dtype=np.float64).reshape(-1, 3)
        r = np.ascontiguousarray(rad, dtype=np.float64).reshape(-1)
        if r.size and float(r.max()) > self.max_radius * (1.0 + 1e-12):
            raise ValueError(f"radius {float(r.max())} exceeds the space's max_radius "
                             f"{self.max_radius}")
        q = 0
        while True:
            self.n, q = _insert_many(p, r, q, self.pos, self.rad, self.nxt, self.head, self.n,
                                     self.gp, self.gi, self._et)
            if q >= r.shape[0]:
                return
            self._grow(r.shape[0] - q)

    def contacts(self, gap):
        """(number of pairs whose surface gap is <= gap, per-sphere counts)."""
        total, cnt = _contacts(self.pos, self.rad, self.nxt, self.head, self.n, self.gp,
                               self.gi, float(gap))
        return int(total), cnt


def pack_grains(space, reg, points, state, make_grain=None):
    """ESyS GrainRandomBoxPacker's two phases in ``space``: a grain sphere proposed at every
    seed-lattice point (radius drawn in the region's range) and kept where it fits, then
    fitted grain spheres until an insertion uses all attempts. ``make_grain(centre, r)``
    returns the (positions, radii) of the grain's particles, which are inserted as they are
    (later grains fit against them); None makes every grain the sphere itself (all in numba).
    Returns [(index of the grain's first particle, number of particles)] in creation order."""
    grains = []
    if make_grain is None:
        n0 = space.n
        space.seed(reg, points, state)
        space.fill(reg, state)
        return [(i, 1) for i in range(n0, space.n)]

    def add(centre, r):
        pos, rad = make_grain(centre, r)
        grains.append((space.n, int(np.size(rad))))
        space.insert(pos, rad)

    rp, ri, _pl = reg
    rmin, rmax = float(rp[6]), float(rp[7])
    for pt in np.asarray(points, float).reshape(-1, 3):
        r = rmin + (rmax - rmin) * uniform(state)
        c = space.test(reg, pt[0], pt[1], pt[2], r)
        if c is not None:
            add(c, r)
    while True:
        c, r, used = space.attempt(reg, state)
        if c is None:
            break
        add(c, r)
        if used >= int(ri[2]):
            break
    return grains


def rng_state(seed: int) -> np.ndarray:
    """The state of ESyS's generator (boost::mt19937) after ``seed(seed)``: what
    ``seedDefaultRng(seed)`` leaves (unseeded, ESyS's generator has boost's default seed 5489).
    :func:`uniform` draws from it and advances it in place."""
    st = np.zeros(1 + _MT_N, dtype=np.int64)
    w = int(seed) & 0xFFFFFFFF
    st[1] = w
    for i in range(1, _MT_N):
        w = (1812433253 * (w ^ (w >> 30)) + i) & 0xFFFFFFFF
        st[1 + i] = w
    st[0] = _MT_N
    return st
