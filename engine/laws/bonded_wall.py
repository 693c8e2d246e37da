"""NRotBondedWall: particles of one tag tied to a planar wall by linear springs
(ESyS NRotBondedWallPrms(name, wallName, normalK, particleTag)).

For each particle whose tag was particleTag when the group was created:
    F = -k_b (u_p - u_w),  u_p = x - x_initial,  u_w = O - O_initial
    k_b = pi r normalK in 3D (ESyS takes pi = 3.1415926536 here), normalK in 2D.
The group's other candidate particles (|dist| < gridSpacing at the last rebuild) meet the wall
as an NRotElasticWall with the same normalK. ``wall.force`` accumulates the force on the
particles. The bonds are kept by particle id.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import Context, check_name, check_positive
from engine.laws.elastic_wall import (
    elastic_wall_forces,
    elastic_wall_response,
    wall_candidates,
    wall_stiffness,
)

BOND_PI = 3.1415926536


@njit(cache=True, error_model="numpy")
def bonded_wall_forces(pos, pos0, rad, slots, origin, origin0, k, two_d, force, wall_force):
    for c in range(slots.shape[0]):
        p = slots[c]
        ke = wall_stiffness(k, rad[p], two_d, BOND_PI)
        for a in range(3):
            f = -ke * ((pos[p, a] - pos0[p, a]) - (origin[a] - origin0[a]))
            force[p, a] += f
            wall_force[a] += f


@njit(cache=True, error_model="numpy")
def bonded_wall_response(pos, pos0, rad, slots, origin, origin0, k, two_d):
    """(sum of k_b, total force of the bonds on the particles)."""
    stiff = 0.0
    fout = np.zeros(3)
    for c in range(slots.shape[0]):
        p = slots[c]
        ke = wall_stiffness(k, rad[p], two_d, BOND_PI)
        stiff += ke
        for a in range(3):
            fout[a] += -ke * ((pos[p, a] - pos0[p, a]) - (origin[a] - origin0[a]))
    return stiff, fout


@njit(cache=True, error_model="numpy")
def servo_bonded_wall(pos, pos0, rad, slots, cand, origin, origin0, normal, k, two_d, target):
    """ESyS applyForceToWall on a bonded wall group: K = sum of bond stiffnesses plus touching
    elastic ones, computed once; then at most 10 moves of (target + F_g) . F^ / K along F^,
    stopping once a move is no longer than 1e-5. Moves ``origin`` in place."""
    fmag = np.sqrt(target[0] ** 2 + target[1] ** 2 + target[2] ** 2)
    if fmag == 0.0:
        return
    fh = target / fmag
    kb, _ = bonded_wall_response(pos, pos0, rad, slots, origin, origin0, k, two_d)
    ke, _ = elastic_wall_response(pos, rad, cand, origin, normal, k, two_d)
    stiff = kb + ke
    for _ in range(10):
        _, fb = bonded_wall_response(pos, pos0, rad, slots, origin, origin0, k, two_d)
        _, fe = elastic_wall_response(pos, rad, cand, origin, normal, k, two_d)
        push = (fb[0] + fe[0]) * fh[0] + (fb[1] + fe[1]) * fh[1] + (fb[2] + fe[2]) * fh[2]
        step = (fmag - push) / stiff if stiff > 0.0 else 1e-5
        for a in range(3):
            origin[a] += step * fh[a]
        if abs(step) <= 1e-5:
            break


@dataclass(frozen=True)
class NRotBondedWallPrms:
    name: str
    wallName: str
    normalK: float
    particleTag: int

    def __post_init__(self):
        law = "NRotBondedWallPrms"
        check_name(law, self.name)
        check_name(law, self.wallName)
        object.__setattr__(self, "normalK", check_positive(law, "normalK", self.normalK))
        tag = self.particleTag
        if not isinstance(tag, (int, np.integer)) or isinstance(tag, bool):
            raise ValueError(f"{law}: particleTag must be an integer, got {self.particleTag!r}")


class BondedWallGroup:
    def __init__(self, prms: NRotBondedWallPrms, wall, particles):
        self.prms = prms
        self.name = prms.name
        self.wall = wall
        self.bonded_ids = np.sort(particles.id[particles.tag == prms.particleTag])
        self.slots = np.zeros(0, np.int64)
        self.candidates = np.zeros(0, np.int64)

    category = "wall"

    def on_rebuild(self, sim, old_keys) -> None:
        """Re-find the bonded ids' slots (those that left the domain drop out) and the elastic
        candidates among the other particles."""
        p, grid_spacing, n = sim.particles, sim.neighbours.grid_spacing, sim.n_owned
        bonded = np.isin(p.id[:n], self.bonded_ids)
        if sim.comm is None:
            self.bonded_ids = np.sort(p.id[bonded])
        self.slots = np.flatnonzero(bonded).astype(np.int64)
        self.candidates = wall_candidates(p.pos[:n], self.wall.origin, self.wall.normal,
                                          grid_spacing, bonded)

    def apply(self, sim) -> None:
        p, ctx = sim.particles, sim.ctx
        w = self.wall
        bonded_wall_forces(p.pos, p.pos0, p.rad, self.slots, w.origin, w.origin0,
                           self.prms.normalK, ctx.two_d, p.force, w.force)
        elastic_wall_forces(p.pos, p.rad, self.candidates, w.origin, w.normal, self.prms.normalK,
                            ctx.two_d, p.force, w.force)

    def servo(self, p, target, ctx: Context) -> None:
        w = self.wall
        servo_bonded_wall(p.pos, p.pos0, p.rad, self.slots, self.candidates, w.origin, w.origin0,
                          w.normal, self.prms.normalK, ctx.two_d, np.asarray(target, np.float64))
