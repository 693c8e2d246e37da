"""Insertion-based random sphere/circle packer in the spirit of ESyS-Particle's RandomBoxPacker.

Algorithm (Place & Mora style space filling, as described in the ESyS-Particle 2.3.5 tutorial):

Phase 1 -- random seeding
    Spheres with radius uniform in [min_radius, max_radius] are dropped at random positions
    inside the box; a sphere is kept if it overlaps nothing (beyond ``tolerance``).  The phase
    ends after ``seed_insert_fails`` consecutive rejected attempts.  The default (1) gives a
    sparse seeding, which is what ESyS does (its first phase is a coarse cubic seed grid of
    spacing ~cubicPackRadius); the bulk of the packing comes from phase 2, whose
    move-to-surface fitter is itself a random insertion.  ``seed_insert_fails=max_insert_fails``
    gives a literal "random insertion until jamming, then gap filling" packing: about 25 %
    more, smaller particles and a *higher* porosity (0.50 instead of 0.44 for the tutorial's
    10x10x10 box, r 0.2..0.5), so it is not the default.

Phase 2 -- gap filling ("fitting")
    Repeatedly pick a random point and a random trial radius, find the nearest particles
    (by surface distance) and the nearest box face, then try, in order:

    1. *move to surface*: if the trial sphere overlaps its nearest neighbour, slide it out
       along the centre line until it just touches that neighbour;
    2. *particle fit*: the sphere touching the 4 nearest spheres (3 circles in 2D), used when
       the nearest box face is farther than the 4th (3rd) neighbour;
    3. *face fit*: the sphere touching the 3 nearest spheres (2 circles in 2D) and the nearest
       box face, used when that face is closer than the 4th (3rd) neighbour.

    A candidate is accepted if its radius lies in [min_radius, max_radius], it lies inside the
    box and it overlaps no particle by more than ``tolerance``.  The phase ends after
    ``max_insert_fails`` consecutive random points produce no accepted sphere.

With ``periodic_x`` the x faces are not walls: particles wrap across x (centres are returned in
[min_x, max_x)), overlaps are tested with the minimum-image convention and no x faces are used
for fitting.  In 2D (``max_corner[2] == min_corner[2]``, or ``two_d=True``) circles are packed in
the xy rectangle and every z equals ``min_corner[2]``.

All per-particle work runs in numba kernels with a cell grid (cell size >= 2*max_radius). The
particles are returned in the order of that grid's cells (z, then y, then x), not in insertion
order, so that neighbours have nearby ids.
The kernels use their own splitmix64 generator seeded from ``np.random.Generator(PCG64(seed))``,
so a given seed always produces identical arrays.
"""

from __future__ import annotations

import math
import numbers

import numpy as np
from numba import njit

__all__ = ["random_box_pack", "packing_porosity"]

# ----------------------------------------------------------------------------------------------
# numba kernels
# ----------------------------------------------------------------------------------------------
# fparams: [lo0, lo1, lo2, hi0, hi1, hi2, min_r, max_r, tol, cs0, cs1, cs2]
# iparams: [nx, ny, nz, periodic_x, two_d, max_fails (phase 2), max_fails (phase 1)]
_LO0, _LO1, _LO2, _HI0, _HI1, _HI2, _RMIN, _RMAX, _TOL, _CS0, _CS1, _CS2 = range(12)
_NX, _NY, _NZ, _PER, _TWOD, _MAXF, _MAXF1 = range(7)

_U64_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_U64_M1 = np.uint64(0xBF58476D1CE4E5B9)
_U64_M2 = np.uint64(0x94D049BB133111EB)
_U64_30 = np.uint64(30)
_U64_27 = np.uint64(27)
_U64_31 = np.uint64(31)
_U64_11 = np.uint64(11)
_INV_2_53 = 1.0 / 9007199254740992.0


@njit(cache=True, error_model="numpy")
def _rand01(state):
    """splitmix64 -> uniform double in [0, 1)."""
    s = state[0] + _U64_GOLDEN
    state[0] = s
    z = s
    z = (z ^ (z >> _U64_30)) * _U64_M1
    z = (z ^ (z >> _U64_27)) * _U64_M2
    z = z ^ (z >> _U64_31)
    return float(z >> _U64_11) * _INV_2_53


@njit(cache=True, error_model="numpy")
def _cell_index(v, lo, cs, n, periodic):
    i = int(math.floor((v - lo) / cs))
    if periodic:
        i = i % n
    elif i < 0:
        i = 0
    elif i >= n:
        i = n - 1
    return i


@njit(cache=True, error_model="numpy")
def _insert(j, px, py, pz, r, pos, rad, nxt, head, fp, ip):
    pos[j, 0] = px
    pos[j, 1] = py
    pos[j, 2] = pz
    rad[j] = r
    ix = _cell_index(px, fp[_LO0], fp[_CS0], ip[_NX], ip[_PER] != 0)
    iy = _cell_index(py, fp[_LO1], fp[_CS1], ip[_NY], False)
    iz = _cell_index(pz, fp[_LO2], fp[_CS2], ip[_NZ], False)
    c = (ix * ip[_NY] + iy) * ip[_NZ] + iz
    nxt[j] = head[c]
    head[c] = j


@njit(cache=True, error_model="numpy")
def _cell_range(c, n, periodic):
    """First/last offsets (-1..1) of the 3-cell stencil around cell c, without duplicates."""
    if periodic:
        if n >= 3:
            return -1, 1
        if n == 2:
            return 0, 1
        return 0, 0
    a = -1 if c > 0 else 0
    b = 1 if c < n - 1 else 0
    return a, b


@njit(cache=True, error_model="numpy")
def _overlaps(px, py, pz, r, pos, rad, nxt, head, fp, ip):
    """True if sphere (p, r) overlaps a stored particle by more than tol (min. image in x)."""
    per = ip[_PER] != 0
    nx, ny, nz = ip[_NX], ip[_NY], ip[_NZ]
    lx = fp[_HI0] - fp[_LO0]
    tol = fp[_TOL]
    cx = _cell_index(px, fp[_LO0], fp[_CS0], nx, per)
    cy = _cell_index(py, fp[_LO1], fp[_CS1], ny, False)
    cz = _cell_index(pz, fp[_LO2], fp[_CS2], nz, False)
    ax, bx = _cell_range(cx, nx, per)
    ay, by = _cell_range(cy, ny, False)
    az, bz = _cell_range(cz, nz, False)
    for dix in range(ax, bx + 1):
        ix = cx + dix
        if per:
            ix = ix % nx
        for diy in range(ay, by + 1):
            iy = cy + diy
            for diz in range(az, bz + 1):
                iz = cz + diz
                j = head[(ix * ny + iy) * nz + iz]
                while j >= 0:
                    dx = pos[j, 0] - px
                    if per:
                        dx -= lx * math.floor(dx / lx + 0.5)
                    dy = pos[j, 1] - py
                    dz = pos[j, 2] - pz
                    s = r + rad[j] - tol
                    if s > 0.0 and dx * dx + dy * dy + dz * dz < s * s:
                        return True
                    j = nxt[j]
    return False


@njit(cache=True, error_model="numpy")
def _in_box(px, py, pz, r, fp, ip):
    tol = fp[_TOL]
    if ip[_PER] == 0:
        if px - r < fp[_LO0] - tol or px + r > fp[_HI0] + tol:
            return False
    if py - r < fp[_LO1] - tol or py + r > fp[_HI1] + tol:
        return False
    if ip[_TWOD] == 0:
        if pz - r < fp[_LO2] - tol or pz + r > fp[_HI2] + tol:
            return False
    return True


@njit(cache=True, error_model="numpy")
def _wrap_x(px, fp, ip):
    if ip[_PER] != 0:
        lo = fp[_LO0]
        lx = fp[_HI0] - lo
        px = lo + (px - lo) - lx * math.floor((px - lo) / lx)
        if px >= fp[_HI0]:  # rounding guard
            px = lo
    return px


@njit(cache=True, error_model="numpy")
def _try_accept(px, py, pz, r, n, pos, rad, nxt, head, fp, ip):
    """Validate candidate; insert it as particle n if valid.  Returns True on insertion."""
    if not (r >= fp[_RMIN] and r <= fp[_RMAX]):
        return False
    if ip[_TWOD] != 0:
        pz = fp[_LO2]
    px = _wrap_x(px, fp, ip)
    if not _in_box(px, py, pz, r, fp, ip):
        return False
    if _overlaps(px, py, pz, r, pos, rad, nxt, head, fp, ip):
        return False
    _insert(n, px, py, pz, r, pos, rad, nxt, head, fp, ip)
    return True


@njit(cache=True, error_model="numpy")
def _random_phase(pos, rad, nxt, head, n, fails, fp, ip, state):
    """Phase 1.  Returns (n, fails, done)."""
    cap = rad.shape[0]
    maxf = ip[_MAXF1]
    per = ip[_PER] != 0
    two_d = ip[_TWOD] != 0
    rmin, rmax = fp[_RMIN], fp[_RMAX]
    while fails < maxf:
        if n >= cap:
            return n, fails, False
        r = rmin + (rmax - rmin) * _rand01(state)
        lx = fp[_HI0] - fp[_LO0]
        if per:
            px = fp[_LO0] + lx * _rand01(state)
        else:
            px = fp[_LO0] + r + (lx - 2.0 * r) * _rand01(state)
        py = fp[_LO1] + r + (fp[_HI1] - fp[_LO1] - 2.0 * r) * _rand01(state)
        if two_d:
            pz = fp[_LO2]
        else:
            pz = fp[_LO2] + r + (fp[_HI2] - fp[_LO2] - 2.0 * r) * _rand01(state)
        if _try_accept(px, py, pz, r, n, pos, rad, nxt, head, fp, ip):
            n += 1
            fails = 0
        else:
            fails += 1
    return n, fails, True


@njit(cache=True, error_model="numpy")
def _nearest(px, py, pz, k, pos, rad, nxt, head, fp, ip, nb_pos, nb_r, nb_d):
    """k nearest particles to point p by surface distance |p-c|-r (minimum-image x positions).

    Fills nb_pos (image positions), nb_r, nb_d sorted ascending; returns how many were found."""
    per = ip[_PER] != 0
    nx, ny, nz = ip[_NX], ip[_NY], ip[_NZ]
    lx = fp[_HI0] - fp[_LO0]
    cx = _cell_index(px, fp[_LO0], fp[_CS0], nx, per)
    cy = _cell_index(py, fp[_LO1], fp[_CS1], ny, False)
    cz = _cell_index(pz, fp[_LO2], fp[_CS2], nz, False)
    ax, bx = _cell_range(cx, nx, per)
    ay, by = _cell_range(cy, ny, False)
    az, bz = _cell_range(cz, nz, False)
    m = 0
    for dix in range(ax, bx + 1):
        ix = cx + dix
        if per:
            ix = ix % nx
        for diy in range(ay, by + 1):
            iy = cy + diy
            for diz in range(az, bz + 1):
                iz = cz + diz
                j = head[(ix * ny + iy) * nz + iz]
                while j >= 0:
                    dx = pos[j, 0] - px
                    if per:
                        dx -= lx * math.floor(dx / lx + 0.5)
                    dy = pos[j, 1] - py
                    dz = pos[j, 2] - pz
                    d = math.sqrt(dx * dx + dy * dy + dz * dz) - rad[j]
                    if m < k or d < nb_d[m - 1]:
                        # insertion sort into the first min(m+1, k) slots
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
                        nb_pos[q, 0] = px + dx
                        nb_pos[q, 1] = py + dy
                        nb_pos[q, 2] = pz + dz
                        if m < k:
                            m += 1
                    j = nxt[j]
    return m


@njit(cache=True, error_model="numpy")
def _closest_face(px, py, pz, fp, ip, face):
    """Nearest box face (wall) to p: face[0:3] = inward unit normal, face[3] = n . point_on_face.

    Returns the separation (inf when there is no face, e.g. never in practice)."""
    best = np.inf
    for ax in range(3):
        if ax == 0 and ip[_PER] != 0:
            continue
        if ax == 2 and ip[_TWOD] != 0:
            continue
        v = px if ax == 0 else (py if ax == 1 else pz)
        lo = fp[_LO0 + ax]
        hi = fp[_HI0 + ax]
        dlo = abs(v - lo)
        dhi = abs(hi - v)
        if dlo < best:
            best = dlo
            face[0] = 0.0
            face[1] = 0.0
            face[2] = 0.0
            face[ax] = 1.0
            face[3] = lo
        if dhi < best:
            best = dhi
            face[0] = 0.0
            face[1] = 0.0
            face[2] = 0.0
            face[ax] = -1.0
            face[3] = -hi
    return best


@njit(cache=True, error_model="numpy")
def _solve_fit(dim, nsph, use_face, nb_pos, nb_r, face, roots, centres):
    """Sphere(s) externally tangent to nsph spheres (+ one face if use_face), dim = 2 or 3.

    nsph + use_face must equal dim + 1.  Equations relative to sphere 0 (c0, r0):
      sphere i:  (ci-c0).x = (|ci-c0|^2 - ri^2 + r0^2)/2 - r (ri - r0)
      face:      n.x       = (n.o - n.c0) + r
    give x = u + r v; |x|^2 = (r + r0)^2 then yields a quadratic in r.
    Writes up to two positive roots (ascending) and centres; returns their count."""
    mat = np.zeros((3, 3))
    b0 = np.zeros(3)
    b1 = np.zeros(3)
    r0 = nb_r[0]
    row = 0
    scale = 0.0
    for i in range(1, nsph):
        s2 = 0.0
        for a in range(dim):
            d = nb_pos[i, a] - nb_pos[0, a]
            mat[row, a] = d
            s2 += d * d
        b0[row] = 0.5 * (s2 - nb_r[i] * nb_r[i] + r0 * r0)
        b1[row] = -(nb_r[i] - r0)
        scale = max(scale, math.sqrt(s2))
        row += 1
    if use_face:
        nc = 0.0
        for a in range(dim):
            mat[row, a] = face[a]
            nc += face[a] * nb_pos[0, a]
        b0[row] = face[3] - nc
        b1[row] = 1.0
        row += 1
    if scale <= 0.0:
        return 0
    u = np.zeros(3)
    v = np.zeros(3)
    if dim == 3:
        c00 = mat[1, 1] * mat[2, 2] - mat[1, 2] * mat[2, 1]
        c01 = mat[1, 2] * mat[2, 0] - mat[1, 0] * mat[2, 2]
        c02 = mat[1, 0] * mat[2, 1] - mat[1, 1] * mat[2, 0]
        det = mat[0, 0] * c00 + mat[0, 1] * c01 + mat[0, 2] * c02
        sc = max(scale, 1.0)
        if abs(det) <= 1e-12 * sc * sc * sc:
            return 0
        inv = np.empty((3, 3))
        inv[0, 0] = c00
        inv[1, 0] = c01
        inv[2, 0] = c02
        inv[0, 1] = mat[0, 2] * mat[2, 1] - mat[0, 1] * mat[2, 2]
        inv[1, 1] = mat[0, 0] * mat[2, 2] - mat[0, 2] * mat[2, 0]
        inv[2, 1] = mat[0, 1] * mat[2, 0] - mat[0, 0] * mat[2, 1]
        inv[0, 2] = mat[0, 1] * mat[1, 2] - mat[0, 2] * mat[1, 1]
        inv[1, 2] = mat[0, 2] * mat[1, 0] - mat[0, 0] * mat[1, 2]
        inv[2, 2] = mat[0, 0] * mat[1, 1] - mat[0, 1] * mat[1, 0]
        for a in range(3):
            su = 0.0
            sv = 0.0
            for bb in range(3):
                su += inv[a, bb] * b0[bb]
                sv += inv[a, bb] * b1[bb]
            u[a] = su / det
            v[a] = sv / det
    else:
        det = mat[0, 0] * mat[1, 1] - mat[0, 1] * mat[1, 0]
        sc = max(scale, 1.0)
        if abs(det) <= 1e-12 * sc * sc:
            return 0
        u[0] = (mat[1, 1] * b0[0] - mat[0, 1] * b0[1]) / det
        u[1] = (mat[0, 0] * b0[1] - mat[1, 0] * b0[0]) / det
        v[0] = (mat[1, 1] * b1[0] - mat[0, 1] * b1[1]) / det
        v[1] = (mat[0, 0] * b1[1] - mat[1, 0] * b1[0]) / det
    qa = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] - 1.0
    qb = 2.0 * (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) - 2.0 * r0
    qc = u[0] * u[0] + u[1] * u[1] + u[2] * u[2] - r0 * r0
    nroots = 0
    if abs(qa) < 1e-12:
        if qb != 0.0:
            rr = -qc / qb
            if rr > 0.0:
                roots[0] = rr
                nroots = 1
    else:
        disc = qb * qb - 4.0 * qa * qc
        if disc < 0.0:
            return 0
        sq = math.sqrt(disc)
        # numerically stable pair of roots
        if qb >= 0.0:
            t = -0.5 * (qb + sq)
        else:
            t = -0.5 * (qb - sq)
        ra = t / qa
        rb = qc / t if t != 0.0 else ra
        lo = min(ra, rb)
        hi = max(ra, rb)
        if lo > 0.0:
            roots[nroots] = lo
            nroots += 1
        if hi > 0.0 and hi != lo:
            roots[nroots] = hi
            nroots += 1
    for q in range(nroots):
        for a in range(3):
            centres[q, a] = nb_pos[0, a] + u[a] + roots[q] * v[a]
    return nroots


@njit(cache=True, error_model="numpy")
def _fit_phase(pos, rad, nxt, head, n, fails, fp, ip, state):
    """Phase 2 (gap filling).  Returns (n, fails, done)."""
    cap = rad.shape[0]
    maxf = ip[_MAXF]
    two_d = ip[_TWOD] != 0
    dim = 2 if two_d else 3
    k = dim + 1
    rmin, rmax = fp[_RMIN], fp[_RMAX]
    nb_pos = np.zeros((4, 3))
    nb_r = np.zeros(4)
    nb_d = np.zeros(4)
    face = np.zeros(4)
    roots = np.zeros(2)
    centres = np.zeros((2, 3))
    while fails < maxf:
        if n >= cap:
            return n, fails, False
        px = fp[_LO0] + (fp[_HI0] - fp[_LO0]) * _rand01(state)
        py = fp[_LO1] + (fp[_HI1] - fp[_LO1]) * _rand01(state)
        if two_d:
            pz = fp[_LO2]
        else:
            pz = fp[_LO2] + (fp[_HI2] - fp[_LO2]) * _rand01(state)
        r = rmin + (rmax - rmin) * _rand01(state)
        m = _nearest(px, py, pz, k, pos, rad, nxt, head, fp, ip, nb_pos, nb_r, nb_d)
        ok = False
        # 1. move-to-surface fitter
        if m == 0:
            ok = _try_accept(px, py, pz, r, n, pos, rad, nxt, head, fp, ip)
        else:
            dx = px - nb_pos[0, 0]
            dy = py - nb_pos[0, 1]
            dz = pz - nb_pos[0, 2]
            d0 = math.sqrt(dx * dx + dy * dy + dz * dz)
            qx, qy, qz = px, py, pz
            if d0 < r + nb_r[0] and d0 > 0.0:
                f = (nb_r[0] + r) / d0
                qx = nb_pos[0, 0] + dx * f
                qy = nb_pos[0, 1] + dy * f
                qz = nb_pos[0, 2] + dz * f
            if d0 > 0.0:
                ok = _try_accept(qx, qy, qz, r, n, pos, rad, nxt, head, fp, ip)
            if not ok and d0 > 0.0:
                dp = _closest_face(px, py, pz, fp, ip, face)
                # 2. neighbour fitter: k spheres, when the face is farther than the k-th sphere
                if m >= k:
                    sx, sy, sz = px, py, pz
                    if d0 < nb_r[0]:  # point inside nearest sphere -> project to its surface
                        f = nb_r[0] / d0
                        sx = nb_pos[0, 0] + dx * f
                        sy = nb_pos[0, 1] + dy * f
                        sz = nb_pos[0, 2] + dz * f
                    ex = sx - nb_pos[k - 1, 0]
                    ey = sy - nb_pos[k - 1, 1]
                    ez = sz - nb_pos[k - 1, 2]
                    dlast = math.sqrt(ex * ex + ey * ey + ez * ez) - nb_r[k - 1]
                    dps = _closest_face(sx, sy, sz, fp, ip, face)
                    if dps > dlast:
                        nr = _solve_fit(dim, k, False, nb_pos, nb_r, face, roots, centres)
                        for q in range(nr):
                            if _try_accept(centres[q, 0], centres[q, 1], centres[q, 2],
                                           roots[q], n, pos, rad, nxt, head, fp, ip):
                                ok = True
                                break
                # 3. face fitter: k-1 spheres + nearest face, when the face is closer
                if not ok and m >= k - 1:
                    dp = _closest_face(px, py, pz, fp, ip, face)
                    use = m == k - 1
                    if not use:
                        ex = px - nb_pos[k - 1, 0]
                        ey = py - nb_pos[k - 1, 1]
                        ez = pz - nb_pos[k - 1, 2]
                        use = dp < math.sqrt(ex * ex + ey * ey + ez * ez) - nb_r[k - 1]
                    if use and dp < np.inf:
                        nr = _solve_fit(dim, k - 1, True, nb_pos, nb_r, face, roots, centres)
                        for q in range(nr):
                            if _try_accept(centres[q, 0], centres[q, 1], centres[q, 2],
                                           roots[q], n, pos, rad, nxt, head, fp, ip):
                                ok = True
                                break
        if ok:
            n += 1
            fails = 0
        else:
            fails += 1
    return n, fails, True


# ----------------------------------------------------------------------------------------------
# Python driver
# ----------------------------------------------------------------------------------------------
def _as_corner(name, value):
    try:
        arr = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of 3 numbers, got {value!r}") from None
    if arr.shape != (3,):
        raise ValueError(f"{name} must have exactly 3 components, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    return arr


def _as_positive_float(name, value, allow_zero=False):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be {bound} and finite, got {value!r}")
    return v


def random_box_pack(min_corner, max_corner, min_radius, max_radius, max_insert_fails=1000,
                    seed=0, periodic_x=False, two_d=None, tolerance=1e-5, *,
                    seed_insert_fails=1) -> tuple[np.ndarray, np.ndarray]:
    """Randomly pack non-overlapping spheres (circles in 2D) into an axis-aligned box.

    Parameters follow ESyS-Particle's ``RandomBoxPacker(minRadius, maxRadius, maxInsertFails,
    bBox, circDimList=[periodic_x, False, False], tolerance)``; ``max_insert_fails`` bounds the
    consecutive failures of the gap-filling phase and ``seed_insert_fails`` (keyword only) those
    of the random seeding phase (see the module docstring).

    Returns ``(positions (n,3) float64, radii (n,) float64)``.  ``two_d=None`` -> auto: 2D when
    ``max_corner[2] == min_corner[2]`` (then all z = min_corner[2] and circles are packed in the
    xy rectangle).  Same ``seed`` -> identical arrays.  Particles lie inside the box to within
    ``tolerance`` (with ``periodic_x`` they wrap across x instead, centres in [min_x, max_x)) and
    no pair overlaps by more than ``tolerance``.
    """
    lo = _as_corner("min_corner", min_corner)
    hi = _as_corner("max_corner", max_corner)
    rmin = _as_positive_float("min_radius", min_radius)
    rmax = _as_positive_float("max_radius", max_radius)
    if rmax < rmin:
        raise ValueError(f"max_radius ({rmax}) must be >= min_radius ({rmin})")
    tol = _as_positive_float("tolerance", tolerance, allow_zero=True)
    if tol >= rmin:
        raise ValueError(f"tolerance ({tol}) must be smaller than min_radius ({rmin})")
    if isinstance(max_insert_fails, bool) or not isinstance(max_insert_fails, numbers.Integral):
        raise ValueError(f"max_insert_fails must be an integer, got {max_insert_fails!r}")
    if max_insert_fails < 1:
        raise ValueError(f"max_insert_fails must be >= 1, got {max_insert_fails}")
    if max_insert_fails > np.iinfo(np.int64).max // 2:
        raise ValueError(f"max_insert_fails is too large: {max_insert_fails}")
    if (isinstance(seed_insert_fails, bool) or not isinstance(seed_insert_fails, numbers.Integral)
            or seed_insert_fails < 0):
        raise ValueError(f"seed_insert_fails must be an integer >= 0, got {seed_insert_fails!r}")
    if seed_insert_fails > np.iinfo(np.int64).max // 2:
        raise ValueError(f"seed_insert_fails is too large: {seed_insert_fails}")
    if not isinstance(periodic_x, (bool, np.bool_)):
        raise ValueError(f"periodic_x must be a bool, got {periodic_x!r}")
    if two_d is not None and not isinstance(two_d, (bool, np.bool_)):
        raise ValueError(f"two_d must be None or a bool, got {two_d!r}")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, numbers.Integral)
                             or seed < 0):
        raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")

    ext = hi - lo
    for ax, name in ((0, "x"), (1, "y")):
        if ext[ax] <= 0.0:
            raise ValueError(f"max_corner must exceed min_corner in {name} "
                             f"(extent {ext[ax]}), got {lo.tolist()} .. {hi.tolist()}")
    if ext[2] < 0.0:
        raise ValueError(f"max_corner must be >= min_corner in z (extent {ext[2]})")
    if two_d is None:
        two_d = bool(ext[2] == 0.0)
    two_d = bool(two_d)
    if not two_d and ext[2] <= 0.0:
        raise ValueError("two_d=False needs a box with positive z extent "
                         "(max_corner[2] > min_corner[2])")
    periodic_x = bool(periodic_x)

    # the box must hold at least one smallest particle
    dims = [(1, "y")] + ([] if two_d else [(2, "z")]) + ([] if periodic_x else [(0, "x")])
    for ax, name in dims:
        if ext[ax] < 2.0 * rmin:
            raise ValueError(f"box {name} extent ({ext[ax]}) is smaller than a particle "
                             f"(2*min_radius = {2.0 * rmin})")
    if periodic_x and ext[0] < 4.0 * rmax:
        raise ValueError(f"periodic_x needs an x extent >= 4*max_radius ({4.0 * rmax}), "
                         f"got {ext[0]}")

    # cell grid: cell edge >= 2*max_radius in every direction
    cell = 2.0 * rmax
    ncell = [max(1, int(math.floor(ext[ax] / cell))) for ax in range(3)]
    if two_d:
        ncell[2] = 1
    if np.prod(np.asarray(ncell, dtype=np.float64)) > 2e8:
        raise ValueError("box too large relative to max_radius (more than 2e8 grid cells)")
    cs = [ext[ax] / ncell[ax] if ext[ax] > 0 else 1.0 for ax in range(3)]

    fp = np.array([lo[0], lo[1], lo[2], hi[0], hi[1], hi[2], rmin, rmax, tol,
                   cs[0], cs[1], cs[2]], dtype=np.float64)
    ip = np.array([ncell[0], ncell[1], ncell[2], int(periodic_x), int(two_d),
                   int(max_insert_fails),
                   int(seed_insert_fails)], dtype=np.int64)

    gen = np.random.Generator(np.random.PCG64(seed))
    state = np.array([gen.integers(0, 2**63, dtype=np.uint64)], dtype=np.uint64)

    # initial capacity: a rough estimate of the final count (arrays grow on demand)
    if two_d:
        cap_est = 0.85 * ext[0] * ext[1] / (math.pi * rmin * rmax)
    else:
        cap_est = 0.70 * ext[0] * ext[1] * ext[2] / (4.0 / 3.0 * math.pi * rmin * rmin * rmax)
    cap = int(min(max(cap_est, 64.0), 5e6))
    pos = np.zeros((cap, 3), dtype=np.float64)
    rad = np.zeros(cap, dtype=np.float64)
    nxt = np.full(cap, -1, dtype=np.int64)
    head = np.full(ncell[0] * ncell[1] * ncell[2], -1, dtype=np.int64)

    n = 0
    for kernel in (_random_phase, _fit_phase):
        fails = 0
        while True:
            n, fails, done = kernel(pos, rad, nxt, head, n, fails, fp, ip, state)
            if done:
                break
            new_cap = 2 * pos.shape[0]
            pos = np.concatenate([pos, np.zeros((new_cap - pos.shape[0], 3))])
            rad = np.concatenate([rad, np.zeros(new_cap - rad.shape[0])])
            nxt = np.concatenate([nxt, np.full(new_cap - nxt.shape[0], -1, dtype=np.int64)])
    pos, rad = pos[:n], rad[:n]
    # in cell order (z, then y, then x cells of 2*max_radius): particles that touch get nearby
    # ids, so that the engine (whose slots are in id order) reads memory in order in its
    # kernels (measured: steps of a 107 000-particle block 30 % faster than in insertion order)
    c = np.minimum(np.floor((pos - lo) / np.asarray(cs)), np.asarray(ncell) - 1).astype(np.int64)
    order = np.lexsort((c[:, 0], c[:, 1], c[:, 2]))
    return pos[order].copy(), rad[order].copy()


def packing_porosity(min_corner, max_corner, radii, two_d=None) -> float:
    """Porosity 1 - (particle volume / box volume); areas in 2D (two_d=None -> auto, as above)."""
    lo = _as_corner("min_corner", min_corner)
    hi = _as_corner("max_corner", max_corner)
    ext = hi - lo
    radii = np.asarray(radii, dtype=np.float64)
    if two_d is None:
        two_d = bool(ext[2] == 0.0)
    if two_d:
        return float(1.0 - np.sum(math.pi * radii**2) / (ext[0] * ext[1]))
    return float(1.0 - np.sum(4.0 / 3.0 * math.pi * radii**3) / (ext[0] * ext[1] * ext[2]))
