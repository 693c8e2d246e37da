"""HertzianViscoElastic: Hertz's repulsion with a visco-elastic (Kuwabara-Kono) term between
unbonded spheres (ESyS HertzianViscoElasticPrms).

While d < r1 + r2, with D = x1 - x2, d = |D|, n = D/d, overlap dn = r1 + r2 - d, its rate
dn' = -n . (v1 - v2) and effective radius R = 1 / (1/r1 + 1/r2):
    f   = 2 E sqrt(R) / (3 (1 - nu^2)) (dn^(3/2) + A sqrt(dn) dn')
    F_1 = max(f, 0) n,   F_2 = -F_1          (a contact never pulls)
(note the prefactor 2/3 here against 1/2 in HertzianElasticPrms: both as ESyS 2.3.5's binary,
tests/data/esys/j_hertzian_viscoelastic). On the centre line, so no torque. Per-pair history
(for the field savers only): F_1 and dn, zero while apart. Fields (ESyS
CHertzianViscoElasticInteraction): count, potential_energy 0.4 |F| dn, force
(fields.hertz_fields).
Parameters (ESyS names): A, damping constant (time); E, Young's modulus (force / length^2);
nu, Poisson's ratio (dimensionless, -1 < nu < 0.5).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import Context, check_name, check_nonneg, check_poisson, check_positive
from engine.laws.fields import HERTZ_HISTORY, hertz_fields, store_hertz
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law


@njit(cache=True, error_model="numpy")
def visco_normal_force(vel, rad, i, j, dx, dy, dz, d, coef, a):
    """Magnitude max(f, 0) of the normal force, coef = 2 E / (3 (1 - nu^2))."""
    rsum = rad[i] + rad[j]
    r_eff = 1.0 / (1.0 / rad[i] + 1.0 / rad[j])
    dn = rsum - d
    rate = -((dx / d) * (vel[i, 0] - vel[j, 0]) + (dy / d) * (vel[i, 1] - vel[j, 1])
             + (dz / d) * (vel[i, 2] - vel[j, 2]))
    f = coef * np.sqrt(r_eff) * (dn ** 1.5 + a * np.sqrt(dn) * rate)
    return max(f, 0.0)


@njit(cache=True, error_model="numpy")
def hertzian_visco_elastic_forces(pos, vel, rad, pi, pj, coef, a, periodic_x, lx, force, hist):
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        rsum = rad[i] + rad[j]
        if d2 < rsum * rsum:
            d = np.sqrt(d2)
            f = visco_normal_force(vel, rad, i, j, dx, dy, dz, d, coef, a) / d
            add_pair_force(force, i, j, f * dx, f * dy, f * dz)
            if f > 0.0:
                store_hertz(hist, q, f * dx, f * dy, f * dz, rsum - d)
            else:       # ESyS sets Vec3(0, 0, 0), no signed zeros
                store_hertz(hist, q, 0.0, 0.0, 0.0, rsum - d)
        else:
            store_hertz(hist, q, 0.0, 0.0, 0.0, 0.0)


@law("pair", history=HERTZ_HISTORY, count="interactions", fields=hertz_fields())
@dataclass(frozen=True)
class HertzianViscoElasticPrms:
    """ESyS HertzianViscoElasticPrms(name, A, E, nu); see the module docstring."""

    name: str
    A: float
    E: float
    nu: float

    def __post_init__(self):
        who = "HertzianViscoElasticPrms"
        check_name(who, self.name)
        object.__setattr__(self, "A", check_nonneg(who, "A", self.A))
        object.__setattr__(self, "E", check_positive(who, "E", self.E))
        object.__setattr__(self, "nu", check_poisson(who, "nu", self.nu))

    def apply(self, p, pi, pj, hist, ctx: Context) -> None:
        coef = 2.0 * self.E / (3.0 * (1.0 - self.nu * self.nu))
        hertzian_visco_elastic_forces(p.pos, p.vel, p.rad, pi, pj, coef, self.A,
                                      ctx.periodic_x, ctx.lx, p.force, hist)
