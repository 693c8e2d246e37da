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
