"""Infinite planar walls (ESyS createWall(name, posn, normal)).

A wall is a point ``origin`` and a unit ``normal`` pointing to its active side. It moves only when
told to (moveWallBy, a loader or a servo); ``force`` is the total force the wall exerted ON the
particles during the last force pass (ESyS getWallForce / WallVectorFieldSaver "Force").
"""
from __future__ import annotations

import numpy as np


class Wall:
    def __init__(self, name: str, origin, normal):
        if not isinstance(name, str) or not name:
            raise ValueError(f"wall name must be a non-empty string, got {name!r}")
        o = np.asarray(origin, dtype=np.float64).reshape(-1)
        nv = np.asarray(normal, dtype=np.float64).reshape(-1)
        if o.shape != (3,) or not np.all(np.isfinite(o)):
            raise ValueError(f"wall {name!r}: posn must be 3 finite numbers, got {origin!r}")
        if nv.shape != (3,) or not np.all(np.isfinite(nv)):
            raise ValueError(f"wall {name!r}: normal must be 3 finite numbers, got {normal!r}")
        length = float(np.sqrt(nv @ nv))
        if length == 0.0:
            raise ValueError(f"wall {name!r}: normal must not be the zero vector")
        self.name = name
        self.origin = o.copy()
        self.origin0 = o.copy()
        self.normal = nv / length
        self.force = np.zeros(3)
        self.velocity = np.zeros(3)  # displacement of the last move divided by dt

    def move_by(self, d) -> None:
        d = np.asarray(d, dtype=np.float64).reshape(3)
        self.origin += d

    def __repr__(self) -> str:
        return f"Wall({self.name!r}, origin={self.origin.tolist()}, normal={self.normal.tolist()})"


class SphereBody:
    """A fixed spherical body that particles bounce off (ESyS createSphereBody(name, posn,
    radius)): a ``centre`` and a ``radius``. Like a wall it is not integrated: it moves only by
    moveSphereBodyBy; ``centre0`` is where it was created (ESyS's displacement origin) and
    ``force`` the total force it exerted ON the particles in the last force pass (ESyS
    getSphereBodyForce, the walls' sign)."""

    def __init__(self, name: str, centre, radius: float):
        if not isinstance(name, str) or not name:
            raise ValueError(f"sphere body name must be a non-empty string, got {name!r}")
        c = np.asarray(centre, dtype=np.float64).reshape(-1)
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise ValueError(f"sphere body {name!r}: posn must be 3 finite numbers, got "
                             f"{centre!r}")
        if isinstance(radius, bool) or not isinstance(radius, (int, float)) \
                or not np.isfinite(radius) or not radius > 0:
            raise ValueError(f"sphere body {name!r}: radius must be a number > 0, got "
                             f"{radius!r}")
        self.name = name
        self.centre = c.copy()
        self.centre0 = c.copy()
        self.radius = float(radius)
        self.force = np.zeros(3)

    def move_by(self, d) -> None:
        dx, dy, dz = (float(v) for v in np.asarray(d, dtype=np.float64).reshape(3))
        c = self.centre
        c[0] += dx
        c[1] += dy
        c[2] += dz

    def __repr__(self) -> str:
        return f"SphereBody({self.name!r}, centre={self.centre.tolist()}, radius={self.radius})"
