"""ESyS's esys.lsm.util value types: Vec3 and BoundingBox."""
from __future__ import annotations

import math


def _fmt(v: float) -> str:
    """C++ ostream default formatting (6 significant digits, %g style), as ESyS prints."""
    return "%g" % v


class Vec3:
    """A 3-vector. ``v * w`` between two Vec3 is the dot product, as in ESyS."""

    __slots__ = ("_v",)

    def __init__(self, x=0.0, y=0.0, z=0.0):
        if isinstance(x, (Vec3, list, tuple)) and y == 0.0 and z == 0.0:
            x, y, z = tuple(x)
        self._v = (float(x), float(y), float(z))

    def X(self):
        return self._v[0]

    def Y(self):
        return self._v[1]

    def Z(self):
        return self._v[2]

    def __getitem__(self, i):
        return self._v[i]

    def __len__(self):
        return 3

    def __iter__(self):
        return iter(self._v)

    def toList(self):
        return list(self._v)

    def toTuple(self):
        return tuple(self._v)

    def norm(self):
        return math.sqrt(sum(c * c for c in self._v))

    def norm2(self):
        return sum(c * c for c in self._v)

    def dot(self, o):
        return sum(a * b for a, b in zip(self._v, o))

    def cross(self, o):
        a, b = self._v, tuple(o)
        return Vec3(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                    a[0] * b[1] - a[1] * b[0])

    def __add__(self, o):
        return Vec3(*(a + b for a, b in zip(self._v, o)))

    def __sub__(self, o):
        return Vec3(*(a - b for a, b in zip(self._v, o)))

    def __neg__(self):
        return Vec3(*(-a for a in self._v))

    def __mul__(self, o):
        if isinstance(o, Vec3):
            return self.dot(o)
        return Vec3(*(a * o for a in self._v))

    __rmul__ = __mul__

    def __truediv__(self, o):
        return Vec3(*(a / o for a in self._v))

    def __eq__(self, o):
        return isinstance(o, Vec3) and self._v == o._v

    def __hash__(self):
        return hash(self._v)

    def __str__(self):
        return " ".join(_fmt(c) for c in self._v)

    def __repr__(self):
        return f"Vec3({self._v[0]!r}, {self._v[1]!r}, {self._v[2]!r})"


class BoundingBox:
    """ESyS BoundingBox(minPt, maxPt)."""

    def __init__(self, minPt=None, maxPt=None):
        self._min = Vec3(minPt if minPt is not None else (0, 0, 0))
        self._max = Vec3(maxPt if maxPt is not None else (0, 0, 0))

    def getMinPt(self):
        return self._min

    def getMaxPt(self):
        return self._max

    def getSizes(self):
        return self._max - self._min

    def getCentre(self):
        return (self._min + self._max) * 0.5

    def __str__(self):
        return f"{self._min} {self._max}"

    def __repr__(self):
        return f"BoundingBox({self._min!r}, {self._max!r})"
