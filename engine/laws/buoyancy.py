"""Buoyancy: a body force F = -rho_f V g on the submerged volume V of each particle (ESyS
BuoyancyPrms(name, acceleration, fluidDensity, fluidHeight), made with LsmMpi.createBuoyancy or
createInteractionGroup).

The height of a particle is h = -x . g/|g| (measured against the acceleration g); the fluid
fills everything below height H = fluidHeight. With the particle's radius r:
- 3D: fully submerged (H >= h + r): V = 4/3 pi r^3; partly (h - r <= H < h + r): with the cap
  depth d = r - |h - H|, V = pi d^2 (3r - d) / 3 when the centre is above the surface (H < h) and
  V = pi (4 r^3 - d^2 (3r - d)) / 3 when below; dry (H < h - r): V = 0.
- 2D (a disc's area): fully submerged V = pi r^2; partly, with theta = 2 acos(|h - H| / r):
  V = r^2 (theta - sin theta) / 2 when the centre is above the surface, and
  V = pi r^2 (pi - (theta - sin theta) / 2) when below; this last is ESyS 2.3.5's formula as it
  is (the area of the disc below a chord is r^2 (pi - (theta - sin theta) / 2): ESyS's has an
  extra factor pi), reproduced here.
Units: acceleration length / time^2, fluidDensity mass / length^3 (length^2 in 2D), fluidHeight
length.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import Context, check_finite, check_name, check_nonneg
from engine.laws.registry import law


@njit(cache=True, error_model="numpy")
def buoyancy_forces(pos, rad, gx, gy, gz, ux, uy, uz, rho, level, two_d, force):
    for p in range(pos.shape[0]):
        r = rad[p]
        h = -(pos[p, 0] * ux + pos[p, 1] * uy + pos[p, 2] * uz)
        if level >= h + r:
            vol = np.pi * r * r if two_d else 4.0 * np.pi * r * r * r / 3.0
        elif level >= h - r:
            if two_d:
                if level < h:
                    theta = 2.0 * np.arccos((h - level) / r)
                    vol = 0.5 * r * r * (theta - np.sin(theta))
                else:
                    theta = 2.0 * np.arccos((level - h) / r)
                    vol = np.pi * r * r * (np.pi - 0.5 * (theta - np.sin(theta)))
            else:
                if level < h:
                    d = r - (h - level)
                    vol = np.pi * d * d * (3.0 * r - d) / 3.0
                else:
                    d = r - (level - h)
                    vol = np.pi * (4.0 * r * r * r - d * d * (3.0 * r - d)) / 3.0
        else:
            vol = 0.0
        force[p, 0] += -1.0 * gx * rho * vol
        force[p, 1] += -1.0 * gy * rho * vol
        force[p, 2] += -1.0 * gz * rho * vol


@law("body")
@dataclass(frozen=True)
class BuoyancyPrms:
    """BuoyancyPrms(name, acceleration, fluidDensity, fluidHeight); see the module docstring."""

    name: str
    acceleration: tuple[float, float, float]
    fluidDensity: float
    fluidHeight: float

    def __post_init__(self):
        check_name("BuoyancyPrms", self.name)
        acc = tuple(self.acceleration)
        if len(acc) != 3:
            raise ValueError(f"BuoyancyPrms: acceleration must have 3 components, got {acc!r}")
        acc = tuple(check_finite("BuoyancyPrms", "acceleration", a) for a in acc)
        if not any(acc):
            raise ValueError("BuoyancyPrms: acceleration must not be zero (it gives 'up')")
        object.__setattr__(self, "acceleration", acc)
        object.__setattr__(self, "fluidDensity",
                           check_nonneg("BuoyancyPrms", "fluidDensity", self.fluidDensity))
        object.__setattr__(self, "fluidHeight",
                           check_finite("BuoyancyPrms", "fluidHeight", self.fluidHeight))

    def apply(self, p, ctx: Context) -> None:
        gx, gy, gz = self.acceleration
        n = math.sqrt(gx * gx + gy * gy + gz * gz)
        buoyancy_forces(p.pos, p.rad, gx, gy, gz, gx / n, gy / n, gz / n, self.fluidDensity,
                        self.fluidHeight, ctx.two_d, p.force)
