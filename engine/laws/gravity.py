"""Gravity: a body force F = m g on every particle (ESyS GravityPrms(name, acceleration))."""
from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from engine.laws.base import Context, check_finite, check_name
from engine.laws.registry import law


@njit(cache=True, error_model="numpy")
def gravity_forces(mass, gx, gy, gz, force):
    for p in range(mass.shape[0]):
        force[p, 0] += mass[p] * gx
        force[p, 1] += mass[p] * gy
        force[p, 2] += mass[p] * gz


@law("body")
@dataclass(frozen=True)
class GravityPrms:
    """acceleration: a 3-vector (length / time^2)."""

    name: str
    acceleration: tuple[float, float, float]

    def __post_init__(self):
        check_name("GravityPrms", self.name)
        acc = tuple(self.acceleration)
        if len(acc) != 3:
            raise ValueError(f"GravityPrms: acceleration must have 3 components, got {acc!r}")
        object.__setattr__(self, "acceleration",
                           tuple(check_finite("GravityPrms", "acceleration", a) for a in acc))

    def apply(self, p, ctx: Context) -> None:
        gx, gy, gz = self.acceleration
        gravity_forces(p.mass, gx, gy, gz, p.force)
