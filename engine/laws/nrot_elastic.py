"""NRotElastic: linear elastic repulsion between unbonded spheres (ESyS NRotElasticPrms).

    F_1 = k_eff (r1 + r2 - d) n,  n = (x1 - x2) / d,  only while d < r1 + r2;  F_2 = -F_1
    k_eff = normalK (r1 + r2) / 4 in 3D, normalK / (r1 + r2) in 2D when scaling (ESyS default),
    else normalK.
Units: normalK is force / length (scaled: force / length^2 in 3D).
History per pair (not read by the force, kept for the field savers as ESyS keeps them in the
interaction): the last force on particle 2 and contact point c = x2 + r2/(r1 + r2) (x1 - x2),
both left as they were while the spheres do not touch and zeroed at each neighbour-list rebuild
(ESyS's ParallelInteractionStorage_NE recreates its interactions then; measured,
tests/data/esys_isavers/bond3d). Fields (ESyS CElasticInteraction): count (1 per pair of the
group's list), potential_energy 0.5 |F|^2 / k_eff, force (ESyS's m_force: the force on the
particle of larger id).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import Context, check_bool, check_name, check_positive
from engine.laws.fields import Fields, count_one, stored_position, xyz
from engine.laws.pairwise import add_pair_force, separation
from engine.laws.registry import law
from engine.pairs import RebuiltPairGroup

#: stiffness scaling modes: k_eff = k, k (r1+r2)/2, k (r1+r2)/4, k / (r1+r2)
SCALE_NONE, SCALE_HALF, SCALE_QUARTER, SCALE_INVERSE = 0, 1, 2, 3


@njit(cache=True, error_model="numpy")
def scaled_stiffness(k: float, rsum: float, mode: int) -> float:
    if mode == 1:
        return k * rsum * 0.5
    if mode == 2:
        return k * rsum * 0.25
    if mode == 3:
        return k / rsum
    return k


@njit(cache=True, error_model="numpy")
def elastic_pair_forces(pos, rad, pi, pj, k, mode, periodic_x, lx, force, hist, reset):
    """Linear repulsion k_eff (r1 + r2 - d) along the centre line, k_eff = scaled_stiffness;
    hist[q] = (force on j, contact point) of the pairs in contact (ELASTIC_HISTORY); with
    ``reset`` the stored force of pairs apart is zeroed (RotElastic), else kept (NRotElastic)."""
    wide = hist.shape[1] > 0        # only while field savers ask (PairGroup.enable_fields)
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        rsum = rad[i] + rad[j]
        if d2 >= rsum * rsum:
            if reset and wide:
                hist[q, 0] = 0.0
                hist[q, 1] = 0.0
                hist[q, 2] = 0.0
        else:
            d = np.sqrt(d2)
            f = scaled_stiffness(k, rsum, mode) * (rsum - d) / d
            add_pair_force(force, i, j, f * dx, f * dy, f * dz)
            if wide:
                store_contact(hist, q, 0, -(f * dx), -(f * dy), -(f * dz), pos, j,
                              rad[j] / rsum, dx, dy, dz)


@njit(cache=True, error_model="numpy")
def store_contact(hist, q, c, fx, fy, fz, pos, j, a, dx, dy, dz):
    """hist[q, c:c+3] = F, hist[q, c+3:c+6] = the contact point x_j + a (x_i - x_j)."""
    hist[q, c] = fx
    hist[q, c + 1] = fy
    hist[q, c + 2] = fz
    hist[q, c + 3] = pos[j, 0] + a * dx
    hist[q, c + 4] = pos[j, 1] + a * dy
    hist[q, c + 5] = pos[j, 2] + a * dz


#: per-pair history of the linear elastic laws (for the field savers only)
ELASTIC_HISTORY = xyz("force") + xyz("cpos")


def elastic_fields(k_eff) -> Fields:
    """ESyS CElasticInteraction's fields, k_eff(view) the pairs' stiffnesses."""
    def energy(v):
        f = v.vec("force")
        return 0.5 * (f * f).sum(axis=1) / k_eff(v)
    return Fields(scalar={"count": count_one, "potential_energy": energy},
                  vector={"force": lambda v: v.esys(v.vec("force"))},
                  position=stored_position)


def _k_eff(v):
    prms = v.prms
    if not prms.scaling:
        return np.full(v.n, prms.normalK)
    rsum = v.rsum()
    return prms.normalK / rsum if v.ctx.two_d else prms.normalK * rsum * 0.25


@law("pair", group=RebuiltPairGroup, history=ELASTIC_HISTORY, keep=0, count="interactions",
     fields=elastic_fields(_k_eff))
@dataclass(frozen=True)
class NRotElasticPrms:
    """ESyS NRotElasticPrms(name, normalK, scaling=True)."""

    name: str
    normalK: float
    scaling: bool = True

    def __post_init__(self):
        check_name("NRotElasticPrms", self.name)
        who = "NRotElasticPrms"
        object.__setattr__(self, "normalK", check_positive(who, "normalK", self.normalK))
        object.__setattr__(self, "scaling", check_bool("NRotElasticPrms", "scaling", self.scaling))

    def apply(self, p, pi, pj, hist, ctx: Context) -> None:
        if not self.scaling:
            mode = SCALE_NONE
        else:
            mode = SCALE_INVERSE if ctx.two_d else SCALE_QUARTER
        elastic_pair_forces(p.pos, p.rad, pi, pj, self.normalK, mode, ctx.periodic_x, ctx.lx,
                            p.force, hist, False)
