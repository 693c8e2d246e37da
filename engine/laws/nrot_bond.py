"""NRotBond: a linear elastic bond between two spheres that breaks when stretched too far
(ESyS NRotBondPrms(name, normalK, breakDistance, tag, scaling=True)).

    F_1 = k_eff (d - r0) (x2 - x1)/d  (tension and compression),  r0 = r1 + r2 (not the
          distance at bond creation)
    k_eff = normalK (r1 + r2)/4 in 3D, normalK/(r1 + r2) in 2D when scaling, else normalK
The bond breaks, at the start of a step and with the last step's distance, when
d - r0 > breakDistance * r0 (breakDistance is relative). Potential energy 0.5 |F|^2 / k_eff.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import check_bool, check_name, check_positive
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law

K_EFF, BREAK = 0, 1          # constants columns
DIST, FORCE = 0, 1           # state columns


@njit(cache=True, error_model="numpy")
def nrot_bond_forces(pos, rad, s1, s2, const, state, periodic_x, lx, force):
    for b in range(s1.shape[0]):
        i = s1[b]
        j = s2[b]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        d = math.sqrt(d2)
        f = const[b, K_EFF] * (d - (rad[i] + rad[j])) / d
        state[b, DIST] = d
        state[b, FORCE] = abs(f) * d
        add_pair_force(force, i, j, -(f * dx), -(f * dy), -(f * dz))   # pulls i towards j


@law("bond", count="bonds")
@dataclass(frozen=True)
class NRotBondPrms:
    """ESyS NRotBondPrms(name, normalK, breakDistance, tag, scaling=True)."""

    name: str
    normalK: float
    breakDistance: float
    tag: int
    scaling: bool = True

    state_width = 2
    esys_type = "Bonded"           # ESyS's interaction type (CheckPointer snapshots)

    def __post_init__(self):
        who = "NRotBondPrms"
        check_name(who, self.name)
        object.__setattr__(self, "normalK", check_positive(who, "normalK", self.normalK))
        object.__setattr__(self, "breakDistance",
                           check_positive(who, "breakDistance", self.breakDistance))
        object.__setattr__(self, "scaling", check_bool(who, "scaling", self.scaling))
        if isinstance(self.tag, bool) or not isinstance(self.tag, (int, np.integer)):
            raise ValueError(f"{who}: tag must be an integer, got {self.tag!r}")

    def constants(self, pos1, pos2, rad1, rad2, two_d: bool) -> np.ndarray:
        r0 = rad1 + rad2
        out = np.empty((r0.shape[0], 2))
        if not self.scaling:
            out[:, K_EFF] = self.normalK
        elif two_d:
            out[:, K_EFF] = self.normalK / r0
        else:
            out[:, K_EFF] = self.normalK * r0 * 0.25
        out[:, BREAK] = self.breakDistance * r0
        return out

    def initial_state(self, pos1, pos2) -> np.ndarray:
        st = np.zeros((pos1.shape[0], 2))
        st[:, DIST] = np.sqrt(((pos1 - pos2) ** 2).sum(axis=1))
        return st

    def forces(self, sim, bonds) -> None:
        p, ctx = sim.particles, sim.ctx
        nrot_bond_forces(p.pos, p.rad, bonds.s1, bonds.s2, bonds.const, bonds.state,
                         ctx.periodic_x, ctx.lx, p.force)

    def broken(self, bonds) -> np.ndarray:
        r0 = bonds.rsum
        return (bonds.state[:, DIST] - r0) > bonds.const[:, BREAK]

    def potential_energy(self, bonds) -> float:
        if not bonds.n:
            return 0.0
        return float((0.5 * bonds.state[:, FORCE] ** 2 / bonds.const[:, K_EFF]).sum())
