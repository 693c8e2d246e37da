"""The ``esys.lsm.geometry`` namespace: particle packers."""
from __future__ import annotations

from engine.compat import unsupported
from engine.compat.lsm import SimpleSphere
from engine.compat.vec import Vec3


class RandomBoxPacker:
    """ESyS RandomBoxPacker(minRadius, maxRadius, cubicPackRadius, maxInsertFails, bBox,
    circDimList, tolerance, seed): random insertion packing of a box (engine.geometry).

    ``seed`` is a dembatch extension (default 0) so packings are reproducible."""

    def __init__(self, minRadius, maxRadius, cubicPackRadius, maxInsertFails, bBox,
                 circDimList=(False, False, False), tolerance=1e-5, seed=0):
        circ = [bool(c) for c in circDimList]
        if len(circ) != 3 or circ[1] or circ[2]:
            raise unsupported("RandomBoxPacker with periodic y or z")
        self.minRadius = minRadius
        self.maxRadius = maxRadius
        self.cubicPackRadius = cubicPackRadius
        self.maxInsertFails = maxInsertFails
        self.bBox = bBox
        self.periodic_x = circ[0]
        self.tolerance = tolerance
        self.seed = seed
        self._spheres = None

    def generate(self):
        from engine.geometry.random_packer import random_box_pack
        lo = tuple(self.bBox.getMinPt())
        hi = tuple(self.bBox.getMaxPt())
        pos, rad = random_box_pack(lo, hi, self.minRadius, self.maxRadius,
                                   max_insert_fails=self.maxInsertFails, seed=self.seed,
                                   periodic_x=self.periodic_x, tolerance=self.tolerance)
        self._spheres = [SimpleSphere(i, Vec3(*pos[i]), float(rad[i])) for i in range(len(rad))]

    def getSimpleSphereCollection(self):
        if self._spheres is None:
            raise ValueError("RandomBoxPacker.getSimpleSphereCollection: call generate() first")
        return list(self._spheres)

    def getNumParticles(self):
        return len(self.getSimpleSphereCollection())


UNSUPPORTED_NAMES = ("CubicBlock", "SimpleBlock", "HexagBlock", "ConnectionFinder",
                     "RandomBoxPacker2D", "GrainRandomBoxPacker", "SimpleSphereCollection")


def _stub(name):
    def f(*a, **k):
        raise unsupported(f"esys.lsm.geometry.{name}")
    f.__name__ = name
    return f


globals().update({n: _stub(n) for n in UNSUPPORTED_NAMES})

__all__ = ["RandomBoxPacker", "SimpleSphere", *UNSUPPORTED_NAMES]
