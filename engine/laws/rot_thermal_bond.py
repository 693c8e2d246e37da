"""RotThermalBond: an elastic-brittle beam between two thermal spheres, with heat conduction
(ESyS RotThermalBondPrms(name, normalK, shearK, torsionK, bendingK, normalBrkForce,
shearBrkForce, torsionBrkForce, bendingBrkForce, diffusivity, tag); its
CRotThermBondedInteraction, the beam of Wang et al. in its older form). Needs
particleType="RotThermalSphere"; bonds are the connections of ``tag``.

Constants, fixed when the bond is made, with rmin = min(r1, r2), s = 2 rmin^2 / (r1 + r2) and
c = 1 in 3D, s = 2 rmin / (r1 + r2) and c = rmin^2 in 2D:
    kr = s normalK, ks = s shearK, kt = s torsionK, kb = c s bendingK
    3D: Fn_max = rmin^2 normalBrkForce, Fs_max = rmin^2 shearBrkForce, Mt_max = rmin^2
        torsionBrkForce, Mb_max = rmin^2 bendingBrkForce
    2D: rmin times each, and rmin^3 bendingBrkForce for Mb_max
    h = diffusivity 2 rmin^2 (r1 + r2) (3D), diffusivity 2 rmin (r1 + r2) (2D)
Kinematics in particle 1's body frame: rb = R(q1) (x2 - x1), r0 = x2_init - x1_init (the
particles' initial positions, so the rest length is their initial distance, not r1 + r2):
    normal   Fr = kr (|rb| - |r0|) rb/|rb|
    shear    Fst = ks |r0| gamma (rb x (rb x r0))/|..|, gamma = angle(rb, r0); moment
             Mst = -|Fst| |rb| (rb x r0)/|..|
    the relative rotation q1^-1 q2, seen in the frame whose z axis is rb, is split into a
    twist psi (moment kt psi about rb) and a bending theta about an axis phi in the normal
    plane: moment kb theta / 2, shear force ks theta r2 and its moment ks theta r2 |rb|
    particle 1: force R^T (Fr + Fst + Fs), torque R^T (Mb + Mt + (Ms + Mst) r1/(r1 + r2));
    particle 2: the opposite force, torque R^T ((Ms + Mst) r2/(r1 + r2) - Mb - Mt)
Failure, tested at the start of each step with the last step's values (Fn = |Fr|, negative
when d < r1 + r2):
    Fn/Fn_max + (Fs/Fs_max)^2 + Mt/Mt_max + Mb/Mb_max > 1   (Fs = |Fst + Fs|)
Heat (only in dembatch's optional heat step, engine/thermal.py: ESyS 2.3.5's binary never runs
it): 1.5 h (T2 - T1)/d^2 into particle 1's heat_trans, the opposite into particle 2's.
Units: the stiffnesses as forces per length (moments per radian), break values as forces and
moments; lengths as the positions. Measured on ESyS 2.3.5: tests/data/esys/o_thermal_bond*.
State per bond (the last force computation's, as ESyS keeps them): Fn, Fs, Mt, Mb, the force on
particle 1 (ESyS's m_force) and the point c = x2 + r2/(r1 + r2) (x1 - x2) (m_cpos; 0 0 0
before the first step). Fields (ESyS CRotThermBondedInteraction's table): count,
potential_energy (the sum of the next four), e_pot_normal Fn^2/(2 kr), e_pot_shear Fs^2/(2 ks),
e_pot_twist Mt^2/(2 kt), e_pot_bend Mb^2/(2 kb) (each 0 where its stiffness is 0),
breaking_criterion Fn/Fn_max + Fs/Fs_max + Mt/Mt_max + Mb/Mb_max (ESyS's getCriterion: the
shear term is NOT squared there, unlike the failure test above), force (on particle 1);
position c. No checked fields.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.bonds import BondGroup
from engine.laws.base import check_name, check_nonneg, check_positive
from engine.laws.brittle_beam import _signed_angle
from engine.laws.fields import Fields, count_one, stored_position, xyz
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law
from engine.neighbours import min_image
from engine.quaternion import matTvec, matvec, qmul, to_matrix
from engine.thermal import check_thermal_particles, pair_heat_transfer

KR, KS, KB, KT, MAX_N, MAX_S, MAX_T, MAX_B, H = range(9)
N_FORCE, SH_FORCE, T_MOMENT, B_MOMENT, FX, CX = 0, 1, 2, 3, 4, 7
STATE = ("n_force", "sh_force", "t_moment", "b_moment") + xyz("force") + xyz("cpos")


@njit(cache=True, error_model="numpy")
def rot_thermal_bond_forces(pos, pos0, quat, rad, s1, s2, const, state, periodic_x, lx, force,
                            torque):
    for b in range(s1.shape[0]):
        i = s1[b]
        j = s2[b]
        m1 = to_matrix(quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3])
        px, py, pz, _ = separation(pos, j, i, periodic_x, lx)
        rbx, rby, rbz = matvec(m1, px, py, pz)
        rb_norm = math.sqrt(rbx * rbx + rby * rby + rbz * rbz)
        # the initial bond vector, as the image the pair sees across a periodic boundary (ESyS:
        # a ghost's initial position is shifted with its position)
        ox = min_image(pos0[j, 0] - pos0[i, 0], periodic_x, lx)
        oy = pos0[j, 1] - pos0[i, 1]
        oz = pos0[j, 2] - pos0[i, 2]
        o_norm = math.sqrt(ox * ox + oy * oy + oz * oz)
        kr = const[b, KR]
        ks = const[b, KS]
        kb = const[b, KB]
        kt = const[b, KT]
        # normal force
        dr = rb_norm - o_norm
        frx = kr * (dr * rbx / rb_norm)
        fry = kr * (dr * rby / rb_norm)
        frz = kr * (dr * rbz / rb_norm)
        # shear from the change of the bond direction
        gcos = (rbx * ox + rby * oy + rbz * oz) / (rb_norm * o_norm)
        gamma = math.acos(gcos) if -1.0 < gcos < 1.0 else 0.0
        ax = rby * oz - rbz * oy  # rb x r0
        ay = rbz * ox - rbx * oz
        az = rbx * oy - rby * ox
        bx = rby * az - rbz * ay  # rb x (rb x r0)
        by = rbz * ax - rbx * az
        bz = rbx * ay - rby * ax
        b_norm = math.sqrt(bx * bx + by * by + bz * bz)
        fstx = fsty = fstz = 0.0
        if b_norm != 0.0:
            c = ks * o_norm * gamma
            fstx, fsty, fstz = c * bx / b_norm, c * by / b_norm, c * bz / b_norm
        mstx = msty = mstz = 0.0
        a_norm = math.sqrt(ax * ax + ay * ay + az * az)
        if a_norm != 0.0:
            c = -math.sqrt(fstx * fstx + fsty * fsty + fstz * fstz) * rb_norm
            mstx, msty, mstz = c * ax / a_norm, c * ay / a_norm, c * az / a_norm
        # the frame whose z axis is rb: the quaternion (m0, m1, m2, 0) of norm sqrt(2)
        q0 = math.sqrt((rb_norm + rbz) / rb_norm)
        q1 = 0.0
        q2 = 0.0
        xy2 = rbx * rbx + rby * rby
        if xy2 != 0.0:
            den = math.sqrt(xy2)
            sq = math.sqrt((rb_norm - rbz) / rb_norm)
            q1 = -sq * rby / den
            q2 = sq * rbx / den
        mq = to_matrix(q0, q1, q2, 0.0)
        mat = (0.5 * mq[0], 0.5 * mq[1], 0.5 * mq[2], 0.5 * mq[3], 0.5 * mq[4], 0.5 * mq[5],
               0.5 * mq[6], 0.5 * mq[7], 0.5 * mq[8])
        # relative rotation q1^-1 q2, its vector part turned into that frame
        pw, pxx, pyy, pzz = qmul(quat[i, 0], -quat[i, 1], -quat[i, 2], -quat[i, 3],
                                 quat[j, 0], quat[j, 1], quat[j, 2], quat[j, 3])
        t1 = (pxx * (q0 * q0 + q1 * q1 - q2 * q2) + 2.0 * q1 * q2 * pyy
              - 2.0 * q0 * q2 * pzz)
        t2 = (pyy * (q0 * q0 - q1 * q1 + q2 * q2) + 2.0 * q1 * q2 * pxx
              + 2.0 * q0 * q1 * pzz)
        t3 = (pzz * (q0 * q0 - q1 * q1 - q2 * q2) + 2.0 * q0 * q2 * pxx
              - 2.0 * q0 * q1 * pyy)
        rw = pw
        rx = t1 * 0.5
        ry = t2 * 0.5
        rz = t3 * 0.5
        temp0 = rw * rw + rz * rz
        psi = 0.0
        if temp0 != 0.0:
            st = math.sqrt(temp0)
            psi = 2.0 * _signed_angle(rz / st, rw / st)
        mtx, mty, mtz = matTvec(mat, 0.0, 0.0, kt * psi)
        temp2 = rx * rx + ry * ry
        mbx = mby = mbz = 0.0
        fsrx = fsry = fsrz = 0.0
        msrx = msry = msrz = 0.0
        if temp2 != 0.0:
            temp1 = rw * rw + rz * rz - rx * rx - ry * ry
            theta = math.acos(temp1) if -1.0 < temp1 < 1.0 else 0.0
            if temp0 == 0.0:
                den = math.sqrt(temp2)
                c_phi = ry / den
                s_phi = -rx / den
            else:
                den = math.sqrt(temp0 * temp2)
                c_phi = (rx * rz + rw * ry) / den
                s_phi = (ry * rz - rw * rx) / den
            mbx, mby, mbz = matTvec(mat, -0.5 * kb * theta * s_phi, 0.5 * kb * theta * c_phi,
                                    0.0)
            r2 = rad[j]
            fsrx, fsry, fsrz = matTvec(mat, -ks * c_phi * theta * r2, -ks * s_phi * theta * r2,
                                       0.0)
            msrx, msry, msrz = matTvec(mat, ks * s_phi * theta * r2 * rb_norm,
                                       -ks * c_phi * theta * r2 * rb_norm, 0.0)
        rs = rad[i] + rad[j]
        e1 = rad[i] / rs
        e2 = rad[j] / rs
        fx, fy, fz = matTvec(m1, frx + fstx + fsrx, fry + fsty + fsry, frz + fstz + fsrz)
        t1x, t1y, t1z = matTvec(m1, mbx + mtx + msrx * e1 + mstx * e1,
                                mby + mty + msry * e1 + msty * e1,
                                mbz + mtz + msrz * e1 + mstz * e1)
        t2x, t2y, t2z = matTvec(m1, msrx * e2 + mstx * e2 - mbx - mtx,
                                msry * e2 + msty * e2 - mby - mty,
                                msrz * e2 + mstz * e2 - mbz - mtz)
        sx, sy, sz = fstx + fsrx, fsty + fsry, fstz + fsrz
        state[b, SH_FORCE] = math.sqrt(sx * sx + sy * sy + sz * sz)
        state[b, T_MOMENT] = math.sqrt(mtx * mtx + mty * mty + mtz * mtz)
        state[b, B_MOMENT] = math.sqrt(mbx * mbx + mby * mby + mbz * mbz)
        fr = math.sqrt(frx * frx + fry * fry + frz * frz)
        dist = math.sqrt(px * px + py * py + pz * pz)
        state[b, N_FORCE] = -fr if dist < rs else fr
        state[b, FX] = fx
        state[b, FX + 1] = fy
        state[b, FX + 2] = fz
        state[b, CX] = pos[j, 0] + e2 * -px
        state[b, CX + 1] = pos[j, 1] + e2 * -py
        state[b, CX + 2] = pos[j, 2] + e2 * -pz
        add_pair_force(force, i, j, fx, fy, fz)
        torque[i, 0] += t1x
        torque[i, 1] += t1y
        torque[i, 2] += t1z
        torque[j, 0] += t2x
        torque[j, 1] += t2y
        torque[j, 2] += t2z


@njit(cache=True, error_model="numpy")
def rot_thermal_bond_broken(const, state):
    n = state.shape[0]
    out = np.zeros(n, np.bool_)
    for b in range(n):
        crit = (state[b, N_FORCE] / const[b, MAX_N]
                + state[b, SH_FORCE] * state[b, SH_FORCE] / (const[b, MAX_S] * const[b, MAX_S])
                + state[b, T_MOMENT] / const[b, MAX_T] + state[b, B_MOMENT] / const[b, MAX_B])
        out[b] = crit > 1.0
    return out


@njit(cache=True, error_model="numpy")
def rot_thermal_bond_energy(const, state):
    e = 0.0
    for b in range(state.shape[0]):
        for k, s in ((KR, N_FORCE), (KS, SH_FORCE), (KT, T_MOMENT), (KB, B_MOMENT)):
            if const[b, k] != 0.0:
                e += 0.5 * state[b, s] * state[b, s] / const[b, k]
    return e


def _part(k, col):
    def energy(v):
        kk = v.const(k)
        f = v.col(col)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(kk != 0.0, 0.5 * (f * f) / kk, 0.0)
    return energy


_PARTS = {"e_pot_normal": _part(KR, "n_force"), "e_pot_shear": _part(KS, "sh_force"),
          "e_pot_twist": _part(KT, "t_moment"), "e_pot_bend": _part(KB, "b_moment")}


def _criterion(v):
    return (v.col("n_force") / v.const(MAX_N) + v.col("sh_force") / v.const(MAX_S)
            + v.col("t_moment") / v.const(MAX_T) + v.col("b_moment") / v.const(MAX_B))


FIELDS = Fields(
    scalar={"count": count_one,
            "potential_energy": lambda v: (_PARTS["e_pot_normal"](v) + _PARTS["e_pot_shear"](v)
                                           + _PARTS["e_pot_twist"](v) + _PARTS["e_pot_bend"](v)),
            **_PARTS, "breaking_criterion": _criterion},
    vector={"force": lambda v: v.vec("force").copy()},
    position=stored_position)


class RotThermalBondGroup(BondGroup):
    """A BondGroup of thermal spheres that also conducts heat in the heat step."""

    def __init__(self, prms, sim, id1=None, id2=None):
        check_thermal_particles(sim, "RotThermalBondPrms")
        super().__init__(prms, sim, id1, id2)

    def heat(self, sim) -> None:
        if self.n:
            c = sim.ctx
            p = sim.particles
            pair_heat_transfer(p.pos, p.temperature, self.s1, self.s2,
                               np.ascontiguousarray(self.const[:, H]), c.periodic_x, c.lx,
                               p.heat_trans)


@law("bond", group=RotThermalBondGroup, count="bonds",
     particle_type="RotThermalSphere", fields=FIELDS)
@dataclass(frozen=True)
class RotThermalBondPrms:
    """ESyS RotThermalBondPrms(name, normalK, shearK, torsionK, bendingK, normalBrkForce,
    shearBrkForce, torsionBrkForce, bendingBrkForce, diffusivity, tag)."""

    name: str
    normalK: float
    shearK: float
    torsionK: float
    bendingK: float
    normalBrkForce: float
    shearBrkForce: float
    torsionBrkForce: float
    bendingBrkForce: float
    diffusivity: float
    tag: int

    state_columns = STATE
    state_width = len(STATE)
    esys_type = "RotThermBonded"   # ESyS's interaction type (CheckPointer snapshots)

    def __post_init__(self):
        who = "RotThermalBondPrms"
        check_name(who, self.name)
        for f in ("normalK", "shearK", "torsionK", "bendingK", "diffusivity"):
            object.__setattr__(self, f, check_nonneg(who, f, getattr(self, f)))
        for f in ("normalBrkForce", "shearBrkForce", "torsionBrkForce", "bendingBrkForce"):
            object.__setattr__(self, f, check_positive(who, f, getattr(self, f)))
        if isinstance(self.tag, bool) or not isinstance(self.tag, (int, np.integer)):
            raise ValueError(f"{who}: tag must be an integer, got {self.tag!r}")

    def constants(self, pos1, pos2, rad1, rad2, two_d: bool) -> np.ndarray:
        """Per-bond constants (kr, ks, kb, kt, Fn_max, Fs_max, Mt_max, Mb_max, h)."""
        rmin = np.where(rad1 <= rad2, rad1, rad2)
        rs = rad1 + rad2
        out = np.empty((rad1.shape[0], 9))
        if two_d:
            s = 2.0 * rmin / rs
            km = rmin * rmin
            sh = 2.0 * rmin * rs
            brk = rmin
            brk_b = km * rmin
        else:
            s = 2.0 * rmin * rmin / rs
            km = np.ones_like(rmin)
            sh = 2.0 * rmin * rmin * rs
            brk = brk_b = rmin * rmin
        out[:, KR] = s * self.normalK
        out[:, KS] = s * self.shearK
        out[:, KB] = km * s * self.bendingK
        out[:, KT] = s * self.torsionK
        out[:, MAX_N] = brk * self.normalBrkForce
        out[:, MAX_S] = brk * self.shearBrkForce
        out[:, MAX_T] = brk * self.torsionBrkForce
        out[:, MAX_B] = brk_b * self.bendingBrkForce
        out[:, H] = sh * self.diffusivity
        return out

    def forces(self, sim, bonds) -> None:
        p, ctx = sim.particles, sim.ctx
        rot_thermal_bond_forces(p.pos, p.pos0, p.quat, p.rad, bonds.s1, bonds.s2, bonds.const,
                                bonds.state, ctx.periodic_x, ctx.lx, p.force, p.torque)

    def broken(self, bonds) -> np.ndarray:
        return rot_thermal_bond_broken(bonds.const, bonds.state)

    def potential_energy(self, bonds) -> float:
        return float(rot_thermal_bond_energy(bonds.const, bonds.state))
