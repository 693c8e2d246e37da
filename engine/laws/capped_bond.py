"""CappedNRotBond: a linear elastic bond whose relative deformation is capped (ESyS
CappedNRotBondPrms(name, normalK, breakDistance, maxForce, tag); ESyS-Particle 2.3.5's
CCappedBondedInteraction).

    e   = (d - r0)/d, capped at |e| <= maxForce (sign kept), r0 = r1 + r2
    F_1 = normalK e (x2 - x1)   (tension and compression), so |F| <= normalK maxForce d
normalK is a spring constant (force/length), never scaled. Despite its name, ESyS's maxForce
caps the dimensionless deformation (d - r0)/d, not the force: the largest force is
normalK maxForce d (measured with ESyS 2.3.5: its binary does what its source says).
The bond breaks, at the start of a step and with the last step's distance, when
d - r0 > breakDistance * r0 (as NRotBondPrms). Potential energy 0.5 |F|^2 / normalK (ESyS's,
of the capped force).
Works for NRotSpheres and RotSpheres alike (the force is central: no moments).
State per bond as NRotShortBondPrms's (engine/laws/short_bond.py), with c = x2 + r2/r0 (x1 - x2).
Fields (ESyS CCappedBondedInteraction's table): count, potential_energy 0.5 |F|^2 / normalK,
strain (r0 - d)/r0, force (on particle 2); position c. No breaking_criterion, no checked fields.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import check_name, check_positive
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law
from engine.laws.short_bond import STATE, linear_bond_energy, linear_bond_fields, store_bond_state

K, BREAK, CAP = 0, 1, 2      # constants columns
DIST, FORCE = 0, 1           # state columns (short_bond.STATE): last distance, |F|^2, ...


@njit(cache=True, error_model="numpy")
def capped_bond_forces(pos, rad, s1, s2, const, state, periodic_x, lx, force):
    for b in range(s1.shape[0]):
        i = s1[b]
        j = s2[b]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        d = math.sqrt(d2)
        e = (d - (rad[i] + rad[j])) / d
        cap = const[b, CAP]
        if abs(e) > cap:
            e = (e / abs(e)) * cap
        f = const[b, K] * e
        fx, fy, fz = dx * f, dy * f, dz * f          # ESyS: D (k e), D = x1 - x2
        store_bond_state(state, b, d, fx, fy, fz, pos, j, rad[j] / (rad[i] + rad[j]), dx, dy, dz)
        add_pair_force(force, i, j, -fx, -fy, -fz)   # pulls i towards j in tension


FIELDS = linear_bond_fields(lambda v: v.const(K), lambda v: v.rsum())


@law("bond", count="bonds", fields=FIELDS)
@dataclass(frozen=True)
class CappedNRotBondPrms:
    """ESyS CappedNRotBondPrms(name, normalK, breakDistance, maxForce, tag)."""

    name: str
    normalK: float
    breakDistance: float
    maxForce: float
    tag: int

    state_columns = STATE
    state_width = len(STATE)
    esys_type = "CappedBonded"     # ESyS's interaction type (CheckPointer snapshots)

    def __post_init__(self):
        who = "CappedNRotBondPrms"
        check_name(who, self.name)
        for f in ("normalK", "breakDistance", "maxForce"):
            object.__setattr__(self, f, check_positive(who, f, getattr(self, f)))
        if isinstance(self.tag, bool) or not isinstance(self.tag, (int, np.integer)):
            raise ValueError(f"{who}: tag must be an integer, got {self.tag!r}")

    def constants(self, pos1, pos2, rad1, rad2, two_d: bool) -> np.ndarray:
        out = np.empty((pos1.shape[0], 3))
        out[:, K] = self.normalK
        out[:, BREAK] = (rad1 + rad2) * self.breakDistance
        out[:, CAP] = self.maxForce
        return out

    def initial_state(self, pos1, pos2) -> np.ndarray:
        st = np.zeros((pos1.shape[0], len(STATE)))
        d = pos1 - pos2
        st[:, DIST] = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
        return st

    def forces(self, sim, bonds) -> None:
        p, ctx = sim.particles, sim.ctx
        capped_bond_forces(p.pos, p.rad, bonds.s1, bonds.s2, bonds.const, bonds.state,
                           ctx.periodic_x, ctx.lx, p.force)

    def broken(self, bonds) -> np.ndarray:
        return (bonds.state[:, DIST] - bonds.rsum) > bonds.const[:, BREAK]

    def potential_energy(self, bonds) -> float:
        return float(linear_bond_energy(bonds.const, bonds.state))
