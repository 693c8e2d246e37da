"""Explicit time integration in ESyS-Particle's order (symplectic Euler).

Translation:  v <- v + dt F / m;  x <- x + dt v
Rotation:     w <- w + dt M / I;  q <- q + (dt / 2) (0, w) q, then q is normalised
with ESyS's floating-point operations (CParticle::integrate, CRotParticle::integrate and
rescale): v += (F (1/m)) dt, w += M ((1/I) dt), q *= 1/|q| -- so runs agree bit for bit.
In 2D (force2dComputations) F_z, M_x and M_y are zeroed first. A non-dynamic particle keeps its
position and velocity; a non-rotating one keeps its orientation and has zero angular velocity.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def integrate_translation(pos, vel, force, inv_mass, dynamic, dt, two_d):
    for p in range(pos.shape[0]):
        if two_d:
            force[p, 2] = 0.0
        if not dynamic[p]:
            continue
        im = inv_mass[p]
        for a in range(3):
            vel[p, a] += force[p, a] * im * dt              # ESyS: (F / m) dt
            pos[p, a] += vel[p, a] * dt


@njit(cache=True, error_model="numpy")
def integrate_rotation(quat, angvel, torque, inv_inertia, rotates, dt, two_d):
    for p in range(quat.shape[0]):
        if two_d:
            torque[p, 0] = 0.0
            torque[p, 1] = 0.0
        if not rotates[p]:
            angvel[p, 0] = 0.0
            angvel[p, 1] = 0.0
            angvel[p, 2] = 0.0
            continue
        ii = inv_inertia[p] * dt
        wx = angvel[p, 0] + torque[p, 0] * ii
        wy = angvel[p, 1] + torque[p, 1] * ii
        wz = angvel[p, 2] + torque[p, 2] * ii
        angvel[p, 0] = wx
        angvel[p, 1] = wy
        angvel[p, 2] = wz
        q0 = quat[p, 0]
        q1 = quat[p, 1]
        q2 = quat[p, 2]
        q3 = quat[p, 3]
        h = 0.5 * dt
        # (0, w) * q = (-w.qv, q0 w + w x qv)
        n0 = q0 + h * (-(wx * q1 + wy * q2 + wz * q3))
        n1 = q1 + h * (q0 * wx + (wy * q3 - wz * q2))
        n2 = q2 + h * (q0 * wy + (wz * q1 - wx * q3))
        n3 = q3 + h * (q0 * wz + (wx * q2 - wy * q1))
        inv = 1.0 / np.sqrt(n0 * n0 + n1 * n1 + n2 * n2 + n3 * n3)    # ESyS: q (1 / |q|)
        quat[p, 0] = n0 * inv
        quat[p, 1] = n1 * inv
        quat[p, 2] = n2 * inv
        quat[p, 3] = n3 * inv


@njit(cache=True, error_model="numpy")
def zero_rows(a):
    for p in range(a.shape[0]):
        for c in range(a.shape[1]):
            a[p, c] = 0.0
