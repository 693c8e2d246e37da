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

A tagged group (ESyS createInteractionGroupTagged(prms, tag1, mask1, tag2, mask2)) keeps only the
pairs whose particle tags fit, as ESyS's ParallelInteractionStorage_NE_T / _ED_T decide: the
group's two (tag, mask) are put in the order of the tags (tag1 <= tag2), each pair's two particle
tags likewise (t1 <= t2), and the pair fits when (t1 & mask1) == (tag1 & mask1) and
(t2 & mask2) == (tag2 & mask2). Tags are read at each rebuild (ESyS: at each update).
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
        # lean (the law's own columns) until a saver asks for the fields: enable_fields
        self.history = np.zeros((sim.neighbours.n_pairs, law_of(prms).lean_width))
        # the tag filter (plain scalars, so checkpoints keep them); see the module docstring
        self.tagged = False
        self.tag1 = self.mask1 = self.tag2 = self.mask2 = 0

    def set_tag_filter(self, tag1: int, mask1: int, tag2: int, mask2: int) -> None:
        """Keep only the pairs whose tags fit (module docstring); the group's tags are stored
        in ESyS's order (the smaller tag first, each with its mask)."""
        if tag1 > tag2:
            tag1, mask1, tag2, mask2 = tag2, mask2, tag1, mask1
        self.tagged = True
        self.tag1, self.mask1, self.tag2, self.mask2 = (int(tag1), int(mask1), int(tag2),
                                                        int(mask2))

    def tags_fit(self, tags: np.ndarray, pi: np.ndarray, pj: np.ndarray) -> np.ndarray:
        """Mask of the pairs (slots pi, pj) whose particle tags fit the group's filter."""
        ti, tj = tags[pi], tags[pj]
        t1, t2 = np.minimum(ti, tj), np.maximum(ti, tj)
        return (((t1 & self.mask1) == (self.tag1 & self.mask1))
                & ((t2 & self.mask2) == (self.tag2 & self.mask2)))

    def _select(self, sim):
        nb = sim.neighbours
        if not self.excluders and not self.tagged:
            return nb.pair_i, nb.pair_j, nb.keys
        keep = np.ones(nb.keys.shape[0], np.bool_)
        if self.excluders:
            excluded = np.concatenate([g.pair_keys() for g in self.excluders])
            keep &= ~np.isin(nb.keys, excluded)
        if self.tagged:
            keep &= self.tags_fit(sim.particles.tag, nb.pair_i, nb.pair_j)
        return nb.pair_i[keep], nb.pair_j[keep], nb.keys[keep]

    def pair_keys(self) -> np.ndarray:
        """Pair keys (min id, max id) of the pairs in the group (as BondGroup.pair_keys)."""
        return self.keys

    def on_rebuild(self, sim, old_keys) -> None:
        pi, pj, keys = self._select(sim)
        new = np.zeros((keys.shape[0], self.history.shape[1]))
        if self.history.shape[1] and self.keys.shape[0]:
            remap_rows(self.keys, self.history, keys, new)
        init = self._init()
        persistent = getattr(self.prms, "persistent", None)
        # pairs new to the group start with zero rows (``new``); only a law's init_history
        # needs them found
        fresh = ~np.isin(keys, self.keys) if init is not None else None
        if init is None and not self._lean():
            persistent = None           # _init_rows would change nothing
        self.pi, self.pj, self.keys, self.history = pi, pj, keys, new
        if persistent is not None and old_keys is not None and self.history.shape[1]:
            gone = ~persistent(sim, pi, pj)
            fresh = gone if fresh is None else fresh | gone
        if fresh is not None:
            self._init_rows(sim, fresh)

    def _lean(self) -> bool:
        return not self.fields_on and law_of(self.prms).keep is not None

    def _init(self):
        """The law's init_history, unless the group is lean (it sets only field columns)."""
        return None if self._lean() else getattr(self.prms, "init_history", None)

    def _init_rows(self, sim, rows) -> None:
        """History rows of pairs that have just joined the group: the law's
        ``init_history(sim, pi, pj) -> rows`` if it has one (what ESyS's interaction
        constructor sets), else zeros. A law with ``persistent(sim, pi, pj) -> mask`` (ESyS's
        isPersistent, of its ParallelInteractionStorage_ED) keeps the history of only those
        pairs at a neighbour rebuild; the others start again as new pairs."""
        idx = np.flatnonzero(rows)
        if not self.history.shape[1] or not idx.shape[0]:
            return
        init = self._init()
        if init is not None:
            self.history[idx] = init(sim, self.pi[idx], self.pj[idx])
        elif self._lean():              # what init_history would set there: zeros
            self.history[idx] = 0.0

    #: the first step whose force pass kept the field columns (set by enable_fields)
    fields_from = 0

    @property
    def fields_on(self) -> bool:
        """Whether the group keeps the history columns its field savers read."""
        return self.history.shape[1] == law_of(self.prms).history_width

    def enable_fields(self, sim) -> None:
        """Keep the law's field-saver columns from now on (a saver asks for them): the
        history widens with those columns, set as a new pair's would be."""
        rec = law_of(self.prms)
        lean, full = self.history.shape[1], rec.history_width
        if lean == full:
            return
        self.fields_from = sim.step + 1     # the first force pass that keeps them
        wide = np.zeros((self.history.shape[0], full))
        wide[:, :lean] = self.history
        init = getattr(self.prms, "init_history", None)
        if init is not None and self.keys.shape[0]:
            wide[:, lean:] = init(sim, self.pi, self.pj)[:, lean:]
        self.history = wide

    def admit(self, sim, keys: np.ndarray) -> None:
        """Pairs released by broken bonds join the group (those in the Verlet list): appended
        at the end, or inserted in key order where the simulation keeps its pair lists in key
        order (on MPI ranks: a rank's pair order then depends only on the set of pairs, which
        is what a resume rebuilds)."""
        nb = sim.neighbours
        sel = np.isin(nb.keys, keys) & ~np.isin(nb.keys, self.keys)
        if self.tagged:
            sel &= self.tags_fit(sim.particles.tag, nb.pair_i, nb.pair_j)
        if not sel.any():
            return
        self.pi = np.concatenate([self.pi, nb.pair_i[sel]])
        self.pj = np.concatenate([self.pj, nb.pair_j[sel]])
        self.keys = np.concatenate([self.keys, nb.keys[sel]])
        self.history = np.concatenate(
            [self.history, np.zeros((int(sel.sum()), self.history.shape[1]))])
        fresh = np.zeros(self.keys.shape[0], np.bool_)
        fresh[-int(sel.sum()):] = True
        self._init_rows(sim, fresh)
        if sim.pairs_in_key_order:
            order = np.argsort(self.keys, kind="stable")
            self.pi, self.pj, self.keys = self.pi[order], self.pj[order], self.keys[order]
            self.history = np.ascontiguousarray(self.history[order])

    def apply(self, sim) -> None:
        self.prms.apply(sim.particles, self.pi, self.pj, self.history, sim.ctx)


class RebuiltPairGroup(PairGroup):
    """A pair group whose history starts again from zero at each neighbour-list rebuild (ESyS's
    ParallelInteractionStorage_NE, which recreates its interactions then); other re-selections
    (exclusions changed) keep it."""

    def on_rebuild(self, sim, old_keys) -> None:
        super().on_rebuild(sim, old_keys)
        if old_keys is not None:
            self.history[:] = 0.0
            self._init_rows(sim, np.ones(self.keys.shape[0], np.bool_))
