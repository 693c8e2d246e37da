"""dembatch's DEM engine: ESyS-Particle 2.3.5 physics in numba kernels.

The engine imports neither ``jobs`` nor ``dembatch``.
"""
from engine.domain import Domain
from engine.laws import (
                         FrictionPrms,
                         GravityPrms,
                         LinDampingPrms,
                         NRotBondedWallPrms,
                         NRotElasticPrms,
                         NRotElasticWallPrms,
                         NRotFrictionPrms,
                         RotDampingPrms,
                         RotElasticPrms,
                         RotFrictionPrms,
)
from engine.loaders import ServoWallLoader, WallLoader
from engine.particles import Particles
from engine.simulation import Simulation

__version__ = "0.1.0"

__all__ = [
    "Domain", "Simulation", "Particles", "WallLoader", "ServoWallLoader",
    "FrictionPrms", "GravityPrms", "LinDampingPrms", "NRotBondedWallPrms", "NRotElasticPrms",
    "NRotElasticWallPrms", "NRotFrictionPrms", "RotDampingPrms", "RotElasticPrms",
    "RotFrictionPrms",
]
