"""NRotFriction: elastic repulsion plus a Coulomb-limited shear spring (ESyS NRotFrictionPrms).

While d < r1 + r2 (n = (x1 - x2)/d, f = (r1 + r2)/2 in 3D and 1 in 2D when scaling, else 1):
    F_n = normalK f (r1 + r2 - d) n                          (on particle 1)
    ds  = (v2 - v1) dt, minus its component along n
    F_s = F_s + shearK f ds;  if |F_s| > dynamicMu |F_n|: F_s = F_s dynamicMu |F_n| / |F_s|
    particle 1 gets F_n + F_s, particle 2 gets -(F_n + F_s)
Out of contact the shear spring F_s is reset to zero. History: F_s (3 values per pair), and for
the field savers (as ESyS keeps them in the interaction): F_n on particle 2, the touching and
slipping flags, the energy dissipated in the step |F_s . ds| (while slipping), and the contact
point c = x2 + r2/(r1 + r2) (x1 - x2) (kept while apart). Out of contact all but c are zero.
Units: normalK, shearK force / length; dynamicMu dimensionless. ``scaling`` defaults to False.
Fields (ESyS CFrictionInteraction, fields.FRICTION_SCALARS and FRICTION_CHECKED; vectors: force
(F_s + F_n on the particle of smaller id), normal_force (ESyS's m_normal_force: F_n on the
other particle)); mu_eff_xy / mu_eff_xz (which print debugging lines in ESyS) are not provided.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import Context, check_bool, check_name, check_nonneg, check_positive
from engine.laws.fields import (
    FRICTION_CHECKED,
    FRICTION_SCALARS,
    Fields,
    first_contact_history,
    stored_position,
    touching_now,
    xyz,
)
from engine.laws.nrot_elastic import store_contact
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law

#: per-pair history: the shear spring, then what the field savers read (module docstring)
HISTORY = xyz("shear_force") + xyz("normal") + xyz("cpos") + ("touching", "slipping", "e_diss")
#: the columns the law itself reads (the shear spring); the rest only while fields are saved
KEEP = 3


@njit(cache=True, error_model="numpy")
def friction_scale(rsum: float, scaling: bool, two_d: bool) -> float:
    if scaling and not two_d:
        return 0.5 * rsum
    return 1.0


@njit(cache=True, error_model="numpy")
def nrot_friction_forces(pos, vel, rad, pi, pj, kn, ks, mu, scaling, two_d, periodic_x, lx,
                         dt, shear, force):
    wide = shear.shape[1] > KEEP       # the field savers' columns too (PairGroup.enable_fields)
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        rsum = rad[i] + rad[j]
        if d2 >= rsum * rsum:
            shear[q, 0] = 0.0
            shear[q, 1] = 0.0
            shear[q, 2] = 0.0
            if wide:
                for c in (3, 4, 5, 9, 10, 11):   # all but the contact point
                    shear[q, c] = 0.0
            continue
        d = np.sqrt(d2)
        s = friction_scale(rsum, scaling, two_d)
        fn_mag = kn * s * (rsum - d)
        nx = dx / d
        ny = dy / d
        nz = dz / d
        # tangential relative displacement of this step
        sx = (vel[j, 0] - vel[i, 0]) * dt
        sy = (vel[j, 1] - vel[i, 1]) * dt
        sz = (vel[j, 2] - vel[i, 2]) * dt
        sn = sx * nx + sy * ny + sz * nz
        sx -= sn * nx
        sy -= sn * ny
        sz -= sn * nz
        fsx = shear[q, 0] + ks * s * sx
        fsy = shear[q, 1] + ks * s * sy
        fsz = shear[q, 2] + ks * s * sz
        fs_mag = np.sqrt(fsx * fsx + fsy * fsy + fsz * fsz)
        limit = mu * abs(fn_mag)
        slipping = fs_mag > limit
        if slipping:
            c = limit / fs_mag
            fsx *= c
            fsy *= c
            fsz *= c
        shear[q, 0] = fsx
        shear[q, 1] = fsy
        shear[q, 2] = fsz
        if wide:
            store_contact(shear, q, 3, -(fn_mag * nx), -(fn_mag * ny), -(fn_mag * nz), pos, j,
                          rad[j] / rsum, dx, dy, dz)
            shear[q, 9] = 1.0
            shear[q, 10] = 1.0 if slipping else 0.0
            shear[q, 11] = abs(fsx * sx + fsy * sy + fsz * sz) if slipping else 0.0
        add_pair_force(force, i, j, fn_mag * nx + fsx, fn_mag * ny + fsy, fn_mag * nz + fsz)


def _stiffness(v):
    """k_n of the pairs of view v (ESyS's m_k)."""
    prms = v.prms
    if prms.scaling and not v.ctx.two_d:
        return prms.normalK * 0.5 * v.rsum()
    return np.full(v.n, prms.normalK)


def _shear_stiffness(v):
    return _stiffness(v) * (v.prms.shearK / v.prms.normalK)


FIELDS = Fields(scalar=FRICTION_SCALARS, checked=FRICTION_CHECKED,
                vector={"force": lambda v: v.esys(v.vec("shear_force") - v.vec("normal")),
                        "normal_force": lambda v: v.esys(v.vec("normal"))},
                position=stored_position)


@law("pair", history=HISTORY, count="touching", fields=FIELDS, keep=KEEP)
@dataclass(frozen=True)
class NRotFrictionPrms:
    """ESyS NRotFrictionPrms(name, normalK, dynamicMu, shearK, scaling=False)."""

    name: str
    normalK: float
    dynamicMu: float
    shearK: float
    scaling: bool = False

    k_n = staticmethod(_stiffness)
    k_s = staticmethod(_shear_stiffness)
    init_history = staticmethod(first_contact_history(HISTORY))
    persistent = staticmethod(touching_now)

    def __post_init__(self):
        who = "NRotFrictionPrms"
        check_name(who, self.name)
        object.__setattr__(self, "normalK", check_positive(who, "normalK", self.normalK))
        object.__setattr__(self, "shearK", check_nonneg(who, "shearK", self.shearK))
        object.__setattr__(self, "dynamicMu", check_nonneg(who, "dynamicMu", self.dynamicMu))
        object.__setattr__(self, "scaling", check_bool(who, "scaling", self.scaling))

    def apply(self, p, pi, pj, hist, ctx: Context) -> None:
        nrot_friction_forces(p.pos, p.vel, p.rad, pi, pj, self.normalK, self.shearK,
                             self.dynamicMu, self.scaling, ctx.two_d, ctx.periodic_x, ctx.lx,
                             ctx.dt, hist, p.force)
