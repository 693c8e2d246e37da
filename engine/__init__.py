"""dembatch's DEM engine: ESyS-Particle 2.3.5 physics in numba kernels.

Every registered interaction law (engine/laws/registry.py) is importable from here by its ESyS
name (``from engine import NRotFrictionPrms``). The engine imports neither ``jobs`` nor
``dembatch``.
"""
__version__ = "0.1.0"

from engine import laws as _laws  # noqa: E402
from engine.domain import Domain  # noqa: E402
from engine.loaders import ServoWallLoader, WallLoader  # noqa: E402
from engine.particles import Particles  # noqa: E402
from engine.simulation import Simulation  # noqa: E402

globals().update(_laws.prms_classes())

__all__ = ["Domain", "Simulation", "Particles", "WallLoader", "ServoWallLoader",
           *_laws.prms_classes()]
