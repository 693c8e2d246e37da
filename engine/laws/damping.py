"""LinDamping and RotDamping: viscous damping solved implicitly per particle (ESyS
LinDampingPrms(name, viscosity, maxIterations) and RotDampingPrms(name, viscosity, maxIterations)).

LinDamping, after every other force F is known, iterates from v_rel = 0:
    v_rel <- v + (dt / m) (F - viscosity m v_rel)
until |v_rel - v_rel_previous| <= TOLERANCE (1e-3, absolute); the damping force is then
F_d = -viscosity m v_rel. If the loop ran maxIterations times ESyS applies no damping force at all
in that step, even when the last iteration converged (reproduced here).
RotDamping does the same with the angular velocity w, torque M and moment of inertia I:
    w_rel <- w + (dt / I) (M - viscosity I w_rel),  M_d = -viscosity I w_rel.
Units: viscosity 1 / time.
"""
from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from engine.laws.base import Context, check_name, check_positive
from engine.laws.registry import law

TOLERANCE = 1e-3


@njit(cache=True, error_model="numpy")
def damping_forces(vel, force, inv_mass, visc, dt, max_iter, tol):
    """Adds -visc m v_rel to force (force and velocity may equally be torque and angular velocity,
    with inv_mass the inverse moment of inertia). ESyS's loop: iterate while |dv|^4 > tol^4 and
    fewer than max_iter iterations; no damping force if the iteration cap was reached."""
    tol4 = tol * tol * tol * tol
    for p in range(vel.shape[0]):
        im = inv_mass[p]
        m = 1.0 / im if im != 0.0 else 0.0
        rx = 0.0
        ry = 0.0
        rz = 0.0
        err = 1.0
        n = 0
        while err * err > tol4 and n < max_iter:
            n += 1
            nx = vel[p, 0] + im * dt * (force[p, 0] - visc * m * rx)
            ny = vel[p, 1] + im * dt * (force[p, 1] - visc * m * ry)
            nz = vel[p, 2] + im * dt * (force[p, 2] - visc * m * rz)
            ex = nx - rx
            ey = ny - ry
            ez = nz - rz
            rx, ry, rz = nx, ny, nz
            err = ex * ex + ey * ey + ez * ez
        if n < max_iter:
            force[p, 0] -= visc * m * rx
            force[p, 1] -= visc * m * ry
            force[p, 2] -= visc * m * rz


def _validate(law: str, obj) -> None:
    check_name(law, obj.name)
    object.__setattr__(obj, "viscosity", check_positive(law, "viscosity", obj.viscosity))
    if not isinstance(obj.maxIterations, int) or isinstance(obj.maxIterations, bool) \
            or obj.maxIterations < 1:
        raise ValueError(f"{law}: maxIterations must be an integer >= 1, got {obj.maxIterations!r}")


@law("damping", single=True, order=0)
@dataclass(frozen=True)
class LinDampingPrms:
    name: str
    viscosity: float
    maxIterations: int = 100

    def __post_init__(self):
        _validate("LinDampingPrms", self)

    def apply(self, p, ctx: Context) -> None:
        damping_forces(p.vel, p.force, p.inv_mass, self.viscosity, ctx.dt, self.maxIterations,
                       TOLERANCE)


@law("damping", rotational_only=True, single=True, order=1)
@dataclass(frozen=True)
class RotDampingPrms:
    name: str
    viscosity: float
    maxIterations: int = 100

    def __post_init__(self):
        _validate("RotDampingPrms", self)

    def apply(self, p, ctx: Context) -> None:
        damping_forces(p.angvel, p.torque, p.inv_inertia, self.viscosity, ctx.dt,
                       self.maxIterations, TOLERANCE)
