"""The ``esys.lsm.util`` namespace."""
from engine.compat.vec import BoundingBox, Vec3

__all__ = ["Vec3", "BoundingBox"]
