"""NRotElastic: linear elastic repulsion between unbonded spheres (ESyS NRotElasticPrms).

    F_1 = k_eff (r1 + r2 - d) n,  n = (x1 - x2) / d,  only while d < r1 + r2;  F_2 = -F_1
    k_eff = normalK (r1 + r2) / 4 in 3D, normalK / (r1 + r2) in 2D when scaling (ESyS default),
    else normalK.
Units: normalK is force / length (scaled: force / length^2 in 3D).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import Context, check_bool, check_name, check_positive
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law

#: stiffness scaling modes: k_eff = k, k (r1+r2)/2, k (r1+r2)/4, k / (r1+r2)
SCALE_NONE, SCALE_HALF, SCALE_QUARTER, SCALE_INVERSE = 0, 1, 2, 3


@njit(cache=True, error_model="numpy")
def scaled_stiffness(k: float, rsum: float, mode: int) -> float:
    if mode == 1:
        return k * rsum * 0.5
    if mode == 2:
        return k * rsum * 0.25
    if mode == 3:
        return k / rsum
    return k


@njit(cache=True, error_model="numpy")
def elastic_pair_forces(pos, rad, pi, pj, k, mode, periodic_x, lx, force):
    """Linear repulsion k_eff (r1 + r2 - d) along the centre line, k_eff = scaled_stiffness."""
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        rsum = rad[i] + rad[j]
        if d2 < rsum * rsum:
            d = np.sqrt(d2)
            f = scaled_stiffness(k, rsum, mode) * (rsum - d) / d
            add_pair_force(force, i, j, f * dx, f * dy, f * dz)


@law("pair", count="interactions")
@dataclass(frozen=True)
class NRotElasticPrms:
    """ESyS NRotElasticPrms(name, normalK, scaling=True)."""

    name: str
    normalK: float
    scaling: bool = True

    def __post_init__(self):
        check_name("NRotElasticPrms", self.name)
        who = "NRotElasticPrms"
        object.__setattr__(self, "normalK", check_positive(who, "normalK", self.normalK))
        object.__setattr__(self, "scaling", check_bool("NRotElasticPrms", "scaling", self.scaling))

    def apply(self, p, pi, pj, hist, ctx: Context) -> None:
        if not self.scaling:
            mode = SCALE_NONE
        else:
            mode = SCALE_INVERSE if ctx.two_d else SCALE_QUARTER
        elastic_pair_forces(p.pos, p.rad, pi, pj, self.normalK, mode, ctx.periodic_x, ctx.lx,
                            p.force)
