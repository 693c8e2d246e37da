"""NRotShortBond: a linear elastic bond whose rest length is the distance of the two spheres when
the bond is made, so overlapping (or separated) particles can be bonded at rest (ESyS
NRotShortBondPrms(name, normalK, breakDistance, tag); ESyS-Particle 2.3.5's
CShortBondedInteraction).

    F_1 = normalK (d - d0) (x2 - x1)/d  (tension and compression), d0 = the centre distance when
          the bond was made; normalK is a spring constant (force/length): never scaled
The bond breaks, at the start of a step and with the last step's distance, when
d - d0 > breakDistance * d0 (breakDistance is relative to d0, not to r1 + r2).
Potential energy 0.5 |F|^2 / normalK.
Works for NRotSpheres and RotSpheres alike (the force is central: no moments).
State per bond (from the last force computation, as ESyS keeps it): d, |F|^2, F on particle 2
(ESyS's m_force = D k (d - d0)/d, D = x1 - x2) and the point c = x2 + (r2/d0) D. Fields (ESyS
CShortBondedInteraction's table): count, potential_energy 0.5 |F|^2 / normalK, strain
(d0 - d)/d0 (compression positive), force (on particle 2); position c. No breaking_criterion
(ESyS's table has none), no checked fields.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import check_name, check_positive
from engine.laws.fields import Fields, count_one, stored_position, xyz
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law

K, R0, BREAK = 0, 1, 2       # constants columns
DIST, FORCE, FX, CX = 0, 1, 2, 5   # state columns (FX.. the force, CX.. the point)
STATE = ("dist", "force2") + xyz("force") + xyz("cpos")


@njit(cache=True, error_model="numpy")
def short_bond_forces(pos, rad, s1, s2, const, state, periodic_x, lx, force):
    for b in range(s1.shape[0]):
        i = s1[b]
        j = s2[b]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        d = math.sqrt(d2)
        f = const[b, K] * (d - const[b, R0]) / d
        fx, fy, fz = dx * f, dy * f, dz * f          # ESyS: D (k (d - r0) / d), D = x1 - x2
        store_bond_state(state, b, d, fx, fy, fz, pos, j, rad[j] / const[b, R0], dx, dy, dz)
        add_pair_force(force, i, j, -fx, -fy, -fz)   # pulls i towards j in tension


@njit(cache=True, error_model="numpy")
def store_bond_state(state, b, d, fx, fy, fz, pos, j, a, dx, dy, dz):
    """A linear bond's state row (STATE): d, |F|^2, F (on particle 2), c = x_j + a D."""
    state[b, DIST] = d
    state[b, FORCE] = fx * fx + fy * fy + fz * fz
    state[b, FX] = fx
    state[b, FX + 1] = fy
    state[b, FX + 2] = fz
    state[b, CX] = pos[j, 0] + a * dx
    state[b, CX + 1] = pos[j, 1] + a * dy
    state[b, CX + 2] = pos[j, 2] + a * dz


def linear_bond_fields(k, r0) -> Fields:
    """ESyS CBondedInteraction's count, potential_energy, strain and force, as the short and
    capped bonds' tables have them; ``k(v)`` and ``r0(v)`` the bonds' stiffness and rest
    length."""
    def energy(v):
        f = v.vec("force")
        return ((0.5 * f) * f).sum(axis=1) / k(v)
    return Fields(scalar={"count": count_one, "potential_energy": energy,
                          "strain": lambda v: (r0(v) - v.col("dist")) / r0(v)},
                  vector={"force": lambda v: v.vec("force").copy()},
                  position=stored_position)


FIELDS = linear_bond_fields(lambda v: v.const(K), lambda v: v.const(R0))


@njit(cache=True, error_model="numpy")
def linear_bond_energy(const, state):
    """0.5 |F|^2 / k over the bonds (state[:, 1] holds |F|^2, const[:, 0] k)."""
    e = 0.0
    for b in range(state.shape[0]):
        e += 0.5 * state[b, FORCE] / const[b, K]
    return e


@law("bond", count="bonds", fields=FIELDS)
@dataclass(frozen=True)
class NRotShortBondPrms:
    """ESyS NRotShortBondPrms(name, normalK, breakDistance, tag)."""

    name: str
    normalK: float
    breakDistance: float
    tag: int

    state_columns = STATE
    state_width = len(STATE)
    esys_type = "ShortBonded"      # ESyS's interaction type (CheckPointer snapshots)

    def __post_init__(self):
        who = "NRotShortBondPrms"
        check_name(who, self.name)
        object.__setattr__(self, "normalK", check_positive(who, "normalK", self.normalK))
        object.__setattr__(self, "breakDistance",
                           check_positive(who, "breakDistance", self.breakDistance))
        if isinstance(self.tag, bool) or not isinstance(self.tag, (int, np.integer)):
            raise ValueError(f"{who}: tag must be an integer, got {self.tag!r}")

    def constants(self, pos1, pos2, rad1, rad2, two_d: bool) -> np.ndarray:
        d = pos1 - pos2
        r0 = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
        if np.any(r0 == 0.0):
            raise ValueError(f"{self.name}: NRotShortBondPrms cannot bond two particles at the "
                             f"same position (rest length 0)")
        out = np.empty((r0.shape[0], 3))
        out[:, K] = self.normalK
        out[:, R0] = r0
        out[:, BREAK] = r0 * self.breakDistance
        return out

    def initial_state(self, pos1, pos2) -> np.ndarray:
        st = np.zeros((pos1.shape[0], len(STATE)))
        d = pos1 - pos2
        st[:, DIST] = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
        return st

    def forces(self, sim, bonds) -> None:
        p, ctx = sim.particles, sim.ctx
        short_bond_forces(p.pos, p.rad, bonds.s1, bonds.s2, bonds.const, bonds.state,
                          ctx.periodic_x, ctx.lx, p.force)

    def snapshot_columns(self, bonds) -> np.ndarray:
        """ESyS's CheckPointer record of a short bond ends with its rest length."""
        return bonds.const[:, R0:R0 + 1]

    def broken(self, bonds) -> np.ndarray:
        return (bonds.state[:, DIST] - bonds.const[:, R0]) > bonds.const[:, BREAK]

    def potential_energy(self, bonds) -> float:
        return float(linear_bond_energy(bonds.const, bonds.state))
