"""NRotBond: a linear elastic bond between two spheres that breaks when stretched too far
(ESyS NRotBondPrms(name, normalK, breakDistance, tag, scaling=True)).

    F_1 = k_eff (d - r0) (x2 - x1)/d  (tension and compression),  r0 = r1 + r2 (not the
          distance at bond creation)
    k_eff = normalK (r1 + r2)/4 in 3D, normalK/(r1 + r2) in 2D when scaling, else normalK
The bond breaks, at the start of a step and with the last step's distance, when
d - r0 > breakDistance * r0 (breakDistance is relative). Potential energy 0.5 |F|^2 / k_eff.
State per bond (from the last force computation, as ESyS keeps it): d, |F|, F on particle 2 and
the point c = x2 + r2/r0 (x1 - x2). Fields (ESyS CBondedInteraction): count, potential_energy,
strain (r0 - d)/r0 (compression positive), breaking_criterion d - breakDistance r0 (ESyS's
m_dist - m_break, as its source and binary have it), force (ESyS's m_force: F on particle 2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import check_bool, check_name, check_positive
from engine.laws.fields import Fields, count_one, stored_position, xyz
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law

K_EFF, BREAK = 0, 1          # constants columns
DIST, FORCE, FX, CX = 0, 1, 2, 5   # state columns (FX..FX+2 the force, CX..CX+2 the point)
STATE = ("dist", "force") + xyz("force") + xyz("cpos")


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
        state[b, FX] = f * dx          # ESyS's m_force, the force on particle 2
        state[b, FX + 1] = f * dy
        state[b, FX + 2] = f * dz
        a = rad[j] / (rad[i] + rad[j])
        state[b, CX] = pos[j, 0] + a * dx
        state[b, CX + 1] = pos[j, 1] + a * dy
        state[b, CX + 2] = pos[j, 2] + a * dz
        add_pair_force(force, i, j, -(f * dx), -(f * dy), -(f * dz))   # pulls i towards j


def _energy(v):
    f = v.vec("force")
    return 0.5 * (f * f).sum(axis=1) / v.const(K_EFF)


FIELDS = Fields(
    scalar={"count": count_one, "potential_energy": _energy,
            "strain": lambda v: (v.rsum() - v.col("dist")) / v.rsum(),
            "breaking_criterion": lambda v: v.col("dist") - v.const(BREAK)},
    vector={"force": lambda v: v.vec("force").copy()},
    position=stored_position)


@law("bond", count="bonds", fields=FIELDS)
@dataclass(frozen=True)
class NRotBondPrms:
    """ESyS NRotBondPrms(name, normalK, breakDistance, tag, scaling=True)."""

    name: str
    normalK: float
    breakDistance: float
    tag: int
    scaling: bool = True

    state_columns = STATE
    state_width = len(STATE)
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
        st = np.zeros((pos1.shape[0], len(STATE)))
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
