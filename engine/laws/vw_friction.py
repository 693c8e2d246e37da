"""VWFriction: elastic repulsion plus a shear spring limited by a velocity-weakening Coulomb
friction (ESyS VWFrictionPrms(name, normalK, staticMu, shearK, alpha)), and what ESyS 2.3.5 makes
of it.

The law (ESyS's CVWFriction; here with ``velocity_weakening=True``). While d < r1 + r2, with
n = (x1 - x2)/d and f = (r1 + r2)/2 in 3D, 1 in 2D:
    F_n = normalK f (r1 + r2 - d) n                              (on particle 1)
    ds  = (v2 - v1) dt, minus its component along n              (centre velocities only)
    F_s = F_s + shearK f ds
    v_t = (v2 - v1) minus its component along n
    mu  = staticMu / (1 + 2 alpha |v_t|)
    if |F_s| > mu |F_n|: F_s = F_s mu |F_n| / |F_s|              (slipping)
    particle 1 gets F_n + F_s, particle 2 gets -(F_n + F_s), at the centres (no torque)
Out of contact F_s is reset to zero. History: F_s, and for the field savers what ESyS's
CFrictionInteraction keeps (engine/laws/nrot_friction.py's HISTORY: F_n on particle 2, the
contact point, touching, slipping, the energy |F_s . ds| dissipated while slipping).
Fields: ESyS runs the group as a plain Friction group, so its field table is
CFrictionInteraction's, NRotFrictionPrms's (count, sticking, slipping, force_deficit,
dissipated_energy, potential_energy; the checked f_fric ... v_slip; force, normal_force), with
k_n = normalK (r1 + r2)/2 (3D) and k_s = shearK (r1 + r2)/2; a parallel storage that keeps
only the touching pairs at a rebuild (ParallelInteractionStorage_ED).

What ESyS 2.3.5 does (the default, ``velocity_weakening=False``; measured on Debian's build,
tests/data/esys/j_vw_friction and j_vw_friction_dt_after): its master sends the record as a
plain "Friction" group (NRotFriction with scaling), so alpha is dropped (mu = staticMu), and it
sends the record as constructed, before the time step is put into it: the group's shear
increments use dt = 0, i.e. no shear force at all, until setTimeStepSize is called after the
group exists (that call passes the time step to every group). The group keeps that time step
(``shear_dt``; Simulation.set_dt updates it) and with velocity_weakening=True uses the
simulation's dt instead.
Units: normalK, shearK force / length; staticMu, dimensionless; alpha, time / length (it
multiplies a speed). ESyS's keyword for the friction coefficient is ``staticMu`` (its docstring
says dynamicMu; the constructor takes staticMu). ``velocity_weakening`` is dembatch's, not
ESyS's.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import Context, check_bool, check_name, check_nonneg, check_positive
from engine.laws.fields import first_contact_history, touching_now
from engine.laws.nrot_elastic import store_contact
from engine.laws.nrot_friction import FIELDS, HISTORY
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law
from engine.pairs import PairGroup


@njit(cache=True, error_model="numpy")
def vw_friction_forces(pos, vel, rad, pi, pj, kn, ks, mu0, alpha, two_d, periodic_x, lx, dt,
                       hist, force):
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        rsum = rad[i] + rad[j]
        if d2 >= rsum * rsum:
            for c in (0, 1, 2, 3, 4, 5, 9, 10, 11):   # all but the contact point
                hist[q, c] = 0.0
            continue
        d = np.sqrt(d2)
        f = 1.0 if two_d else 0.5 * rsum
        k = f * kn
        # elastic force on particle 2 (ESyS's m_normal_force), -F on particle 1
        c = k * (d - rsum) / d
        fx, fy, fz = dx * c, dy * c, dz * c
        # this step's displacement, less its part along D (ESyS CFrictionInteraction's order)
        sx = vel[j, 0] * dt - vel[i, 0] * dt
        sy = vel[j, 1] * dt - vel[i, 1] * dt
        sz = vel[j, 2] * dt - vel[i, 2] * dt
        sd = (sx * dx + sy * dy + sz * dz) / (dx * dx + dy * dy + dz * dz)
        sx -= sd * dx
        sy -= sd * dy
        sz -= sd * dz
        kse = f * ks
        fsx = hist[q, 0] + kse * sx
        fsy = hist[q, 1] + kse * sy
        fsz = hist[q, 2] + kse * sz
        mu = mu0
        if alpha != 0.0:
            nx, ny, nz = dx / d, dy / d, dz / d
            vx = vel[j, 0] - vel[i, 0]
            vy = vel[j, 1] - vel[i, 1]
            vz = vel[j, 2] - vel[i, 2]
            vn = vx * nx + vy * ny + vz * nz
            tx, ty, tz = vx - vn * nx, vy - vn * ny, vz - vn * nz
            mu = mu0 / (1.0 + 2.0 * alpha * np.sqrt(tx * tx + ty * ty + tz * tz))
        fs = np.sqrt(fsx * fsx + fsy * fsy + fsz * fsz)
        fn = np.sqrt(fx * fx + fy * fy + fz * fz)
        slipping = fs > fn * mu
        if slipping:
            r = (mu * fn) / fs
            fsx *= r
            fsy *= r
            fsz *= r
        hist[q, 0] = fsx
        hist[q, 1] = fsy
        hist[q, 2] = fsz
        store_contact(hist, q, 3, fx, fy, fz, pos, j, rad[j] / rsum, dx, dy, dz)
        hist[q, 9] = 1.0
        hist[q, 10] = 1.0 if slipping else 0.0
        hist[q, 11] = abs(fsx * sx + fsy * sy + fsz * sz) if slipping else 0.0
        add_pair_force(force, i, j, -fx, -fy, -fz)
        add_pair_force(force, i, j, fsx, fsy, fsz)


def _stiffness(v):
    """k_n of the pairs of view v (ESyS's m_k: normalK (r1 + r2)/2 in 3D, normalK in 2D)."""
    if v.ctx.two_d:
        return np.full(v.n, v.prms.normalK)
    return v.prms.normalK * 0.5 * v.rsum()


def _shear_stiffness(v):
    return _stiffness(v) * (v.prms.shearK / v.prms.normalK)


class VWFrictionGroup(PairGroup):
    """The pair group of VWFrictionPrms: a PairGroup with the time step its shear increments
    use (``shear_dt``: 0 when created, as ESyS 2.3.5; set by Simulation.set_dt through
    ``on_dt_changed``)."""

    def __init__(self, prms, sim):
        super().__init__(prms, sim)
        self.shear_dt = 0.0

    def on_dt_changed(self, dt: float) -> None:
        self.shear_dt = float(dt)

    def apply(self, sim) -> None:
        self.prms.apply(sim.particles, self.pi, self.pj, self.history, sim.ctx, self.shear_dt)


@law("pair", group=VWFrictionGroup, history=HISTORY, count="touching", fields=FIELDS)
@dataclass(frozen=True)
class VWFrictionPrms:
    """ESyS VWFrictionPrms(name, normalK, staticMu, shearK, alpha), plus dembatch's
    velocity_weakening (default False: as ESyS 2.3.5's binary); see the module docstring."""

    name: str
    normalK: float
    staticMu: float
    shearK: float
    alpha: float
    velocity_weakening: bool = False

    k_n = staticmethod(_stiffness)
    k_s = staticmethod(_shear_stiffness)
    init_history = staticmethod(first_contact_history(HISTORY))
    persistent = staticmethod(touching_now)

    def __post_init__(self):
        who = "VWFrictionPrms"
        check_name(who, self.name)
        object.__setattr__(self, "normalK", check_positive(who, "normalK", self.normalK))
        object.__setattr__(self, "staticMu", check_nonneg(who, "staticMu", self.staticMu))
        object.__setattr__(self, "shearK", check_nonneg(who, "shearK", self.shearK))
        object.__setattr__(self, "alpha", check_nonneg(who, "alpha", self.alpha))
        object.__setattr__(self, "velocity_weakening",
                           check_bool(who, "velocity_weakening", self.velocity_weakening))

    def apply(self, p, pi, pj, hist, ctx: Context, shear_dt: float = 0.0) -> None:
        if self.velocity_weakening:
            alpha, dt = self.alpha, ctx.dt
        else:
            alpha, dt = 0.0, shear_dt
        vw_friction_forces(p.pos, p.vel, p.rad, pi, pj, self.normalK, self.shearK,
                           self.staticMu, alpha, ctx.two_d, ctx.periodic_x, ctx.lx, dt, hist,
                           p.force)
