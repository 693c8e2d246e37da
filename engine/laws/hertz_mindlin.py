"""HertzMindlin: Hertz normal force with a Mindlin-type shear spring limited by Coulomb friction
(ESyS HertzMindlinPrms).

While d < r1 + r2, with D = x1 - x2, d = |D|, n = D/d, dn = r1 + r2 - d, R = 1 / (1/r1 + 1/r2):
    F_n = 4/3 E sqrt(R) dn^(3/2) n                                  (on particle 1; nu unused)
    ds  = (v2 - v1) dt minus its component along n  (centre velocities only)
    F_s = F_s + 8/3 E / (2 (1 + nu)) sqrt(R dn) ds
    if |F_s| > dynamicMu |F_n|: F_s = dynamicMu |F_n| F_s / |F_s|     (slipping)
    particle 1: F_n + F_s, particle 2: -(F_n + F_s); no torque (as ESyS 2.3.5's binary does
    for HertzianViscoElasticFrictionPrms, measured for this law too: tests/data/esys/
    j_hertz_mindlin)
Out of contact F_s is reset to zero, and every pair's F_s at each neighbour-list rebuild
(ESyS's history-free pair storage, see hertzian_visco_elastic_friction.py). dt is the time step
size. History per pair: F_s (3 values) and the slipping flag, then for the field savers
(fields.FRICTION_HISTORY) F_n on particle 1, the contact point, touching, and the energy
dissipated while slipping, mu |F_n . (v2 - v1) dt| (ESyS's m_E_diss). Fields (ESyS
CHertzMindlinInteraction): fields.hertz_friction_fields (count, sticking, slipping,
dissipated_energy, potential_energy 0.5 |F_n|^2 / E; the checked ones; force, normal_force).
Parameters (ESyS names): youngsModulus (force / length^2); poissonsRatio (-1 < nu < 0.5);
dynamicMu, friction coefficient (dimensionless).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import Context, check_name, check_nonneg, check_poisson, check_positive
from engine.laws.fields import first_contact_history, hertz_friction_fields, hertz_overlap_now
from engine.laws.hertzian_visco_elastic_friction import (
    HISTORY,
    RebuiltPairGroup,
    store_hertz_contact,
)
from engine.laws.pairwise import add_pair_force, coulomb_limit, separation
from engine.laws.registry import law


@njit(cache=True, error_model="numpy")
def hertz_mindlin_forces(pos, vel, rad, pi, pj, e_mod, nu, mu, periodic_x, lx, dt, hist,
                         force):
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        rsum = rad[i] + rad[j]
        if d2 >= rsum * rsum:
            for c in (0, 1, 2, 3, 4, 5, 6, 10, 11):     # all but the contact point
                hist[q, c] = 0.0
            continue
        r_eff = 1.0 / (1.0 / rad[i] + 1.0 / rad[j])
        d = np.sqrt(d2)
        dn = rsum - d
        nx, ny, nz = dx / d, dy / d, dz / d
        fn = 4.0 / 3.0 * e_mod * np.sqrt(r_eff) * dn ** 1.5
        sx = vel[j, 0] * dt - vel[i, 0] * dt
        sy = vel[j, 1] * dt - vel[i, 1] * dt
        sz = vel[j, 2] * dt - vel[i, 2] * dt
        sn = sx * nx + sy * ny + sz * nz
        kt = 2.0 / 3.0 * 8.0 * e_mod / 2.0 / (1.0 + nu) * np.sqrt(r_eff) * np.sqrt(dn)
        fsx = hist[q, 0] + kt * (sx - sn * nx)
        fsy = hist[q, 1] + kt * (sy - sn * ny)
        fsz = hist[q, 2] + kt * (sz - sn * nz)
        fsx, fsy, fsz = coulomb_limit(hist, q, fsx, fsy, fsz, mu * fn)
        add_pair_force(force, i, j, fn * nx + fsx, fn * ny + fsy, fn * nz + fsz)
        store_hertz_contact(hist, q, fn * nx, fn * ny, fn * nz, True, pos, vel, i, j,
                            rad[j] / rsum, dx, dy, dz, mu, dt)


def _normal_now(v):
    """|F_n| = 4/3 E sqrt(R) dn^1.5 from the current positions (ESyS's getAbsMuFN)."""
    dn, r_eff, _, _ = hertz_overlap_now(v)
    with np.errstate(invalid="ignore"):
        return np.abs(4.0 / 3.0 * v.prms.youngsModulus * np.sqrt(r_eff) * dn ** 1.5)


@law("pair", group=RebuiltPairGroup, history=HISTORY, count="touching",
     fields=hertz_friction_fields(_normal_now, lambda prms: prms.youngsModulus))
@dataclass(frozen=True)
class HertzMindlinPrms:
    """ESyS HertzMindlinPrms(name, youngsModulus, poissonsRatio, dynamicMu); see the module
    docstring."""

    name: str
    youngsModulus: float
    poissonsRatio: float
    dynamicMu: float

    init_history = staticmethod(first_contact_history(HISTORY))

    def __post_init__(self):
        who = "HertzMindlinPrms"
        check_name(who, self.name)
        object.__setattr__(self, "youngsModulus",
                           check_positive(who, "youngsModulus", self.youngsModulus))
        object.__setattr__(self, "poissonsRatio",
                           check_poisson(who, "poissonsRatio", self.poissonsRatio))
        object.__setattr__(self, "dynamicMu", check_nonneg(who, "dynamicMu", self.dynamicMu))

    def apply(self, p, pi, pj, hist, ctx: Context) -> None:
        hertz_mindlin_forces(p.pos, p.vel, p.rad, pi, pj, self.youngsModulus,
                             self.poissonsRatio, self.dynamicMu, ctx.periodic_x, ctx.lx, ctx.dt,
                             hist, p.force)
