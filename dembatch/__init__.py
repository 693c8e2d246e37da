"""dembatch: restartable batch DEM experiments with ESyS-Particle 2.3.5 physics."""
from engine import __version__

__all__ = ["__version__"]
