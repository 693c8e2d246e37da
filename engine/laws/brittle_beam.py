"""BrittleBeam: a cylindrical elastic beam between two rotational spheres, with Mohr-Coulomb
failure (ESyS BrittleBeamPrms(name, youngsModulus, poissonsRatio, cohesion, tanAngle, tag); the
beam model of Wang et al. 2006 as ESyS-Particle 2.3.5 implements it).

Constants, fixed when the bond is made, with G = E / (2 (1 + nu)) and d0 the centre distance then:
  3D (R = d0/2, L = d0, A = R^2, I = R^4/4, J = R^4/2):
     kr = pi E A / L, ks = pi G A / L, kb = pi E I / L, kt = pi G J / L
     Fn_max = pi (C / tanAngle) A, Fs_max = pi C A, Mb_max = pi (C / tanAngle) I / R,
     Mt_max = pi C J / R
  2D: the same with A = I = J = R = L = 1.
Kinematics in particle 1's body frame (rb = the centre difference x2 - x1 seen from particle 1,
D0 = x2 - x1 when the bond was made, r0 = r1 + r2):
  normal     Fr = kr (|rb| - r0) rb/|rb|
  shear      Fst = ks r0 gamma (rb x (rb x D0))/|..|, gamma = angle(rb, D0); moment -|Fst| axis
  relative rotation q1^-1 q2, seen in a frame whose z axis is rb, is split into a twist psi about
  rb (moment kt psi) and a bending theta about an axis in the plane normal to rb (moment
  kb theta / 2, and a shear force ks r0 theta / 2 with its moment); the shear moments are shared
  between the particles in proportion r1 : r2 of the centre distance.
Failure, tested at the start of each step with the last step's values (Fn signed, positive in
tension): sigma = Fn/Fn_max + Mb/Mb_max, tau = Fs/Fs_max + Mt/Mt_max; the bond breaks when
sigma > 1 or tau > 1 - sigma. Broken bonds are removed; the pair may then meet through an unbonded
group (createExclusion).
Units: E and C are stresses; lengths as the positions.
The force kernel (brittle_beam_forces, ESyS's CRotBondedInteraction with its order of
floating-point operations) is also RotBondPrms's (engine/laws/rot_bond.py).
State per bond (last force computation): Fn (signed), |Fs|, |Mt|, |Mb|, the force F on particle 1
and the point c = x2 + r2/r0 (x1 - x2). Fields (ESyS CRotBondedInteraction): count,
potential_energy (the sum of) e_pot_normal 0.5 Fn^2/kr, e_pot_shear 0.5 Fs^2/ks, e_pot_twist
0.5 Mt^2/kt, e_pot_bend 0.5 Mb^2/kb; breaking_criterion Fn/Fn_max + Fs/Fs_max + Mt/Mt_max +
Mb/Mb_max (ESyS's getCriterion, not the failure rule above); vectors force F,
normal_force (F . u) u and tangential_force F - (F . u) u, u the current unit x1 - x2.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import check_name, check_positive
from engine.laws.fields import Fields, count_one, norm, stored_position, xyz
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law
from engine.quaternion import matTvec, matvec, qmul, to_matrix

HALF_SQRT_2 = 0.5 * math.sqrt(2.0)

# columns of the per-bond constants and state arrays
KR, KS, KB, KT, MAX_N, MAX_S, MAX_T, MAX_B = range(8)
N_FORCE, SH_FORCE, T_MOMENT, B_MOMENT, FX, CX = 0, 1, 2, 3, 4, 7
STATE = ("n_force", "sh_force", "t_moment", "b_moment") + xyz("force") + xyz("cpos")


@njit(cache=True, error_model="numpy")
def _signed_angle(s, c):
    """ESyS calc_angle: acos(c) with the sign of s (0 when |c| >= 1 or s == 0)."""
    if s == 0.0 or c >= 1.0 or c <= -1.0:
        return 0.0
    a = math.acos(c)
    return a if s > 0.0 else -a


@njit(cache=True, error_model="numpy")
def brittle_beam_forces(pos, quat, rad, s1, s2, const, d0, state, periodic_x, lx, force,
                        torque):
    """ESyS CRotBondedInteraction::calcForces, with its order of floating-point operations."""
    for b in range(s1.shape[0]):
        i = s1[b]
        j = s2[b]
        m1 = to_matrix(quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3])
        px, py, pz, p2 = separation(pos, j, i, periodic_x, lx)
        p_norm = math.sqrt(p2)
        rbx, rby, rbz = matvec(m1, px, py, pz)
        rb_norm = math.sqrt(rbx * rbx + rby * rby + rbz * rbz)
        r0 = rad[i] + rad[j]
        kr = const[b, KR]
        ks = const[b, KS]
        kb = const[b, KB]
        kt = const[b, KT]
        # normal force: kr ((|rb| - r0) rb / |rb|)
        c = rb_norm - r0
        frx = kr * (c * rbx / rb_norm)
        fry = kr * (c * rby / rb_norm)
        frz = kr * (c * rbz / rb_norm)
        # shear from the turn of the bond direction
        dx, dy, dz = d0[b, 0], d0[b, 1], d0[b, 2]
        gcos = (rbx * dx + rby * dy + rbz * dz) / (rb_norm * math.sqrt(dx * dx + dy * dy
                                                                       + dz * dz))
        gamma = math.acos(gcos) if -1.0 < gcos < 1.0 else 0.0
        ax = rby * dz - rbz * dy  # rb x D0
        ay = rbz * dx - rbx * dz
        az = rbx * dy - rby * dx
        bx = rby * az - rbz * ay  # rb x (rb x D0)
        by = rbz * ax - rbx * az
        bz = rbx * ay - rby * ax
        b_norm = math.sqrt(bx * bx + by * by + bz * bz)
        fstx = fsty = fstz = 0.0
        if b_norm != 0.0:
            c = ks * r0 * gamma
            fstx, fsty, fstz = c * bx / b_norm, c * by / b_norm, c * bz / b_norm
        mstx = msty = mstz = 0.0
        a_norm = math.sqrt(ax * ax + ay * ay + az * az)
        if a_norm != 0.0:
            c = -math.sqrt(fstx * fstx + fsty * fsty + fstz * fstz)
            mstx, msty, mstz = c * ax / a_norm, c * ay / a_norm, c * az / a_norm
        # the frame whose z axis is rb (quaternion qm)
        q0 = HALF_SQRT_2 * math.sqrt((rb_norm + rbz) / rb_norm)
        q1 = -HALF_SQRT_2 * math.sqrt((rb_norm - rbz) / rb_norm)
        q2 = -q1
        xy2 = rbx * rbx + rby * rby
        if xy2 != 0.0:
            den = math.sqrt(xy2)
            q1 = q1 * rby / den
            q2 = q2 * rbx / den
        mat = to_matrix(q0, q1, q2, 0.0)
        # relative rotation r = qm^-1 (q1^-1 q2) qm
        a0, a1, a2, a3 = qmul(quat[i, 0], -quat[i, 1], -quat[i, 2], -quat[i, 3],
                              quat[j, 0], quat[j, 1], quat[j, 2], quat[j, 3])
        a0, a1, a2, a3 = qmul(q0, -q1, -q2, -0.0, a0, a1, a2, a3)
        rw, rx, ry, rz = qmul(a0, a1, a2, a3, q0, q1, q2, 0.0)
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
            temp1 = temp0 - temp2
            theta = math.acos(temp1) if -1.0 < temp1 < 1.0 else 0.0
            if temp0 == 0.0:
                den = math.sqrt(temp2)
                c_phi = ry / den
                s_phi = -rx / den
            else:
                den = math.sqrt(temp0 * temp2)
                c_phi = (rx * rz + rw * ry) / den
                s_phi = (ry * rz - rw * rx) / den
            mbx, mby, mbz = matTvec(mat, -0.5 * kb * theta * s_phi, 0.5 * kb * theta * c_phi, 0.0)
            fsrx, fsry, fsrz = matTvec(mat, -0.5 * ks * c_phi * theta * r0,
                                       -0.5 * ks * s_phi * theta * r0, 0.0)
            msrx, msry, msrz = matTvec(mat, 0.5 * ks * s_phi * theta * r0,
                                       -0.5 * ks * c_phi * theta * r0, 0.0)
        e1 = rad[i] / r0
        e2 = rad[j] / r0
        fx, fy, fz = matTvec(m1, frx + fstx + fsrx, fry + fsty + fsry, frz + fstz + fsrz)
        t1x, t1y, t1z = matTvec(m1, mbx + mtx + msrx * e1 * p_norm + mstx * e1 * p_norm,
                                mby + mty + msry * e1 * p_norm + msty * e1 * p_norm,
                                mbz + mtz + msrz * e1 * p_norm + mstz * e1 * p_norm)
        t2x, t2y, t2z = matTvec(m1, msrx * e2 * p_norm + mstx * e2 * p_norm - mbx - mtx,
                                msry * e2 * p_norm + msty * e2 * p_norm - mby - mty,
                                msrz * e2 * p_norm + mstz * e2 * p_norm - mbz - mtz)
        sx, sy, sz = fstx + fsrx, fsty + fsry, fstz + fsrz
        state[b, SH_FORCE] = math.sqrt(sx * sx + sy * sy + sz * sz)
        state[b, T_MOMENT] = math.sqrt(mtx * mtx + mty * mty + mtz * mtz)
        state[b, B_MOMENT] = math.sqrt(mbx * mbx + mby * mby + mbz * mbz)
        fr = math.sqrt(frx * frx + fry * fry + frz * frz)
        state[b, N_FORCE] = -fr if p_norm < r0 else fr
        state[b, FX] = fx
        state[b, FX + 1] = fy
        state[b, FX + 2] = fz
        a = rad[j] / r0
        state[b, CX] = pos[j, 0] - a * px
        state[b, CX + 1] = pos[j, 1] - a * py
        state[b, CX + 2] = pos[j, 2] - a * pz
        add_pair_force(force, i, j, fx, fy, fz)
        torque[i, 0] += t1x
        torque[i, 1] += t1y
        torque[i, 2] += t1z
        torque[j, 0] += t2x
        torque[j, 1] += t2y
        torque[j, 2] += t2z


@njit(cache=True, error_model="numpy")
def brittle_beam_broken(const, state, truncated, beta1, beta2):
    n = state.shape[0]
    out = np.zeros(n, np.bool_)
    for b in range(n):
        tau = state[b, SH_FORCE] / const[b, MAX_S] + beta2 * state[b, T_MOMENT] / const[b, MAX_T]
        sigma = state[b, N_FORCE] / const[b, MAX_N] + beta1 * state[b, B_MOMENT] / const[b, MAX_B]
        out[b] = sigma > truncated or tau > 1.0 - sigma
    return out


@njit(cache=True, error_model="numpy")
def brittle_beam_energy(const, state):
    e = 0.0
    for b in range(state.shape[0]):
        e += 0.5 * state[b, N_FORCE] ** 2 / const[b, KR]
        e += 0.5 * state[b, SH_FORCE] ** 2 / const[b, KS]
        e += 0.5 * state[b, T_MOMENT] ** 2 / const[b, KT]
        e += 0.5 * state[b, B_MOMENT] ** 2 / const[b, KB]
    return e


@njit(cache=True, error_model="numpy")
def bond_energies(const, state, rows, part):
    """Per bond of ``rows``: 0.5 x^2 / k of energy part ``part`` (0..3: normal Fn with kr,
    shear Fs with ks, twist Mt with kt, bend Mb with kb; 0 where k == 0), or for part -1 the
    sum ((normal + shear) + twist) + bend, ESyS's order."""
    out = np.empty(rows.shape[0])
    for q in range(rows.shape[0]):
        b = rows[q]
        total = 0.0
        for m in range(4):
            if part >= 0 and m != part:
                continue
            c = (N_FORCE, SH_FORCE, T_MOMENT, B_MOMENT)[m]
            k = (KR, KS, KT, KB)[m]
            kk = const[b, k]
            x = state[b, c]
            e = 0.5 * (x * x) / kk if kk != 0.0 else 0.0
            total = e if (m == 0 or part >= 0) else total + e
        out[q] = total
    return out


def _part(m):
    return lambda v: bond_energies(v.group.const, v.group.state, v.rows, m)


_E_PARTS = {"e_pot_normal": _part(0), "e_pot_shear": _part(1), "e_pot_twist": _part(2),
            "e_pot_bend": _part(3)}
_energy = _part(-1)


def _criterion(v):
    return (((v.col("n_force") / v.const(MAX_N) + v.col("sh_force") / v.const(MAX_S))
             + v.col("t_moment") / v.const(MAX_T)) + v.col("b_moment") / v.const(MAX_B))


def _normal_force(v):
    d = v.d()
    u = d / norm(d)[:, None]
    return (v.vec("force") * u).sum(axis=1)[:, None] * u


FIELDS = Fields(
    scalar={"count": count_one, "potential_energy": _energy, **_E_PARTS,
            "breaking_criterion": _criterion},
    vector={"force": lambda v: v.vec("force").copy(), "normal_force": _normal_force,
            "tangential_force": lambda v: v.vec("force") - _normal_force(v)},
    position=stored_position)


@law("bond", rotational_only=True, count="bonds", fields=FIELDS)
@dataclass(frozen=True)
class BrittleBeamPrms:
    """ESyS BrittleBeamPrms(name, youngsModulus, poissonsRatio, cohesion, tanAngle, tag)."""

    name: str
    youngsModulus: float
    poissonsRatio: float
    cohesion: float
    tanAngle: float
    tag: int
    meanR_scaling: bool = True
    truncated: float = 1.0
    beta1: float = 1.0
    beta2: float = 1.0

    state_columns = STATE
    state_width = len(STATE)
    esys_type = "RotBonded"        # ESyS's interaction type (CheckPointer snapshots)

    def __post_init__(self):
        who = "BrittleBeamPrms"
        check_name(who, self.name)
        for f in ("youngsModulus", "cohesion", "tanAngle", "truncated"):
            object.__setattr__(self, f, check_positive(who, f, getattr(self, f)))
        nu = self.poissonsRatio
        if isinstance(nu, bool) or not isinstance(nu, (int, float)) or not -1.0 < nu < 0.5:
            raise ValueError(f"{who}: poissonsRatio must be in (-1, 0.5), got {nu!r}")
        object.__setattr__(self, "poissonsRatio", float(nu))
        for f in ("beta1", "beta2"):
            v = getattr(self, f)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or v < 0:
                raise ValueError(f"{who}: {f} must be >= 0, got {v!r}")
        if isinstance(self.tag, bool) or not isinstance(self.tag, (int, np.integer)):
            raise ValueError(f"{who}: tag must be an integer, got {self.tag!r}")

    def constants(self, pos1, pos2, rad1, rad2, two_d: bool) -> np.ndarray:
        """Per-bond constants (kr, ks, kb, kt, Fn_max, Fs_max, Mt_max, Mb_max) for bonds made
        now between particles at pos1 and pos2."""
        e, c = self.youngsModulus, self.cohesion
        g = e / (2.0 * (1.0 + self.poissonsRatio))
        n = pos1.shape[0]
        if two_d:
            area = inertia = polar = r_eff = length = np.ones(n)
        else:
            d = np.sqrt(((pos2 - pos1) ** 2).sum(axis=1))
            r_eff = 0.5 * d if self.meanR_scaling else np.minimum(rad1, rad2)
            length = d
            area = r_eff * r_eff
            polar = 0.5 * r_eff * r_eff * r_eff * r_eff      # ESyS's order of operations
            inertia = 0.5 * polar
        out = np.empty((n, 8))
        out[:, KR] = np.pi * e * area / length
        out[:, KS] = np.pi * g * area / length
        out[:, KB] = np.pi * e * inertia / length
        out[:, KT] = np.pi * g * polar / length
        out[:, MAX_N] = np.pi * c / self.tanAngle * area
        out[:, MAX_S] = np.pi * c * area
        out[:, MAX_B] = np.pi * c / self.tanAngle * inertia / r_eff
        out[:, MAX_T] = np.pi * c * polar / r_eff
        return out

    def forces(self, sim, bonds) -> None:
        p, ctx = sim.particles, sim.ctx
        brittle_beam_forces(p.pos, p.quat, p.rad, bonds.s1, bonds.s2, bonds.const, bonds.d0,
                            bonds.state, ctx.periodic_x, ctx.lx, p.force, p.torque)

    def broken(self, bonds) -> np.ndarray:
        return brittle_beam_broken(bonds.const, bonds.state, self.truncated, self.beta1,
                                   self.beta2)

    def potential_energy(self, bonds) -> float:
        return float(brittle_beam_energy(bonds.const, bonds.state))
