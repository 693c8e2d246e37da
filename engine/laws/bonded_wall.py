"""NRotBondedWall: particles of one tag tied to a planar wall by linear springs
(ESyS NRotBondedWallPrms(name, wallName, normalK, particleTag[, tagMask])).

At every neighbour rebuild (and when the group is made) the group takes the particles within
gridSpacing of the wall plane, |(x - O) . n| < gridSpacing (ESyS CBWallInteractionGroup::Update
with getParticlesAtPlane); those whose tag fits, (tag & tagMask) == (particleTag & tagMask)
(tagMask -1 when not given, as in ESyS), are bonded:
    F = -k_b (u_p - u_w),  u_p = x - x_initial,  u_w = O - O_initial
    k_b = pi r normalK in 3D (ESyS takes pi = 3.1415926536 here), normalK in 2D;
the others meet the wall as an NRotElasticWall with the same normalK. So a tagged particle
farther than gridSpacing from the wall at a rebuild feels nothing from it until a rebuild finds
it near again (measured on ESyS 2.3.5, tests/data/esys/k_bonded_wall_far). ``wall.force``
accumulates the force on the particles.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import check_name, check_positive
from engine.laws.elastic_wall import (
    elastic_wall_forces,
    elastic_wall_response,
    move_origin,
    servo_direction,
    wall_candidates,
    wall_stiffness,
)
from engine.laws.registry import law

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
def bonded_wall_response(pos, pos0, rad, slots, cand, origin, origin0, normal, k, two_d):
    """[sum of k_b, sum of the touching elastic k_eff, force of the bonds on the particles
    (x, y, z), elastic force on the other candidates (x, y, z)]: what the servo needs of this
    rank's particles."""
    out = np.zeros(8)
    for c in range(slots.shape[0]):
        p = slots[c]
        ke = wall_stiffness(k, rad[p], two_d, BOND_PI)
        out[0] += ke
        for a in range(3):
            out[2 + a] += -ke * ((pos[p, a] - pos0[p, a]) - (origin[a] - origin0[a]))
    elastic = elastic_wall_response(pos, rad, cand, origin, normal, k, two_d)
    out[1] = elastic[0]
    for a in range(3):
        out[5 + a] = elastic[1 + a]
    return out


class BondedWallGroup:
    """A bonded wall group: the wall, the slots of the particles bonded to it and the elastic
    candidates among the other particles near it."""

    category = "wall"
    #: particle-slot arrays (each with the arrays that run parallel to it); engine/pairs.py
    slot_fields = {"candidates": (), "slots": ()}

    def __init__(self, prms, sim):
        self.prms = prms
        self.name = prms.name
        self.wall = sim.wall(prms.wallName)
        self.slots = np.zeros(0, np.int64)
        self.candidates = np.zeros(0, np.int64)

    def on_rebuild(self, sim, old_keys) -> None:
        """The particles near the wall: bonded (tag fits) or elastic (the others)."""
        p, grid_spacing, n = sim.particles, sim.neighbours.grid_spacing, sim.n_owned
        prms = self.prms
        fits = (p.tag[:n] & prms.tagMask) == (prms.particleTag & prms.tagMask)
        self.slots = wall_candidates(p.pos[:n], self.wall.origin, self.wall.normal,
                                     grid_spacing, ~fits)
        self.candidates = wall_candidates(p.pos[:n], self.wall.origin, self.wall.normal,
                                          grid_spacing, fits)

    def apply(self, sim) -> None:
        p, ctx = sim.particles, sim.ctx
        w = self.wall
        bonded_wall_forces(p.pos, p.pos0, p.rad, self.slots, w.origin, w.origin0,
                           self.prms.normalK, ctx.two_d, p.force, w.force)
        elastic_wall_forces(p.pos, p.rad, self.candidates, w.origin, w.normal, self.prms.normalK,
                            ctx.two_d, p.force, w.force)

    def servo(self, sim, target) -> None:
        """ESyS applyForceToWall on a bonded wall group: K = sum of bond stiffnesses plus
        touching elastic ones (over the ranks), computed once; then at most 10 moves of
        (target + F_g) . F^ / K along F^, stopping once a move is no longer than 1e-5."""
        fmag, fh = servo_direction(target)
        if fmag == 0.0:
            return
        p, w, k, two_d = sim.particles, self.wall, self.prms.normalK, sim.domain.two_d
        origin, stiff = w.origin, None
        for _ in range(10):
            kb, ke, b0, b1, b2, e0, e1, e2 = sim.reduce_sum(bonded_wall_response(
                p.pos, p.pos0, p.rad, self.slots, self.candidates, origin, w.origin0, w.normal,
                k, two_d)).tolist()
            if stiff is None:
                stiff = kb + ke
            push = (b0 + e0) * fh[0] + (b1 + e1) * fh[1] + (b2 + e2) * fh[2]
            step = (fmag - push) / stiff if stiff > 0.0 else 1e-5
            move_origin(origin, step, fh)
            if abs(step) <= 1e-5:
                break


@law("wall", group=BondedWallGroup)
@dataclass(frozen=True)
class NRotBondedWallPrms:
    """ESyS NRotBondedWallPrms(name, wallName, normalK, particleTag, tagMask=-1)."""

    name: str
    wallName: str
    normalK: float
    particleTag: int
    tagMask: int = -1

    def __post_init__(self):
        who = "NRotBondedWallPrms"
        check_name(who, self.name)
        check_name(who, self.wallName)
        object.__setattr__(self, "normalK", check_positive(who, "normalK", self.normalK))
        for k in ("particleTag", "tagMask"):
            v = getattr(self, k)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool):
                raise ValueError(f"{who}: {k} must be an integer, got {v!r}")
            object.__setattr__(self, k, int(v))
