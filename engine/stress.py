"""ESyS-Particle 2.3.5's per-particle stress (the particle fields sigma_xx_2d, sigma_xy_2d,
sigma_yy_2d and sigma_d), computed at save time from what the interaction groups keep.

ESyS (Model/Particle.cpp applyForce): every force F applied to a particle at a point c during
the step's force pass adds  s_ij -= F_i (c - x)_j  to its matrix s (reset with the force), x the
particle's position in that pass. Its fields:
    sigma_xx_2d = s_00 / (pi r^2),  sigma_xy_2d = s_01 / (pi r^2),  sigma_yy_2d = s_11 / (pi r^2)
    sigma_d     = sum_ij (s_ij - tr(s) delta_ij)^2   (Matrix3::norm is the squared Frobenius
                  norm; the trace is not divided by 3 and no area scaling is applied)

The points ESyS passes (its calcForces), hence what each law adds:
  pair laws (elastic, frictional, VWFriction, Hertzian, Hertz-Mindlin): the contact point
      c = x2 + r2/(r1 + r2) (x1 - x2); F on p1 and -F on p2 at c
  NRotBond, BrittleBeam / RotBond: the point c = x2 + r2/r0 (x1 - x2) (r0 = r1 + r2): likewise
  RotThermalElastic, RotThermalFriction, RotThermalBond: their stored force and point, likewise
  CappedNRotBond: c = x2 + r2/(r1 + r2) (x1 - x2); NRotShortBond: c = x2 + r2/d0 (x1 - x2),
      d0 the bond's rest length (ESyS's m_r0 there); both recomputed from X (stateless)
  elastic wall: c = x - dist n, F = k_eff (r - dist) n, so s += dist F (x) n
  elastic sphere body: c = x - dist u (u the unit vector from the body's centre), likewise
  at the particle's centre (adds nothing): bonded and soft bonded walls, gravity, buoyancy, the
      damping laws, LinearDashpot, bonded triangle meshes and bonded 2-D meshes
A law not in ``PAIR_STRESS`` / ``ZERO_STRESS`` / ``WALL_STRESS`` makes the fields fail with a
one-line error naming it (its force-time point is not computed yet): today the elastic triangle
and 2-D meshes (NRotElasticTriMeshPrms, NRotElasticLinMeshPrms, NRotElasticMesh2DPrms),
and HertzMindlinViscoPrms (its normal damping force is not stored). The radii are those at save
time: a RotThermalSphere with thermal expansion changes them after the force pass (not
measured).

How, without slowing the ordinary step: the pair and bond laws already keep, per interaction,
the force of the last force pass and its contact point (the columns their interaction field
savers read, engine/laws/fields.py). What they do not keep is x of that pass (the particles
have moved since, in the integration): a Simulation whose savers ask for a stress field
(``needs_stress``) copies the positions and wall origins at each force pass
(``Simulation.force_pass``); others do nothing more per step. A saver first asked after a force
pass that was not recorded falls back to x - v dt (the integrator's step undone, exact up to
round-off).
"""
from __future__ import annotations

import numpy as np

from engine.laws.fields import InteractionView
from engine.neighbours import min_image_rows

STRESS_FIELDS = ("sigma_xx_2d", "sigma_xy_2d", "sigma_yy_2d", "sigma_d")

#: laws whose forces all act at the particles' centres (no stress)
ZERO_STRESS = frozenset({
    "NRotBondedWallPrms", "NRotSoftBondedWallPrms", "GravityPrms", "BuoyancyPrms",
    "LinDampingPrms", "RotDampingPrms", "LocalDampingPrms", "RotLocalDampingPrms",
    "ABCDampingPrms", "LinearDashpotPrms", "NRotBondedTriMeshPrms", "NRotBondedLinMeshPrms"})


def needs_stress(saver) -> bool:
    spec = getattr(saver, "spec", None)
    return isinstance(spec, dict) and spec.get("field") in STRESS_FIELDS


# --------------------------------------------------------------- the laws' contributions
# Each takes the InteractionView of every interaction of a group and the force-pass positions X
# and returns (applied mask or None, F on the group's first slot (n, 3), point c (n, 3)).

def _separation(v, X):
    return min_image_rows(X[v.first] - X[v.second], v.sim.domain)


def _elastic(v, X):
    # NRotElastic keeps its force while apart: applied where the pair touched (kernel's test)
    d = _separation(v, X)
    rs = v.p.rad[v.first] + v.p.rad[v.second]
    return (d * d).sum(axis=1) < rs * rs, -v.vec("force"), v.vec("cpos")


def _friction(v, X):
    # normal_* is the normal force on the second slot, shear_force_* the friction on the first
    return v.col("touching") > 0, v.vec("shear_force") - v.vec("normal"), v.vec("cpos")


def _hertz_friction(v, X):
    # normal_* is the normal force on the first slot
    return v.col("touching") > 0, v.vec("shear_force") + v.vec("normal"), v.vec("cpos")


def _hertz(v, X):
    # the stored force (on the first slot) is zero while apart; ESyS's point from ESyS's p1, p2
    x1, x2 = X[v.s1], X[v.s2]
    r1, r2 = v.rad1(), v.rad2()
    d = min_image_rows(x1 - x2, v.sim.domain)
    c = x2 + (r2 / (r1 + r2))[:, None] * d
    return None, v.vec("force"), c


def _bond_on_second(v, X):
    # the stored force acts on the second slot (ESyS CBondedInteraction m_force on p2)
    return None, -v.vec("force"), v.vec("cpos")


def _bond_on_first(v, X):
    # ESyS CRotBondedInteraction applies m_force to p1
    return None, v.vec("force"), v.vec("cpos")


def _central_bond(rest, point_r0):
    """A stateless central bond (ESyS CBondedInteraction::calcForces and its kin), recomputed
    from X: F = D f(d) on p2 (D = x1 - x2), at c = x2 + r2/r0 D."""
    def fn(v, X):
        D = _separation(v, X)
        dx, dy, dz = D[:, 0], D[:, 1], D[:, 2]
        d = np.sqrt(dx * dx + dy * dy + dz * dz)
        f = rest(v, d)
        F = np.stack([dx * f, dy * f, dz * f], axis=1)
        r0 = point_r0(v)
        c = X[v.second] + (v.p.rad[v.second] / r0)[:, None] * D
        return None, -F, c
    return fn


def _capped_factor(v, d):
    from engine.laws.capped_bond import CAP, K
    e = (d - (v.p.rad[v.first] + v.p.rad[v.second])) / d
    cap = v.const(CAP)
    e = np.where(np.abs(e) > cap, (e / np.abs(e)) * cap, e)
    return v.const(K) * e


def _short_factor(v, d):
    from engine.laws.short_bond import R0, K
    return v.const(K) * (d - v.const(R0)) / d


def _short_r0(v):
    from engine.laws.short_bond import R0
    return v.const(R0)


PAIR_STRESS = {
    "NRotElasticPrms": _elastic, "RotElasticPrms": _elastic,
    "NRotFrictionPrms": _friction, "FrictionPrms": _friction, "RotFrictionPrms": _friction,
    "VWFrictionPrms": _friction,        # ESyS 2.3.5 runs a plain CFrictionInteraction for it
    "HertzMindlinPrms": _hertz_friction, "HertzianViscoElasticFrictionPrms": _hertz_friction,
    "HertzianElasticPrms": _hertz, "HertzianViscoElasticPrms": _hertz,
    "NRotBondPrms": _bond_on_second, "BrittleBeamPrms": _bond_on_first,
    "RotBondPrms": _bond_on_first,
    "CappedNRotBondPrms": _central_bond(_capped_factor,
                                        lambda v: v.p.rad[v.first] + v.p.rad[v.second]),
    "NRotShortBondPrms": _central_bond(_short_factor, _short_r0),
    # the thermal laws keep ESyS's force (zero while apart) and point
    "RotThermalElasticPrms": _bond_on_second, "RotThermalFrictionPrms": _hertz_friction,
    "RotThermalBondPrms": _bond_on_first,
}


def _elastic_wall(sim, g, X, origins, S):
    from engine.laws.elastic_wall import wall_stiffness
    w = g.wall
    o = origins.get(id(w), w.origin)
    n = w.normal
    cand = g.candidates
    x = X[cand]
    r = sim.particles.rad[cand]
    dist = ((x[:, 0] - o[0]) * n[0] + (x[:, 1] - o[1]) * n[1] + (x[:, 2] - o[2]) * n[2])
    on = dist < r
    if not on.any():
        return
    cand, x, r, dist = cand[on], x[on], r[on], dist[on]
    two_d = sim.ctx.two_d
    ke = np.array([wall_stiffness(g.prms.normalK, float(ri), two_d) for ri in r])
    f = (ke * (r - dist))[:, None] * n[None, :]
    c = x - dist[:, None] * n[None, :]
    _apply(S, cand, f, c - x)


def _elastic_sphere_body(sim, g, X, origins, S):
    from engine.laws.elastic_wall import wall_stiffness
    b = g.wall
    cand = g.candidates
    x = X[cand]
    p = x - origins.get(id(b), b.centre)[None, :]
    norm = np.sqrt(p[:, 0] * p[:, 0] + p[:, 1] * p[:, 1] + p[:, 2] * p[:, 2])
    dist = norm - b.radius
    r = sim.particles.rad[cand]
    on = dist < r
    if not on.any():
        return
    cand, x, p, norm, dist, r = cand[on], x[on], p[on], norm[on], dist[on], r[on]
    ke = np.array([wall_stiffness(g.prms.normalK, float(ri), sim.ctx.two_d) for ri in r])
    u = p / norm[:, None]
    f = (ke * (r - dist))[:, None] * u
    _apply(S, cand, f, (x - dist[:, None] * u) - x)


WALL_STRESS = {"NRotElasticWallPrms": _elastic_wall,
               "NRotElasticSphereBodyPrms": _elastic_sphere_body}


def _apply(S, slots, f, rel):
    """s_ij -= f_i rel_j for each row, in order."""
    np.subtract.at(S, slots, f[:, :, None] * rel[:, None, :])


def force_pass_state(sim):
    """(X, {id(wall or sphere body): origin or centre}) of the last force pass."""
    fp = getattr(sim, "force_pass", None)
    if fp is not None and fp[0] == sim.step:
        return fp[1], fp[2]
    p = sim.particles
    if sim.step == 0:
        return p.pos, {}
    X = p.pos - p.vel * sim.dt * p.dynamic[:, None]
    return X, {}


def law_name(group) -> str:
    return type(getattr(group, "prms", group)).__name__


def particle_stress(sim) -> np.ndarray:
    """ESyS's matrix s of every particle slot (owned particles exact; (n_slots, 3, 3)).
    Step 0 (before any force pass): zeros, as ESyS's constructor sets."""
    p = sim.particles
    S = np.zeros((p.pos.shape[0], 3, 3))
    if sim.step == 0:
        return S
    X, origins = force_pass_state(sim)
    for g in sim.wall_groups:
        name = law_name(g)
        if name in ZERO_STRESS:
            continue
        fn = WALL_STRESS.get(name)
        if fn is None:
            raise ValueError(_missing(name, g))
        fn(sim, g, X, origins, S)
    for g in sim.body_groups + sim.damping_groups:
        if law_name(g) not in ZERO_STRESS:
            raise ValueError(_missing(law_name(g), g))
    for g in sim.pair_groups + sim.bond_groups:
        name = law_name(g)
        if name in ZERO_STRESS:
            continue
        fn = PAIR_STRESS.get(name)
        if fn is None:
            raise ValueError(_missing(name, g))
        s1 = g.s1 if g.category == "bond" else g.pi
        if s1.shape[0] == 0:
            continue
        v = InteractionView(sim, g, np.arange(s1.shape[0]))
        v.second = g.s2 if g.category == "bond" else g.pj
        mask, f, c = fn(v, X)
        a, b = v.first, v.second
        if mask is not None:
            a, b, f, c = a[mask], b[mask], f[mask], c[mask]
        dom = sim.domain
        _apply(S, a, f, min_image_rows(c - X[a], dom))
        _apply(S, b, -f, min_image_rows(c - X[b], dom))
    return S


def _missing(name, g) -> str:
    return (f"particle stress fields (sigma_*): interaction group {getattr(g, 'name', '?')!r} "
            f"({name}) does not "
            f"provide its forces' application points yet")


def stress_values(field: str, S: np.ndarray, rad: np.ndarray) -> np.ndarray:
    """The ESyS field of matrices S (n, 3, 3) of particles of radii rad."""
    if field == "sigma_d":
        tr = S[:, 0, 0] + S[:, 1, 1] + S[:, 2, 2]
        dev = S - tr[:, None, None] * np.eye(3)[None]
        return (dev * dev).sum(axis=(1, 2))
    area = np.pi * rad * rad
    i, j = {"sigma_xx_2d": (0, 0), "sigma_xy_2d": (0, 1), "sigma_yy_2d": (1, 1)}[field]
    return S[:, i, j] / area
