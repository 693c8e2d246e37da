"""What every pair kernel (unbonded contacts and bonds) shares: the separation of two particles
under the periodic-x minimum image, and Newton's third law for the force.

Convention, for every pair law: ``separation(pos, i, j, ...)`` is x_i - x_j, and a force F
computed for particle i is added by ``add_pair_force(force, i, j, F)``: +F on i, -F on j.
Both are small numba functions that LLVM inlines into the kernels that call them.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from engine.neighbours import min_image


@njit(cache=True, error_model="numpy")
def separation(pos, i, j, periodic_x, lx):
    """(dx, dy, dz, d^2) of x_i - x_j, x under the periodic minimum image."""
    dx = min_image(pos[i, 0] - pos[j, 0], periodic_x, lx)
    dy = pos[i, 1] - pos[j, 1]
    dz = pos[i, 2] - pos[j, 2]
    return dx, dy, dz, dx * dx + dy * dy + dz * dz


@njit(cache=True, error_model="numpy")
def add_pair_force(force, i, j, fx, fy, fz):
    """F = (fx, fy, fz) on particle i, -F on particle j."""
    force[i, 0] += fx
    force[i, 1] += fy
    force[i, 2] += fz
    force[j, 0] -= fx
    force[j, 1] -= fy
    force[j, 2] -= fz


@njit(cache=True, error_model="numpy")
def coulomb_limit(hist, q, fsx, fsy, fsz, limit):
    """Caps the shear force F_s at |F_s| <= limit (sliding), keeps it in hist[q, 0:3] with the
    slipping flag in hist[q, 3], and returns the capped F_s (the Hertz friction laws)."""
    fs = np.sqrt(fsx * fsx + fsy * fsy + fsz * fsz)
    slipping = fs > limit
    if slipping:
        c = limit / fs
        fsx *= c
        fsy *= c
        fsz *= c
    hist[q, 0] = fsx
    hist[q, 1] = fsy
    hist[q, 2] = fsz
    hist[q, 3] = 1.0 if slipping else 0.0
    return fsx, fsy, fsz


@njit(cache=True, error_model="numpy")
def touching_pairs(pos, rad, pi, pj, periodic_x, lx):
    """Mask of the pairs (slots pi, pj) with d^2 <= (r1 + r2)^2."""
    out = np.empty(pi.shape[0], np.bool_)
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        _, _, _, d2 = separation(pos, i, j, periodic_x, lx)
        rs = rad[i] + rad[j]
        out[q] = d2 <= rs * rs
    return out
