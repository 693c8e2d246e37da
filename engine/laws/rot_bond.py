"""RotBond: the rotational bond of ESyS-Particle 2.3.5 between two rotational spheres: normal,
shear, torsion and bending springs with a Mohr-Coulomb breaking rule (ESyS
RotBondPrms(name, normalK, shearK, torsionK, bendingK, normalBrkForce, shearBrkForce,
torsionBrkForce, bendingBrkForce, tag, scaling=True, meanR_scaling=True, truncated=1.0)).

ESyS computes it with the same interaction as BrittleBeamPrms (CRotBondedInteraction); what
differs is where the constants come from: here the four stiffnesses and four strengths are given
directly, there they follow from E, nu, cohesion and tanAngle (with factors pi), and here
``scaling=False`` turns the size scaling off (BrittleBeam always scales in 3D).

Constants, fixed when the bond is made (d0 = the centre distance then):
  scaling and 3D: R = d0/2 (meanR_scaling) or min(r1, r2) (meanR_scaling=False), L = d0,
      A = R^2, J = R^4/2, I = J/2;  otherwise (scaling=False, or 2D) A = I = J = R = L = 1
  kr = normalK A/L, ks = shearK A/L, kt = torsionK J/L, kb = bendingK I/L
  Fn_max = normalBrkForce A, Fs_max = shearBrkForce A, Mt_max = torsionBrkForce J/R,
  Mb_max = bendingBrkForce I/R
  So with scaling the K are moduli (stress units) and the BrkForce strengths (stresses); without,
  the K are spring constants (force/length for kr, ks; moment/radian for kt, kb) and the
  BrkForce forces and moments.
Forces and moments: engine/laws/brittle_beam.py (the same kernel): normal kr (|rb| - r0) along
the bond with r0 = r1 + r2 (not d0), shear ks r0 gamma from the turn of the bond direction, twist
kt psi about the bond, bending kb theta / 2 with its shear force ks r0 theta / 2.
Failure, tested at the start of each step with the last step's values (Fn positive in tension):
  sigma = Fn/Fn_max + Mb/Mb_max, tau = Fs/Fs_max + Mt/Mt_max; the bond breaks when
  sigma > truncated or tau > 1 - sigma (ESyS's beta1 = beta2 = 1: its Python API does not set
  them).
Potential energy 0.5 (Fn^2/kr + Fs^2/ks + Mt^2/kt + Mb^2/kb), a term 0 where its k is 0.
Units: lengths as the positions; forces, moments consistent with them.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import check_bool, check_finite, check_name, check_nonneg, check_positive
from engine.laws.brittle_beam import (
    B_MOMENT,
    KB,
    KR,
    KS,
    KT,
    MAX_B,
    MAX_N,
    MAX_S,
    MAX_T,
    N_FORCE,
    SH_FORCE,
    STATE,
    T_MOMENT,
    brittle_beam_broken,
    brittle_beam_forces,
)
from engine.laws.brittle_beam import FIELDS as BRITTLE_BEAM_FIELDS
from engine.laws.registry import law


@njit(cache=True, error_model="numpy")
def rot_bond_energy(const, state):
    e = 0.0
    for b in range(state.shape[0]):
        for k, s in ((KR, N_FORCE), (KS, SH_FORCE), (KT, T_MOMENT), (KB, B_MOMENT)):
            if const[b, k] != 0.0:
                e += 0.5 * state[b, s] * state[b, s] / const[b, k]
    return e


@law("bond", rotational_only=True, count="bonds", fields=BRITTLE_BEAM_FIELDS)
@dataclass(frozen=True)
class RotBondPrms:
    """ESyS RotBondPrms(name, normalK, shearK, torsionK, bendingK, normalBrkForce,
    shearBrkForce, torsionBrkForce, bendingBrkForce, tag, scaling=True, meanR_scaling=True,
    truncated=1.0)."""

    name: str
    normalK: float
    shearK: float
    torsionK: float
    bendingK: float
    normalBrkForce: float
    shearBrkForce: float
    torsionBrkForce: float
    bendingBrkForce: float
    tag: int
    scaling: bool = True
    meanR_scaling: bool = True
    truncated: float = 1.0

    state_columns = STATE          # the BrittleBeam kernel's (the same ESyS class)
    state_width = len(STATE)
    esys_type = "RotBonded"        # ESyS's interaction type (CheckPointer snapshots)

    def __post_init__(self):
        who = "RotBondPrms"
        check_name(who, self.name)
        for f in ("normalK", "shearK", "torsionK", "bendingK"):
            object.__setattr__(self, f, check_nonneg(who, f, getattr(self, f)))
        for f in ("normalBrkForce", "shearBrkForce", "torsionBrkForce", "bendingBrkForce"):
            object.__setattr__(self, f, check_positive(who, f, getattr(self, f)))
        object.__setattr__(self, "truncated", check_finite(who, "truncated", self.truncated))
        for f in ("scaling", "meanR_scaling"):
            object.__setattr__(self, f, check_bool(who, f, getattr(self, f)))
        if isinstance(self.tag, bool) or not isinstance(self.tag, (int, np.integer)):
            raise ValueError(f"{who}: tag must be an integer, got {self.tag!r}")

    def constants(self, pos1, pos2, rad1, rad2, two_d: bool) -> np.ndarray:
        """Per-bond constants (kr, ks, kb, kt, Fn_max, Fs_max, Mt_max, Mb_max; the columns of
        brittle_beam) for bonds made now between particles at pos1 and pos2."""
        n = pos1.shape[0]
        if two_d or not self.scaling:
            area = inertia = polar = r_eff = length = np.ones(n)
        else:
            d = np.sqrt(((pos2 - pos1) ** 2).sum(axis=1))
            r_eff = 0.5 * d if self.meanR_scaling else np.minimum(rad1, rad2)
            length = d
            area = r_eff * r_eff
            polar = 0.5 * r_eff * r_eff * r_eff * r_eff      # ESyS's order of operations
            inertia = 0.5 * polar
        out = np.empty((n, 8))
        out[:, KR] = self.normalK * area / length
        out[:, KS] = self.shearK * area / length
        out[:, KB] = self.bendingK * inertia / length
        out[:, KT] = self.torsionK * polar / length
        out[:, MAX_N] = self.normalBrkForce * area
        out[:, MAX_S] = self.shearBrkForce * area
        out[:, MAX_B] = self.bendingBrkForce * inertia / r_eff
        out[:, MAX_T] = self.torsionBrkForce * polar / r_eff
        return out

    def forces(self, sim, bonds) -> None:
        p, ctx = sim.particles, sim.ctx
        brittle_beam_forces(p.pos, p.quat, p.rad, bonds.s1, bonds.s2, bonds.const, bonds.d0,
                            bonds.state, ctx.periodic_x, ctx.lx, p.force, p.torque)

    def broken(self, bonds) -> np.ndarray:
        return brittle_beam_broken(bonds.const, bonds.state, self.truncated, 1.0, 1.0)

    def potential_energy(self, bonds) -> float:
        return float(rot_bond_energy(bonds.const, bonds.state))
