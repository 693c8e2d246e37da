"""NRotElasticWall: one-sided elastic repulsion of particles by a planar wall
(ESyS NRotElasticWallPrms(name, wallName, normalK)).

With dist = (x - O) . n for a candidate particle of radius r:
    if dist < r:  F = k_eff (r - dist) n,  k_eff = pi r normalK in 3D, normalK in 2D
The wall feels -F; ``wall.force`` accumulates F (the force on the particles, ESyS's sign).
Candidates are the particles with |dist| < gridSpacing at the last neighbour rebuild (as ESyS).
A tagged group (ESyS createInteractionGroupTagged(prms, tag, mask)) takes as candidates only the
particles with (particle tag & mask) == (tag & mask) (ESyS CTaggedEWallInteractionGroup).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import check_name, check_positive
from engine.laws.registry import law

PI = 3.141592654  # ESyS's literal for the elastic wall


@njit(cache=True, error_model="numpy")
def wall_stiffness(k: float, r: float, two_d: bool, pi: float = PI) -> float:
    return k if two_d else pi * r * k


@njit(cache=True, error_model="numpy")
def wall_candidates(pos, origin, normal, reach, exclude):
    """Slots of particles within ``reach`` of the wall plane (either side), except those
    flagged in ``exclude``."""
    n = pos.shape[0]
    out = np.empty(n, np.int64)
    m = 0
    for p in range(n):
        if exclude.shape[0] and exclude[p]:
            continue
        dist = ((pos[p, 0] - origin[0]) * normal[0] + (pos[p, 1] - origin[1]) * normal[1]
                + (pos[p, 2] - origin[2]) * normal[2])
        if abs(dist) < reach:
            out[m] = p
            m += 1
    return out[:m].copy()


@njit(cache=True, error_model="numpy")
def elastic_wall_forces(pos, rad, cand, origin, normal, k, two_d, force, wall_force):
    for c in range(cand.shape[0]):
        p = cand[c]
        dist = ((pos[p, 0] - origin[0]) * normal[0] + (pos[p, 1] - origin[1]) * normal[1]
                + (pos[p, 2] - origin[2]) * normal[2])
        r = rad[p]
        if dist < r:
            f = wall_stiffness(k, r, two_d) * (r - dist)
            for a in range(3):
                force[p, a] += f * normal[a]
                wall_force[a] += f * normal[a]


@njit(cache=True, error_model="numpy")
def elastic_wall_response(pos, rad, cand, origin, normal, k, two_d):
    """[sum of k_eff of the touching candidates, total force on them (x, y, z)]: what the servo
    needs of this rank's particles."""
    out = np.zeros(4)
    for c in range(cand.shape[0]):
        p = cand[c]
        dist = ((pos[p, 0] - origin[0]) * normal[0] + (pos[p, 1] - origin[1]) * normal[1]
                + (pos[p, 2] - origin[2]) * normal[2])
        r = rad[p]
        if dist < r:
            ke = wall_stiffness(k, r, two_d)
            out[0] += ke
            for a in range(3):
                out[1 + a] += ke * (r - dist) * normal[a]
    return out


def servo_direction(target) -> tuple[float, list[float]]:
    """(|F|, F / |F|) of a servo's target force F (3 numbers), as Python floats (the servo
    loops below are Python: a few iterations, each one kernel call and, on MPI ranks, one
    sum over the ranks)."""
    t0, t1, t2 = np.asarray(target, np.float64).tolist()
    fmag = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    if fmag == 0.0:
        return 0.0, [0.0, 0.0, 0.0]
    return fmag, [t0 / fmag, t1 / fmag, t2 / fmag]


def move_origin(origin: np.ndarray, step: float, direction) -> None:
    """origin += step * direction, component by component (as ESyS)."""
    origin[0] += step * direction[0]
    origin[1] += step * direction[1]
    origin[2] += step * direction[2]


class ElasticWallGroup:
    """A wall interaction group: the law, its wall and the current candidate slots."""

    category = "wall"
    #: particle-slot arrays (each with the arrays that run parallel to it); engine/pairs.py
    slot_fields = {"candidates": ()}

    def __init__(self, prms, sim):
        self.prms = prms
        self.name = prms.name
        self.wall = sim.wall(prms.wallName)
        self.candidates = np.zeros(0, np.int64)
        # the tag filter (plain scalars, so checkpoints keep them); see the module docstring
        self.tagged = False
        self.tag = self.mask = 0

    def set_tag_filter(self, tag: int, mask: int) -> None:
        self.tagged = True
        self.tag, self.mask = int(tag), int(mask)

    def on_rebuild(self, sim, old_keys) -> None:
        n = sim.n_owned
        exclude = np.zeros(0, np.bool_)
        if self.tagged:
            exclude = (sim.particles.tag[:n] & self.mask) != (self.tag & self.mask)
        self.candidates = wall_candidates(sim.particles.pos[:n], self.wall.origin,
                                          self.wall.normal, sim.neighbours.grid_spacing, exclude)

    def apply(self, sim) -> None:
        p, ctx = sim.particles, sim.ctx
        elastic_wall_forces(p.pos, p.rad, self.candidates, self.wall.origin, self.wall.normal,
                            self.prms.normalK, ctx.two_d, p.force, self.wall.force)

    def servo(self, sim, target) -> None:
        """ESyS applyForceToWall on an elastic wall: move the wall along F^ = target/|target|
        until the particles' push balances ``target``. K = sum of touching k_eff, F_g = force
        of the particles on the wall (both summed over the ranks); df = (target + F_g) . F^;
        move by df / K (1e-5 when K = 0); repeat while fewer than 50 moves and
        df / |target| > 1e-3."""
        fmag, fh = servo_direction(target)
        if fmag == 0.0:
            return
        p, w, k, two_d = sim.particles, self.wall, self.prms.normalK, sim.domain.two_d
        origin = w.origin
        for _ in range(50):
            stiff, f0, f1, f2 = sim.reduce_sum(elastic_wall_response(
                p.pos, p.rad, self.candidates, origin, w.normal, k, two_d)).tolist()
            df = fmag - (f0 * fh[0] + f1 * fh[1] + f2 * fh[2])
            step = df / stiff if stiff > 0.0 else 1e-5
            move_origin(origin, step, fh)
            if df / fmag <= 1e-3:
                break


@law("wall", group=ElasticWallGroup)
@dataclass(frozen=True)
class NRotElasticWallPrms:
    """ESyS NRotElasticWallPrms(name, wallName, normalK)."""

    name: str
    wallName: str
    normalK: float

    def __post_init__(self):
        check_name("NRotElasticWallPrms", self.name)
        check_name("NRotElasticWallPrms", self.wallName)
        object.__setattr__(self, "normalK",
                           check_positive("NRotElasticWallPrms", "normalK", self.normalK))
