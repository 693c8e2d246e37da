"""RotFriction: frictional contact between unbonded rotational spheres, with torques.

ESyS FrictionPrms(name, youngsModulus, poissonsRatio, dynamicMu, staticMu, rigid=False,
meanR_scaling=True) and RotFrictionPrms(name, normalK, dynamicMu, staticMu, shearK, scaling=True,
rigid=False, meanR_scaling=True).

Stiffnesses k = K A / L in 3D when scaled (FrictionPrms always is; RotFrictionPrms when
scaling), with L = r1 + r2 and A = ((r1 + r2)/2)^2 (meanR_scaling) or min(r1, r2)^2; in 2D, or
unscaled, k = K. K is normalK / shearK, or for FrictionPrms pi E / pi G, G = E / (2 (1 + nu)).
So with meanR_scaling, kn = K (r1 + r2)/4.
``rigid`` (Wang's rigid-body-rotation friction) is accepted and, as in ESyS 2.3.5, has no
effect: its master never sends it to the workers (measured, tests/data/esys/
f_rot_friction_rigid is bit for bit the run without it).
While d < r1 + r2, with D = x1 - x2 and contact point c = x2 + r2/(r1 + r2) D:
    F_n = kn (r1 + r2 - d) D/d                                   (on particle 1)
    v_ci = v_i + w_i x (c - x_i);  ds = (v_c2 - v_c1) dt minus its component along D
    F_s = F_s + ks ds
    if |F_s| > staticMu |F_n|: F_s = dynamicMu |F_n| F_s/|F_s| (the contact is slipping)
    Measured on ESyS-Particle 2.3.5 (Debian's build): the slip test always uses staticMu, also
    right after a slip, although its source suggests dynamicMu while slipping; we follow the
    binary (tests/data/esys/f_rot_friction_*: agreement to 1e-10 over 4000 steps with repeated
    slips, against 1e-2 with the source's rule).
    particle 1: force F_n + F_s, torque (c - x1) x F_s;  particle 2: the opposite force,
    torque (c - x2) x (-F_s)
History per pair: F_s (3 values) and the slipping flag; and for the field savers (as ESyS keeps
them in the interaction) F_n on particle 2, the contact point c (kept while apart), the touching
flag and the energy dissipated in the step |F_s . ds| (while slipping). Out of contact all but c
are zero.
Fields (ESyS CRotFrictionInteraction): fields.FRICTION_SCALARS plus slip_distance
(|ds| dt of the current velocities at the stored contact point, while slipping: ESyS's
getAbsSlip, dt twice as in its source); vectors force (F_n + F_s on the particle of smaller id),
normal_force (ESyS's m_normal_force: F_n on the other particle), tangential_force and
frictional_force (both F_s on the particle of smaller id). No checked fields (as ESyS).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import (
    Context,
    check_bool,
    check_name,
    check_nonneg,
    check_poisson,
    check_positive,
)
from engine.laws.fields import (
    FRICTION_HISTORY,
    FRICTION_SCALARS,
    Fields,
    first_contact_history,
    norm,
    stored_position,
    touching_now,
)
from engine.laws.nrot_elastic import store_contact
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law

PI = np.pi


@njit(cache=True, error_model="numpy")
def rot_friction_forces(pos, vel, angvel, rad, pi, pj, kn_coef, ks_coef, scale_mode,
                        mu_dyn, mu_static, periodic_x, lx, dt, hist, force, torque):
    """kn = kn_coef * s with s = 1 (scale_mode 0), r1 + r2 (1) or min(r1, r2)^2 / (r1 + r2)
    (2); likewise ks."""
    wide = hist.shape[1] > KEEP     # the field savers' columns too (PairGroup.enable_fields)
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        rsum = rad[i] + rad[j]
        if d2 >= rsum * rsum:
            hist[q, 0] = 0.0
            hist[q, 1] = 0.0
            hist[q, 2] = 0.0
            hist[q, 3] = 0.0
            if wide:
                for c in (4, 5, 6, 10, 11):   # all but the contact point
                    hist[q, c] = 0.0
            continue
        d = np.sqrt(d2)
        if scale_mode == 1:
            sc = rsum
        elif scale_mode == 2:
            rmin = min(rad[i], rad[j])
            sc = rmin * rmin / rsum
        else:
            sc = 1.0
        kn = kn_coef * sc
        ks = ks_coef * sc
        fn_mag = kn * (rsum - d)
        nx = dx / d
        ny = dy / d
        nz = dz / d
        # lever arms from each centre to the contact point
        a1 = -rad[i] / rsum
        a2 = rad[j] / rsum
        l1x, l1y, l1z = a1 * dx, a1 * dy, a1 * dz
        l2x, l2y, l2z = a2 * dx, a2 * dy, a2 * dz
        v1x = vel[i, 0] + angvel[i, 1] * l1z - angvel[i, 2] * l1y
        v1y = vel[i, 1] + angvel[i, 2] * l1x - angvel[i, 0] * l1z
        v1z = vel[i, 2] + angvel[i, 0] * l1y - angvel[i, 1] * l1x
        v2x = vel[j, 0] + angvel[j, 1] * l2z - angvel[j, 2] * l2y
        v2y = vel[j, 1] + angvel[j, 2] * l2x - angvel[j, 0] * l2z
        v2z = vel[j, 2] + angvel[j, 0] * l2y - angvel[j, 1] * l2x
        sx = (v2x - v1x) * dt
        sy = (v2y - v1y) * dt
        sz = (v2z - v1z) * dt
        sn = sx * nx + sy * ny + sz * nz
        sx -= sn * nx
        sy -= sn * ny
        sz -= sn * nz
        fsx = hist[q, 0] + ks * sx
        fsy = hist[q, 1] + ks * sy
        fsz = hist[q, 2] + ks * sz
        fs_mag = np.sqrt(fsx * fsx + fsy * fsy + fsz * fsz)
        if fs_mag > mu_static * fn_mag:
            c = mu_dyn * fn_mag / fs_mag
            fsx *= c
            fsy *= c
            fsz *= c
            slipping = True
        else:
            slipping = False
        hist[q, 0] = fsx
        hist[q, 1] = fsy
        hist[q, 2] = fsz
        hist[q, 3] = 1.0 if slipping else 0.0
        if wide:
            store_contact(hist, q, 4, -(fn_mag * nx), -(fn_mag * ny), -(fn_mag * nz), pos, j,
                          a2, dx, dy, dz)
            hist[q, 10] = 1.0
            hist[q, 11] = abs(fsx * sx + fsy * sy + fsz * sz) if slipping else 0.0
        add_pair_force(force, i, j, fn_mag * nx + fsx, fn_mag * ny + fsy, fn_mag * nz + fsz)
        torque[i, 0] += l1y * fsz - l1z * fsy
        torque[i, 1] += l1z * fsx - l1x * fsz
        torque[i, 2] += l1x * fsy - l1y * fsx
        torque[j, 0] -= l2y * fsz - l2z * fsy
        torque[j, 1] -= l2z * fsx - l2x * fsz
        torque[j, 2] -= l2x * fsy - l2y * fsx


def _check_flags(who, prms) -> None:
    for flag in ("rigid", "meanR_scaling"):
        object.__setattr__(prms, flag, check_bool(who, flag, getattr(prms, flag)))


def _scaling(scaling: bool, mean_r: bool, ctx: Context) -> tuple[int, float]:
    """(scale_mode of rot_friction_forces, factor on K): see the module docstring."""
    if not scaling or ctx.two_d:
        return 0, 1.0
    return (1, 0.25) if mean_r else (2, 1.0)


#: per-pair history of both frictional laws: the shear spring force and the slipping flag, then
#: what the field savers read (module docstring)
ROT_FRICTION_HISTORY = FRICTION_HISTORY
#: the columns the laws keep without field savers: the shear spring and the slipping flag
KEEP = 4


def _slip_distance(v):
    p, c = v.p, v.vec("cpos")
    d = v.d()
    vp1 = p.vel[v.s1] + np.cross(p.angvel[v.s1], c - p.pos[v.s1])
    vp2 = p.vel[v.s2] + np.cross(p.angvel[v.s2], c - p.pos[v.s2])
    ds = (vp2 - vp1) * v.ctx.dt
    with np.errstate(invalid="ignore", divide="ignore"):
        ds = ds - ((ds * d).sum(axis=1) / (d * d).sum(axis=1))[:, None] * d
    on = (v.col("touching") > 0) & (v.col("slipping") > 0)
    return np.where(on, norm(ds) * v.ctx.dt, 0.0)


ROT_FRICTION_FIELDS = Fields(
    scalar={**FRICTION_SCALARS, "slip_distance": _slip_distance},
    vector={"force": lambda v: v.esys(v.vec("shear_force") - v.vec("normal")),
            "normal_force": lambda v: v.esys(v.vec("normal")),
            "tangential_force": lambda v: v.esys(v.vec("shear_force")),
            "frictional_force": lambda v: v.esys(v.vec("shear_force"))},
    position=stored_position)


def _stiffnesses(prms, v, kn_coef, ks_coef, mode):
    """(k_n, k_s) of the pairs of view v, as rot_friction_forces computes them."""
    if mode == 1:
        sc = v.rsum()
    elif mode == 2:
        r = np.minimum(v.rad1(), v.rad2())
        sc = r * r / v.rsum()
    else:
        sc = np.ones(v.n)
    return kn_coef * sc, ks_coef * sc


@law("pair", history=ROT_FRICTION_HISTORY, keep=KEEP, rotational_only=True,
     count="touching", fields=ROT_FRICTION_FIELDS)
@dataclass(frozen=True)
class FrictionPrms:
    """ESyS FrictionPrms(name, youngsModulus, poissonsRatio, dynamicMu, staticMu)."""

    name: str
    youngsModulus: float
    poissonsRatio: float
    dynamicMu: float
    staticMu: float
    rigid: bool = False
    meanR_scaling: bool = True

    def __post_init__(self):
        who = "FrictionPrms"
        check_name(who, self.name)
        object.__setattr__(self, "youngsModulus",
                           check_positive(who, "youngsModulus", self.youngsModulus))
        object.__setattr__(self, "poissonsRatio",
                           check_poisson(who, "poissonsRatio", self.poissonsRatio))
        object.__setattr__(self, "dynamicMu", check_nonneg(who, "dynamicMu", self.dynamicMu))
        object.__setattr__(self, "staticMu", check_nonneg(who, "staticMu", self.staticMu))
        _check_flags(who, self)

    init_history = staticmethod(first_contact_history(ROT_FRICTION_HISTORY))
    persistent = staticmethod(touching_now)

    @property
    def shear_modulus(self) -> float:
        return self.youngsModulus / (2.0 * (1.0 + self.poissonsRatio))

    def _coefs(self, ctx):
        mode, f = _scaling(True, self.meanR_scaling, ctx)
        return PI * self.youngsModulus * f, PI * self.shear_modulus * f, mode

    def k_n(self, v):
        return _stiffnesses(self, v, *self._coefs(v.ctx))[0]

    def k_s(self, v):
        return _stiffnesses(self, v, *self._coefs(v.ctx))[1]

    def apply(self, p, pi, pj, hist, ctx: Context) -> None:
        kn, ks, mode = self._coefs(ctx)
        rot_friction_forces(p.pos, p.vel, p.angvel, p.rad, pi, pj, kn, ks, mode,
                            self.dynamicMu, self.staticMu, ctx.periodic_x, ctx.lx, ctx.dt, hist,
                            p.force, p.torque)


@law("pair", history=ROT_FRICTION_HISTORY, keep=KEEP, rotational_only=True,
     count="touching", fields=ROT_FRICTION_FIELDS)
@dataclass(frozen=True)
class RotFrictionPrms:
    """ESyS RotFrictionPrms(name, normalK, dynamicMu, staticMu, shearK, scaling=True,
    rigid=False, meanR_scaling=True)."""

    name: str
    normalK: float
    dynamicMu: float
    staticMu: float
    shearK: float
    scaling: bool = True
    rigid: bool = False
    meanR_scaling: bool = True

    def __post_init__(self):
        who = "RotFrictionPrms"
        check_name(who, self.name)
        object.__setattr__(self, "normalK", check_positive(who, "normalK", self.normalK))
        object.__setattr__(self, "shearK", check_nonneg(who, "shearK", self.shearK))
        object.__setattr__(self, "dynamicMu", check_nonneg(who, "dynamicMu", self.dynamicMu))
        object.__setattr__(self, "staticMu", check_nonneg(who, "staticMu", self.staticMu))
        object.__setattr__(self, "scaling", check_bool(who, "scaling", self.scaling))
        _check_flags(who, self)

    init_history = staticmethod(first_contact_history(ROT_FRICTION_HISTORY))
    persistent = staticmethod(touching_now)

    def _coefs(self, ctx):
        mode, f = _scaling(self.scaling, self.meanR_scaling, ctx)
        return self.normalK * f, self.shearK * f, mode

    def k_n(self, v):
        return _stiffnesses(self, v, *self._coefs(v.ctx))[0]

    def k_s(self, v):
        return _stiffnesses(self, v, *self._coefs(v.ctx))[1]

    def apply(self, p, pi, pj, hist, ctx: Context) -> None:
        mode, f = _scaling(self.scaling, self.meanR_scaling, ctx)
        rot_friction_forces(p.pos, p.vel, p.angvel, p.rad, pi, pj, self.normalK * f,
                            self.shearK * f, mode, self.dynamicMu, self.staticMu,
                            ctx.periodic_x, ctx.lx, ctx.dt, hist, p.force, p.torque)
