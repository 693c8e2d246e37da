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


class _Block:
    """A lattice of SimpleSpheres (ESyS CubicBlock / HexagBlock / SimpleBlock): iterable, so
    sim.createParticles(block) and ConnectionFinder(pList=block) take it."""

    _make = None

    def __init__(self, dimCount, radius=0.5):
        pos, rad = type(self)._make(dimCount, radius)
        self._pos = pos
        self._rad = rad

    def _spheres(self):
        return [SimpleSphere(i, Vec3(*self._pos[i]), float(self._rad[i]))
                for i in range(self._rad.shape[0])]

    def __iter__(self):
        return iter(self._spheres())

    def __len__(self):
        return int(self._rad.shape[0])

    def getNumParticles(self):
        return len(self)

    def rotate(self, axis, axisPt=Vec3(0, 0, 0)):
        """ESyS rotate(axis, axisPt): by |axis| radians (ESyS's sense) about axis through
        axisPt."""
        from engine.geometry import rotate
        self._pos = rotate(self._pos, tuple(axis), tuple(axisPt))

    def translate(self, translation):
        from engine.geometry import translate
        self._pos = translate(self._pos, tuple(translation))


def _factory(name):
    def make(dim_count, radius):
        import engine.geometry as g
        return getattr(g, name)(list(dim_count), radius)
    return staticmethod(make)


class CubicBlock(_Block):
    """ESyS CubicBlock(dimCount, radius): face-centred cubic packing."""

    _make = _factory("cubic_block")


class HexagBlock(_Block):
    """ESyS HexagBlock(dimCount, radius): hexagonal close packing."""

    _make = _factory("hexag_block")


class SimpleBlock(_Block):
    """ESyS SimpleBlock(dimCount, radius): simple cubic packing."""

    _make = _factory("simple_block")


class ConnectionFinder:
    """ESyS ConnectionFinder(maxDist, bondTag, pList): bonds between particles whose surfaces
    are at most maxDist apart (sim.createConnections takes it)."""

    def __init__(self, maxDist, bondTag, pList):
        import numpy as np

        from engine.geometry import find_connections
        spheres = list(pList)
        if not spheres:
            raise ValueError("ConnectionFinder: pList is empty")
        pos = np.array([s.getPosn().toTuple() for s in spheres])
        rad = np.array([s.getRadius() for s in spheres])
        ids = np.array([s.getId() for s in spheres], dtype=np.int64)
        if not isinstance(bondTag, int) or isinstance(bondTag, bool):
            raise ValueError(f"ConnectionFinder: bondTag must be an integer, got {bondTag!r}")
        self._id1, self._id2 = find_connections(pos, rad, ids, float(maxDist))
        self._tag = bondTag

    def connection_arrays(self):
        import numpy as np
        return self._id1, self._id2, np.full(self._id1.shape, self._tag, dtype=np.int64)

    def getNumConnections(self):
        return int(self._id1.shape[0])

    def __iter__(self):
        return iter([(int(a), int(b), self._tag) for a, b in zip(self._id1, self._id2)])

    def __len__(self):
        return self.getNumConnections()


class TaggedIdConnection:
    """ESyS TaggedIdConnection(id1, id2, tag): one bond for sim.createConnections([...])."""

    def __init__(self, id1, id2, tag):
        for name, v in (("id1", id1), ("id2", id2), ("tag", tag)):
            if not isinstance(v, int) or isinstance(v, bool):
                raise ValueError(f"TaggedIdConnection: {name} must be an integer, got {v!r}")
        self._t = (id1, id2, tag)

    def getP1Id(self):
        return self._t[0]

    def getP2Id(self):
        return self._t[1]

    def getTag(self):
        return self._t[2]

    def __iter__(self):
        return iter(self._t)


UNSUPPORTED_NAMES = ("RandomBoxPacker2D", "GrainRandomBoxPacker", "SimpleSphereCollection")


def _stub(name):
    def f(*a, **k):
        raise unsupported(f"esys.lsm.geometry.{name}")
    f.__name__ = name
    return f


globals().update({n: _stub(n) for n in UNSUPPORTED_NAMES})

__all__ = ["RandomBoxPacker", "SimpleSphere", "CubicBlock", "HexagBlock", "SimpleBlock",
           "ConnectionFinder", "TaggedIdConnection", *UNSUPPORTED_NAMES]
