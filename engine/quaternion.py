"""Quaternion helpers for numba kernels. A quaternion is (w, x, y, z), stored as 4 floats.

ESyS-Particle's conventions: the product (s1, v1)(s2, v2) = (s1 s2 - v1.v2, s1 v2 + s2 v1 +
v1 x v2);
the inverse of a unit quaternion is its conjugate; ``to_matrix`` gives the matrix that takes a
global vector into the body frame (the transpose of the usual rotation matrix R(q)).
"""
from __future__ import annotations

from numba import njit


@njit(cache=True, error_model="numpy")
def qmul(a0, a1, a2, a3, b0, b1, b2, b3):
    return (a0 * b0 - (a1 * b1 + a2 * b2 + a3 * b3),
            a0 * b1 + b0 * a1 + (a2 * b3 - a3 * b2),
            a0 * b2 + b0 * a2 + (a3 * b1 - a1 * b3),
            a0 * b3 + b0 * a3 + (a1 * b2 - a2 * b1))


@njit(cache=True, error_model="numpy")
def to_matrix(w, x, y, z):
    """ESyS Quaternion::to_matrix (global -> body frame), as a row-major 9-tuple."""
    return (w * w + x * x - y * y - z * z, 2.0 * (x * y + w * z), 2.0 * (x * z - w * y),
            2.0 * (x * y - w * z), w * w - x * x + y * y - z * z, 2.0 * (y * z + w * x),
            2.0 * (x * z + w * y), 2.0 * (y * z - w * x), w * w - x * x - y * y + z * z)


@njit(cache=True, error_model="numpy")
def matvec(m, v0, v1, v2):
    return (m[0] * v0 + m[1] * v1 + m[2] * v2,
            m[3] * v0 + m[4] * v1 + m[5] * v2,
            m[6] * v0 + m[7] * v1 + m[8] * v2)


@njit(cache=True, error_model="numpy")
def matTvec(m, v0, v1, v2):
    """m transposed times v."""
    return (m[0] * v0 + m[3] * v1 + m[6] * v2,
            m[1] * v0 + m[4] * v1 + m[7] * v2,
            m[2] * v0 + m[5] * v1 + m[8] * v2)
