"""RotThermalFriction: frictional contact between thermal spheres, with torques, frictional
heating and heat conduction (ESyS RotThermalFrictionPrms(name, normalK, dynamicMu, staticMu,
shearK, diffusivity); its CRotThermFrictionInteraction). Needs particleType="RotThermalSphere".

Constants, fixed when ESyS makes the interaction (at a neighbour rebuild, for each pair of the
Verlet list not already in contact), with rmin = min(r1, r2):
    kn = normalK s, ks = shearK s, s = 2 rmin^2 / (r1 + r2) (3D), 2 rmin / (r1 + r2) (2D)
    h  = diffusivity 2 rmin^2 (r1 + r2) (3D), diffusivity 2 rmin (r1 + r2) (2D)
While d < r1 + r2, with D = x2 - x1, contact point c = x2 - r2/(r1 + r2) D, w_t the particles'
angvel_t (engine/thermal.py) and dt_law the law's time step:
    F_n = kn (d - r1 - r2) D/d                                  (on particle 1)
    ds  = (w2_t x (c - x2) - w1_t x (c - x1) + dv - (dv.D/d^2) D) dt_law,  dv = v2 - v1
          (only the translational part is projected on the contact plane)
    F_s rotates with the pair: F_s += dt_law ((w_s.D) D/d^2 + D x dv/d^2) x F_s,
          w_s = (w1_t + w2_t)/2
    sticking: if |F_s + ks ds| > staticMu |F_n|: F_s = dynamicMu |F_n| (F_s + ks ds)/|..|,
              slipping; else F_s += ks ds
    slipping: if |F_s + ks ds| > |F_s|: F_s = dynamicMu |F_n| (F_s + ks ds)/|..|;
              else F_s += ks ds and the contact sticks again
    particle 1: force F_n + F_s, torque (c - x1) x F_s; particle 2: the opposite force,
    torque (c - x2) x (-F_s). Out of contact F_s = 0 and the contact is not slipping.
dt_law: ESyS gives this law the time step only through LsmMpi.setTimeStepSize calls made after
the group was created, and 0 otherwise (its createInteractionGroup does not pass it) — then
ds = 0 and there is no shear force at all. Measured on ESyS 2.3.5:
tests/data/esys/n_thermal_friction (set after) and n_thermal_friction_dt0 (set before only).
Heat (only in dembatch's optional heat step, engine/thermal.py: ESyS 2.3.5's binary never
runs it): for every pair of the group 1.5 h (T2 - T1)/d^2 into particle 1's heat_trans (the
opposite into particle 2's); while slipping Q = F_s . ds into heat_frict, r1^3 : r2^3 (2D:
r1^2 : r2^2).
History per pair: F_s, the slipping flag, ds, kn, ks, h, for the field savers ESyS's
m_normal_force (F_n on particle 1), m_cpos (the contact point; x1 + r1/(r1 + r2) (x2 - x1) when
the interaction is made, kept while apart), the touching flag and m_E_diss (|F_s . ds| while
slipping), and the flag that the constants are set.
Fields (ESyS CRotThermFrictionInteraction's table): count (below), sticking, slipping,
force_deficit (always 0), dissipated_energy, potential_energy 1/2 |F_n|^2/kn + 1/2 |F_s|^2/ks;
vectors force F_s - F_n (as 2.3.5 writes it, F_n being the normal force on particle 1) and
normal_force F_n, both for the particle of smaller id and zero while apart; position m_cpos.
No checked fields.
Field "count": every interaction of the group, touching or not (ESyS's thermal friction keeps
AInteraction's Count = 1; measured: its count SUM saver equals the group's Verlet pairs, byte for
byte, over the n_thermal_friction run).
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

FS, SLIP, DS, KN, KS, H, FN, CP, TOUCH, EDISS, MADE = 0, 3, 4, 7, 8, 9, 10, 13, 16, 17, 18
HISTORY = (("shear_force_x", "shear_force_y", "shear_force_z", "slipping", "ds_x", "ds_y",
            "ds_z", "kn", "ks", "diffusivity") + xyz("normal") + xyz("cpos")
           + ("touching", "e_diss", "made"))


@njit(cache=True, error_model="numpy")
def rot_thermal_friction_forces(pos, vel, angvel_t, rad, pi, pj, normal_k, shear_k,
                                diffusivity, mu_dyn, mu_static, two_d, periodic_x, lx, dt,
                                hist, force, torque):
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        # D = x2 - x1 (particle 1 = i)
        dx, dy, dz, d2 = separation(pos, j, i, periodic_x, lx)
        eq = rad[i] + rad[j]
        if hist[q, MADE] == 0.0:
            s, sh = pair_scale(rad[i], rad[j], two_d)
            hist[q, KN] = s * normal_k
            hist[q, KS] = s * shear_k
            hist[q, H] = sh * diffusivity
            hist[q, MADE] = 1.0
            a1 = rad[i] / eq              # ESyS's constructor: m_cpos = x1 + (x2 - x1) r1/r0
            hist[q, CP] = pos[i, 0] + dx * a1
            hist[q, CP + 1] = pos[i, 1] + dy * a1
            hist[q, CP + 2] = pos[i, 2] + dz * a1
        if not d2 < eq * eq:
            for c in (0, 1, 2, SLIP, FN, FN + 1, FN + 2, TOUCH, EDISS):
                hist[q, c] = 0.0
            continue
        kn = hist[q, KN]
        ks = hist[q, KS]
        d = np.sqrt(d2)
        c = kn * (d - eq) / d
        fnx = dx * c
        fny = dy * c
        fnz = dz * c
        # contact point relative to each centre (x2 as the image of x1 + D when periodic)
        if periodic_x:
            x2x = pos[i, 0] + dx
        else:
            x2x = pos[j, 0]
        a = rad[j] / eq
        cx = x2x - a * dx
        cy = pos[j, 1] - a * dy
        cz = pos[j, 2] - a * dz
        l1x, l1y, l1z = cx - (x2x - dx if periodic_x else pos[i, 0]), cy - pos[i, 1], \
            cz - pos[i, 2]
        l2x, l2y, l2z = cx - x2x, cy - pos[j, 1], cz - pos[j, 2]
        w1x, w1y, w1z = angvel_t[i, 0], angvel_t[i, 1], angvel_t[i, 2]
        w2x, w2y, w2z = angvel_t[j, 0], angvel_t[j, 1], angvel_t[j, 2]
        r1x = w1y * l1z - w1z * l1y
        r1y = w1z * l1x - w1x * l1z
        r1z = w1x * l1y - w1y * l1x
        r2x = w2y * l2z - w2z * l2y
        r2y = w2z * l2x - w2x * l2z
        r2z = w2x * l2y - w2y * l2x
        dvx = vel[j, 0] - vel[i, 0]
        dvy = vel[j, 1] - vel[i, 1]
        dvz = vel[j, 2] - vel[i, 2]
        pr = (dvx * dx + dvy * dy + dvz * dz) / d2
        sx = (r2x - r1x + (dvx - pr * dx)) * dt
        sy = (r2y - r1y + (dvy - pr * dy)) * dt
        sz = (r2z - r1z + (dvz - pr * dz)) * dt
        hist[q, DS] = sx
        hist[q, DS + 1] = sy
        hist[q, DS + 2] = sz
        # rotation of the stored shear force with the pair
        d0sq = d * d
        wsx = 0.5 * (w1x + w2x)
        wsy = 0.5 * (w1y + w2y)
        wsz = 0.5 * (w1z + w2z)
        sp = wsx * dx + wsy * dy + wsz * dz
        ox = sp * dx / d0sq + (dy * dvz - dz * dvy) / d0sq
        oy = sp * dy / d0sq + (dz * dvx - dx * dvz) / d0sq
        oz = sp * dz / d0sq + (dx * dvy - dy * dvx) / d0sq
        fx = hist[q, 0]
        fy = hist[q, 1]
        fz = hist[q, 2]
        fx, fy, fz = (fx + dt * (oy * fz - oz * fy), fy + dt * (oz * fx - ox * fz),
                      fz + dt * (ox * fy - oy * fx))
        tx = fx + ks * sx
        ty = fy + ks * sy
        tz = fz + ks * sz
        t_norm = np.sqrt(tx * tx + ty * ty + tz * tz)
        fn_norm = np.sqrt(fnx * fnx + fny * fny + fnz * fnz)
        if hist[q, SLIP] == 0.0:
            limit = fn_norm * mu_static
        else:
            limit = np.sqrt(fx * fx + fy * fy + fz * fz)
        if t_norm > limit:
            m = mu_dyn * fn_norm
            fx = m * tx / t_norm
            fy = m * ty / t_norm
            fz = m * tz / t_norm
            hist[q, SLIP] = 1.0
            hist[q, EDISS] = abs(fx * sx + fy * sy + fz * sz)
        else:
            fx = tx
            fy = ty
            fz = tz
            hist[q, SLIP] = 0.0
            hist[q, EDISS] = 0.0
        hist[q, 0] = fx
        hist[q, 1] = fy
        hist[q, 2] = fz
        hist[q, FN] = fnx
        hist[q, FN + 1] = fny
        hist[q, FN + 2] = fnz
        hist[q, CP] = cx
        hist[q, CP + 1] = cy
        hist[q, CP + 2] = cz
        hist[q, TOUCH] = 1.0
        add_pair_force(force, i, j, fnx, fny, fnz)
        add_pair_force(force, i, j, fx, fy, fz)
        torque[i, 0] += l1y * fz - l1z * fy
        torque[i, 1] += l1z * fx - l1x * fz
        torque[i, 2] += l1x * fy - l1y * fx
        torque[j, 0] += l2y * (-fz) - l2z * (-fy)
        torque[j, 1] += l2z * (-fx) - l2x * (-fz)
        torque[j, 2] += l2x * (-fy) - l2y * (-fx)


@njit(cache=True, error_model="numpy")
def friction_heat(rad, pi, pj, hist, two_d, heat_frict):
    """While slipping: Q = F_s . ds, shared r1^3 : r2^3 (2D r1^2 : r2^2)."""
    for q in range(pi.shape[0]):
        if hist[q, SLIP] == 0.0:
            continue
        i = pi[q]
        j = pj[q]
        qf = (hist[q, 0] * hist[q, DS] + hist[q, 1] * hist[q, DS + 1]
              + hist[q, 2] * hist[q, DS + 2])
        r1 = rad[i]
        r2 = rad[j]
        if two_d:
            ratio = r1 * r1 / (r1 * r1 + r2 * r2)
        else:
            ratio = r1 * r1 * r1 / (r1 * r1 * r1 + r2 * r2 * r2)
        heat_frict[i] += qf * ratio
        heat_frict[j] += qf * (1.0 - ratio)


def _touching(v):
    return v.col("touching") > 0


def _energy(v):
    fn, fs = v.vec("normal"), v.vec("shear_force")
    with np.errstate(invalid="ignore", divide="ignore"):
        return (((0.5 * fn) * fn).sum(axis=1) / v.col("kn")
                + ((0.5 * fs) * fs).sum(axis=1) / v.col("ks"))


FIELDS = Fields(
    scalar={"count": count_one,
            "sticking": lambda v: (_touching(v) & (v.col("slipping") == 0)).astype(float),
            "slipping": lambda v: (v.col("slipping") > 0).astype(float),
            "force_deficit": zeros,
            "dissipated_energy": lambda v: v.col("e_diss").copy(),
            "potential_energy": _energy},
    vector={"force": lambda v: v.esys(v.vec("shear_force") - v.vec("normal")),
            "normal_force": lambda v: v.esys(v.vec("normal"))},
    position=stored_position)


class RotThermalFrictionGroup(ThermalPairGroup):
    remake = "separated"


@law("pair", group=RotThermalFrictionGroup, history=HISTORY,
     count="interactions", particle_type="RotThermalSphere", fields=FIELDS)
@dataclass(frozen=True)
class RotThermalFrictionPrms:
    """ESyS RotThermalFrictionPrms(name, normalK, dynamicMu, staticMu, shearK, diffusivity)."""

    name: str
    normalK: float
    dynamicMu: float
    staticMu: float
    shearK: float
    diffusivity: float

    def __post_init__(self):
        who = "RotThermalFrictionPrms"
        check_name(who, self.name)
        object.__setattr__(self, "normalK", check_positive(who, "normalK", self.normalK))
        for f in ("dynamicMu", "staticMu", "shearK", "diffusivity"):
            object.__setattr__(self, f, check_nonneg(who, f, getattr(self, f)))

    def apply(self, p, pi, pj, hist, ctx: Context, law_dt: float = 0.0) -> None:
        rot_thermal_friction_forces(p.pos, p.vel, p.angvel_t, p.rad, pi, pj, self.normalK,
                                    self.shearK, self.diffusivity, self.dynamicMu,
                                    self.staticMu, ctx.two_d, ctx.periodic_x, ctx.lx, law_dt,
                                    hist, p.force, p.torque)

    def heat(self, sim, group) -> None:
        c = sim.ctx
        p = sim.particles
        friction_heat(p.rad, group.pi, group.pj, group.history, c.two_d, p.heat_frict)
        pair_heat_transfer(p.pos, p.temperature, group.pi, group.pj,
                           np.ascontiguousarray(group.history[:, H]), c.periodic_x, c.lx,
                           p.heat_trans)
