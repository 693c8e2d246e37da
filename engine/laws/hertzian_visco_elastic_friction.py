"""HertzianViscoElasticFriction: the visco-elastic Hertz repulsion of HertzianViscoElasticPrms
plus a Coulomb-limited linear shear spring (ESyS HertzianViscoElasticFrictionPrms).

While d < r1 + r2, with D = x1 - x2, d = |D|, n = D/d, dn = r1 + r2 - d, dn' = -n . (v1 - v2),
R = 1 / (1/r1 + 1/r2):
    F_n = max(2 E sqrt(R) / (3 (1 - nu^2)) (dn^(3/2) + A sqrt(dn) dn'), 0) n   (on particle 1)
    dF  = shearK (v2 - v1) dt, minus its component along D     (centre velocities only: the
          spins do not enter the slip, as in ESyS 2.3.5)
    F_s = F_s + dF;  if |F_s| > dynamicMu |F_n|: F_s = dynamicMu |F_n| F_s / |F_s|  (slipping)
    particle 1: F_n + F_s, particle 2: -(F_n + F_s), and no torque: measured on ESyS 2.3.5
    (Debian's build), the shear force leaves RotSpheres' spins unchanged, although its source
    applies it at the contact point (tests/data/esys/j_hertzian_viscoelastic_friction: spinning
    RotSpheres sliding on each other; with the torque the runs part after 660 steps)
Out of contact F_s is reset to zero, and so is every pair's F_s at each neighbour-list rebuild:
ESyS keeps this law in its history-free pair storage, which recreates all its interactions at
each rebuild (measured: the shear force drops to one increment at the rebuild, in contact).
dt is the time step size when the group is created, as
ESyS's createInteractionGroup takes it. History per pair: F_s (3 values) and the slipping flag,
then for the field savers (fields.FRICTION_HISTORY) F_n on particle 1, the contact point,
touching, and the energy dissipated while slipping, mu |F_n . (v2 - v1) dt|. Fields (ESyS
CHertzianViscoElasticFrictionInteraction): fields.hertz_friction_fields.
Parameters (ESyS names): A, damping constant (time); E, Young's modulus (force / length^2);
nu, Poisson's ratio (-1 < nu < 0.5); dynamicMu, friction coefficient; shearK, shear spring
stiffness (force / length, not scaled by the radii).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import Context, check_name, check_nonneg, check_poisson, check_positive
from engine.laws.fields import (
    FRICTION_HISTORY,
    first_contact_history,
    hertz_friction_fields,
    hertz_overlap_now,
)
from engine.laws.hertzian_visco_elastic import visco_normal_force
from engine.laws.pairwise import add_pair_force, coulomb_limit, separation
from engine.laws.registry import law
from engine.pairs import RebuiltPairGroup  # noqa: F401  (also imported from here)


@njit(cache=True, error_model="numpy")
def hertzian_visco_elastic_friction_forces(pos, vel, rad, pi, pj, coef, a, mu, ks, periodic_x,
                                           lx, dt, hist, force):
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        rsum = rad[i] + rad[j]
        if d2 >= rsum * rsum:
            for c in (0, 1, 2, 3, 4, 5, 6, 10, 11):     # all but the contact point
                hist[q, c] = 0.0
            continue
        d = np.sqrt(d2)
        fn = visco_normal_force(vel, rad, i, j, dx, dy, dz, d, coef, a)
        # shear increment from the relative displacement of the centres in one step
        sx = ks * (vel[j, 0] * dt - vel[i, 0] * dt)
        sy = ks * (vel[j, 1] * dt - vel[i, 1] * dt)
        sz = ks * (vel[j, 2] * dt - vel[i, 2] * dt)
        sn = (sx * dx + sy * dy + sz * dz) / d2
        fsx = hist[q, 0] + (sx - sn * dx)
        fsy = hist[q, 1] + (sy - sn * dy)
        fsz = hist[q, 2] + (sz - sn * dz)
        fsx, fsy, fsz = coulomb_limit(hist, q, fsx, fsy, fsz, mu * fn)
        f = fn / d
        add_pair_force(force, i, j, f * dx + fsx, f * dy + fsy, f * dz + fsz)
        store_hertz_contact(hist, q, f * dx, f * dy, f * dz, fn > 0.0, pos, vel, i, j,
                            rad[j] / rsum, dx, dy, dz, mu, dt)


HISTORY = FRICTION_HISTORY


def _normal_now(v):
    """max(F_n, 0) from the current positions and velocities (ESyS's getAbsMuFN)."""
    prms = v.prms
    dn, r_eff, dist, d = hertz_overlap_now(v)
    rate = -((d / dist[:, None]) * (v.p.vel[v.s1] - v.p.vel[v.s2])).sum(axis=1)
    with np.errstate(invalid="ignore"):
        f = (2.0 * prms.E * np.sqrt(r_eff) / (3.0 * (1.0 - prms.nu * prms.nu))
             * (dn ** 1.5 + prms.A * np.sqrt(dn) * rate))
    return np.maximum(f, 0.0)


@njit(cache=True, error_model="numpy")
def store_hertz_contact(hist, q, fx, fy, fz, pushing, pos, vel, i, j, a, dx, dy, dz, mu, dt):
    """The field-saver columns of FRICTION_HISTORY of a pair in contact (the Hertz friction
    laws): F_n on i (exact zeros when it does not push, as ESyS), the contact point, touching,
    and while slipping the dissipated energy mu |F_n . (v_j - v_i) dt| (ESyS's m_E_diss)."""
    if not pushing:
        fx = 0.0
        fy = 0.0
        fz = 0.0
    hist[q, 4] = fx
    hist[q, 5] = fy
    hist[q, 6] = fz
    hist[q, 7] = pos[j, 0] + a * dx
    hist[q, 8] = pos[j, 1] + a * dy
    hist[q, 9] = pos[j, 2] + a * dz
    hist[q, 10] = 1.0
    hist[q, 11] = 0.0
    if hist[q, 3] > 0.0:
        hist[q, 11] = mu * abs(fx * (vel[j, 0] * dt - vel[i, 0] * dt)
                               + fy * (vel[j, 1] * dt - vel[i, 1] * dt)
                               + fz * (vel[j, 2] * dt - vel[i, 2] * dt))


@law("pair", group=RebuiltPairGroup, history=HISTORY, count="touching",
     fields=hertz_friction_fields(_normal_now))
@dataclass(frozen=True)
class HertzianViscoElasticFrictionPrms:
    """ESyS HertzianViscoElasticFrictionPrms(name, A, E, nu, dynamicMu, shearK); see the module
    docstring."""

    name: str
    A: float
    E: float
    nu: float
    dynamicMu: float
    shearK: float

    init_history = staticmethod(first_contact_history(HISTORY))

    def __post_init__(self):
        who = "HertzianViscoElasticFrictionPrms"
        check_name(who, self.name)
        object.__setattr__(self, "A", check_nonneg(who, "A", self.A))
        object.__setattr__(self, "E", check_positive(who, "E", self.E))
        object.__setattr__(self, "nu", check_poisson(who, "nu", self.nu))
        object.__setattr__(self, "dynamicMu", check_nonneg(who, "dynamicMu", self.dynamicMu))
        object.__setattr__(self, "shearK", check_nonneg(who, "shearK", self.shearK))

    def apply(self, p, pi, pj, hist, ctx: Context) -> None:
        coef = 2.0 * self.E / (3.0 * (1.0 - self.nu * self.nu))
        hertzian_visco_elastic_friction_forces(
            p.pos, p.vel, p.rad, pi, pj, coef, self.A, self.dynamicMu, self.shearK,
            ctx.periodic_x, ctx.lx, ctx.dt, hist, p.force)
