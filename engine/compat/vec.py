"""ESyS's esys.lsm.util value types: Vec3, BoundingBox, BoundingSphere and Quaternion."""
from __future__ import annotations

import math
import numbers


def _fmt(v: float) -> str:
    """C++ ostream default formatting (6 significant digits, %g style), as ESyS prints."""
    return "%g" % v


class Vec3:
    """ESyS Vec3(x, y, z) (also Vec3([x, y, z])). Components can be set (``v[0] = 1.0``), as
    in ESyS. ``v * w`` between two Vec3 is the dot product and ``-v``, ``2 * v`` work (dembatch
    extensions; ESyS has neither)."""

    __slots__ = ("_v",)

    def __init__(self, x=0.0, y=0.0, z=0.0):
        if not isinstance(x, numbers.Real) and y == 0.0 and z == 0.0:
            x, y, z = tuple(x)
        self._v = [float(x), float(y), float(z)]

    def X(self):
        return self._v[0]

    def Y(self):
        return self._v[1]

    def Z(self):
        return self._v[2]

    def __getitem__(self, i):
        return self._v[i]

    def __setitem__(self, i, value):
        if not -3 <= i < 3:
            raise IndexError(f"Vec3 index {i} out of range")
        self._v[i] = float(value)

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

    def rotate(self, axis, axisPt=None):
        """ESyS Vec3.rotate(axis, axisPt): this point rotated by |axis| radians about the line
        through axisPt along axis, in ESyS's (clockwise) sense; returns a new Vec3."""
        a = tuple(axis)
        phi = math.sqrt(sum(c * c for c in a))
        pt = (0.0, 0.0, 0.0) if axisPt is None else tuple(axisPt)
        if not phi > 0.0:
            return Vec3(*self._v)
        n = [c / phi for c in a]
        r = [self._v[i] - pt[i] for i in range(3)]
        c, s = math.cos(phi), math.sin(phi)
        nr = sum(n[i] * r[i] for i in range(3))
        rxn = (r[1] * n[2] - r[2] * n[1], r[2] * n[0] - r[0] * n[2], r[0] * n[1] - r[1] * n[0])
        return Vec3(*(r[i] * c + n[i] * nr * (1.0 - c) + rxn[i] * s + pt[i] for i in range(3)))

    def cross(self, o):
        a, b = self._v, tuple(o)
        return Vec3(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                    a[0] * b[1] - a[1] * b[0])

    def __add__(self, o):
        if isinstance(o, numbers.Real):
            return Vec3(*(a + o for a in self._v))
        return Vec3(*(a + b for a, b in zip(self._v, o)))

    def __sub__(self, o):
        if isinstance(o, numbers.Real):
            return Vec3(*(a - o for a in self._v))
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
        return hash(tuple(self._v))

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
        return Vec3(self._min)

    def getMaxPt(self):
        return Vec3(self._max)

    def getSize(self):
        return self._max - self._min

    getSizes = getSize      # the C++ name (dembatch has always accepted it)

    def getCentre(self):
        return (self._min + self._max) * 0.5

    getCenter = getCentre

    def intersectsWith(self, pt):
        """True if the point lies in the box (boundary included)."""
        p = tuple(pt)
        return all(self._min[i] <= p[i] <= self._max[i] for i in range(3))

    def __eq__(self, o):
        return (isinstance(o, BoundingBox) and self._min == o._min and self._max == o._max)

    __hash__ = object.__hash__

    def __str__(self):
        return f"{self._min} {self._max}"

    def __repr__(self):
        return f"{type(self).__name__}({self._min!r}, {self._max!r})"


class BoundingSphere:
    """ESyS BoundingSphere(centrePt=Vec3(0,0,0), radius=0.0): a centre and a radius (the
    region a RandomSpherePacker fills)."""

    def __init__(self, centrePt=None, radius=0.0):
        self._c = Vec3(centrePt if centrePt is not None else (0, 0, 0))
        self._r = float(radius)

    def getCentre(self):
        return Vec3(self._c)

    getCenter = getCentre

    def getRadius(self):
        return self._r

    def __str__(self):
        return f"{self._c} {_fmt(self._r)}"

    def __repr__(self):
        return f"BoundingSphere({self._c!r}, {self._r!r})"


class Quaternion:
    """ESyS Quaternion(q0=1, q1=0, q2=0, q3=0): q0 is the scalar part."""

    __slots__ = ("_q",)

    def __init__(self, q0=1.0, q1=0.0, q2=0.0, q3=0.0):
        self._q = [float(q0), float(q1), float(q2), float(q3)]

    def __getitem__(self, i):
        return self._q[i]

    def __setitem__(self, i, value):
        if not -4 <= i < 4:
            raise IndexError(f"Quaternion index {i} out of range")
        self._q[i] = float(value)

    def __len__(self):
        return 4

    def __iter__(self):
        return iter(self._q)

    def __eq__(self, o):
        return isinstance(o, Quaternion) and self._q == o._q

    __hash__ = object.__hash__

    def toList(self):
        return list(self._q)

    def toTuple(self):
        return tuple(self._q)

    def normalise(self):
        n = math.sqrt(sum(c * c for c in self._q))
        if n > 0.0:
            self._q = [c / n for c in self._q]

    normalize = normalise

    def asAngleAxisPair(self):
        """(angle 2 acos(q0), vector part (q1, q2, q3)), as ESyS's C++ defines it (ESyS's
        Python binding of 2.3.5 returns asAngleAxis() here by mistake)."""
        return 2.0 * math.acos(max(-1.0, min(1.0, self._q[0]))), Vec3(*self._q[1:])

    def asAngleAxis(self):
        """The vector part scaled to length 2 acos(q0) (nan for the identity, as in ESyS)."""
        v = self._q[1:]
        norm = math.sqrt(sum(c * c for c in v))
        ang = 2.0 * math.acos(self._q[0]) if -1.0 <= self._q[0] <= 1.0 else math.nan
        f = ang / norm if norm > 0.0 else math.nan
        return Vec3(*(c * f for c in v))

    def __str__(self):
        return " ".join(_fmt(c) for c in self._q)

    def __repr__(self):
        return "Quaternion({}, {}, {}, {})".format(*self._q)
