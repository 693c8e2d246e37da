"""LinearDashpot: a viscous dashpot between two particles within a cut-off distance, meant to be
added to an elastic or bonded law (ESyS LinearDashpotPrms(name, damp, cutoff)).

While d < cutoff (r1 + r2), with D = x1 - x2, d = |D|, r = (r1 + r2) / 2:
    A   = pi r^2 in 3D, 2 r in 2D                         (the dashpot's cross section)
    F   = damp A (v1 - v2) / d                            (on particle 2; -F on particle 1)
at the particles' centres (no torque); the whole relative velocity is damped, its tangential
part too. Beyond the cut-off there is no force. The pairs are those of the Verlet list (ESyS:
of its neighbour table), so a cut-off beyond r1 + r2 + verletDist reaches only the pairs found
at the last rebuild, as in ESyS (measured: tests/data/esys/j_linear_dashpot_long_cutoff; with
every pair within the cut-off the runs differ by 0.6 of the scale). No history. A tagged group
(createInteractionGroupTagged(prms, tag1, mask1, tag2, mask2)) takes only the pairs whose tags
fit (engine/pairs.py); ESyS 2.3.5 honours the tags for this law (measured:
tests/data/esys/j_linear_dashpot_tagged).
Parameters (ESyS names): damp, the viscosity (force time / length^2 in 3D, force time / length
in 2D: F = damp A strain rate); cutoff, the interaction range relative to r1 + r2
(dimensionless, > 0). Measured against ESyS 2.3.5: tests/data/esys/j_linear_dashpot(_2d).
History (for the field savers, as ESyS's CLinearDashpotInteraction keeps them): F of the last
step within the cut-off (ESyS's m_force; kept while beyond it) and the midpoint (x1 + x2)/2 of
every step; ESyS recreates the interactions at each neighbour rebuild
(ParallelInteractionStorage_NE), so both go back to zero then. Fields (ESyS's table): count (1
per interaction of the group, within the cut-off or not), force (F, on the particle of larger
id); position the midpoint. No checked fields.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import Context, check_name, check_nonneg, check_positive
from engine.laws.fields import Fields, count_one, stored_position, xyz
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law
from engine.pairs import RebuiltPairGroup

#: per-pair history (for the field savers only): ESyS's m_force and m_cpos
HISTORY = xyz("force") + xyz("cpos")


@njit(cache=True, error_model="numpy")
def linear_dashpot_forces(pos, vel, rad, pi, pj, damp, cutoff, two_d, periodic_x, lx, hist,
                          force):
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        hist[q, 3] = (pos[i, 0] + pos[j, 0]) * 0.5
        hist[q, 4] = (pos[i, 1] + pos[j, 1]) * 0.5
        hist[q, 5] = (pos[i, 2] + pos[j, 2]) * 0.5
        cut = cutoff * (rad[i] + rad[j])
        if d2 >= cut * cut:
            continue
        r_avg = 0.5 * (rad[i] + rad[j])
        area = 2.0 * r_avg if two_d else math.pi * r_avg * r_avg
        d = np.sqrt(d2)
        fx = (vel[i, 0] - vel[j, 0]) / d * damp * area
        fy = (vel[i, 1] - vel[j, 1]) / d * damp * area
        fz = (vel[i, 2] - vel[j, 2]) / d * damp * area
        hist[q, 0] = fx
        hist[q, 1] = fy
        hist[q, 2] = fz
        add_pair_force(force, i, j, -fx, -fy, -fz)


FIELDS = Fields(scalar={"count": count_one},
                vector={"force": lambda v: v.esys(v.vec("force"))},
                position=stored_position)


@law("pair", group=RebuiltPairGroup, history=HISTORY, count="interactions", fields=FIELDS)
@dataclass(frozen=True)
class LinearDashpotPrms:
    """ESyS LinearDashpotPrms(name, damp, cutoff); see the module docstring."""

    name: str
    damp: float
    cutoff: float

    def __post_init__(self):
        who = "LinearDashpotPrms"
        check_name(who, self.name)
        object.__setattr__(self, "damp", check_nonneg(who, "damp", self.damp))
        object.__setattr__(self, "cutoff", check_positive(who, "cutoff", self.cutoff))

    def apply(self, p, pi, pj, hist, ctx: Context) -> None:
        linear_dashpot_forces(p.pos, p.vel, p.rad, pi, pj, self.damp, self.cutoff, ctx.two_d,
                              ctx.periodic_x, ctx.lx, hist, p.force)
