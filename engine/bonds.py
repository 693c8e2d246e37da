"""Bonded interaction groups: the bonds of one tag, kept by particle ids, with per-bond
constants (fixed when the bond is made) and state (last forces), for any bond law
(laws/nrot_bond.py, laws/brittle_beam.py).

A bond law record provides ``constants(pos1, pos2, rad1, rad2, two_d)``, ``forces(sim, bonds)``,
``broken(bonds) -> mask``, ``potential_energy(bonds)`` and ``state_width``; optionally
``initial_state(pos1, pos2)``.

Every group keeps the log of its broken bonds: ``broken_id1``, ``broken_id2`` (particle ids, as
the bond had them) and ``broken_step`` (int64, the step in which the bond was removed, i.e. the
step whose start found it broken with the previous step's forces — ESyS's updateInteractions),
in (step, pair key) order. The log is part of the group's state, so checkpoints keep it (a resume
continues it bit for bit) and job snapshots (engine/snapshots.py) list each broken bond with
its step.
"""
from __future__ import annotations

import numpy as np

from engine.neighbours import id_keys, min_image_rows, slots_of_ids


class BondGroup:
    """The bonds of one tag under one bond law (ESyS: a bonded interaction group). Made from
    the simulation's connections of ``prms.tag`` (``BondGroup(prms, sim)``, the registry's
    default for bond laws) or from explicit id arrays."""

    category = "bond"
    #: particle-slot arrays (engine/pairs.py); the bonds themselves are kept by id
    slot_fields = {"s1": (), "s2": ()}

    def __init__(self, prms, sim, id1: np.ndarray | None = None, id2: np.ndarray | None = None):
        if id1 is None:
            c1, c2, tag = sim.connections
            sel = tag == prms.tag
            id1, id2 = c1[sel], c2[sel]
        self.prms = prms
        self.name = prms.name
        # as ESyS (ParallelInteractionStorage_E::tryInsert): each bond from its lower particle id
        # to its higher one, a pair bonded twice once, in the order the connections came
        id1, id2 = np.asarray(id1, np.int64), np.asarray(id2, np.int64)
        lo, hi = np.minimum(id1, id2), np.maximum(id1, id2)
        _, first = np.unique(id_keys(lo, hi), return_index=True)
        keep = np.sort(first)
        self.id1 = np.ascontiguousarray(lo[keep])
        self.id2 = np.ascontiguousarray(hi[keep])
        self.n_broken = 0
        self.broken_id1 = np.zeros(0, np.int64)
        self.broken_id2 = np.zeros(0, np.int64)
        self.broken_step = np.zeros(0, np.int64)
        self._map_slots(sim)
        if np.any(self.s1 < 0) or np.any(self.s2 < 0):
            k = int(np.argmax((self.s1 < 0) | (self.s2 < 0)))
            raise ValueError(f"{prms.name}: bond {int(self.id1[k])}-{int(self.id2[k])} refers to "
                             f"a particle id that does not exist")
        p = sim.particles
        x1, x2 = p.pos[self.s1], p.pos[self.s2]
        d0 = min_image_rows(x2 - x1, sim.domain)
        self.d0 = d0
        # the partner where the bond sees it: x2 itself unless across the periodic boundary
        # (so that pos2 - pos1 is exactly x2 - x1, as in ESyS)
        x2 = np.where(d0 == x2 - x1, x2, x1 + d0)
        self.const = prms.constants(x1, x2, p.rad[self.s1], p.rad[self.s2], sim.domain.two_d)
        if hasattr(prms, "initial_state"):
            self.state = prms.initial_state(x1, x2)
        else:
            self.state = np.zeros((self.id1.shape[0], prms.state_width))
        self.rsum = p.rad[self.s1] + p.rad[self.s2]

    @property
    def n(self) -> int:
        return self.id1.shape[0]

    def _map_slots(self, sim) -> None:
        ids = sim.particles.id
        self.s1 = slots_of_ids(ids, self.id1)
        self.s2 = slots_of_ids(ids, self.id2)

    def _keep(self, mask: np.ndarray) -> None:
        for f in ("id1", "id2", "s1", "s2", "d0", "const", "state", "rsum"):
            setattr(self, f, np.ascontiguousarray(getattr(self, f)[mask]))

    def pair_keys(self) -> np.ndarray:
        """Pair keys (min id, max id) of the bonds in the group."""
        return id_keys(self.id1, self.id2)

    def on_rebuild(self, sim, old_keys) -> None:
        """Particles may have been removed or reordered: re-find the slots; bonds whose
        particle has left the domain are dropped."""
        self._map_slots(sim)
        gone = (self.s1 < 0) | (self.s2 < 0)
        if gone.any():
            self._keep(~gone)

    def update(self, sim) -> np.ndarray:
        """Remove the bonds that broke in the last step; returns their pair keys."""
        if not self.n:
            return np.zeros(0, np.int64)
        broken = self.prms.broken(self)
        if not broken.any():
            return np.zeros(0, np.int64)
        keys = self.pair_keys()[broken]
        self.n_broken += int(broken.sum())
        order = np.argsort(keys, kind="stable")
        self.broken_id1 = np.concatenate([self.broken_id1, self.id1[broken][order]])
        self.broken_id2 = np.concatenate([self.broken_id2, self.id2[broken][order]])
        self.broken_step = np.concatenate([self.broken_step,
                                           np.full(int(broken.sum()), sim.step, np.int64)])
        self._keep(~broken)
        return keys

    def apply(self, sim) -> None:
        if self.n:
            self.prms.forces(sim, self)

    def potential_energy(self) -> float:
        return self.prms.potential_energy(self)
