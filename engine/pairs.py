"""Interaction groups, and the group of an unbonded pair law (the shared Verlet list).

Every interaction group speaks one protocol:
  name            the ESyS interaction name
  category        its place in the force pass (engine/laws/registry.py: "wall", "body", "pair",
                  "bond", "damping")
  prms            its parameter record
  slot_fields     {array name: (names of the arrays that run parallel to it)}: the group's
                  arrays of particle slots. Checkpoints store them as particle ids; on MPI ranks
                  they hold only particles the rank owns (or, for pairs and bonds, pairs with
                  one owned particle)
  on_rebuild(sim, old_keys)   after every neighbour rebuild (slots may have changed)
  apply(sim)                  its forces, in the force pass
  on_slots_changed(sim)       optional: the slot arrays were cut to a rank or gathered
Body and damping laws are their own group (``apply(particles, ctx)``).

A PairGroup is the group of a pair law (engine/laws/*: ``apply(particles, pi, pj, history,
ctx)``): the pairs of the Verlet list, minus those excluded, with one history row per pair
(the law's registered history columns), carried across rebuilds by the pair's particle ids.
With exclusions (ESyS createExclusion) the group skips the pairs that are bonded in the
excluding groups; a pair whose bond breaks is admitted at once if it is in the Verlet list.
"""
from __future__ import annotations

import numpy as np

from engine.laws.registry import law_of
from engine.neighbours import remap_rows


def prms_of(group):
    """The parameter record of an interaction group (a body or damping group is its own)."""
    return getattr(group, "prms", group)


class PairGroup:
    """The group of an unbonded pair law; see the module docstring."""

    category = "pair"
    slot_fields = {"pi": (), "pj": ()}

    def __init__(self, prms, sim):
        self.prms = prms
        self.name = prms.name
        self.excluders: list = []
        self.pi = np.zeros(0, np.int64)
        self.pj = np.zeros(0, np.int64)
        self.keys = np.zeros(0, np.int64)
        self.history = np.zeros((sim.neighbours.n_pairs, law_of(prms).history_width))

    def _select(self, sim):
        nb = sim.neighbours
        if not self.excluders:
            return nb.pair_i, nb.pair_j, nb.keys
        excluded = np.concatenate([g.pair_keys() for g in self.excluders])
        keep = ~np.isin(nb.keys, excluded)
        return nb.pair_i[keep], nb.pair_j[keep], nb.keys[keep]

    def pair_keys(self) -> np.ndarray:
        """Pair keys (min id, max id) of the pairs in the group (as BondGroup.pair_keys)."""
        return self.keys

    def on_rebuild(self, sim, old_keys) -> None:
        pi, pj, keys = self._select(sim)
        new = np.zeros((keys.shape[0], self.history.shape[1]))
        if self.history.shape[1] and self.keys.shape[0]:
            remap_rows(self.keys, self.history, keys, new)
        self.pi, self.pj, self.keys, self.history = pi, pj, keys, new

    def admit(self, sim, keys: np.ndarray) -> None:
        """Pairs released by broken bonds join the group (those in the Verlet list): appended
        at the end, or inserted in key order where the simulation keeps its pair lists in key
        order (on MPI ranks: a rank's pair order then depends only on the set of pairs, which
        is what a resume rebuilds)."""
        nb = sim.neighbours
        sel = np.isin(nb.keys, keys) & ~np.isin(nb.keys, self.keys)
        if not sel.any():
            return
        self.pi = np.concatenate([self.pi, nb.pair_i[sel]])
        self.pj = np.concatenate([self.pj, nb.pair_j[sel]])
        self.keys = np.concatenate([self.keys, nb.keys[sel]])
        self.history = np.concatenate(
            [self.history, np.zeros((int(sel.sum()), self.history.shape[1]))])
        if sim.pairs_in_key_order:
            order = np.argsort(self.keys, kind="stable")
            self.pi, self.pj, self.keys = self.pi[order], self.pj[order], self.keys[order]
            self.history = np.ascontiguousarray(self.history[order])

    def apply(self, sim) -> None:
        self.prms.apply(sim.particles, self.pi, self.pj, self.history, sim.ctx)
