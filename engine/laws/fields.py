"""Per-interaction fields of the laws: what ESyS-Particle 2.3.5's interaction field savers
(InteractionScalarFieldSaverPrms & co., seed Appendix B.2) read from each interaction.

A law declares its fields once, in its own file, and hands them to its registration::

    FIELDS = Fields(
        scalar={"count": count_one,
                "potential_energy": lambda v: 0.5 * (v.vec("force") ** 2).sum(1) / v.prms.k(v)},
        vector={"force": lambda v: v.esys(v.vec("force"))},
        checked={"f_normal": lambda v: (v.col("touching") > 0, norm(v.vec("normal")))},
        position=lambda v: v.vec("cpos"))

    @law("pair", history=(..., "force_x", "force_y", "force_z", "cpos_x", ...), fields=FIELDS)

Each function takes an ``InteractionView`` ``v`` (the group's interactions counted on this rank,
oriented as ESyS orients them) and returns, vectorised over them, an (n,) array (scalar), an
(n, 3) array (vector) or (valid mask, (n,) values) (checked scalar: ESyS's pair<bool,double>,
only the valid ones are summed or written). ``position`` gives the interaction's position
(ESyS getPos(), for most laws the contact point of the last force computation; RAW, RAW_WITH_ID
and RAW_WITH_POS_ID write it). Values that ESyS keeps from the force computation (forces, the
slipping flag, the contact point) must be stored by the law's kernel: in its per-pair history
columns (pair laws) or its per-bond state columns (bond laws), named by ``history`` /
``state_columns``; ``v.col(name)`` and ``v.vec(prefix)`` read them.

Orientation: ESyS's first particle p1 of a pair interaction is the one with the smaller id; of a
bond, the first particle of its connection (the group's s1). Laws store ESyS's vectors as ESyS
computes them with the group's first slot (pi of a pair group, s1 of a bond group) as p1 (e.g.
the elastic m_force = D k (d - r0)/d with D = x1 - x2, the force on p2); ``v.esys(x)`` negates
them where that slot is ESyS's p2 (``flip``). Storing them that way keeps ESyS's signed zeros.

Which interactions a group lists, and what a new one holds, follow ESyS's interaction storages
(measured with the recorded cases tests/data/esys_isavers/):
  ParallelInteractionStorage_NE (elastic and Hertz laws): every interaction is recreated at a
      neighbour rebuild, so the values stored since (an elastic force kept while apart) go back
      to zero then: ``group=engine.pairs.RebuiltPairGroup``.
  ParallelInteractionStorage_ED (NRotFriction, RotFriction/FrictionPrms): at a rebuild only
      the persistent pairs (touching now) keep their state: the record's ``persistent(sim, pi,
      pj) -> mask`` (``touching_now``); the others start again.
  A new interaction holds what ESyS's constructor sets: the record's ``init_history(sim, pi,
      pj) -> rows`` (``first_contact_history``: the frictional laws' contact point), else zeros.
  Before the run an unbonded group is empty at the step-0 saves unless the first
      createExclusion updated it (engine/savers.py, engine/compat/lsm.py).
"""
from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from engine.neighbours import min_image_rows

KINDS = ("scalar", "vector", "checked")


@dataclass(frozen=True)
class Fields:
    """The interaction fields of one law (see the module docstring)."""

    scalar: dict[str, Callable] = field(default_factory=dict)
    vector: dict[str, Callable] = field(default_factory=dict)
    checked: dict[str, Callable] = field(default_factory=dict)
    position: Callable | None = None

    def table(self, kind: str) -> dict[str, Callable]:
        return {"scalar": self.scalar, "vector": self.vector, "checked": self.checked}[kind]


class InteractionView:
    """The interactions of ``group`` at ``rows`` (indices into its pair / bond arrays), with
    ESyS's orientation: ``s1``, ``s2`` are the slots of ESyS's first and second particle and
    ``flip`` marks the rows where s1 is the group's second slot."""

    def __init__(self, sim, group, rows: np.ndarray):
        self.sim = sim
        self.group = group
        self.prms = group.prms
        self.p = sim.particles
        self.ctx = sim.ctx
        self.rows = rows
        self._bond = group.category == "bond"
        if self._bond:
            self._names = getattr(group.prms, "state_columns", ())
        else:
            from engine.laws.registry import law_of
            self._names = law_of(group.prms).history

    # what a field reads is made when it is first read (a saver runs every step)
    @functools.cached_property
    def first(self) -> np.ndarray:
        return (self.group.s1 if self._bond else self.group.pi)[self.rows]

    @functools.cached_property
    def _other(self) -> np.ndarray:
        return (self.group.s2 if self._bond else self.group.pj)[self.rows]

    @functools.cached_property
    def flip(self) -> np.ndarray:
        if self._bond:
            return np.zeros(self.rows.shape[0], np.bool_)
        return self.p.id[self.first] > self.p.id[self._other]

    @functools.cached_property
    def s1(self) -> np.ndarray:
        return self.first if self._bond else np.where(self.flip, self._other, self.first)

    @functools.cached_property
    def s2(self) -> np.ndarray:
        return self._other if self._bond else np.where(self.flip, self.first, self._other)

    @functools.cached_property
    def _data(self) -> np.ndarray:
        return (self.group.state if self._bond else self.group.history)[self.rows]

    @property
    def n(self) -> int:
        return self.rows.shape[0]

    def col(self, name: str) -> np.ndarray:
        """The stored column ``name`` (a history / state column of the law)."""
        return self._data[:, self._names.index(name)]

    def vec(self, prefix: str) -> np.ndarray:
        """The stored vector of columns prefix_x, prefix_y, prefix_z, as an (n, 3) array."""
        k = self._names.index(prefix + "_x")
        return self._data[:, k:k + 3]

    def esys(self, x: np.ndarray) -> np.ndarray:
        """A vector stored in ESyS's convention with the group's first slot as p1, for ESyS's
        actual p1 (negated where ``flip``)."""
        return np.where(self.flip[:, None], -x, x)

    def const(self, k: int) -> np.ndarray:
        """Column k of a bond group's per-bond constants."""
        return self.group.const[self.rows, k]

    # current (save-time) geometry, as ESyS's field functions read it
    def pos1(self) -> np.ndarray:
        return self.p.pos[self.s1]

    def pos2(self) -> np.ndarray:
        return self.p.pos[self.s2]

    def rad1(self) -> np.ndarray:
        return self.p.rad[self.s1]

    def rad2(self) -> np.ndarray:
        return self.p.rad[self.s2]

    def rsum(self) -> np.ndarray:
        return self.p.rad[self.s1] + self.p.rad[self.s2]

    def d(self) -> np.ndarray:
        """x1 - x2 now (periodic minimum image)."""
        return min_image_rows(self.p.pos[self.s1] - self.p.pos[self.s2], self.sim.domain)


def norm(x: np.ndarray) -> np.ndarray:
    """Row norms of an (n, 3) array."""
    return np.sqrt((x * x).sum(axis=1))


def count_one(v: InteractionView) -> np.ndarray:
    """ESyS's Count of an interaction that always counts (elastic pairs, bonds)."""
    return np.ones(v.n)


def zeros(v: InteractionView) -> np.ndarray:
    return np.zeros(v.n)


def first_contact_history(names: tuple[str, ...]):
    """An ``init_history`` for a law whose ESyS constructor sets the contact point to
    x1 + (x2 - x1) r1/(r1 + r2) (the frictional laws): zeros but the cpos columns."""
    k = names.index("cpos_x")

    def init_history(sim, pi, pj):
        p = sim.particles
        flip = p.id[pi] > p.id[pj]
        a, b = np.where(flip, pj, pi), np.where(flip, pi, pj)
        d = min_image_rows(p.pos[a] - p.pos[b], sim.domain)
        out = np.zeros((pi.shape[0], len(names)))
        out[:, k:k + 3] = p.pos[a] + (-d) * p.rad[a][:, None] / (p.rad[a] + p.rad[b])[:, None]
        return out
    return init_history


def touching_now(sim, pi, pj) -> np.ndarray:
    """ESyS's isPersistent of the frictional laws: d^2 <= (r1 + r2)^2 now."""
    from engine.laws.pairwise import touching_pairs
    c = sim.ctx
    return touching_pairs(sim.particles.pos, sim.particles.rad, pi, pj, c.periodic_x, c.lx)


#: per-pair history of the Hertzian elastic laws (for the field savers): ESyS's m_force (the
#: force on p1) and m_dn (the overlap), zero while apart
HERTZ_HISTORY = ("force_x", "force_y", "force_z", "dn")


def hertz_fields() -> Fields:
    """ESyS CHertzianElasticInteraction's / CHertzianViscoElasticInteraction's fields: count,
    potential_energy 0.4 |F| dn, force. Their getPos returns a contact point calcForces never
    sets (m_cpos): written as 0 0 0."""
    return Fields(scalar={"count": count_one,
                          "potential_energy": lambda v: 0.4 * norm(v.vec("force")) * v.col("dn")},
                  vector={"force": lambda v: v.esys(v.vec("force"))},
                  position=lambda v: np.zeros((v.n, 3)))


@njit(cache=True, error_model="numpy")
def store_hertz(hist, q, fx, fy, fz, dn):
    hist[q, 0] = fx
    hist[q, 1] = fy
    hist[q, 2] = fz
    hist[q, 3] = dn


def stored_position(v: InteractionView) -> np.ndarray:
    """The contact point the kernel stored in columns cpos_x, cpos_y, cpos_z."""
    return v.vec("cpos")


#: history / state columns of a stored vector
def xyz(prefix: str) -> tuple[str, str, str]:
    return (prefix + "_x", prefix + "_y", prefix + "_z")


# ------------------------------------------------------------ the frictional laws' fields
# (ESyS CFrictionInteraction / CRotFrictionInteraction / the Hertz friction laws). They read the
# history columns shear_force_*, normal_* (F_n on the group's first particle), touching,
# slipping and e_diss, and the law's stiffnesses prms.k_n(view), prms.k_s(view) (ESyS m_k, m_ks).
# normal_* is ESyS's m_normal_force (the normal force on p2), shear_force_* its m_Ffric (the shear
# force on p1).

def _touching(v):
    return v.col("touching") > 0


def _friction_energy(v):
    fn, fs = v.vec("normal"), v.vec("shear_force")
    return 0.5 * (fn * fn).sum(axis=1) / v.prms.k_n(v) + 0.5 * (fs * fs).sum(axis=1) / v.prms.k_s(v)


FRICTION_SCALARS = {
    "count": lambda v: _touching(v).astype(float),
    "sticking": lambda v: (_touching(v) & (v.col("slipping") == 0)).astype(float),
    "slipping": lambda v: (v.col("slipping") > 0).astype(float),
    # ESyS's m_force_deficit is set to zero and never to anything else
    "force_deficit": zeros,
    "dissipated_energy": lambda v: v.col("e_diss").copy(),
    "potential_energy": _friction_energy,
}

#: contact area ESyS uses for the stresses: 0.7854 (r1 + r2)^2
AREA = 0.7854


def _in_contact_now(v):
    d = v.d()
    rs = v.rsum()
    return (d * d).sum(axis=1) < rs * rs


def _normal_now(v):
    """|F_n| from the current positions (ESyS's getAbsMuFN, which despite its name has no mu)."""
    d = v.d()
    dist = norm(d)
    return np.abs(v.prms.k_n(v) * (dist - v.rsum()))


def _v_slip(v):
    d = v.d()
    touching = norm(d) <= v.rsum()
    with np.errstate(invalid="ignore", divide="ignore"):
        n = d / norm(d)[:, None]
    rel = v.p.vel[v.s2] - v.p.vel[v.s1]
    tan = rel - (rel * n).sum(axis=1)[:, None] * n
    return touching, norm(tan)


#: per-pair history of the frictional laws with a slipping flag (RotFriction, FrictionPrms and
#: the Hertz friction laws): the shear spring F_s and the flag (read by the force), then for the
#: field savers the normal force, the contact point, the touching flag and the energy dissipated
FRICTION_HISTORY = (("shear_force_x", "shear_force_y", "shear_force_z", "slipping")
                    + ("normal_x", "normal_y", "normal_z", "cpos_x", "cpos_y", "cpos_z")
                    + ("touching", "e_diss"))


def friction_checked(normal_now) -> dict:
    """The checked fields of ESyS's frictional interactions; ``normal_now(v)`` is |F_n| from the
    current positions (getAbsMuFN, getMaxFricStress)."""
    return {
        "f_fric": lambda v: (_in_contact_now(v), norm(v.vec("shear_force"))),
        "fric_stress": lambda v: (_in_contact_now(v),
                                  norm(v.vec("shear_force")) / (v.rsum() ** 2 * AREA)),
        "f_normal": lambda v: (_touching(v), norm(v.vec("normal"))),
        "normal_stress": lambda v: (_touching(v),
                                    norm(v.vec("normal")) / (v.rsum() ** 2 * AREA)),
        "muF_n": lambda v: (_in_contact_now(v), normal_now(v)),
        "max_fric_stress": lambda v: (_in_contact_now(v),
                                      normal_now(v) / (v.rsum() ** 2 * AREA)),
        "v_slip": _v_slip,
    }


FRICTION_CHECKED = friction_checked(_normal_now)


def hertz_friction_fields(normal_now, young=lambda prms: prms.E) -> Fields:
    """ESyS CHertzMindlinInteraction's / CHertzianViscoElasticFrictionInteraction's fields
    (history as ROT_FRICTION_HISTORY, normal_* the normal force on p1 there): count, sticking,
    slipping, dissipated_energy, potential_energy 0.5 |F_n|^2 / E (ESyS divides by E, Young's
    modulus ``young(prms)``); checked
    as the linear friction with ``normal_now`` the Hertz force now; vectors normal_force and
    force = F_s - F_n (as ESyS 2.3.5 writes it: its getForce subtracts a normal force that acts
    on p1 here)."""
    scalars = {k: FRICTION_SCALARS[k] for k in ("count", "sticking", "slipping",
                                                 "dissipated_energy")}
    scalars["potential_energy"] = lambda v: (0.5 * (v.vec("normal") ** 2).sum(axis=1)
                                             / young(v.prms))
    return Fields(scalar=scalars, checked=friction_checked(normal_now),
                  vector={"force": lambda v: v.esys(v.vec("shear_force") - v.vec("normal")),
                          "normal_force": lambda v: v.esys(v.vec("normal"))},
                  position=stored_position)


def hertz_overlap_now(v):
    """(dn, R, d, x1 - x2) of the pairs now (dn may be negative: apart)."""
    d = v.d()
    dist = norm(d)
    r1, r2 = v.rad1(), v.rad2()
    return v.rsum() - dist, 1.0 / (1.0 / r1 + 1.0 / r2), dist, d
