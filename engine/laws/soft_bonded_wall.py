"""NRotSoftBondedWall: particles of one tag tied to a planar wall by a normal and a shear spring
(ESyS NRotSoftBondedWallPrms(name, wallName, normalK, shearK, particleTag, tagMask, scaling)).

Bonded particles: at every neighbour rebuild (and when the group is made), the particles whose
tag fits, (tag & tagMask) == (particleTag & tagMask), and whose centre is within gridSpacing of
the wall plane, |(x - O) . n| < gridSpacing (ESyS CSoftBWallInteractionGroup::Update with
getParticlesAtPlane). Nothing else meets the wall: the group has no elastic contact for the other
particles (unlike NRotBondedWall). For each bonded particle, with the wall's normal n as given to
createWall (not necessarily of unit length):
    u  = (x - x_initial) - (O - O_initial)            relative displacement [length]
    d  = (u . n) / |n|                                normal part of u [length]
    Fw = (k_n d / |n|) n + k_s (u - (d / |n|) n)      force on the wall [force]
    F  = -Fw                                          force on the particle
with k_n = normalK s, k_s = shearK s [force / length], s = pi r in 3D (pi = 3.1415926536) and
s = 1 in 2D when scaling is True, s = 1 when it is False. ``wall.force`` accumulates F (the
force on the particles, the ``Wall.force`` sign).

applyForceToWall on this group (ESyS CSoftBWallInteractionGroup::applyForce): with
F^ = target / |target| and K = sum of k_n of the bonds (over the ranks), repeat up to 10 times:
F_g = sum over the bonds of (Fw . F^) F^ (over the ranks), move the wall by
((target + F_g) . F^ / K) F^, stop once that move is no longer than 1e-5. ESyS divides by K = 0
when nothing is bonded; here the wall then moves 1e-5 per iteration, as NRotBondedWall's servo.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws.base import check_bool, check_name, check_nonneg, check_positive
from engine.laws.elastic_wall import move_origin, servo_direction, wall_candidates
from engine.laws.registry import law

SOFT_PI = 3.1415926536   # ESyS's literal in CSoftBondedWallInteraction


@njit(cache=True, error_model="numpy")
def _scale(r, scaling, two_d):
    if scaling and not two_d:
        return SOFT_PI * r
    return 1.0


@njit(cache=True, error_model="numpy")
def _wall_force(pos, pos0, p, origin, origin0, normal, kn, ks):
    """The force of bond ``p`` on the wall (ESyS CSoftBondedWallInteraction::getForce)."""
    u0 = (pos[p, 0] - pos0[p, 0]) - (origin[0] - origin0[0])
    u1 = (pos[p, 1] - pos0[p, 1]) - (origin[1] - origin0[1])
    u2 = (pos[p, 2] - pos0[p, 2]) - (origin[2] - origin0[2])
    nn = np.sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2])
    d = (u0 * normal[0] + u1 * normal[1] + u2 * normal[2]) / nn
    fn = (kn * d) / nn
    dn = d / nn
    return (fn * normal[0] + ks * (u0 - dn * normal[0]),
            fn * normal[1] + ks * (u1 - dn * normal[1]),
            fn * normal[2] + ks * (u2 - dn * normal[2]))


@njit(cache=True, error_model="numpy")
def soft_bonded_wall_forces(pos, pos0, rad, slots, origin, origin0, normal, normal_k, shear_k,
                            scaling, two_d, force, wall_force):
    for c in range(slots.shape[0]):
        p = slots[c]
        s = _scale(rad[p], scaling, two_d)
        w0, w1, w2 = _wall_force(pos, pos0, p, origin, origin0, normal, normal_k * s,
                                 shear_k * s)
        force[p, 0] += -w0
        force[p, 1] += -w1
        force[p, 2] += -w2
        wall_force[0] += -w0
        wall_force[1] += -w1
        wall_force[2] += -w2


@njit(cache=True, error_model="numpy")
def soft_bonded_wall_stiffness(rad, slots, normal_k, scaling, two_d):
    k = 0.0
    for c in range(slots.shape[0]):
        k += normal_k * _scale(rad[slots[c]], scaling, two_d)
    return k


@njit(cache=True, error_model="numpy")
def soft_bonded_wall_push(pos, pos0, rad, slots, origin, origin0, normal, normal_k, shear_k,
                          scaling, two_d, f0, f1, f2):
    """sum over the bonds of (Fw . F^) F^, F^ = (f0, f1, f2)."""
    out = np.zeros(3)
    for c in range(slots.shape[0]):
        p = slots[c]
        s = _scale(rad[p], scaling, two_d)
        w0, w1, w2 = _wall_force(pos, pos0, p, origin, origin0, normal, normal_k * s,
                                 shear_k * s)
        a = w0 * f0 + w1 * f1 + w2 * f2
        out[0] += a * f0
        out[1] += a * f1
        out[2] += a * f2
    return out


class SoftBondedWallGroup:
    """A soft bonded wall group: the wall and the slots of the particles bonded to it."""

    category = "wall"
    #: particle-slot arrays (each with the arrays that run parallel to it); engine/pairs.py
    slot_fields = {"slots": ()}

    def __init__(self, prms, sim):
        self.prms = prms
        self.name = prms.name
        self.wall = sim.wall(prms.wallName)
        self.slots = np.zeros(0, np.int64)

    def on_rebuild(self, sim, old_keys) -> None:
        p, n, prms = sim.particles, sim.n_owned, self.prms
        other = (p.tag[:n] & prms.tagMask) != (prms.particleTag & prms.tagMask)
        self.slots = wall_candidates(p.pos[:n], self.wall.origin, self.wall.normal,
                                     sim.neighbours.grid_spacing, other)

    def apply(self, sim) -> None:
        p, w, prms = sim.particles, self.wall, self.prms
        soft_bonded_wall_forces(p.pos, p.pos0, p.rad, self.slots, w.origin, w.origin0, w.normal,
                                prms.normalK, prms.shearK, prms.scaling, sim.ctx.two_d,
                                p.force, w.force)

    def servo(self, sim, target) -> None:
        """ESyS applyForceToWall (module docstring)."""
        fmag, fh = servo_direction(target)
        if fmag == 0.0:
            return
        p, w, prms, two_d = sim.particles, self.wall, self.prms, sim.domain.two_d
        t = np.asarray(target, np.float64).tolist()
        stiff = float(sim.reduce_sum(np.array([soft_bonded_wall_stiffness(
            p.rad, self.slots, prms.normalK, prms.scaling, two_d)]))[0])
        for _ in range(10):
            g0, g1, g2 = sim.reduce_sum(soft_bonded_wall_push(
                p.pos, p.pos0, p.rad, self.slots, w.origin, w.origin0, w.normal, prms.normalK,
                prms.shearK, prms.scaling, two_d, fh[0], fh[1], fh[2])).tolist()
            num = (t[0] + g0) * fh[0] + (t[1] + g1) * fh[1] + (t[2] + g2) * fh[2]
            step = num / stiff if stiff > 0.0 else 1e-5
            move_origin(w.origin, step, fh)
            if abs(step) <= 1e-5:
                break


def _check_int(who: str, name: str, v) -> int:
    if not isinstance(v, (int, np.integer)) or isinstance(v, bool):
        raise ValueError(f"{who}: {name} must be an integer, got {v!r}")
    return int(v)


@law("wall", group=SoftBondedWallGroup)
@dataclass(frozen=True)
class NRotSoftBondedWallPrms:
    """ESyS NRotSoftBondedWallPrms(name, wallName, normalK, shearK, particleTag, tagMask,
    scaling): see the module docstring."""

    name: str
    wallName: str
    normalK: float
    shearK: float
    particleTag: int
    tagMask: int
    scaling: bool

    def __post_init__(self):
        who = "NRotSoftBondedWallPrms"
        check_name(who, self.name)
        if not isinstance(self.wallName, str) or not self.wallName:
            raise ValueError(f"{who}: wallName must be a non-empty string, "
                             f"got {self.wallName!r}")
        object.__setattr__(self, "normalK", check_positive(who, "normalK", self.normalK))
        object.__setattr__(self, "shearK", check_nonneg(who, "shearK", self.shearK))
        object.__setattr__(self, "particleTag", _check_int(who, "particleTag",
                                                           self.particleTag))
        object.__setattr__(self, "tagMask", _check_int(who, "tagMask", self.tagMask))
        object.__setattr__(self, "scaling", check_bool(who, "scaling", self.scaling))
