"""Interaction laws, one law (or law family) per file, with ESyS-Particle's names and parameters.

Every law file holds a parameter record that validates on construction (``ValueError`` naming the
parameter) and a numba kernel. Pair laws act on the pairs of the shared Verlet list and keep any
per-pair history in arrays parallel to it (rows are carried across rebuilds by particle ids);
wall laws act on a wall's candidate particles; body laws (gravity, damping) on every particle.
"""
from engine.laws.base import Context, check_finite, check_nonneg, check_positive
from engine.laws.bonded_wall import NRotBondedWallPrms
from engine.laws.damping import LinDampingPrms, RotDampingPrms
from engine.laws.elastic_wall import NRotElasticWallPrms
from engine.laws.gravity import GravityPrms
from engine.laws.nrot_elastic import NRotElasticPrms
from engine.laws.nrot_friction import NRotFrictionPrms
from engine.laws.rot_elastic import RotElasticPrms
from engine.laws.rot_friction import FrictionPrms, RotFrictionPrms

__all__ = [
    "Context", "check_finite", "check_nonneg", "check_positive",
    "LinDampingPrms", "RotDampingPrms", "GravityPrms", "NRotElasticPrms", "NRotFrictionPrms",
    "RotElasticPrms", "FrictionPrms", "RotFrictionPrms", "NRotElasticWallPrms",
    "NRotBondedWallPrms",
]
