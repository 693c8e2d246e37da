"""Regular sphere blocks and rigid transforms, reproducing ESyS-Particle 2.3.5.

All functions are pure: they take and return numpy arrays (positions ``(n, 3)`` float64, radii
``(n,)`` float64).  Particle ``k`` of a block has ESyS id ``k`` (ids are the row index) and tag
0; ESyS gives these SimpleSpheres the default mass ``r**3``.

ESyS conventions (source: danielfrascarelli/esys-particle)

``CubicBlock(dimCount, radius)`` / ``HexagBlock``
    (Python/esys/lsm/geometry/CubicBlockPy.cpp, HexagBlockPy.cpp -> Geometry/ClosePackBlock.hpp,
    Geometry/ClosePackIterator.{hpp,cpp}, Geometry/CubicBlockIterator.hpp,
    Geometry/HexagBlockIterator.hpp)  Close packings of equal spheres built from triangular
    layers.  With lattice indices ``(i, j, k)`` (``0 <= i < dimCount[0]`` etc.) the iterator
    runs ``i`` fastest, then ``j``, then ``k``; ids are assigned 0, 1, 2, ... in that order.
    The "packing" coordinates are::

        a = off_a(j, k) + 2 r i              (spacing 2r within a row)
        b = off_b(k, i) + sqrt(3) r j        (row spacing inside a layer)
        c =               sqrt(8/3) r k      (layer spacing)

    CubicBlock (face-centred cubic, ABC stacking): ``off_a = r`` iff ``(j odd) xor
    (k % 3 == 2)`` else 0, ``off_b = (0, 2r/sqrt3, r/sqrt3)[k % 3]``.
    HexagBlock (hexagonal close packing, ABAB stacking): ``off_a = r`` iff ``(j + k)`` odd,
    ``off_b = r/sqrt3`` for odd ``k`` else 0.
    The packing axes are mapped to x, y, z by the orientation; the Python default
    (``DEFAULT``) uses ``(a, b, c) -> (x, z, y)`` (layers stacked along y) when
    ``dimCount[2] > 1`` and ``(a, b, c) -> (x, y, z)`` (a single hexagonal layer in the xy
    plane, z = 0) when ``dimCount[2] <= 1``.  So ``dimCount[0]`` counts along x,
    ``dimCount[1]`` along z and ``dimCount[2]`` along y for a 3D block.  The iterator's minimum
    point is never set, i.e. particle 0 sits at the origin (0, 0, 0) (its centre, not its
    corner).  A ``dimCount=[6, 6, 6], radius=0.5`` block has 216 spheres spanning centres
    x in [0, 5.5], y in [0, 5 sqrt(8/3)/2] ~ [0, 4.08], z in [0, 5 sqrt(3)/2 + 1/sqrt(3)].

``SimpleBlock(dimCount, radius)``
    (Geometry/SimpleBlock.hpp)  Simple cubic lattice, centre ``2 r idx + r`` on each axis,
    except z where the ``+ r`` is only added when ``dimCount[2] > 1`` (2D blocks lie in z = 0);
    id ``= i + j nx + k nx ny`` (x fastest).

``rotate(axis, axisPt)``
    (Geometry/SimpleParticle.hpp ``SimpleParticle::rotate``; same formula in
    Foundation/vec3.hpp ``Vec3::rotate``)  ``phi = |axis|``, ``n = axis/phi``,
    ``r = p - axisPt``, ``r' = r cos(phi) + n (n.r)(1 - cos(phi)) + (r x n) sin(phi)``.
    Note the ``r x n`` term: this is a *clockwise* rotation by ``phi`` about ``n``
    (right-hand rule rotation by ``-phi``); e.g. axis (0, 0, pi/2) maps (1, 0, 0) to (0, -1, 0).
    A zero axis leaves the positions unchanged.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = ["cubic_block", "hexag_block", "simple_block", "rotate", "translate"]

_SQRT_3 = math.sqrt(3.0)
_SQRT_8_OVER_3 = math.sqrt(8.0 / 3.0)
_SQRT_1_OVER_3 = 1.0 / math.sqrt(3.0)


# ----------------------------------------------------------------------------------------------
# validation helpers
# ----------------------------------------------------------------------------------------------
def _dim_counts(dim_count) -> tuple[int, int, int]:
    try:
        vals = list(dim_count)
    except TypeError:
        raise ValueError(f"dim_count must be a sequence of 3 integers, got {dim_count!r}") from None
    if len(vals) != 3:
        raise ValueError(f"dim_count must have exactly 3 components, got {len(vals)}")
    out = []
    for v in vals:
        if isinstance(v, bool) or not isinstance(v, numbers.Integral) or int(v) < 1:
            raise ValueError(f"dim_count entries must be integers >= 1, got {dim_count!r}")
        out.append(int(v))
    return out[0], out[1], out[2]


def _radius(radius) -> float:
    if isinstance(radius, bool) or not isinstance(radius, numbers.Real):
        raise ValueError(f"radius must be a finite number > 0, got {radius!r}")
    r = float(radius)
    if not (math.isfinite(r) and r > 0.0):
        raise ValueError(f"radius must be a finite number > 0, got {radius!r}")
    return r


def _vec3(value, name: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of 3 numbers, got {value!r}") from None
    if arr.size != 3:
        raise ValueError(f"{name} must have exactly 3 components, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return arr


def _positions(pos) -> np.ndarray:
    try:
        arr = np.asarray(pos, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError("pos must be a numeric (n, 3) array") from None
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"pos must have shape (n, 3), got {arr.shape}")
    return arr


# ----------------------------------------------------------------------------------------------
# close packings (ESyS ClosePackIterator)
# ----------------------------------------------------------------------------------------------
def _close_pack(dim_count, radius, origin, kind: str):
    ni, nj, nk = _dim_counts(dim_count)
    r = _radius(radius)
    o = _vec3(origin, "origin")

    # lattice indices in ESyS iteration order: i fastest, then j, then k
    k, j, i = np.meshgrid(np.arange(nk), np.arange(nj), np.arange(ni), indexing="ij")
    i = i.reshape(-1)
    j = j.reshape(-1)
    k = k.reshape(-1)

    if kind == "cubic":
        off_a = np.where((j % 2 == 1) ^ (k % 3 == 2), r, 0.0)
        off_b = np.array([0.0, 2.0 * _SQRT_1_OVER_3 * r, _SQRT_1_OVER_3 * r])[k % 3]
    else:  # hexagonal close packing
        off_a = np.where((j + k) % 2 == 1, r, 0.0)
        off_b = np.where(k % 2 == 1, _SQRT_1_OVER_3 * r, 0.0)

    a = off_a + i * (2.0 * r)
    b = off_b + j * (r * _SQRT_3)
    c = k * (r * _SQRT_8_OVER_3)

    pos = np.empty((i.size, 3), dtype=np.float64)
    if nk <= 1:  # orientation XYZ: single layer in the xy plane
        dims = (0, 1, 2)
    else:  # DEFAULT orientation: layers stacked along y
        dims = (0, 2, 1)
    pos[:, dims[0]] = a
    pos[:, dims[1]] = b
    pos[:, dims[2]] = c
    pos += o
    rad = np.full(i.size, r, dtype=np.float64)
    return pos, rad


def cubic_block(dim_count, radius=0.5, origin=(0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """ESyS ``CubicBlock(dimCount, radius)``: face-centred cubic packing of equal spheres.

    Returns ``(pos, rad)`` with ``prod(dim_count)`` spheres; row ``k`` is ESyS particle id
    ``k``.  ``origin`` is added to every centre (ESyS itself uses the origin (0, 0, 0), where
    particle 0 is centred).  See the module docstring for the exact lattice convention.
    """
    return _close_pack(dim_count, radius, origin, "cubic")


def hexag_block(dim_count, radius=0.5, origin=(0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """ESyS ``HexagBlock(dimCount, radius)``: hexagonal close packing (ABAB layers).

    Same index/id/orientation conventions as :func:`cubic_block`.
    """
    return _close_pack(dim_count, radius, origin, "hexag")


def simple_block(dim_count, radius=0.5, origin=(0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """ESyS ``SimpleBlock(dimCount, radius)``: simple cubic lattice of touching spheres.

    Centre of lattice site ``(i, j, k)`` is ``(2ri + r, 2rj + r, 2rk + r)`` (the z ``+ r`` only
    when ``dim_count[2] > 1``) plus ``origin``; id ``= i + j nx + k nx ny`` = row index.
    """
    nx, ny, nz = _dim_counts(dim_count)
    r = _radius(radius)
    o = _vec3(origin, "origin")
    k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    pos = np.empty((nx * ny * nz, 3), dtype=np.float64)
    pos[:, 0] = i.reshape(-1) * (2.0 * r) + r
    pos[:, 1] = j.reshape(-1) * (2.0 * r) + r
    pos[:, 2] = k.reshape(-1) * (2.0 * r) + (r if nz > 1 else 0.0)
    pos += o
    return pos, np.full(pos.shape[0], r, dtype=np.float64)


# ----------------------------------------------------------------------------------------------
# rigid transforms
# ----------------------------------------------------------------------------------------------
def rotate(pos, axis, axis_point=(0.0, 0.0, 0.0)) -> np.ndarray:
    """ESyS ``SimpleSphereCollection.rotate(axis, axisPt)`` applied to ``pos`` (new array).

    Rotation by ``phi = |axis|`` radians about the line through ``axis_point`` with direction
    ``axis``, using ESyS's formula ``r' = r cos(phi) + n (n.r)(1 - cos(phi)) + (r x n) sin(phi)``
    -- i.e. clockwise about ``n`` when looking from the tip of ``n`` (right-hand rotation by
    ``-phi``).  ``axis = 0`` returns an unchanged copy.
    """
    p = _positions(pos)
    ax = _vec3(axis, "axis")
    pt = _vec3(axis_point, "axis_point")
    phi = math.sqrt(float(ax @ ax))
    if not phi > 0.0:
        return p.copy()
    n = ax / phi
    c = math.cos(phi)
    s = math.sin(phi)
    rel = p - pt
    out = rel * c + np.outer(rel @ n, n) * (1.0 - c) + np.cross(rel, n) * s
    out += pt
    return out


def translate(pos, translation) -> np.ndarray:
    """ESyS ``SimpleSphereCollection.translate(translation)``: ``pos + translation`` (new array)."""
    p = _positions(pos)
    t = _vec3(translation, "translation")
    return p + t
