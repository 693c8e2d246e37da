"""HertzMindlinVisco: Hertz normal force and a one-step Mindlin shear force, both with viscous
damping set by a coefficient of restitution, the shear force capped by Coulomb friction
(ESyS HertzMindlinViscoPrms).

While d < r1 + r2, with D = x1 - x2, d = |D|, n = D/d, dn = r1 + r2 - d, R = 1 / (1/r1 + 1/r2),
M = 1 / (1/m1 + 1/m2), v = v2 - v1, v_n = (v . n) n, v_t = v - v_n, L = ln(restitution),
b = L / sqrt(L^2 + PI^2):
    F_n = 4/3 E sqrt(R) dn^(3/2) n                                        (elastic, on particle 1)
    F_d = 2 sqrt(5/3) b sqrt(M E) R^(1/4) dn^(1/4) v_n                    (normal damping)
    ds  = (v2 - v1) dt minus its component along n  (centre velocities only)
    F_s = 8/3 E / (2 (1 + nu)) sqrt(R dn) ds
          - sqrt(80/3) b sqrt(M E / (2 (1 + nu))) R^(1/4) dn^(1/4) v_t    (tangential damping)
    if |F_s| > dynamicMu |F_n|: F_s = dynamicMu |F_n| F_s / |F_s|         (slipping)
    particle 1: (F_n - F_d) + F_s, particle 2: -((F_n - F_d) + F_s); no torque
The shear force is not accumulated: ESyS 2.3.5 recomputes it from this step's displacement alone
(its source assigns, not adds, the increment), so the law keeps no history. PI is ESyS's literal
3.1415926: the binary (Debian's 2.3.5) follows it (agreement 6e-17 of the scale; with math.pi
2.5e-7), and applies no torque: spinning RotSpheres keep their spins (both measured:
tests/data/esys/j_hertz_mindlin_visco, and in 2D j_hertz_mindlin_visco_2d). Out of contact
there is no force. dt is the time step size (ESyS passes it to the group when it is created).
Parameters (ESyS names): youngsModulus E (force / length^2); poissonsRatio nu (-1 < nu < 0.5);
dynamicMu, friction coefficient (dimensionless); restitution, coefficient of restitution
(0 < e <= 1; 1: no damping). Masses are the particles' masses.
History (for the field savers only; the force reads none of it): fields.FRICTION_HISTORY, as
ESyS's CHertzMindlinViscoInteraction keeps them: F_s, slipping, the elastic F_n on particle 1
(no damping in it), the contact point, touching, and while slipping the energy
mu |F_n . (v2 - v1) dt|. ESyS recreates the interactions at each neighbour rebuild
(ParallelInteractionStorage_NE), its constructor setting the contact point. Fields: those of
HertzMindlinPrms (fields.hertz_friction_fields: potential_energy 0.5 |F_n|^2 / E, force
F_s - F_n as 2.3.5 writes it, ...), but muF_n and max_fric_stress (from the current positions
and velocities) subtract the normal damping, computed with the overlap of the last force
computation (ESyS's m_dn, kept in a history column: kept while apart, as ESyS).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import (
    Context,
    check_finite,
    check_name,
    check_nonneg,
    check_poisson,
    check_positive,
)
from engine.laws.fields import first_contact_history, hertz_friction_fields, hertz_overlap_now
from engine.laws.hertzian_visco_elastic_friction import (
    HISTORY,
    RebuiltPairGroup,
    store_hertz_contact,
)
from engine.laws.pairwise import add_pair_force, coulomb_limit, separation
from engine.laws.registry import law

PI = 3.1415926  # ESyS's literal in this law's damping coefficient
#: per-pair history: fields.FRICTION_HISTORY and ESyS's m_dn (the overlap of the last step in
#: contact: kept while apart)
VISCO_HISTORY = HISTORY + ("dn",)
DN = len(HISTORY)


@njit(cache=True, error_model="numpy")
def hertz_mindlin_visco_forces(pos, vel, rad, mass, pi, pj, e_mod, nu, mu, ln_e, root,
                               periodic_x, lx, dt, hist, force):
    # ln_e = ln(restitution), root = sqrt(ln_e^2 + PI^2); the products in ESyS's order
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
        hist[q, DN] = dn
        nrm = np.sqrt(dx * dx + dy * dy + dz * dz)
        nx, ny, nz = dx / nrm, dy / nrm, dz / nrm
        fn = 4.0 / 3.0 * e_mod * np.sqrt(r_eff) * dn ** 1.5
        fnx, fny, fnz = nx * fn, ny * fn, nz * fn
        m_eff = 1.0 / (1.0 / mass[i] + 1.0 / mass[j])
        vx = vel[j, 0] - vel[i, 0]
        vy = vel[j, 1] - vel[i, 1]
        vz = vel[j, 2] - vel[i, 2]
        vn = vx * nx + vy * ny + vz * nz
        vnx, vny, vnz = vn * nx, vn * ny, vn * nz
        cn = (2.0 * np.sqrt(5.0 / 3.0) * ln_e / root * np.sqrt(m_eff * e_mod) * r_eff ** 0.25
              * dn ** 0.25)
        add_pair_force(force, i, j, fnx - cn * vnx, fny - cn * vny, fnz - cn * vnz)
        # shear: this step's tangential displacement of the centres, and tangential damping
        sx = vel[j, 0] * dt - vel[i, 0] * dt
        sy = vel[j, 1] * dt - vel[i, 1] * dt
        sz = vel[j, 2] * dt - vel[i, 2] * dt
        sn = sx * nx + sy * ny + sz * nz
        sx -= sn * nx
        sy -= sn * ny
        sz -= sn * nz
        kt = 2.0 / 3.0 * 8.0 * e_mod / 2.0 / (1.0 + nu) * np.sqrt(r_eff) * np.sqrt(dn)
        ct = (np.sqrt(80.0 / 3.0) * ln_e / root * np.sqrt(m_eff * e_mod / 2.0 / (1.0 + nu))
              * r_eff ** 0.25 * dn ** 0.25)
        fsx = kt * sx - ct * (vx - vnx)
        fsy = kt * sy - ct * (vy - vny)
        fsz = kt * sz - ct * (vz - vnz)
        limit = mu * np.sqrt(fnx * fnx + fny * fny + fnz * fnz)
        fsx, fsy, fsz = coulomb_limit(hist, q, fsx, fsy, fsz, limit)
        add_pair_force(force, i, j, fsx, fsy, fsz)
        store_hertz_contact(hist, q, fnx, fny, fnz, True, pos, vel, i, j, rad[j] / rsum, dx, dy,
                            dz, mu, dt)


def _normal_now(v):
    """ESyS's getAbsMuFN: |F_n - F_d| from the current positions and velocities, the damping
    F_d with the overlap of the last force computation (m_dn), as 2.3.5 has it."""
    dn, r_eff, dist, d = hertz_overlap_now(v)
    e_mod = v.prms.youngsModulus
    with np.errstate(invalid="ignore", divide="ignore"):
        n = d / dist[:, None]
        fn = n * (4.0 / 3.0 * e_mod * np.sqrt(r_eff) * dn ** 1.5)[:, None]
        m1, m2 = v.p.mass[v.s1], v.p.mass[v.s2]
        m_eff = 1.0 / (1.0 / m1 + 1.0 / m2)
        rel = v.p.vel[v.s2] - v.p.vel[v.s1]
        vn = (rel * n).sum(axis=1)[:, None] * n
        ln_e = math.log(v.prms.restitution)
        cn = (2.0 * np.sqrt(5.0 / 3.0) * ln_e / np.sqrt(ln_e ** 2 + PI ** 2)
              * np.sqrt(m_eff * e_mod) * r_eff ** 0.25 * v.col("dn") ** 0.25)
        f = fn - cn[:, None] * vn
        return np.sqrt((f * f).sum(axis=1))


@law("pair", group=RebuiltPairGroup, history=VISCO_HISTORY, count="touching",
     fields=hertz_friction_fields(_normal_now, lambda prms: prms.youngsModulus))
@dataclass(frozen=True)
class HertzMindlinViscoPrms:
    """ESyS HertzMindlinViscoPrms(name, youngsModulus, poissonsRatio, dynamicMu, restitution);
    see the module docstring."""

    name: str
    youngsModulus: float
    poissonsRatio: float
    dynamicMu: float
    restitution: float

    init_history = staticmethod(first_contact_history(VISCO_HISTORY))

    def __post_init__(self):
        who = "HertzMindlinViscoPrms"
        check_name(who, self.name)
        object.__setattr__(self, "youngsModulus",
                           check_positive(who, "youngsModulus", self.youngsModulus))
        object.__setattr__(self, "poissonsRatio",
                           check_poisson(who, "poissonsRatio", self.poissonsRatio))
        object.__setattr__(self, "dynamicMu", check_nonneg(who, "dynamicMu", self.dynamicMu))
        e = check_finite(who, "restitution", self.restitution)
        if not 0.0 < e <= 1.0:
            raise ValueError(f"{who}: restitution must be in (0, 1], got {self.restitution!r}")
        object.__setattr__(self, "restitution", e)

    def apply(self, p, pi, pj, hist, ctx: Context) -> None:
        ln_e = math.log(self.restitution)
        root = math.sqrt(ln_e ** 2 + PI ** 2)
        hertz_mindlin_visco_forces(p.pos, p.vel, p.rad, p.mass, pi, pj, self.youngsModulus,
                                   self.poissonsRatio, self.dynamicMu, ln_e, root,
                                   ctx.periodic_x, ctx.lx, ctx.dt, hist, p.force)
