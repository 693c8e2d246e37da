"""The spatial domain: a box, an optional periodic X direction and the 2D flag."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Domain:
    """Axis-aligned box [lo, hi] (ESyS setSpatialDomain(bBox, circDimList)).

    periodic_x: ESyS circDimList = [True, False, False]; particles leaving through x wrap round.
    two_d: ESyS force2dComputations(True); z forces and x/y torques are zeroed.
    Particles that leave the box in a non-periodic direction are removed from the simulation at
    the next neighbour rebuild, as ESyS does (see ``kept``).
    """

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    periodic_x: bool = False
    two_d: bool = False

    def __post_init__(self):
        lo = tuple(float(v) for v in self.lo)
        hi = tuple(float(v) for v in self.hi)
        if len(lo) != 3 or len(hi) != 3:
            raise ValueError("spatial domain corners must have 3 components")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        for k, axis in enumerate("xyz"):
            if not np.isfinite(lo[k]) or not np.isfinite(hi[k]):
                raise ValueError(f"spatial domain {axis} bounds must be finite, "
                                 f"got {lo[k]}, {hi[k]}")
            if hi[k] < lo[k] or (hi[k] == lo[k] and not (self.two_d and k == 2)):
                raise ValueError(
                    f"spatial domain must have max > min in {axis}, got {lo[k]} .. {hi[k]}"
                    + (" (a flat z extent needs force2dComputations(True))" if k == 2 else ""))

    @property
    def length_x(self) -> float:
        return self.hi[0] - self.lo[0]

    def grid_bounds(self, grid_spacing: float) -> tuple[np.ndarray, np.ndarray]:
        """ESyS's grid-aligned domain: each non-periodic extent grown symmetrically to a whole
        number of gridSpacing cells. Particles inside it are the "inner" ones."""
        lo = np.array(self.lo)
        hi = np.array(self.hi)
        for k in range(3):
            if (k == 0 and self.periodic_x) or (k == 2 and self.two_d):
                continue
            length = hi[k] - lo[k]
            grown = grid_spacing * np.ceil(length / grid_spacing - 1e-9)
            lo[k] -= 0.5 * (grown - length)
            hi[k] += 0.5 * (grown - length)
        return lo, hi

    def kept(self, pos: np.ndarray, grid_spacing: float) -> np.ndarray:
        """Mask of particles ESyS keeps at a rebuild: inside the grid-aligned domain plus one
        padding cell of gridSpacing in every non-periodic direction."""
        lo, hi = self.grid_bounds(grid_spacing)
        keep = np.ones(pos.shape[0], dtype=bool)
        for k in range(3):
            if (k == 0 and self.periodic_x) or (k == 2 and self.two_d):
                continue
            keep &= (pos[:, k] >= lo[k] - grid_spacing) & (pos[:, k] < hi[k] + grid_spacing)
        return keep

    def inner(self, pos: np.ndarray, grid_spacing: float) -> np.ndarray:
        """Mask of particles inside the grid-aligned domain (those ESyS reports)."""
        lo, hi = self.grid_bounds(grid_spacing)
        inside = np.ones(pos.shape[0], dtype=bool)
        for k in range(3):
            if (k == 0 and self.periodic_x) or (k == 2 and self.two_d):
                continue
            inside &= (pos[:, k] >= lo[k]) & (pos[:, k] < hi[k])
        return inside

    def contains(self, pos: np.ndarray) -> np.ndarray:
        """Boolean mask of positions inside the box (periodic x is always inside)."""
        inside = np.ones(pos.shape[0], dtype=bool)
        for k in range(3):
            if k == 0 and self.periodic_x:
                continue
            if k == 2 and self.two_d:
                continue
            inside &= (pos[:, k] >= self.lo[k]) & (pos[:, k] <= self.hi[k])
        return inside
