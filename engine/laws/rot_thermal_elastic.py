"""RotThermalElastic: elastic repulsion between thermal spheres, with heat conduction (ESyS
RotThermalElasticPrms(name, normalK, diffusivity); its CRotThermElasticInteraction). Needs
particleType="RotThermalSphere".

Constants, fixed when ESyS makes the interaction (at every neighbour rebuild, for every pair of
the Verlet list), with rmin = min(r1, r2):
    k = normalK 2 rmin^2 / (r1 + r2)   (3D),   normalK 2 rmin / (r1 + r2)   (2D)
    h = diffusivity 2 rmin^2 (r1 + r2) (3D),   diffusivity 2 rmin (r1 + r2) (2D)
Force, while d = |x1 - x2| < r1 + r2 (a central force: no torque):
    F_1 = -k (d - r1 - r2) (x1 - x2)/d,  F_2 = -F_1
Heat (only in dembatch's optional heat step, engine/thermal.py: ESyS 2.3.5's binary never
runs it), for every pair of the group, in contact or not:
    Q_1 = 1.5 h (T2 - T1) / d^2,  Q_2 = -Q_1   (added to the particles' heat_trans)
Units: normalK a force per length (per length^2 before the radius factor), diffusivity as the
heat step's T rate over length^3; lengths as the positions.
History per pair: the constants k and h, for the field savers ESyS's m_force (F_2, the force on
particle 2, of the last step in contact: zero while apart) and m_cpos (the contact point
x2 + r2/(r1 + r2) (x1 - x2) of the last step in contact, 0 0 0 before; kept while apart), and
the flag that the constants are set. Fields (ESyS CRotThermElasticInteraction's table): count
(1 per interaction of the group, touching or not), potential_energy (always 0 in ESyS 2.3.5: it
is 1/2 m_nForce^2 / k and m_nForce is never set), force (F on the particle of larger id);
position m_cpos. No checked fields.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import Context, check_name, check_nonneg, check_positive
from engine.laws.fields import Fields, count_one, stored_position, xyz, zeros
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law
from engine.thermal import ThermalPairGroup, pair_heat_transfer, pair_scale

K, H, FX, CX, MADE = 0, 1, 2, 5, 8
HISTORY = ("k", "diffusivity") + xyz("force") + xyz("cpos") + ("made",)


@njit(cache=True, error_model="numpy")
def rot_thermal_elastic_forces(pos, rad, pi, pj, normal_k, diffusivity, two_d, periodic_x, lx,
                               hist, force):
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        if hist[q, MADE] == 0.0:
            s, sh = pair_scale(rad[i], rad[j], two_d)
            hist[q, K] = s * normal_k
            hist[q, H] = sh * diffusivity
            hist[q, MADE] = 1.0
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        eq = rad[i] + rad[j]
        if d2 < eq * eq:
            d = np.sqrt(d2)
            k = hist[q, K]
            f = d - eq
            fx = dx / d * k * f
            fy = dy / d * k * f
            fz = dz / d * k * f
            a = rad[j] / eq
            hist[q, FX] = fx
            hist[q, FX + 1] = fy
            hist[q, FX + 2] = fz
            hist[q, CX] = pos[j, 0] + a * dx
            hist[q, CX + 1] = pos[j, 1] + a * dy
            hist[q, CX + 2] = pos[j, 2] + a * dz
            add_pair_force(force, i, j, -fx, -fy, -fz)
        else:
            hist[q, FX] = 0.0
            hist[q, FX + 1] = 0.0
            hist[q, FX + 2] = 0.0


FIELDS = Fields(scalar={"count": count_one, "potential_energy": zeros},
                vector={"force": lambda v: v.esys(v.vec("force"))},
                position=stored_position)


class RotThermalElasticGroup(ThermalPairGroup):
    remake = "all"


@law("pair", group=RotThermalElasticGroup, history=HISTORY, count="interactions",
     particle_type="RotThermalSphere", fields=FIELDS)
@dataclass(frozen=True)
class RotThermalElasticPrms:
    """ESyS RotThermalElasticPrms(name, normalK, diffusivity)."""

    name: str
    normalK: float
    diffusivity: float

    def __post_init__(self):
        who = "RotThermalElasticPrms"
        check_name(who, self.name)
        object.__setattr__(self, "normalK", check_positive(who, "normalK", self.normalK))
        object.__setattr__(self, "diffusivity",
                           check_nonneg(who, "diffusivity", self.diffusivity))

    def apply(self, p, pi, pj, hist, ctx: Context, law_dt: float = 0.0) -> None:
        rot_thermal_elastic_forces(p.pos, p.rad, pi, pj, self.normalK, self.diffusivity,
                                   ctx.two_d, ctx.periodic_x, ctx.lx, hist, p.force)

    def heat(self, sim, group) -> None:
        c = sim.ctx
        p = sim.particles
        pair_heat_transfer(p.pos, p.temperature, group.pi, group.pj,
                           np.ascontiguousarray(group.history[:, H]), c.periodic_x, c.lx,
                           p.heat_trans)
