"""RotElastic: elastic repulsion between unbonded rotational spheres (ESyS RotElasticPrms).

A central force, so no torque:
    F_1 = k_eff (r1 + r2 - d) n while d < r1 + r2,  k_eff = normalK (r1 + r2) / 2 in 3D,
    normalK in 2D.
ESyS 2.3.5's workers ignore the ``scaling`` flag of RotElasticPrms and always scale like this; the
flag is accepted for compatibility and has no effect (as in ESyS).
History and fields as NRotElasticPrms (ESyS CRotElasticInteraction: count, potential_energy,
force), except that the stored force is zeroed while the spheres are apart (ESyS's RotElastic
does that, its NRotElastic keeps the last force; the contact point stays in both).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.laws.base import Context, check_bool, check_name, check_positive
from engine.laws.nrot_elastic import (
    ELASTIC_HISTORY,
    SCALE_HALF,
    SCALE_NONE,
    elastic_fields,
    elastic_pair_forces,
)
from engine.laws.registry import law
from engine.pairs import RebuiltPairGroup


def _k_eff(v):
    return np.full(v.n, v.prms.normalK) if v.ctx.two_d else v.prms.normalK * v.rsum() * 0.5


@law("pair", group=RebuiltPairGroup, history=ELASTIC_HISTORY, keep=0, rotational_only=True,
     count="interactions", fields=elastic_fields(_k_eff))
@dataclass(frozen=True)
class RotElasticPrms:
    """ESyS RotElasticPrms(name, normalK, scaling=True)."""

    name: str
    normalK: float
    scaling: bool = True

    def __post_init__(self):
        check_name("RotElasticPrms", self.name)
        who = "RotElasticPrms"
        object.__setattr__(self, "normalK", check_positive(who, "normalK", self.normalK))
        object.__setattr__(self, "scaling", check_bool("RotElasticPrms", "scaling", self.scaling))

    def apply(self, p, pi, pj, hist, ctx: Context) -> None:
        mode = SCALE_NONE if ctx.two_d else SCALE_HALF
        elastic_pair_forces(p.pos, p.rad, pi, pj, self.normalK, mode, ctx.periodic_x, ctx.lx,
                            p.force, hist, True)
