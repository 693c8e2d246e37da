"""ABCDamping: viscous damping for absorbing boundaries (ESyS ABCDampingPrms(type, name,
viscosity, maxIterations, Vref, pos, normal, c1), with type "ABCDamping").

Each particle gets its own viscosity from the distance d = |(x0 - pos) . normal| of its initial
position x0 to the plane through `pos` with normal `normal`:
    viscosity_p = viscosity exp(-c1 d)
so that particles near the boundary are damped strongly and those far from it hardly at all.
The damping is then LinDamping's implicit viscous damping relative to the velocity Vref, after
every other force F is known: from v_rel = 0 iterate
    v_rel <- v - Vref + (dt / m) (F - viscosity_p m v_rel)
until |v_rel - v_rel_previous|^2 <= 1e-3^2 or maxIterations iterations; the force is
F_d = -viscosity_p m v_rel, and none at all if the loop ran maxIterations times.
Units: viscosity 1 / time, c1 1 / length, Vref length / time; `normal` is used as given (ESyS
does not normalise it, nor does dembatch).
ESyS keeps the group under its name, among the other dampings in the ASCII order of their keys;
here it comes after LinDamping, RotDamping and LocalDamping (order 4).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import Context, check_finite, check_name, check_nonneg
from engine.laws.registry import law

TOLERANCE = 1e-3


@njit(cache=True, error_model="numpy")
def abc_damping_forces(vel, force, inv_mass, pos0, visc0, c1, px, py, pz, nx, ny, nz,
                       vrx, vry, vrz, dt, max_iter, tol):
    tol4 = tol * tol * tol * tol
    for p in range(vel.shape[0]):
        dist = abs((pos0[p, 0] - px) * nx + (pos0[p, 1] - py) * ny + (pos0[p, 2] - pz) * nz)
        visc = visc0 / np.exp(dist * c1)
        im = inv_mass[p]
        m = 1.0 / im if im != 0.0 else 0.0
        rx = 0.0
        ry = 0.0
        rz = 0.0
        err = 1.0
        n = 0
        while err * err > tol4 and n < max_iter:
            n += 1
            ax = vel[p, 0] - vrx + im * dt * (force[p, 0] - rx * visc * m)
            ay = vel[p, 1] - vry + im * dt * (force[p, 1] - ry * visc * m)
            az = vel[p, 2] - vrz + im * dt * (force[p, 2] - rz * visc * m)
            ex = ax - rx
            ey = ay - ry
            ez = az - rz
            rx, ry, rz = ax, ay, az
            err = ex * ex + ey * ey + ez * ez
        if n < max_iter:
            force[p, 0] -= visc * rx * m
            force[p, 1] -= visc * ry * m
            force[p, 2] -= visc * rz * m


def _vec3(name: str, value) -> tuple[float, float, float]:
    v = tuple(value)
    if len(v) != 3:
        raise ValueError(f"ABCDampingPrms: {name} must have 3 components, got {v!r}")
    return tuple(check_finite("ABCDampingPrms", name, c) for c in v)


@law("damping", order=4)
@dataclass(frozen=True)
class ABCDampingPrms:
    """ABCDampingPrms(type, name, viscosity, maxIterations, Vref, pos, normal, c1); see the
    module docstring."""

    type: str
    name: str
    viscosity: float
    maxIterations: int
    Vref: tuple[float, float, float]
    pos: tuple[float, float, float]
    normal: tuple[float, float, float]
    c1: float

    def __post_init__(self):
        if self.type != "ABCDamping":
            raise ValueError(f"ABCDampingPrms: type must be 'ABCDamping' (ESyS's workers make a "
                             f"plain LinDamping / RotDamping of any other), got {self.type!r}")
        check_name("ABCDampingPrms", self.name)
        object.__setattr__(self, "viscosity",
                           check_nonneg("ABCDampingPrms", "viscosity", self.viscosity))
        if not isinstance(self.maxIterations, int) or isinstance(self.maxIterations, bool) \
                or self.maxIterations < 1:
            raise ValueError(f"ABCDampingPrms: maxIterations must be an integer >= 1, got "
                             f"{self.maxIterations!r}")
        for f in ("Vref", "pos", "normal"):
            object.__setattr__(self, f, _vec3(f, getattr(self, f)))
        object.__setattr__(self, "c1", check_finite("ABCDampingPrms", "c1", self.c1))

    def apply(self, p, ctx: Context) -> None:
        abc_damping_forces(p.vel, p.force, p.inv_mass, p.pos0, self.viscosity, self.c1,
                           *self.pos, *self.normal, *self.Vref, ctx.dt, self.maxIterations,
                           TOLERANCE)
