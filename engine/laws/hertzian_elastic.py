"""HertzianElastic: Hertz's elastic repulsion between unbonded spheres (ESyS HertzianElasticPrms).

While the spheres overlap, d < r1 + r2, with D = x1 - x2, d = |D|, overlap dn = r1 + r2 - d and
effective radius R = 1 / (1/r1 + 1/r2):
    F_1 = E sqrt(R) / (2 (1 - nu^2)) dn^(3/2) D/d,   F_2 = -F_1
(ESyS 2.3.5's prefactor is E sqrt(R) / (2 (1 - nu^2)), not Hertz's textbook 4/3 E*; we follow
the binary, tests/data/esys/j_hertzian_elastic). The force acts on the centre line, so it
gives no torque. Per-pair history (for the field savers only): F on particle 1 and dn, zero while
apart. Fields (ESyS CHertzianElasticInteraction): count, potential_energy 0.4 |F| dn, force
(fields.hertz_fields).
Parameters (ESyS names): E, Young's modulus (force / length^2); nu, Poisson's ratio
(dimensionless, -1 < nu < 0.5).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import Context, check_name, check_poisson, check_positive
from engine.laws.fields import HERTZ_HISTORY, hertz_fields, store_hertz
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law


@njit(cache=True, error_model="numpy")
def hertzian_elastic_forces(pos, rad, pi, pj, coef, periodic_x, lx, force, hist):
    """F = coef sqrt(R) dn^1.5 along D/d, coef = E / (2 (1 - nu^2))."""
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        rsum = rad[i] + rad[j]
        if d2 < rsum * rsum:
            r_eff = 1.0 / (1.0 / rad[i] + 1.0 / rad[j])
            d = np.sqrt(d2)
            dn = rsum - d
            f = coef * np.sqrt(r_eff) * dn ** 1.5 / d
            add_pair_force(force, i, j, f * dx, f * dy, f * dz)
            store_hertz(hist, q, f * dx, f * dy, f * dz, dn)
        else:
            store_hertz(hist, q, 0.0, 0.0, 0.0, 0.0)


@law("pair", history=HERTZ_HISTORY, count="interactions", fields=hertz_fields())
@dataclass(frozen=True)
class HertzianElasticPrms:
    """ESyS HertzianElasticPrms(name, E, nu); see the module docstring."""

    name: str
    E: float
    nu: float

    def __post_init__(self):
        who = "HertzianElasticPrms"
        check_name(who, self.name)
        object.__setattr__(self, "E", check_positive(who, "E", self.E))
        object.__setattr__(self, "nu", check_poisson(who, "nu", self.nu))

    def apply(self, p, pi, pj, hist, ctx: Context) -> None:
        coef = self.E / (2.0 * (1.0 - self.nu * self.nu))
        hertzian_elastic_forces(p.pos, p.rad, pi, pj, coef, ctx.periodic_x, ctx.lx, p.force,
                                hist)
