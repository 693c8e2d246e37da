"""The ``esys.lsm.geometry`` namespace: spheres and their collections, the packers
(RandomBoxPacker, RandomSpherePacker, CubicBoxPacker, GrainRandomBoxPacker), regular blocks,
GougeConfig, connection finders and ESyS's small geometric value types.

The algorithms are in :mod:`engine.geometry` (``fit_packer``: ESyS's seed lattice + fitted
insertion; ``gouge``: the GougeConfig layout; ``connections``; ``blocks``). Every packer
without an explicit ``seed`` draws from the default generator of :mod:`engine.compat.util`
(``seedDefaultRng``; ESyS's mt19937, drawn in ESyS's order), so a script packs the same way
every run and ``seedDefaultRng(n)`` gives what ESyS gives after it. Collections are iterable
and hold SimpleSpheres, so ``sim.createParticles(...)`` takes any of them; connection lists
iterate as ``(id1, id2, tag)`` and have ``connection_arrays()``, so ``sim.createConnections(...)``
takes them.
"""
from __future__ import annotations

import enum
import math
import os
import subprocess
import sys
import threading
import types

import numpy as np

from engine.compat import unsupported
from engine.compat import util as _util
from engine.compat.lsm import SimpleSphere as _LsmSimpleSphere
from engine.compat.util import (
    FileUtil,
    FoundationPy,
    InstallInfo,
    OptParse,
    PathSearcher,
    Process,
    ThreadedWriter,
    getLogger,
    pathSearcher,
    process,
    seedDefaultRng,
)
from engine.compat.vec import BoundingBox, BoundingSphere, Quaternion, Vec3

_DBL_MAX = sys.float_info.max


def _vec3(v, what):
    try:
        out = Vec3(v)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a Vec3, got {v!r}") from None
    return out


def _bool3(v, what):
    try:
        out = [bool(c) for c in v]
    except TypeError:
        raise ValueError(f"{what} must be a list of 3 booleans, got {v!r}") from None
    if len(out) != 3:
        raise ValueError(f"{what} must be a list of 3 booleans, got {v!r}")
    return out


def _positive(name, who, v, allow_zero=False):
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ValueError(f"{who}: {name} must be a number, got {v!r}")
    if not (math.isfinite(v) and (v >= 0 if allow_zero else v > 0)):
        raise ValueError(f"{who}: {name} must be {'>= 0' if allow_zero else '> 0'}, got {v!r}")
    return float(v)


def _count(name, who, v):
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
        raise ValueError(f"{who}: {name} must be an integer >= 1, got {v!r}")
    return int(v)


def _stream(seed, who):
    """The random stream a packer draws from: the default generator (shared, advanced in
    place) or, for dembatch's explicit ``seed``, a generator of its own seeded with it."""
    from engine.geometry.fit_packer import rng_state
    if seed is None:
        return _util.default_stream()
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"{who}: seed must be an integer >= 0 or None, got {seed!r}")
    return rng_state(int(seed) & 0xFFFFFFFF)


# ----------------------------------------------------------------------------------------------
# spheres and collections
# ----------------------------------------------------------------------------------------------
class SimpleSphere(_LsmSimpleSphere):
    """ESyS SimpleSphere: a packer's sphere, made as ESyS's three overloads allow:
    SimpleSphere(centre=Vec3(0,0,0), radius=1.0, id=0, tag=0, mass=radius**3),
    SimpleSphere(id, posn, radius, mass) (an int first, or the keyword posn) and
    SimpleSphere(sphere) (a copy)."""

    def __init__(self, *args, **kwargs):
        if len(args) == 1 and not kwargs and isinstance(args[0], _LsmSimpleSphere):
            o = args[0]
            super().__init__(o.getId(), Vec3(o.getPosn()), o.getRadius(), o.getMass(),
                             o.getTag())
            return
        if "posn" in kwargs or (args and isinstance(args[0], (int, np.integer))
                                and not isinstance(args[0], bool)):
            names = ("id", "posn", "radius", "mass")
            if len(args) > 4:
                raise TypeError("SimpleSphere(id, posn, radius, mass) takes 4 arguments")
            got = dict(zip(names, args))
            for k, v in kwargs.items():
                if k not in names or k in got:
                    raise TypeError(f"SimpleSphere(id, posn, radius, mass): unexpected or "
                                    f"repeated argument {k!r}")
                got[k] = v
            missing = [n for n in names if n not in got]
            if missing:
                raise TypeError(f"SimpleSphere(id, posn, radius, mass): missing "
                                f"{', '.join(missing)}")
            super().__init__(got["id"], Vec3(got["posn"]), got["radius"], got["mass"], 0)
            return
        self._centre_form(*args, **kwargs)

    def _centre_form(self, centre=None, radius=1.0, id=0, tag=0, mass=None):
        super().__init__(id, Vec3(centre if centre is not None else (0, 0, 0)), radius, mass,
                         tag)

    def getCentre(self):
        return self.getPosn()

    getCenter = getPos = getCentre

    def setCentre(self, position):
        self.setPosn(position)

    setCenter = setPos = setCentre

    def setId(self, id):
        self._id = int(id)

    def setRadius(self, radius):
        self._rad = float(radius)

    setRad = setRadius

    def translate(self, translation):
        self.translateBy(translation)

    def rotate(self, axis, pt=None):
        """Rigid rotation by |axis| radians about the line through pt along axis (ESyS's
        sense, see engine.geometry.blocks.rotate)."""
        self._pos = self._pos.rotate(axis, pt)

    def _copy(self):
        s = SimpleSphere(self._pos, self._rad, self._id, self._tag, self._mass)
        return s

    @classmethod
    def _from(cls, p):
        if isinstance(p, SimpleSphere):
            return p._copy()
        try:
            return cls(Vec3(p.getPosn()), float(p.getRadius()), int(p.getId()),
                       int(p.getTag()), float(p.getMass()))
        except AttributeError:
            raise ValueError(f"expected a SimpleSphere, got {type(p).__name__}") from None


class _Spheres:
    """Ordered SimpleSpheres, iterable (references: changing a sphere got by iteration
    changes the collection, as in ESyS)."""

    def __init__(self):
        self._items: list[SimpleSphere] = []

    @classmethod
    def _of_arrays(cls, pos, rad, ids=None, tags=None):
        c = cls.__new__(cls)
        _Spheres.__init__(c)
        n = len(rad)
        ids = range(n) if ids is None else ids
        tags = [0] * n if tags is None else tags
        c._items = [SimpleSphere(Vec3(*pos[i]), float(rad[i]), int(ids[i]), int(tags[i]))
                    for i in range(n)]
        return c

    def _add(self, sphere):
        s = SimpleSphere._from(sphere)
        self._items.append(s)
        return s

    def __iter__(self):
        return SimpleSphereCollectionIterator(self._items)

    def __len__(self):
        return len(self._items)

    def _bbox(self):
        if not self._items:
            return BoundingBox(Vec3(_DBL_MAX, _DBL_MAX, _DBL_MAX),
                               Vec3(-_DBL_MAX, -_DBL_MAX, -_DBL_MAX))
        pos = np.array([s.getPosn().toTuple() for s in self._items])
        rad = np.array([s.getRadius() for s in self._items])[:, None]
        return BoundingBox(Vec3(*(pos - rad).min(axis=0)), Vec3(*(pos + rad).max(axis=0)))

    def rotate(self, axis, axisPt=None, pt=None):
        """Rotate every sphere by |axis| radians about the line through axisPt (ESyS: pt)."""
        p = axisPt if axisPt is not None else pt
        for s in self._items:
            s.rotate(axis, p)

    def translate(self, translation):
        t = Vec3(translation)
        for s in self._items:
            s.translateBy(t)

    # dembatch: arrays for the engine
    def _arrays(self):
        pos = np.array([s.getPosn().toTuple() for s in self._items]).reshape(-1, 3)
        rad = np.array([s.getRadius() for s in self._items], dtype=np.float64)
        ids = np.array([s.getId() for s in self._items], dtype=np.int64)
        tags = np.array([s.getTag() for s in self._items], dtype=np.int64)
        return pos, rad, ids, tags


class SimpleSphereCollection(_Spheres):
    """ESyS SimpleSphereCollection: create(sphere), getNumSpheres(), getBBox(), rotate,
    translate, iteration."""

    def create(self, sphere):
        return self._add(sphere)

    def getNumSpheres(self):
        return len(self._items)

    def getBBox(self):
        return self._bbox()


class ParticleCollection(_Spheres):
    """ESyS ParticleCollection: createParticle(particle), getNumParticles(),
    getParticleBBox(), rotate, translate, iteration."""

    def createParticle(self, particle):
        return self._add(particle)

    def getNumParticles(self):
        return len(self._items)

    def getParticleBBox(self):
        return self._bbox()


class Grain(ParticleCollection):
    """ESyS Grain(id=-1): an aggregate of particles with an id."""

    def __init__(self, id=-1):
        super().__init__()
        self._gid = int(id)

    def getId(self):
        return self._gid

    def setId(self, id):
        self._gid = int(id)


class _Iterator:
    """ESyS's iterator classes (returned by collections, never made by users)."""

    def __init__(self, items):
        self._it = iter(list(items))

    def __iter__(self):
        return self

    def __next__(self):
        return next(self._it)

    next = __next__


class SimpleSphereCollectionIterator(_Iterator):
    """Iterator over the spheres of a collection (ESyS: returned by iteration and by
    getSimpleSphereIterator)."""


class GrainCollectionGrainIterator(_Iterator):
    """Iterator over the grains of a GrainCollection."""


class TaggedIdConnectionIterator(_Iterator):
    """Iterator over the TaggedIdConnections of a connection finder."""


class SsNeighbourParticleIdPairIterator(_Iterator):
    """Iterator over the id pairs found by a SimpleSphereNeighbours."""


class GrainCollection:
    """ESyS GrainCollection: createGrain(), getGrainIterator(), getNumGrains(),
    getNumParticles(), iteration over the grains."""

    def __init__(self):
        self._grains: list[Grain] = []

    def createGrain(self):
        g = Grain()
        self._grains.append(g)
        return g

    def getGrainIterator(self):
        return GrainCollectionGrainIterator(self._grains)

    def getNumGrains(self):
        return len(self._grains)

    def getNumParticles(self):
        return sum(len(g) for g in self._grains)

    def __iter__(self):
        return self.getGrainIterator()

    def __len__(self):
        return len(self._grains)


# ----------------------------------------------------------------------------------------------
# connections
# ----------------------------------------------------------------------------------------------
class TaggedIdConnection:
    """ESyS TaggedIdConnection(id1, id2, tag): one bond; getId1, getId2, getTag (also
    getP1Id / getP2Id); iterates as (id1, id2, tag) for sim.createConnections([...])."""

    __slots__ = ("_t",)

    def __init__(self, id1, id2, tag=0):
        for name, v in (("id1", id1), ("id2", id2), ("tag", tag)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise ValueError(f"TaggedIdConnection: {name} must be an integer, got {v!r}")
        self._t = (int(id1), int(id2), int(tag))

    def getId1(self):
        return self._t[0]

    def getId2(self):
        return self._t[1]

    def getTag(self):
        return self._t[2]

    getP1Id = getId1
    getP2Id = getId2

    def __iter__(self):
        return iter(self._t)

    def __eq__(self, o):
        return isinstance(o, TaggedIdConnection) and self._t == o._t

    def __hash__(self):
        return hash(self._t)

    def __repr__(self):
        return "TaggedIdConnection({}, {}, {})".format(*self._t)


class _ConnectionList(list):
    """A list of TaggedIdConnection with the engine's fast path (connection_arrays)."""

    @classmethod
    def of(cls, id1, id2, tag):
        out = cls(TaggedIdConnection(int(a), int(b), int(t)) for a, b, t in zip(id1, id2, tag))
        out._arr = (np.asarray(id1, np.int64), np.asarray(id2, np.int64),
                    np.asarray(tag, np.int64))
        return out

    def connection_arrays(self):
        arr = getattr(self, "_arr", None)
        if arr is None or arr[0].shape[0] != len(self):
            t = np.array([tuple(c) for c in self], dtype=np.int64).reshape(-1, 3)
            arr = (t[:, 0].copy(), t[:, 1].copy(), t[:, 2].copy())
        return arr


def _sphere_arrays(pList, who):
    if isinstance(pList, _Spheres):
        pos, rad, ids, _tags = pList._arrays()
        return pos, rad, ids
    spheres = list(pList)
    for s in spheres:
        if not hasattr(s, "getPosn"):
            raise ValueError(f"{who}: expected SimpleSphere objects, got {type(s).__name__}")
    pos = np.array([tuple(s.getPosn()) for s in spheres], dtype=np.float64).reshape(-1, 3)
    rad = np.array([s.getRadius() for s in spheres], dtype=np.float64)
    ids = np.array([s.getId() for s in spheres], dtype=np.int64)
    return pos, rad, ids


class DistConnections:
    """ESyS DistConnections(maxDist, connTag, iterable): connections between spheres whose
    surfaces are at most maxDist apart; addParticles(iterable[, connTag]) adds more spheres
    (and their connections with those added before); iterates TaggedIdConnections."""

    _tag_kw = "connTag"

    def __init__(self, maxDist=0.01, connTag=0, iterable=(), *, _who="DistConnections"):
        self._who = _who
        self._max = _positive("maxDist", _who, maxDist, allow_zero=True)
        if isinstance(connTag, bool) or not isinstance(connTag, (int, np.integer)):
            raise ValueError(f"{_who}: the tag must be an integer, got {connTag!r}")
        self._tag = int(connTag)
        self._pos = np.zeros((0, 3))
        self._rad = np.zeros(0)
        self._ids = np.zeros(0, dtype=np.int64)
        self._c = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64))
        self._add(iterable, self._tag)

    def _add(self, iterable, tag):
        from engine.geometry import find_connections
        pos, rad, ids = _sphere_arrays(iterable, self._who)
        if not rad.size:
            return
        n0 = self._rad.size
        self._pos = np.concatenate([self._pos, pos])
        self._rad = np.concatenate([self._rad, rad])
        self._ids = np.concatenate([self._ids, ids])
        # every pair with at least one new sphere
        i1, i2 = find_connections(self._pos, self._rad, np.arange(self._rad.size), self._max)
        new = i2 >= n0
        a, b = self._ids[i1[new]], self._ids[i2[new]]
        id1, id2 = np.minimum(a, b), np.maximum(a, b)
        c1 = np.concatenate([self._c[0], id1])
        c2 = np.concatenate([self._c[1], id2])
        ct = np.concatenate([self._c[2], np.full(id1.size, int(tag), np.int64)])
        order = np.lexsort((ct, c2, c1))
        self._c = (c1[order], c2[order], ct[order])

    def addParticles(self, *args, **kw):
        """addParticles(spheres[, tag]) (keywords: iterable / pList and connTag / bondTag)."""
        names = (("iterable", "pList"), (self._tag_kw,))
        vals = list(args) + [None] * (2 - len(args))
        if len(args) > 2:
            raise TypeError(f"{self._who}.addParticles takes at most 2 arguments")
        for k, v in kw.items():
            slot = next((i for i, ns in enumerate(names) if k in ns), None)
            if slot is None:
                raise TypeError(f"{self._who}.addParticles: unexpected argument {k!r}")
            vals[slot] = v
        if vals[0] is None:
            raise TypeError(f"{self._who}.addParticles needs the spheres to add")
        self._add(vals[0], self._tag if vals[1] is None else int(vals[1]))

    def getNumConnections(self):
        return int(self._c[0].size)

    def getNumParticles(self):
        return int(self._rad.size)

    def connection_arrays(self):
        return self._c

    def __iter__(self):
        return TaggedIdConnectionIterator(
            TaggedIdConnection(int(a), int(b), int(t)) for a, b, t in zip(*self._c))

    def __len__(self):
        return self.getNumConnections()


class ConnectionFinder(DistConnections):
    """ESyS ConnectionFinder(maxDist, bondTag, pList): bonds between particles whose surfaces
    are at most maxDist apart (sim.createConnections takes it)."""

    _tag_kw = "bondTag"

    def __init__(self, maxDist=0.01, bondTag=0, pList=()):
        super().__init__(maxDist, bondTag, pList, _who="ConnectionFinder")


class ParticleIdPair(tuple):
    """A pair of particle ids (ESyS esys.lsm.ParticleIdPair): p[0], p[1]."""

    def __new__(cls, id1, id2):
        return super().__new__(cls, (int(id1), int(id2)))


class SimpleSphereNeighbours:
    """ESyS SimpleSphereNeighbours(maxDist=0.01, bBox, circDimList): getNeighbours(iterable)
    returns the id pairs of the given spheres whose surfaces are at most maxDist apart
    (periodic x honoured with the period of bBox)."""

    def __init__(self, maxDist=0.01, bBox=None, circDimList=(False, False, False)):
        self._max = _positive("maxDist", "SimpleSphereNeighbours", maxDist, allow_zero=True)
        self._bbox = bBox if bBox is not None else BoundingBox(Vec3(-10, -10, -10),
                                                               Vec3(10, 10, 10))
        circ = _bool3(circDimList, "SimpleSphereNeighbours: circDimList")
        if circ[1] or circ[2]:
            raise unsupported("SimpleSphereNeighbours with periodic y or z")
        self._per = circ[0]
        self._pairs = 0
        self._spheres = 0

    def getNeighbours(self, iterable):
        from engine.geometry import find_connections
        pos, rad, ids = _sphere_arrays(iterable, "SimpleSphereNeighbours")
        self._spheres += int(rad.size)
        if rad.size < 2:
            return []
        lx = float(self._bbox.getSize()[0])
        a, b = find_connections(pos, rad, ids, self._max, periodic_x=self._per, lx=lx)
        self._pairs += int(a.size)
        return [ParticleIdPair(x, y) for x, y in zip(a, b)]

    def getNumIdPairs(self):
        return self._pairs

    def getNumSpheres(self):
        return self._spheres

    def __len__(self):
        return self._pairs


# ----------------------------------------------------------------------------------------------
# small value types
# ----------------------------------------------------------------------------------------------
class Orientation(enum.IntEnum):
    """ESyS Orientation of CubicBlock / HexagBlock layers: the packing's row, layer and
    stacking axes (XZY: rows along x, layers in x-z, stacked along y). DEFAULT is XZY for a
    3D block and XYZ for a one-layer block."""

    DEFAULT = 0
    XYZ = 1
    XZY = 2
    YXZ = 3
    YZX = 4
    ZXY = 5
    ZYX = 6


Orientation.values = {int(o): o for o in Orientation}
Orientation.names = {o.name: o for o in Orientation}


class SolidBox(BoundingBox):
    """ESyS SolidBox(minPt, maxPt): a box; intersects(sphere) is True when the sphere meets
    the solid box."""

    def intersects(self, sphere):
        c, r = tuple(sphere.getPosn()), float(sphere.getRadius())
        mn, mx = self.getMinPt(), self.getMaxPt()
        d2 = 0.0
        for i in range(3):
            if c[i] < mn[i]:
                d2 += (c[i] - mn[i]) ** 2
            elif c[i] > mx[i]:
                d2 += (c[i] - mx[i]) ** 2
        return d2 <= r * r


class HollowBox(BoundingBox):
    """ESyS HollowBox(minPt, maxPt): a box's surface; intersects(sphere) is True when the
    sphere meets one of its faces."""

    def intersects(self, sphere):
        c, r = tuple(sphere.getPosn()), float(sphere.getRadius())
        mn, mx = self.getMinPt(), self.getMaxPt()
        d2 = 0.0
        face = False
        for i in range(3):
            if c[i] < mn[i]:
                face = True
                d2 += (c[i] - mn[i]) ** 2
            elif c[i] > mx[i]:
                face = True
                d2 += (c[i] - mx[i]) ** 2
            elif c[i] - mn[i] <= r or mx[i] - c[i] <= r:
                face = True
        return face and d2 <= r * r


# ----------------------------------------------------------------------------------------------
# regular blocks
# ----------------------------------------------------------------------------------------------
_ORIENT_AXES = {"XYZ": (0, 1, 2), "XZY": (0, 2, 1), "YXZ": (1, 0, 2), "YZX": (1, 2, 0),
                "ZXY": (2, 0, 1), "ZYX": (2, 1, 0)}


class _Block(SimpleSphereCollection):
    """A lattice of SimpleSpheres (ESyS CubicBlock / HexagBlock / SimpleBlock)."""

    _kind = None

    def __init__(self, dimCount=(0, 0, 0), radius=0.5, orientation=Orientation.DEFAULT):
        super().__init__()
        dims = list(dimCount)
        if len(dims) != 3:
            raise ValueError(f"{type(self).__name__}: dimCount must have 3 entries, "
                             f"got {dimCount!r}")
        if any(int(d) == 0 for d in dims):      # ESyS makes an empty collection
            return
        pos, rad = self._make(dims, float(radius), orientation)
        self._items = [SimpleSphere(Vec3(*pos[i]), float(rad[i]), i) for i in range(len(rad))]

    def _make(self, dims, radius, orientation):
        import engine.geometry as g
        if self._kind == "simple":
            return g.simple_block(dims, radius)
        pos, rad = getattr(g, f"{self._kind}_block")(dims, radius)
        o = Orientation(orientation)
        if o is not Orientation.DEFAULT:
            # engine.geometry builds DEFAULT; recover the packing coordinates (a, b, c)
            default = (0, 2, 1) if dims[2] > 1 else (0, 1, 2)
            abc = pos[:, list(default)]
            out = np.empty_like(pos)
            for src, dst in enumerate(_ORIENT_AXES[o.name]):
                out[:, dst] = abc[:, src]
            pos = out
        return pos, rad


class CubicBlock(_Block):
    """ESyS CubicBlock(dimCount, radius, orientation=Orientation.DEFAULT): a face-centred
    cubic packing."""

    _kind = "cubic"


class HexagBlock(_Block):
    """ESyS HexagBlock(dimCount, radius, orientation=Orientation.DEFAULT): a hexagonal close
    packing."""

    _kind = "hexag"


class SimpleBlock(_Block):
    """ESyS SimpleBlock(dimCount, radius): a simple cubic lattice."""

    _kind = "simple"

    def __init__(self, dimCount=(0, 0, 0), radius=0.5):
        super().__init__(dimCount, radius)


# ----------------------------------------------------------------------------------------------
# packers
# ----------------------------------------------------------------------------------------------
class Packer:
    """ESyS's abstract packer base (not constructible from Python, as in ESyS)."""

    def __init__(self, *a, **k):
        raise unsupported(f"esys.lsm.geometry.{type(self).__name__}()",
                          "an abstract ESyS base class: it cannot be instantiated from Python")

    def _init(self):
        self._spheres = SimpleSphereCollection()
        self._generated = False

    def getSimpleSphereCollection(self):
        """The packing's spheres (ESyS: empty before generate())."""
        return self._spheres

    def getSimpleSphereIterator(self):
        return iter(self._spheres)

    getParticleIterator = getSimpleSphereIterator   # what ESyS's SphericalGrainGen calls

    def getNumSpheres(self):
        return len(self._spheres)

    getNumParticles = getNumSpheres

    def __iter__(self):
        """The packing's spheres (a dembatch leniency: ``sim.createParticles(packer)``)."""
        return iter(self._spheres)

    def __len__(self):
        return len(self._spheres)

    def generate(self):
        raise NotImplementedError


class BoxPackerBase(Packer):
    """ESyS base class of BoxPacker."""


class BoxPacker(BoxPackerBase):
    """ESyS base of the packers of a rectangular region."""


class CubicBoxPackerBase(BoxPacker):
    """ESyS base class of CubicBoxPacker."""


class RndCubicBoxPackerBase(BoxPacker):
    """ESyS base class of RandomSpherePacker."""


class RandomSpherePackerBase(RndCubicBoxPackerBase):
    """ESyS base class of RandomSpherePacker."""


class RandomBoxPackerBase(BoxPacker):
    """ESyS base class of RandomBoxPacker."""


class GrainCubicBoxPacker(BoxPacker):
    """ESyS base class of GrainRndBoxPacker."""


class GrainRndBoxPacker(GrainCubicBoxPacker):
    """ESyS base class of GrainRandomBoxPackerBase."""


class GrainRandomBoxPackerBase(GrainRndBoxPacker):
    """ESyS base class of GrainRandomBoxPacker."""


def _box_corners(bBox, who):
    lo = np.array(tuple(_vec3(bBox.getMinPt(), f"{who}: bBox")), float)
    hi = np.array(tuple(_vec3(bBox.getMaxPt(), f"{who}: bBox")), float)
    ext = hi - lo
    if ext[0] <= 0 or ext[1] <= 0 or ext[2] < 0:
        raise ValueError(f"{who}: bBox must have positive x and y sizes and a z size >= 0, "
                         f"got {bBox}")
    return lo, hi


def _box_planes(lo, hi, circ, two_d):
    """ESyS RandomBoxPacker's default fit planes: the box faces except periodic ones."""
    planes = []
    if not circ[1]:
        planes += [((0.0, 1.0, 0.0), lo), ((0.0, -1.0, 0.0), hi)]
    if not circ[0]:
        planes += [((1.0, 0.0, 0.0), lo), ((-1.0, 0.0, 0.0), hi)]
    if not two_d and not circ[2]:
        planes += [((0.0, 0.0, 1.0), lo), ((0.0, 0.0, -1.0), hi)]
    return planes


def _periodic_x_only(circ, who):
    if sum(circ) > 1:
        raise ValueError(f"{who}: only a single dimension may be circular, got {circ}")
    if circ[1] or circ[2]:
        raise unsupported(f"{who} with periodic y or z",
                          "the engine is periodic in x only: circDimList=[True, False, False]")


class RandomBoxPacker(RandomBoxPackerBase):
    """ESyS RandomBoxPacker(minRadius, maxRadius, cubicPackRadius, maxInsertFails, bBox,
    circDimList=[False]*3, tolerance=0.001, seed=None): random spheres packed into a box by
    ESyS's algorithm (engine.geometry.fit_packer: seeds on a lattice of cubicPackRadius, then
    fitted insertion against the neighbours and the box faces).

    ``seed`` is a dembatch extension: without it the seed comes from the default generator
    (seedDefaultRng)."""

    def __init__(self, minRadius, maxRadius, cubicPackRadius, maxInsertFails, bBox,
                 circDimList=(False, False, False), tolerance=0.001, seed=None):
        who = "RandomBoxPacker"
        circ = _bool3(circDimList, f"{who}: circDimList")
        _periodic_x_only(circ, who)
        self._init()
        self.minRadius = _positive("minRadius", who, minRadius)
        self.maxRadius = _positive("maxRadius", who, maxRadius)
        if self.maxRadius < self.minRadius:
            raise ValueError(f"{who}: maxRadius ({maxRadius}) must be >= minRadius "
                             f"({minRadius})")
        self.cubicPackRadius = _positive("cubicPackRadius", who, cubicPackRadius)
        self.maxInsertFails = _count("maxInsertFails", who, maxInsertFails)
        self.bBox = bBox
        self._lo, self._hi = _box_corners(bBox, who)
        self.periodic_x = circ[0]
        self._circ = circ
        self.tolerance = _positive("tolerance", who, tolerance, allow_zero=True)
        self.seed = seed

    def generate(self):
        from engine.geometry.fit_packer import PackingSpace, grid_points
        lo, hi = self._lo, self._hi
        two_d = bool(hi[2] == lo[2])
        big = max(self.maxRadius, self.cubicPackRadius)
        sp = PackingSpace(lo, hi, big, periodic_x=self.periodic_x,
                          table_spacing=8.0 * self.minRadius, border_width=4.0 * big,
                          capacity=1024)
        reg = sp.region(lo, hi, self.minRadius, self.maxRadius, self.tolerance,
                        self.maxInsertFails, planes=_box_planes(lo, hi, self._circ, two_d),
                        two_d=two_d)
        state = _stream(self.seed, "RandomBoxPacker")
        sp.seed(reg, grid_points(lo, hi, self.cubicPackRadius), state)
        sp.fill(reg, state)
        self._spheres = SimpleSphereCollection._of_arrays(sp.positions(), sp.radii())


class CubicBoxPacker(CubicBoxPackerBase):
    """ESyS CubicBoxPacker(radius, bBox, circDimList=[False]*3, tolerance=0.001): the spheres
    of ESyS's close-packing lattice of ``radius`` that fit in the box (a zero z size gives the
    2D hexagonal lattice)."""

    def __init__(self, radius, bBox, circDimList=(False, False, False), tolerance=0.001):
        self._init()
        self._r = _positive("radius", "CubicBoxPacker", radius)
        self._lo, self._hi = _box_corners(bBox, "CubicBoxPacker")
        self._circ = _bool3(circDimList, "CubicBoxPacker: circDimList")
        _periodic_x_only(self._circ, "CubicBoxPacker")
        self._tol = _positive("tolerance", "CubicBoxPacker", tolerance, allow_zero=True)

    def generate(self):
        from engine.geometry.fit_packer import PackingSpace, grid_points, rng_state
        lo, hi, r = self._lo, self._hi, self._r
        two_d = bool(hi[2] == lo[2])
        sp = PackingSpace(lo, hi, r, periodic_x=self._circ[0], table_spacing=4.0 * r,
                          border_width=4.0 * r)
        reg = sp.region(lo, hi, r, r, self._tol, 1, two_d=two_d)
        sp.seed(reg, grid_points(lo, hi, r), rng_state(0), fixed_radius=r)
        self._spheres = SimpleSphereCollection._of_arrays(sp.positions(), sp.radii())


class RandomSpherePacker(RandomSpherePackerBase):
    """ESyS RandomSpherePacker(minRadius, maxRadius, cubicPackRadius, maxInsertFails, bSphere,
    tolerance=0.001, do2d=False, seed=None): random spheres packed into a bounding sphere
    (circles in the z=0 plane with do2d). ``seed`` as for RandomBoxPacker."""

    def __init__(self, minRadius, maxRadius, cubicPackRadius, maxInsertFails, bSphere,
                 tolerance=0.001, do2d=False, seed=None):
        who = "RandomSpherePacker"
        self._init()
        self._rmin = _positive("minRadius", who, minRadius)
        self._rmax = _positive("maxRadius", who, maxRadius)
        if self._rmax < self._rmin:
            raise ValueError(f"{who}: maxRadius ({maxRadius}) must be >= minRadius "
                             f"({minRadius})")
        self._cpr = _positive("cubicPackRadius", who, cubicPackRadius)
        self._fails = _count("maxInsertFails", who, maxInsertFails)
        if not hasattr(bSphere, "getRadius"):
            raise ValueError(f"{who}: bSphere must be a BoundingSphere, got {bSphere!r}")
        self._c = np.array(tuple(bSphere.getCentre()), float)
        self._R = _positive("bSphere radius", who, bSphere.getRadius())
        self._tol = _positive("tolerance", who, tolerance, allow_zero=True)
        self._2d = bool(do2d)
        self._seed = seed

    def _pack(self, state):
        from engine.geometry.fit_packer import PackingSpace, grid_points
        c, R = self._c, self._R
        if self._2d:
            lo = np.array([c[0] - R, c[1] - R, 0.0])
            hi = np.array([c[0] + R, c[1] + R, 0.0])
        else:
            lo, hi = c - R, c + R
        big = max(self._rmax, self._cpr)
        sp = PackingSpace(lo, hi, big, table_spacing=8.0 * self._rmin,
                          capacity=64)
        reg = sp.region(lo, hi, self._rmin, self._rmax, self._tol, self._fails,
                        two_d=self._2d, sphere=(c if not self._2d else (c[0], c[1], 0.0), R))
        sp.seed(reg, grid_points(lo, hi, self._cpr), state)
        sp.fill(reg, state)
        return sp.positions(), sp.radii()

    def generate(self):
        pos, rad = self._pack(_stream(self._seed, "RandomSpherePacker"))
        self._spheres = SimpleSphereCollection._of_arrays(pos, rad)


# ----------------------------------------------------------------------------------------------
# grains
# ----------------------------------------------------------------------------------------------
class RndGrainGen:
    """ESyS RndGrainGen(minGrainRadius, maxGrainRadius, minParticleRadius, maxParticleRadius):
    the base of grain generators; subclasses implement getGrain(sphere) -> Grain, a grain
    inside the given sphere."""

    def __init__(self, minGrainRadius, maxGrainRadius, minParticleRadius, maxParticleRadius):
        who = type(self).__name__
        self._g = (_positive("minGrainRadius", who, minGrainRadius),
                   _positive("maxGrainRadius", who, maxGrainRadius),
                   _positive("minParticleRadius", who, minParticleRadius),
                   _positive("maxParticleRadius", who, maxParticleRadius))
        if self._g[1] < self._g[0] or self._g[3] < self._g[2]:
            raise ValueError(f"{who}: maximum radii must be >= minimum radii, got {self._g}")

    def getMinGrainRadius(self):
        return self._g[0]

    def getMaxGrainRadius(self):
        return self._g[1]

    def getMinParticleRadius(self):
        return self._g[2]

    def getMaxParticleRadius(self):
        return self._g[3]

    def getGrain(self, sphere):
        raise TypeError(f"{type(self).__name__}.getGrain is not implemented: a grain generator "
                        "subclasses RndGrainGen and defines getGrain(sphere)")

    def _single(self):
        """True when every grain is the given sphere itself (the numba fast path)."""
        return False


class _SingleParticleGrainGen(RndGrainGen):
    """ESyS SingleParticleGrainGen(minGRadius, maxGRadius): grains of one particle each."""

    def __init__(self, minGRadius, maxGRadius):
        super().__init__(minGRadius, maxGRadius, minGRadius, maxGRadius)

    def getGrain(self, p):
        g = Grain()
        g.createParticle(p)
        return g

    def _single(self):
        return type(self).getGrain is _SingleParticleGrainGen.getGrain


_SingleParticleGrainGen.__name__ = _SingleParticleGrainGen.__qualname__ = \
    "SingleParticleGrainGen"


def _spherical_grain(gen, p, min_r, max_r):
    packer = RandomSpherePacker(minRadius=min_r, maxRadius=max_r, cubicPackRadius=max_r,
                                maxInsertFails=gen.maxInsertFails,
                                bSphere=BoundingSphere(p.getPosn(), p.getRadius()),
                                do2d=gen.do2d, tolerance=0.1 * min_r)
    packer.generate()
    g = Grain()
    for s in packer.getParticleIterator():
        g.createParticle(s)
    return g


class ScaledMinMaxGrainGen(RndGrainGen):
    """ESyS SphericalGrainGen.ScaledMinMaxGrainGen(minGRadius, maxGRadius, do2d=False,
    radiusScale=(0.1, 0.4), maxInsertFails=5000): spherical grains of random particles with
    radii radiusScale * the grain radius."""

    def __init__(self, minGRadius, maxGRadius, do2d=False, radiusScale=(0.1, 0.4),
                 maxInsertFails=5000):
        self.do2d = do2d
        self.maxInsertFails = maxInsertFails
        self.minPRadiusScale, self.maxPRadiusScale = radiusScale[0], radiusScale[1]
        super().__init__(minGRadius, maxGRadius, self.minPRadiusScale * minGRadius,
                         self.maxPRadiusScale * maxGRadius)

    def getGrain(self, p):
        return _spherical_grain(self, p, p.getRadius() * self.minPRadiusScale,
                                p.getRadius() * self.maxPRadiusScale)


class ScaledMaxGrainGen(RndGrainGen):
    """ESyS SphericalGrainGen.ScaledMaxGrainGen(minGRadius, maxGRadius, do2d=False,
    minPRadius=0.15*minGRadius, radiusScale=0.1, maxInsertFails=5000)."""

    def __init__(self, minGRadius, maxGRadius, do2d=False, minPRadius=None, radiusScale=0.1,
                 maxInsertFails=5000):
        if minPRadius is None:
            minPRadius = minGRadius * 0.15
        self.do2d = do2d
        self.maxInsertFails = maxInsertFails
        self.minPRadius = minPRadius
        self.maxPRadiusScale = radiusScale
        super().__init__(minGRadius, maxGRadius, minPRadius, radiusScale * maxGRadius)

    def getGrain(self, p):
        return _spherical_grain(self, p, self.minPRadius, p.getRadius() * self.maxPRadiusScale)


class AbsGrainGen(RndGrainGen):
    """ESyS SphericalGrainGen.AbsGrainGen(minGRadius, maxGRadius, do2d=False,
    minPRadius=0.15*maxPRadius, maxPRadius=0.4*maxGRadius, maxInsertFails=5000)."""

    def __init__(self, minGRadius, maxGRadius, do2d=False, minPRadius=None, maxPRadius=None,
                 maxInsertFails=5000):
        if maxPRadius is None:
            maxPRadius = maxGRadius * 0.4
        if minPRadius is None:
            minPRadius = maxPRadius * 0.15
        self.do2d = do2d
        self.maxInsertFails = maxInsertFails
        self.minPRadius = minPRadius
        self.maxPRadius = maxPRadius
        super().__init__(minGRadius, maxGRadius, minPRadius, maxPRadius)

    def getGrain(self, p):
        return _spherical_grain(self, p, self.minPRadius, self.maxPRadius)


class _GrainModule(types.ModuleType):
    """ESyS's modules esys.lsm.geometry.SingleParticleGrainGen / SphericalGrainGen. Calling
    the module ``SingleParticleGrainGen(...)`` makes the class of the same name (a dembatch
    leniency; in ESyS the name is the module)."""

    def __call__(self, *a, **k):
        cls = self.__dict__.get(self.__name__.rsplit(".", 1)[-1])
        if cls is None:
            raise TypeError(f"module {self.__name__} is not callable")
        return cls(*a, **k)


SingleParticleGrainGen = _GrainModule("esys.lsm.geometry.SingleParticleGrainGen",
                                      "Defines the SingleParticleGrainGen class which extends "
                                      "RndGrainGen.")
SingleParticleGrainGen.SingleParticleGrainGen = _SingleParticleGrainGen
SingleParticleGrainGen.RndGrainGen = RndGrainGen
SingleParticleGrainGen.Grain = Grain
SphericalGrainGen = _GrainModule("esys.lsm.geometry.SphericalGrainGen",
                                 "Grain generators of spherical grains of random particles.")
SphericalGrainGen.__dict__.update(ScaledMinMaxGrainGen=ScaledMinMaxGrainGen,
                                  ScaledMaxGrainGen=ScaledMaxGrainGen, AbsGrainGen=AbsGrainGen,
                                  RndGrainGen=RndGrainGen, Grain=Grain,
                                  RandomSpherePacker=RandomSpherePacker,
                                  BoundingSphere=BoundingSphere)


def _grain_parts(grain, who):
    if not isinstance(grain, ParticleCollection):
        raise ValueError(f"{who}: getGrain must return a Grain, got {type(grain).__name__}")
    pos, rad, _ids, tags = grain._arrays()
    return pos, rad, tags


def _pack_grains(space, reg, points, state, gen, who):
    """engine.geometry.fit_packer.pack_grains with the generator's getGrain (None: grains of
    one particle, all in numba). Returns ([(first index, count)] per grain, tags or None)."""
    from engine.geometry.fit_packer import pack_grains
    if gen._single():
        return pack_grains(space, reg, points, state, None), None
    tags = []

    def make(centre, r):
        pos, rad, tg = _grain_parts(gen.getGrain(SimpleSphere(Vec3(*centre), r)), who)
        tags.append(tg)
        return pos, rad

    return pack_grains(space, reg, points, state, make), tags


class GrainRandomBoxPacker(GrainRandomBoxPackerBase):
    """ESyS GrainRandomBoxPacker(grainGenerator, cubicPackRadius, maxInsertFails, bBox,
    circDimList=[False]*3, tolerance=0.001, seed=None): grains (from grainGenerator.getGrain,
    called with each fitted sphere of radius in [minGrainRadius, maxGrainRadius]) packed into a
    box; later grains fit against the particles of the earlier ones. ``seed`` as for
    RandomBoxPacker."""

    def __init__(self, grainGenerator, cubicPackRadius, maxInsertFails, bBox,
                 circDimList=(False, False, False), tolerance=0.001, seed=None):
        who = "GrainRandomBoxPacker"
        self._init()
        if not isinstance(grainGenerator, RndGrainGen):
            raise ValueError(f"{who}: grainGenerator must be a RndGrainGen, got "
                             f"{type(grainGenerator).__name__}")
        self._gen = grainGenerator
        self._cpr = _positive("cubicPackRadius", who, cubicPackRadius)
        self._fails = _count("maxInsertFails", who, maxInsertFails)
        self._lo, self._hi = _box_corners(bBox, who)
        self._circ = _bool3(circDimList, f"{who}: circDimList")
        _periodic_x_only(self._circ, who)
        self._tol = _positive("tolerance", who, tolerance, allow_zero=True)
        self._seed = seed
        self._grains = GrainCollection()

    def generate(self):
        from engine.geometry.fit_packer import PackingSpace, grid_points
        gen, lo, hi = self._gen, self._lo, self._hi
        two_d = bool(hi[2] == lo[2])
        gmin, gmax = gen.getMinGrainRadius(), gen.getMaxGrainRadius()
        big = max(gmax, gen.getMaxParticleRadius(), self._cpr)
        sp = PackingSpace(lo, hi, big, periodic_x=self._circ[0], table_spacing=8.0 * gmin,
                          border_width=4.0 * max(gmin, self._cpr))
        reg = sp.region(lo, hi, gmin, gmax, self._tol, self._fails,
                        planes=_box_planes(lo, hi, self._circ, two_d), two_d=two_d)
        state = _stream(self._seed, "GrainRandomBoxPacker")
        spans, tags = _pack_grains(sp, reg, grid_points(lo, hi, self._cpr), state, gen,
                                   "GrainRandomBoxPacker")
        pos, rad = sp.positions(), sp.radii()
        tg = np.zeros(rad.size, np.int64) if tags is None else (
            np.concatenate(tags) if tags else np.zeros(0, np.int64))
        self._spheres = SimpleSphereCollection._of_arrays(pos, rad, tags=tg)
        self._grains = GrainCollection()
        items = self._spheres._items
        for k, (start, count) in enumerate(spans):
            g = self._grains.createGrain()
            g.setId(k + 1)        # ESyS numbers a packer's grains from 1
            g._items = items[start:start + count]

    def getNumGrains(self):
        return self._grains.getNumGrains()

    def getGrainIterator(self):
        return self._grains.getGrainIterator()

    def getGrainCollection(self):
        return self._grains


# ----------------------------------------------------------------------------------------------
# GougeConfig
# ----------------------------------------------------------------------------------------------
class ParticleRndPackPrms:
    """ESyS ParticleRndPackPrms(size, minRadius, maxRadius): a rough block's thickness and
    particle radii."""

    def __init__(self, size, minRadius, maxRadius):
        who = "ParticleRndPackPrms"
        self.size = _positive("size", who, size, allow_zero=True)
        self.minRadius = _positive("minRadius", who, minRadius)
        self.maxRadius = _positive("maxRadius", who, maxRadius)
        if self.maxRadius < self.minRadius:
            raise ValueError(f"{who}: maxRadius ({maxRadius}) must be >= minRadius "
                             f"({minRadius})")


class GrainRndPackPrms:
    """ESyS GrainRndPackPrms(size, grainGenerator, connTag=0): the gouge layer's thickness, its
    grain generator and the tag of the bonds inside grains."""

    def __init__(self, size, grainGenerator, connTag=0):
        who = "GrainRndPackPrms"
        self.size = _positive("size", who, size, allow_zero=True)
        if not isinstance(grainGenerator, RndGrainGen):
            raise ValueError(f"{who}: grainGenerator must be a RndGrainGen, got "
                             f"{type(grainGenerator).__name__}")
        self.grainGenerator = grainGenerator
        if isinstance(connTag, bool) or not isinstance(connTag, (int, np.integer)):
            raise ValueError(f"{who}: connTag must be an integer, got {connTag!r}")
        self.connTag = int(connTag)


class GougeConfigPrms:
    """ESyS GougeConfigPrms(bBox, padRadius, rndBlockPrms, rndGougePrms, maxInsertFails,
    circDimList=[False]*3, overlapTol=0.001, connectionTol=0.01, blockConnTag=0): a gouge layer
    between rough blocks, layered along y (ESyS's XZ orientation)."""

    def __init__(self, bBox, padRadius, rndBlockPrms, rndGougePrms, maxInsertFails,
                 circDimList=(False, False, False), overlapTol=0.001, connectionTol=0.01,
                 blockConnTag=0):
        who = "GougeConfigPrms"
        self.bBox = bBox
        self._lo, self._hi = _box_corners(bBox, who)
        self.padRadius = _positive("padRadius", who, padRadius)
        if not isinstance(rndBlockPrms, ParticleRndPackPrms):
            raise ValueError(f"{who}: rndBlockPrms must be a ParticleRndPackPrms")
        if not isinstance(rndGougePrms, GrainRndPackPrms):
            raise ValueError(f"{who}: rndGougePrms must be a GrainRndPackPrms")
        self.rndBlockPrms = rndBlockPrms
        self.rndGougePrms = rndGougePrms
        self.maxInsertFails = _count("maxInsertFails", who, maxInsertFails)
        self.circDimList = _bool3(circDimList, f"{who}: circDimList")
        _periodic_x_only(self.circDimList, who)
        self.overlapTol = _positive("overlapTol", who, overlapTol, allow_zero=True)
        self.connectionTol = _positive("connectionTol", who, connectionTol, allow_zero=True)
        if isinstance(blockConnTag, bool) or not isinstance(blockConnTag, (int, np.integer)):
            raise ValueError(f"{who}: blockConnTag must be an integer, got {blockConnTag!r}")
        self.blockConnTag = int(blockConnTag)
        gen = rndGougePrms.grainGenerator
        self._gmin, self._gmax = gen.getMinParticleRadius(), gen.getMaxParticleRadius()

    def getMaxParticleRadius(self):
        return max(self.padRadius, self.rndBlockPrms.maxRadius, self._gmax)

    def getMinParticleRadius(self):
        return min(self.padRadius, self.rndBlockPrms.minRadius, self._gmin)

    def is2d(self):
        from engine.geometry.fit_packer import grid_sphere_bbox
        lo, hi = grid_sphere_bbox(self._lo, self._hi, self.getMaxParticleRadius())
        return bool(hi[2] - lo[2] == 0.0)


class GougeConfig:
    """ESyS GougeConfig(prms): generate() builds the regular blocks, the rough blocks and the
    gouge layer (engine.geometry.gouge), then the bonds: between touching (within
    connectionTol) particles of the blocks, not across the gouge, tagged blockConnTag; inside
    each grain, tagged connTag."""

    def __init__(self, prms):
        if not isinstance(prms, GougeConfigPrms):
            raise ValueError(f"GougeConfig needs a GougeConfigPrms, got {type(prms).__name__}")
        self._prms = prms
        self._layout = None
        self._pos = np.zeros((0, 3))
        self._rad = np.zeros(0)
        self._tag = np.zeros(0, np.int64)
        self._region = np.zeros(0, np.int64)   # 0 regular, 1/2 rough blocks, 3 gouge
        self._grain_spans = []
        self._conn = (np.zeros(0, np.int64),) * 3

    def generate(self):
        from engine.geometry.fit_packer import PackingSpace, grid_points
        from engine.geometry.gouge import gouge_layout
        p = self._prms
        fb, gp = p.rndBlockPrms, p.rndGougePrms
        gen = gp.grainGenerator
        lay = gouge_layout(p._lo, p._hi, p.padRadius, fb.size, fb.minRadius, fb.maxRadius,
                           gp.size, p._gmin, p._gmax, p.circDimList, p.overlapTol)
        self._layout = lay
        lo, hi = lay["bbox"]
        tlo, thi = lay["table"]
        two_d = lay["two_d"]
        per = p.circDimList[0]
        big = max(lay["max_radius"], gen.getMaxGrainRadius())
        space_lo, space_hi = lo.copy(), hi.copy()
        if per:
            space_lo[0], space_hi[0] = tlo[0], thi[0]
        sp = PackingSpace(space_lo, space_hi, big, periodic_x=per,
                          table_spacing=4.0 * lay["min_radius"],
                          border_width=2.1 * lay["max_radius"], capacity=1024)
        state = _stream(getattr(p, "seed", None), "GougeConfig")
        tol, fails = p.overlapTol, p.maxInsertFails
        region = []
        for rlo, rhi in lay["regular"]:
            reg = sp.region(rlo, rhi, p.padRadius, p.padRadius, tol, 1, two_d=two_d)
            n0 = sp.n
            sp.seed(reg, grid_points(rlo, rhi, p.padRadius), state, fixed_radius=p.padRadius)
            region += [0] * (sp.n - n0)
        for k, (rlo, rhi, planes) in enumerate(lay["fault"]):
            reg = sp.region(rlo, rhi, fb.minRadius, fb.maxRadius, tol, fails, planes=planes,
                            two_d=two_d)
            n0 = sp.n
            sp.seed(reg, grid_points(rlo, rhi, fb.maxRadius), state)
            sp.fill(reg, state)
            region += [1 + k] * (sp.n - n0)
        self._grain_spans = []
        grain_tags = []
        for rlo, rhi, planes in lay["gouge"]:
            gmin, gmax = gen.getMinGrainRadius(), gen.getMaxGrainRadius()
            reg = sp.region(rlo, rhi, gmin, gmax, tol, fails, planes=planes, two_d=two_d)
            n0 = sp.n
            spans, tags = _pack_grains(sp, reg, grid_points(rlo, rhi, gmax), state, gen,
                                       "GougeConfig")
            self._grain_spans += spans
            grain_tags.append(np.zeros(sp.n - n0, np.int64) if tags is None else
                              (np.concatenate(tags) if tags else np.zeros(0, np.int64)))
            region += [3] * (sp.n - n0)
        self._pos, self._rad = sp.positions(), sp.radii()
        self._region = np.asarray(region, dtype=np.int64)
        self._tag = np.zeros(self._rad.size, np.int64)
        if grain_tags:
            self._tag[self._region == 3] = np.concatenate(grain_tags)
        self._connect()

    def _connect(self):
        from engine.geometry import find_connections
        p = self._prms
        lx = float(self._layout["table"][1][0] - self._layout["table"][0][0])
        per = p.circDimList[0]
        ids = np.arange(self._rad.size, dtype=np.int64)
        blk = np.flatnonzero(self._region != 3)
        a, b = find_connections(self._pos[blk], self._rad[blk], ids[blk], p.connectionTol,
                                periodic_x=per, lx=lx)
        ra, rb = self._region[a], self._region[b]
        keep = ~(((ra == 1) & (rb == 2)) | ((ra == 2) & (rb == 1)))
        c1, c2 = [a[keep]], [b[keep]]
        ct = [np.full(int(keep.sum()), p.blockConnTag, np.int64)]
        grain_of = np.full(self._rad.size, -1, np.int64)
        for k, (start, count) in enumerate(self._grain_spans):
            grain_of[start:start + count] = k
        multi = np.flatnonzero(grain_of >= 0)
        if multi.size > 1:
            ga, gb = find_connections(self._pos[multi], self._rad[multi], ids[multi],
                                      p.connectionTol, periodic_x=per, lx=lx)
            same = grain_of[ga] == grain_of[gb]
            c1.append(ga[same])
            c2.append(gb[same])
            ct.append(np.full(int(same.sum()), p.rndGougePrms.connTag, np.int64))
        c1, c2, ct = np.concatenate(c1), np.concatenate(c2), np.concatenate(ct)
        order = np.lexsort((ct, c2, c1))
        self._conn = (c1[order], c2[order], ct[order])

    # ------------------------------------------------------------------ queries
    def _need(self):
        if self._layout is None:
            raise ValueError("GougeConfig: call generate() first")

    def getNumParticles(self):
        return int(self._rad.size)

    def getNumGrains(self):
        return len(self._grain_spans)

    def getParticleCollection(self):
        return SimpleSphereCollection._of_arrays(self._pos, self._rad, tags=self._tag)

    def getGrainCollection(self):
        spheres = self.getParticleCollection()._items
        gc = GrainCollection()
        for k, (start, count) in enumerate(self._grain_spans):
            g = gc.createGrain()
            g.setId(k + 1)
            g._items = spheres[start:start + count]
        return gc

    def getConnectionList(self):
        return _ConnectionList.of(*self._conn)

    def getCircDimList(self):
        return list(self._prms.circDimList)

    def getParticleBoundingBox(self):
        if not self._rad.size:
            return BoundingBox()
        r = self._rad[:, None]
        return BoundingBox(Vec3(*(self._pos - r).min(axis=0)),
                           Vec3(*(self._pos + r).max(axis=0)))

    getParticleBBox = getParticleBoundingBox

    def getDomainBoundingBox(self):
        """The particles' box, with the period's ends in periodic dimensions and z = 0 in 2D
        (what sim.setSpatialDomain wants)."""
        self._need()
        bb = self.getParticleBoundingBox()
        mn, mx = bb.getMinPt(), bb.getMaxPt()
        tlo, thi = self._layout["table"]
        for i in range(3):
            if self._prms.circDimList[i]:
                mn[i], mx[i] = tlo[i], thi[i]
        if self._layout["two_d"]:
            mn[2] = mx[2] = 0.0
        return BoundingBox(mn, mx)

    getDomainBBox = getDomainBoundingBox

    def tagGougeParticles(self, tag):
        self._tag[self._region == 3] = int(tag)

    def tagRndBlockParticles(self, tag):
        self._tag[(self._region == 1) | (self._region == 2)] = int(tag)

    def tagDrivingPlateParticles(self, lowDrivingTag, highDrivingTag, distanceFromBBoxEdge):
        """Particles within distanceFromBBoxEdge of the bottom (top) of the particles' box
        along y get lowDrivingTag (highDrivingTag)."""
        if not self._rad.size:
            return
        y, r = self._pos[:, 1], self._rad
        lo, hi = (y - r).min(), (y + r).max()
        d = float(distanceFromBBoxEdge)
        self._tag[y - r <= lo + d] = int(lowDrivingTag)
        self._tag[y + r >= hi - d] = int(highDrivingTag)

    def write(self, fileName):
        """ESyS's .geo file (LSMGeometry 1.2) of the particles and bonds."""
        self._need()
        p = self._prms
        tlo, thi = (v.copy() for v in self._layout["table"])
        mr, tol = self._layout["max_radius"], p.overlapTol
        if abs(thi[2] - tlo[2]) < 2.0 * mr:
            tlo[2] -= mr + tol
            thi[2] += mr + tol
        thi = thi + tol
        inside = np.all((self._pos >= tlo) & (self._pos <= thi), axis=1)
        sel = np.flatnonzero(inside)

        def g(v, prec=6):
            return f"{v:.{prec}g}"

        lines = ["LSMGeometry 1.2",
                 "BoundingBox " + " ".join(g(v) for v in (*tlo, *thi)),
                 "PeriodicBoundaries " + " ".join(str(int(c)) for c in p.circDimList),
                 "Dimension " + ("2D" if self._layout["two_d"] else "3D"),
                 "BeginParticles", "Simple", str(sel.size)]
        for i in sel:
            x, y, z = self._pos[i]
            lines.append(f"{g(x, 12)} {g(y, 12)} {g(z, 12)} {g(self._rad[i], 12)} {i} "
                         f"{self._tag[i]}")
        lines += ["EndParticles", "BeginConnect", str(self._conn[0].size)]
        lines += [f"{a} {b} {t}" for a, b, t in zip(*self._conn)]
        with open(fileName, "w") as fh:
            fh.write("\n".join(lines) + "\nEndConnect")

    def writeVtkXml(self, fileName):
        """A VTK XML PolyData file (.vtu-style points with radius, id and tag, bonds as
        lines) for ParaView."""
        self._need()
        n = self._rad.size
        pts = " ".join(f"{x:.9g} {y:.9g} {z:.9g}" for x, y, z in self._pos)
        conn = " ".join(f"{a} {b}" for a, b in zip(self._conn[0], self._conn[1]))
        offs = " ".join(str(2 * (k + 1)) for k in range(self._conn[0].size))

        def arr(name, vals, typ):
            return (f'<DataArray type="{typ}" Name="{name}" format="ascii">'
                    + " ".join(str(v) for v in vals) + "</DataArray>")

        xml = ['<?xml version="1.0"?>',
               '<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">',
               "<PolyData>",
               f'<Piece NumberOfPoints="{n}" NumberOfLines="{self._conn[0].size}">',
               "<PointData>",
               arr("radius", [f"{r:.9g}" for r in self._rad], "Float64"),
               arr("particleTag", self._tag.tolist(), "Int32"),
               arr("id", range(n), "Int32"),
               "</PointData>",
               '<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">'
               + pts + "</DataArray></Points>",
               "<Lines>",
               f'<DataArray type="Int32" Name="connectivity" format="ascii">{conn}</DataArray>',
               f'<DataArray type="Int32" Name="offsets" format="ascii">{offs}</DataArray>',
               "</Lines>",
               "</Piece>", "</PolyData>", "</VTKFile>"]
        with open(fileName, "w") as fh:
            fh.write("\n".join(xml) + "\n")


# ----------------------------------------------------------------------------------------------
# the rest of ESyS's names
# ----------------------------------------------------------------------------------------------
#: ESyS's compiled module of these classes (esys.lsm.geometry.GeometryPy): the same classes.
GeometryPy = types.ModuleType("esys.lsm.geometry.GeometryPy",
                              "ESyS's compiled geometry module: the classes of "
                              "esys.lsm.geometry.")

__all__ = [
    "SimpleSphere", "SimpleSphereCollection", "ParticleCollection", "Grain", "GrainCollection",
    "SimpleSphereCollectionIterator", "GrainCollectionGrainIterator",
    "TaggedIdConnectionIterator", "SsNeighbourParticleIdPairIterator",
    "TaggedIdConnection", "DistConnections", "ConnectionFinder", "SimpleSphereNeighbours",
    "Orientation", "SolidBox", "HollowBox", "CubicBlock", "HexagBlock", "SimpleBlock",
    "Packer", "BoxPackerBase", "BoxPacker", "CubicBoxPackerBase", "RndCubicBoxPackerBase",
    "RandomSpherePackerBase", "RandomBoxPackerBase", "GrainCubicBoxPacker", "GrainRndBoxPacker",
    "GrainRandomBoxPackerBase", "RandomBoxPacker", "CubicBoxPacker", "RandomSpherePacker",
    "GrainRandomBoxPacker", "RndGrainGen", "SingleParticleGrainGen", "SphericalGrainGen",
    "ParticleRndPackPrms", "GrainRndPackPrms", "GougeConfigPrms", "GougeConfig",
    "Vec3", "BoundingBox", "BoundingSphere", "Quaternion", "seedDefaultRng",
    "GeometryPy", "FoundationPy", "FileUtil", "InstallInfo", "OptParse", "PathSearcher",
    "Process", "ThreadedWriter", "getLogger", "pathSearcher", "process",
    "os", "subprocess", "sys", "threading",
]
_NOT_GEOMETRY_PY = {"FoundationPy", "GeometryPy", "FileUtil", "InstallInfo", "OptParse",
                    "PathSearcher", "Process", "ThreadedWriter", "getLogger", "pathSearcher",
                    "process", "os", "subprocess", "sys", "threading", "SingleParticleGrainGen",
                    "SphericalGrainGen"}
GeometryPy.__dict__.update({n: globals()[n] for n in __all__ if n not in _NOT_GEOMETRY_PY})


def __getattr__(name):
    if name == "esys" and "esys" in sys.modules:
        return sys.modules["esys"]
    raise AttributeError(f"module 'esys.lsm.geometry' has no attribute {name!r}")
