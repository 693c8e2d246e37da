"""NRotElasticWall: one-sided elastic repulsion of particles by a planar wall
(ESyS NRotElasticWallPrms(name, wallName, normalK)).

With dist = (x - O) . n for a candidate particle of radius r:
    if dist < r:  F = k_eff (r - dist) n,  k_eff = pi r normalK in 3D, normalK in 2D
The wall feels -F; ``wall.force`` accumulates F (the force on the particles, ESyS's sign).
Candidates are the particles with |dist| < gridSpacing at the last neighbour rebuild (as ESyS).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import Context, check_name, check_positive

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
    """(sum of k_eff of touching particles, total force on the particles) for the servo."""
    stiff = 0.0
    fout = np.zeros(3)
    for c in range(cand.shape[0]):
        p = cand[c]
        dist = ((pos[p, 0] - origin[0]) * normal[0] + (pos[p, 1] - origin[1]) * normal[1]
                + (pos[p, 2] - origin[2]) * normal[2])
        r = rad[p]
        if dist < r:
            ke = wall_stiffness(k, r, two_d)
            stiff += ke
            for a in range(3):
                fout[a] += ke * (r - dist) * normal[a]
    return stiff, fout


@dataclass(frozen=True)
class NRotElasticWallPrms:
    name: str
    wallName: str
    normalK: float

    def __post_init__(self):
        check_name("NRotElasticWallPrms", self.name)
        check_name("NRotElasticWallPrms", self.wallName)
        object.__setattr__(self, "normalK",
                           check_positive("NRotElasticWallPrms", "normalK", self.normalK))


class ElasticWallGroup:
    """A wall interaction group: the law, its wall and the current candidate slots."""

    def __init__(self, prms: NRotElasticWallPrms, wall):
        self.prms = prms
        self.name = prms.name
        self.wall = wall
        self.candidates = np.zeros(0, np.int64)

    category = "wall"

    def on_rebuild(self, sim, old_keys) -> None:
        self.candidates = wall_candidates(sim.particles.pos[:sim.n_owned], self.wall.origin,
                                          self.wall.normal, sim.neighbours.grid_spacing,
                                          np.zeros(0, np.bool_))

    def apply(self, sim) -> None:
        p, ctx = sim.particles, sim.ctx
        elastic_wall_forces(p.pos, p.rad, self.candidates, self.wall.origin, self.wall.normal,
                            self.prms.normalK, ctx.two_d, p.force, self.wall.force)

    def servo(self, p, target, ctx: Context) -> None:
        servo_elastic_wall(p.pos, p.rad, self.candidates, self.wall.origin, self.wall.normal,
                           self.prms.normalK, ctx.two_d, np.asarray(target, np.float64))


@njit(cache=True, error_model="numpy")
def servo_elastic_wall(pos, rad, cand, origin, normal, k, two_d, target):
    """ESyS applyForceToWall on an elastic wall: move the wall along F^ = target/|target| until
    the particles' push balances ``target``. K = sum of touching k_eff, F_g = force of the
    particles on the wall; df = (target + F_g) . F^; move by df / K (1e-5 when K = 0); repeat
    while fewer than 50 moves and df / |target| > 1e-3. Moves ``origin`` in place."""
    fmag = np.sqrt(target[0] ** 2 + target[1] ** 2 + target[2] ** 2)
    if fmag == 0.0:
        return
    fh = target / fmag
    for _ in range(50):
        stiff, on_particles = elastic_wall_response(pos, rad, cand, origin, normal, k, two_d)
        df = fmag - (on_particles[0] * fh[0] + on_particles[1] * fh[1] + on_particles[2] * fh[2])
        step = df / stiff if stiff > 0.0 else 1e-5
        for a in range(3):
            origin[a] += step * fh[a]
        if df / fmag <= 1e-3:
            break
