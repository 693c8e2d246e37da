"""A law that dembatch does not ship, registered here the way docs/extending.md tells a user to:
one file, one ``@law`` line. tests/test_law_registry.py runs it on one process, through a
checkpoint into a new process and on two MPI ranks (tests/mpi_driver.py, model
``plugin_walton_braun``).

WaltonBraunPrms(name, loadingK, unloadingK): the hysteretic normal contact of Walton & Braun
(J. Rheol. 30, 949, 1986) between unbonded spheres, with overlap delta = r1 + r2 - d:

    loading   F = loadingK delta
    unloading F = unloadingK (delta - delta_0),  delta_0 = delta_max (1 - loadingK / unloadingK)
    i.e. F = max(0, min(loadingK delta, unloadingK (delta - delta_0))) along n = (x1 - x2) / d,
    on particle 1 (particle 2 gets -F); delta_max, the largest overlap of the contact so far, is
    its one history column, reset to 0 once the spheres are apart. The energy lost per contact
    is the area between the two branches (a restitution coefficient sqrt(loadingK/unloadingK)).

Units: loadingK, unloadingK force / length.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from engine.laws import law
from engine.laws.base import check_name, check_positive
from engine.laws.pairwise import add_pair_force, separation


@njit(cache=True, error_model="numpy")
def walton_braun_forces(pos, rad, pi, pj, k1, k2, periodic_x, lx, delta_max, force):
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        rsum = rad[i] + rad[j]
        if d2 >= rsum * rsum:
            delta_max[q, 0] = 0.0
            continue
        d = np.sqrt(d2)
        delta = rsum - d
        if delta > delta_max[q, 0]:
            delta_max[q, 0] = delta
        delta_0 = delta_max[q, 0] * (1.0 - k1 / k2)
        f = max(0.0, min(k1 * delta, k2 * (delta - delta_0))) / d
        add_pair_force(force, i, j, f * dx, f * dy, f * dz)


@law("pair", history=("delta_max",), count="touching")
@dataclass(frozen=True)
class WaltonBraunPrms:
    """WaltonBraunPrms(name, loadingK, unloadingK); see the module docstring."""

    name: str
    loadingK: float
    unloadingK: float

    def __post_init__(self):
        check_name("WaltonBraunPrms", self.name)
        for f in ("loadingK", "unloadingK"):
            object.__setattr__(self, f, check_positive("WaltonBraunPrms", f, getattr(self, f)))
        if self.unloadingK < self.loadingK:
            raise ValueError(f"WaltonBraunPrms: unloadingK must be >= loadingK "
                             f"({self.loadingK!r}), got {self.unloadingK!r}")

    def apply(self, p, pi, pj, hist, ctx) -> None:
        walton_braun_forces(p.pos, p.rad, pi, pj, self.loadingK, self.unloadingK,
                            ctx.periodic_x, ctx.lx, hist, p.force)


def build():
    """About 500 spheres falling into a box and settling: every contact loses energy."""
    from engine import Domain, GravityPrms, LinDampingPrms, NRotElasticWallPrms, Simulation
    from engine.geometry import random_box_pack
    from engine.savers import Saver, Schedule
    pos, rad = random_box_pack((-3, 0.5, -3), (3, 5, 3), 0.25, 0.5, max_insert_fails=400,
                               seed=3)
    sim = Simulation(Domain((-6, -2, -6), (6, 8, 6)), 1.5, 0.1, 1e-3)
    sim.add_particles(pos, rad)
    sim.add_interaction(WaltonBraunPrms("contacts", 2000.0, 8000.0))
    for name, o, n in (("floor", (0, 0, 0), (0, 1, 0)), ("left", (-3, 0, 0), (1, 0, 0)),
                       ("right", (3, 0, 0), (-1, 0, 0)), ("back", (0, 0, -3), (0, 0, 1)),
                       ("front", (0, 0, 3), (0, 0, -1))):
        sim.add_wall(name, o, n)
        sim.add_interaction(NRotElasticWallPrms(name + "_repel", name, 2000.0))
    sim.add_interaction(GravityPrms("gravity", (0, -9.81, 0)))
    sim.add_interaction(LinDampingPrms("damping", 0.5, 50))
    for name, spec in (("touching", {"kind": "interaction_scalar", "group": "contacts",
                                     "field": "count"}),
                       ("ekin", {"kind": "particle_scalar", "field": "e_kin"})):
        sim.savers.append(Saver(name, spec, Schedule(0, 10 ** 9, 10), None))
    return sim
