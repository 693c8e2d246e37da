"""One rank of an MPI run: the Simulation of the particles this rank owns plus ghost copies of
the other ranks' particles within the halo (SPMD, no master process).

Layout on each rank: slots [0, n_owned) are the owned particles in id order, then the ghosts in
id order. A pair or bond with one owned particle is computed on every rank that owns one of its
two particles (LAMMPS's ``newton off``): both ranks see the same inputs, so they compute the same
force and the same history or bond state, and nothing is sent back. Ghost-ghost pairs are not
computed. Pair, bond and wall-candidate lists are kept in key (particle id) order, so a rank's
state is a function of the set of pairs, which a checkpoint holds.

Each step: the global "has any particle moved more than verletDist / 2" test; at a rebuild,
periodic wrap and removal of the owned particles, migration of particles that left the rank's box
(with the pair histories and bonds they take part in), new ghosts, new lists — and every
REBALANCE_EVERY rebuilds, new cut planes if the particle counts have drifted apart; forces (the wall
forces summed over the ranks before anything reads them); integration of the owned particles;
the halo exchange of x, v (w, q) to the ghosts; savers (their sums are collective, the root
writes). The halo is the longest reach at the rebuild: max(2 maxRadius + verletDist, longest
bond), so every pair within reach and every bond has both particles on the ranks that compute
it until the next rebuild.
"""
from __future__ import annotations

import copy

import numpy as np

from engine.bonds import BondGroup
from engine.neighbours import (
    ID_LIMIT,
    id_keys,
    min_image_rows,
    pair_keys,
    slots_of_ids,
    wrap_periodic_x,
)
from engine.pairs import PairGroup
from engine.parallel.comm import CommTimer, allmax, allsum, any_rank, pack_ghosts, unpack_ghosts
from engine.parallel.decomposition import Decomposition
from engine.particles import Particles
from engine.simulation import Simulation

BOND_FIELDS = ("id1", "id2", "d0", "const", "state", "rsum")
BROKEN_FIELDS = ("broken_id1", "broken_id2", "broken_step")   # a bond group's broken-bond log
#: every this many neighbour rebuilds, the cuts move if a rank holds more than REBALANCE_RATIO
#: times the mean number of particles (deterministic: it depends on the state only)
REBALANCE_EVERY = 20
REBALANCE_RATIO = 1.2


def _is_candidate_group(g) -> bool:
    """A group whose particle lists (its ``slot_fields``) are found anew from the owned
    particles at every rebuild: walls, meshes and plug-in groups. Pair and bond groups keep
    per-pair state that migrates with the particles."""
    return not isinstance(g, (PairGroup, BondGroup))


def _fields(p: Particles, index) -> dict:
    return {f: getattr(p, f)[index] for f in p.all_fields()}


def _set_fields(p: Particles, parts: list[dict], order=None) -> None:
    for f in p.all_fields():
        arr = np.concatenate([d[f] for d in parts]) if len(parts) > 1 else parts[0][f]
        if order is not None:
            arr = arr[order]
        setattr(p, f, np.ascontiguousarray(arr))


def _bond_rows(g: BondGroup, mask) -> dict:
    return {f: getattr(g, f)[mask] for f in BOND_FIELDS}


def halo_width(rmax: float, verlet_dist: float, longest_bond: float) -> float:
    """How far from its box a rank needs the other ranks' particles: the longest pair reach
    (r_i + r_j + verletDist <= 2 maxRadius + verletDist) or the longest bond."""
    return max(2.0 * rmax + verlet_dist, longest_bond)


def _longest_bond(sim, pos=None) -> float:
    """Longest bond of ``sim``'s bond groups at positions ``pos`` (default: now)."""
    pos = sim.particles.pos if pos is None else pos
    out = 0.0
    for g in sim.bond_groups:
        if g.n:
            d = min_image_rows(pos[g.s2] - pos[g.s1], sim.domain)
            out = max(out, float(np.sqrt((d * d).sum(axis=1)).max()))
    return out


class ParallelSimulation(Simulation):
    """A Simulation that is one rank of a domain decomposition; see the module docstring.
    Made by ``make_parallel``; ``global_simulation()`` collects the whole state on rank 0."""

    pairs_in_key_order = True

    # ---------------------------------------------------------------- ranks
    @property
    def n_owned(self) -> int:
        return self._n_owned

    @property
    def n_ranks(self) -> int:
        return self.size

    @property
    def is_root(self) -> bool:
        return self.rank == 0

    def reduce_sum(self, value):
        with self.comm_timer:
            return allsum(self.comm, value)

    def counted_here(self, s1: np.ndarray, s2: np.ndarray) -> np.ndarray:
        """Mask of the pairs (slots s1, s2) counted on this rank: those whose particle with
        the smaller id is owned here (so every pair is counted on exactly one rank)."""
        ids = self.particles.id
        return np.where(ids[s1] < ids[s2], s1, s2) < self._n_owned

    def gather_particles(self, fields) -> tuple[dict, np.ndarray]:
        """The given fields of every rank's owned particles, in id order, and their inner
        mask, on every rank (one allgather)."""
        p, n = self.particles, self._n_owned
        inner = self.inner_mask()[:n]
        with self.comm_timer:
            parts = self.comm.allgather(({f: getattr(p, f)[:n] for f in fields}, inner))
        order = np.argsort(np.concatenate([d["id"] for d, _ in parts]), kind="stable")
        whole = {f: np.concatenate([d[f] for d, _ in parts])[order] for f in fields}
        return whole, np.concatenate([m for _, m in parts])[order]

    def _init_parallel(self, comm, decomposition: Decomposition, halo: float) -> None:
        self.comm = comm
        self.rank = comm.Get_rank()
        self.size = comm.Get_size()
        self.decomposition = decomposition
        self.halo = float(halo)
        self.comm_timer = CommTimer()
        self.n_rebalances = 0
        self._send: dict[int, np.ndarray] = {}
        self._recv: dict[int, np.ndarray] = {}
        self._buffers: dict = {}
        self._broken_first = {g.name: 0 for g in self.bond_groups}
        self._broken_offset = {g.name: g.n_broken for g in self.bond_groups}
        # particles added during the run (add_particles) drop the ghosts until the next rebuild
        self._ghosts_dropped = False
        self._added_longest_bond = 0.0

    def add_particles(self, pos, rad, mass=None, ids=None, tags=None, vel=None, angvel=None,
                      inertia=None, quat=None, pos0=None, thermal=None) -> None:
        """Add particles to a split simulation (ESyS createParticle(s) during a run). Collective:
        every rank is given the same particles (every rank runs the same script) and checks
        them the same way; each keeps those its box holds as owned particles. The ghosts are
        dropped at once and made anew at the next rebuild, which ``refresh()`` (or the next
        step) does; until then the groups' particle lists are stale, so nothing else may run
        in between."""
        pos = np.atleast_2d(np.asarray(pos, dtype=np.float64))
        m = pos.shape[0]
        if pos.shape[1] != 3 or not np.all(np.isfinite(pos)):
            raise ValueError("particle positions must be finite (x, y, z) triples")
        p = self.particles
        rad = np.broadcast_to(np.asarray(rad, dtype=np.float64), (m,)).copy()
        mass = rad ** 3 if mass is None else np.broadcast_to(
            np.asarray(mass, dtype=np.float64), (m,)).copy()
        for what, v in (("radius", rad), ("mass", mass)):
            if np.any(~(v > 0)):
                raise ValueError(f"{what} must be > 0, got {v[~(v > 0)][0]!r}")
        if ids is None:
            start = int(allmax(self.comm, float(p.id[:self._n_owned].max())
                               if self._n_owned else -1.0)) + 1
            ids = np.arange(start, start + m)
        ids = np.asarray(ids, dtype=np.int64).reshape(m)
        if np.any((ids < 0) | (ids >= ID_LIMIT)):
            raise ValueError(f"particle id must be in [0, {ID_LIMIT}), got {int(ids.min())}")
        inside = self.domain.contains(pos)
        if not inside.all():
            k = int(np.argmin(inside))
            raise ValueError(f"particle {int(ids[k])} at {pos[k].tolist()} is outside the spatial "
                             f"domain {self.domain.lo} .. {self.domain.hi}")
        uniq, counts = np.unique(ids, return_counts=True)
        with self.comm_timer:
            taken = np.concatenate(self.comm.allgather(
                np.intersect1d(ids, p.id[:self._n_owned])))
        dup = np.concatenate([taken, uniq[counts > 1]])
        if dup.shape[0]:
            raise ValueError(f"particle id {int(dup.min())} is used twice")

        def rows(v, width, default):
            if v is None:
                return None if default is None else np.tile(default, (m, 1))
            return np.asarray(v, np.float64).reshape(m, width)

        if not self._ghosts_dropped:
            self._added_longest_bond = _longest_bond(self)     # slots still valid
            p.keep(np.arange(self._n_owned))
            self._ghosts_dropped = True
        mine = self.decomposition.owner(pos) == self.rank
        tag = np.zeros(m, np.int64) if tags is None else np.broadcast_to(
            np.asarray(tags, np.int64), (m,))
        if inertia is None and self.particle_type == "RotThermalSphere":
            inertia = 0.5 * mass * rad * rad
        inert = None if inertia is None else np.broadcast_to(
            np.asarray(inertia, np.float64), (m,))[mine]
        if thermal:
            thermal = {f: np.broadcast_to(np.asarray(v, np.float64), (m, 3) if
                                          f == "expansion" else (m,))[mine]
                       for f, v in thermal.items()}
        vel, angvel, quat, pos0 = (rows(vel, 3, None), rows(angvel, 3, None),
                                   rows(quat, 4, None), rows(pos0, 3, None))
        p.append(ids[mine], pos[mine], rad[mine], mass[mine], tag=tag[mine],
                 vel=None if vel is None else vel[mine],
                 angvel=None if angvel is None else angvel[mine],
                 quat=None if quat is None else quat[mine], inertia=inert,
                 pos0=None if pos0 is None else pos0[mine], thermal=thermal)
        if p.n > 1 and np.any(p.id[1:] < p.id[:-1]):
            p.keep(np.argsort(p.id, kind="stable"))
        self._n_owned = p.n
        self._grow_init_extent(pos, rad)
        self._needs_rebuild = True

    # ---------------------------------------------------------------- set-up from global state
    def _localize(self) -> None:
        """From the whole (global) state present on every rank, keep this rank's part."""
        p = self.particles
        ref = p.pos_rebuild if self._started else p.pos
        owner = self.decomposition.owner(ref)
        owned = owner == self.rank
        ghost = ~owned & self.decomposition.near(self.rank, ref, self.halo)
        global_ids = p.id.copy()
        owned_ids = global_ids[owned]
        n_owned = int(owned.sum())
        self._send = {}
        for r in range(self.size):
            if r != self.rank:
                s = np.flatnonzero(self.decomposition.near(r, ref[owned], self.halo))
                if s.shape[0]:
                    self._send[r] = s.astype(np.int64)
        ghost_owner = owner[ghost]
        self._recv = {}
        for r in range(self.size):
            s = np.flatnonzero(ghost_owner == r)
            if s.shape[0]:
                self._recv[r] = (n_owned + s).astype(np.int64)
        p.keep(np.concatenate([np.flatnonzero(owned), np.flatnonzero(ghost)]))
        self._n_owned = n_owned
        for g in self.bond_groups:
            keep = np.isin(g.id1, owned_ids) | np.isin(g.id2, owned_ids)
            self._set_bonds(g, [_bond_rows(g, keep)], removed=np.zeros(0, np.int64))
        for g in self.wall_groups + self.pair_groups:
            if _is_candidate_group(g):
                self._filter_candidates(g, global_ids, owned_ids)
        if self._started:
            self._build_pairs(p.pos_rebuild)
            for g in self.pair_groups:
                if isinstance(g, PairGroup):
                    g.on_rebuild(self, None)
        else:
            self._needs_rebuild = True

    def _filter_candidates(self, g, global_ids, owned_ids) -> None:
        """Keep the entries of the group's slot arrays whose particle this rank owns."""
        for f, companions in g.slot_fields.items():
            arr = getattr(g, f)
            ids = global_ids[arr] if arr.shape[0] else np.zeros(0, np.int64)
            keep = np.isin(ids, owned_ids)
            setattr(g, f, np.searchsorted(owned_ids, ids[keep]).astype(np.int64))
            for c in companions:
                setattr(g, c, np.ascontiguousarray(getattr(g, c)[keep]))
        if hasattr(g, "on_slots_changed"):
            g.on_slots_changed(self)

    # ---------------------------------------------------------------- lists
    def _build_pairs(self, pos) -> None:
        """Local Verlet list: pairs with at least one owned particle, in key order, each
        oriented from the smaller to the larger particle id."""
        p, nb, n = self.particles, self.neighbours, self._n_owned
        nb.build(pos, p.rad, p.id, self.domain)
        keep = (nb.pair_i < n) | (nb.pair_j < n)
        order = np.argsort(nb.keys[keep], kind="stable")
        pi, pj = nb.pair_i[keep][order], nb.pair_j[keep][order]
        # i is the particle with the smaller id, as on one process (where slots are in id
        # order): histories are vectors from i to j, the same on every rank
        swap = p.id[pi] > p.id[pj]
        nb.pair_i = np.ascontiguousarray(np.where(swap, pj, pi))
        nb.pair_j = np.ascontiguousarray(np.where(swap, pi, pj))
        nb.keys = np.ascontiguousarray(nb.keys[keep][order])

    def _set_bonds(self, g: BondGroup, parts: list[dict], removed) -> None:
        """The bonds of ``parts`` with an owned particle, once each, in key order."""
        rows = {f: np.concatenate([d[f] for d in parts]) for f in BOND_FIELDS}
        keys = id_keys(rows["id1"], rows["id2"])
        _, first = np.unique(keys, return_index=True)   # sorted by key, duplicates dropped
        owned_ids = self.particles.id[:self._n_owned]
        sel = first[np.isin(rows["id1"][first], owned_ids) | np.isin(rows["id2"][first],
                                                                       owned_ids)]
        for f in BOND_FIELDS:
            setattr(g, f, np.ascontiguousarray(rows[f][sel]))
        g._map_slots(self)
        missing = (g.s1 < 0) | (g.s2 < 0)
        if missing.any():
            other = np.where(g.s1 < 0, g.id1, g.id2)
            lost = missing & ~np.isin(other, removed)
            if lost.any():
                k = int(np.argmax(lost))
                raise RuntimeError(
                    f"internal: {g.name}: bond {int(g.id1[k])}-{int(g.id2[k])} has a particle "
                    f"outside the halo {self.halo:g}")
            g._keep(~missing)

    # ---------------------------------------------------------------- rebuild
    def _rebuild(self) -> None:
        p, d, comm = self.particles, self.domain, self.comm
        old_keys = self.neighbours.keys
        if self._ghosts_dropped:            # particles were added: measured before that
            longest_bond = self._added_longest_bond
            self._ghosts_dropped = False
        else:
            longest_bond = _longest_bond(self)                    # ghosts still in place
        p.keep(np.arange(self._n_owned))                         # drop the ghosts
        if d.periodic_x:
            wrap_periodic_x(p.pos, p.pos0, p.circ_shift, d.lo[0], d.length_x)
        inside = d.kept(p.pos, self.neighbours.grid_spacing)
        gone = self.reduce_sum(np.array([float((~inside).sum()), float(p.mass[~inside].sum())]))
        removed = np.zeros(0, np.int64)
        if gone[0] > 0:
            self.n_removed += int(round(gone[0]))
            self.removed_mass += float(gone[1])
            with self.comm_timer:
                removed = np.concatenate(comm.allgather(p.id[~inside]))
            p.keep(inside)
        with self.comm_timer:
            rmax, longest_bond = allmax(comm, [float(p.rad.max()) if p.n else 0.0,
                                               longest_bond])
        self.halo = halo_width(rmax, self.neighbours.verlet_dist, longest_bond)
        builds = self.neighbours.n_builds
        if builds and builds % REBALANCE_EVERY == 0:
            with self.comm_timer:
                counts = comm.allgather(p.n)
            if max(counts) > REBALANCE_RATIO * max(1.0, sum(counts) / len(counts)):
                # the particles have flowed: new cuts (same dims) from where they are now
                with self.comm_timer:
                    every_pos = np.concatenate(comm.allgather(p.pos))
                self.decomposition = Decomposition.build(every_pos, d, self.halo, self.size,
                                                         self.decomposition.dims)
                self.n_rebalances += 1

        # migration: particles, with the pair histories and bonds they take part in
        owner = self.decomposition.owner(p.pos)
        leaving = owner != self.rank
        lids = p.id[leaving]
        ldest = owner[leaving]
        order = np.argsort(lids)
        lids, ldest = lids[order], ldest[order]

        def dest_of(ids):
            k = slots_of_ids(lids, ids)
            return np.where(k >= 0, ldest[np.maximum(k, 0)], -1) if lids.shape[0] else k

        pair_groups = [g for g in self.pair_groups if isinstance(g, PairGroup)]
        pair_dest = []
        for g in pair_groups:
            pair_dest.append((dest_of(g.keys // ID_LIMIT), dest_of(g.keys % ID_LIMIT)))
        bond_dest = [(dest_of(g.id1), dest_of(g.id2)) for g in self.bond_groups]
        out = []
        for r in range(self.size):
            if r == self.rank:
                out.append(None)
                continue
            msg = {"p": _fields(p, owner == r), "pairs": [], "bonds": []}
            for g, (da, db) in zip(pair_groups, pair_dest):
                m = (da == r) | (db == r)
                msg["pairs"].append((g.keys[m], g.history[m]))
            for g, (da, db) in zip(self.bond_groups, bond_dest):
                msg["bonds"].append(_bond_rows(g, (da == r) | (db == r)))
            out.append(msg)
        with self.comm_timer:
            mig = [m for m in comm.alltoall(out) if m is not None]
        parts = [_fields(p, ~leaving)] + [m["p"] for m in mig]
        ids = np.concatenate([q["id"] for q in parts])
        _set_fields(p, parts, np.argsort(ids, kind="stable"))
        self._n_owned = n = p.n
        for k, g in enumerate(pair_groups):
            if not any(m["pairs"][k][0].shape[0] for m in mig):
                continue                                   # nothing new: keys stay unique
            keys = np.concatenate([g.keys] + [m["pairs"][k][0] for m in mig])
            hist = np.concatenate([g.history] + [m["pairs"][k][1] for m in mig])
            _, first = np.unique(keys, return_index=True)
            g.keys, g.history = keys[first], np.ascontiguousarray(hist[first])

        # ghosts: every owned particle within the halo of another rank's box
        out = []
        for r in range(self.size):
            if r == self.rank:
                out.append(None)
                continue
            s = np.flatnonzero(self.decomposition.near(r, p.pos, self.halo)).astype(np.int64)
            out.append(_fields(p, s))
            self._send[r] = s
        self._send = {r: s for r, s in self._send.items() if s.shape[0]}
        with self.comm_timer:
            got = comm.alltoall(out)
        sources = [r for r in range(self.size) if r != self.rank]
        ghost_parts = [got[r] for r in sources]
        gids = np.concatenate([q["id"] for q in ghost_parts]) if ghost_parts else \
            np.zeros(0, np.int64)
        gorder = np.argsort(gids, kind="stable")
        where = np.empty(gorder.shape[0], np.int64)
        where[gorder] = n + np.arange(gorder.shape[0])
        self._recv = {}
        start = 0
        for r, q in zip(sources, ghost_parts):
            m = q["id"].shape[0]
            if m:
                self._recv[r] = where[start:start + m]
            start += m
        if ghost_parts and gids.shape[0]:
            allp = [_fields(p, slice(None))] + ghost_parts
            full = np.concatenate([np.arange(n), n + gorder])
            _set_fields(p, allp, full)
        self._buffers = {}

        for k, g in enumerate(self.bond_groups):
            self._set_bonds(g, [_bond_rows(g, slice(None))] + [m["bonds"][k] for m in mig],
                            removed)
        self._build_pairs(p.pos)
        for g in self.bond_groups + self.pair_groups + self.wall_groups:
            g.on_rebuild(self, old_keys)
        p.pos_rebuild[:] = p.pos
        self._needs_rebuild = False

    # ---------------------------------------------------------------- stepping
    def _exchange_halo(self) -> None:
        """Send x, v (w, q) of the owned particles other ranks hold as ghosts."""
        if not self._send and not self._recv:
            return
        with self.comm_timer:
            p, rot = self.particles, self.rotational
            width = 13 if rot else 6
            reqs = []
            recv_bufs = {}
            for r, slots in self._recv.items():
                buf = self._buffers.get(("r", r))
                if buf is None or buf.shape[0] != slots.shape[0]:
                    buf = self._buffers[("r", r)] = np.empty((slots.shape[0], width))
                recv_bufs[r] = buf
                reqs.append(self.comm.Irecv(buf, source=r, tag=7))
            for r, slots in self._send.items():
                buf = self._buffers.get(("s", r))
                if buf is None or buf.shape[0] != slots.shape[0]:
                    buf = self._buffers[("s", r)] = np.empty((slots.shape[0], width))
                pack_ghosts(slots, p.pos, p.vel, p.angvel, p.quat, rot, buf)
                reqs.append(self.comm.Isend(buf, dest=r, tag=7))
            from mpi4py import MPI
            MPI.Request.Waitall(reqs)
            for r, slots in self._recv.items():
                unpack_ghosts(slots, recv_bufs[r], p.pos, p.vel, p.angvel, p.quat, rot)
        if self.particle_type == "RotThermalSphere":
            self._exchange_fields(("angvel_t",))     # the thermal friction law reads it

    def _exchange_fields(self, fields) -> None:
        """Send the given per-particle fields (float64, (n,) or (n, 3)) of the owned particles
        that other ranks hold as ghosts."""
        if not self._send and not self._recv:
            return
        p = self.particles
        cols = [getattr(p, f) for f in fields]
        width = sum(1 if a.ndim == 1 else a.shape[1] for a in cols)
        with self.comm_timer:
            from mpi4py import MPI
            reqs, recv_bufs = [], {}
            for r, slots in self._recv.items():
                buf = recv_bufs[r] = np.empty((slots.shape[0], width))
                reqs.append(self.comm.Irecv(buf, source=r, tag=8))
            for r, slots in self._send.items():
                buf = np.ascontiguousarray(np.column_stack([a[slots] for a in cols]))
                reqs.append(self.comm.Isend(buf, dest=r, tag=8))
                recv_bufs[("s", r)] = buf      # kept alive until Waitall
            MPI.Request.Waitall(reqs)
            for r, slots in self._recv.items():
                buf, c = recv_bufs[r], 0
                for a in cols:
                    w = 1 if a.ndim == 1 else a.shape[1]
                    if a.ndim == 1:
                        a[slots] = buf[:, c]
                    else:
                        a[slots] = buf[:, c:c + w]
                    c += w

    def _heat_step(self) -> None:
        """The heat step on the owned particles (ghost positions are fresh from the halo
        exchange after the integration), then the ghosts' new temperatures and radii."""
        super()._heat_step()
        self._exchange_fields(("temperature", "rad"))

    def _walls_done(self) -> None:
        walls = [g.wall for g in self.wall_groups]
        if not walls:
            return
        unique = list({id(w): w for w in walls}.values())
        total = self.reduce_sum(np.concatenate([w.force for w in unique]))
        for k, w in enumerate(unique):
            w.force[:] = total[3 * k:3 * k + 3]

    def compute_forces(self) -> None:
        super().compute_forces()
        for m in self.meshes.values():     # totals on the meshes (nothing in a step reads them)
            if getattr(m, "triangle_force", None) is not None:
                total = self.reduce_sum(np.concatenate([m.force, m.triangle_force.ravel()]))
                m.force[:] = total[:3]
                m.triangle_force[:] = total[3:].reshape(m.triangle_force.shape)

    def _bonds_broken(self, group, keys) -> None:
        """Count the broken bonds whose first particle this rank owns (summed at a gather)."""
        owned_ids = self.particles.id[:self._n_owned]
        self._broken_first[group.name] += int(np.isin(keys // ID_LIMIT, owned_ids).sum())

    def _any(self, flag: bool) -> bool:
        with self.comm_timer:
            return any_rank(self.comm, flag)

    def _rebuild_due(self) -> bool:
        """Due on every rank as soon as it is due on one (one Allreduce)."""
        return self._any(super()._rebuild_due())

    def _integrate(self) -> None:
        super()._integrate()
        self._exchange_halo()

    # ---------------------------------------------------------------- global state
    def global_simulation(self) -> Simulation | None:
        """The whole state as one serial Simulation, on rank 0 (None on the others):
        particles in id order, pair lists and bonds in key order, wall candidates in id order.
        Collective: every rank must call it."""
        return self._gather()

    def _gather(self):
        p, n = self.particles, self._n_owned
        ids = p.id
        nb = self.neighbours
        broken = self.reduce_sum(np.array([float(self._broken_first[g.name])
                                           for g in self.bond_groups])) \
            if self.bond_groups else np.zeros(0)
        groups = []
        for g in self.pair_groups + self.bond_groups + self.wall_groups:
            if isinstance(g, PairGroup):
                groups.append({"keys": g.keys, "history": g.history, "pi": ids[g.pi],
                               "pj": ids[g.pj]})
            elif isinstance(g, BondGroup):
                groups.append(dict(_bond_rows(g, slice(None)),
                                   **{f: getattr(g, f) for f in BROKEN_FIELDS}))
            else:
                d = {}
                for f, companions in g.slot_fields.items():
                    d[f] = ids[getattr(g, f)]
                    for c in companions:
                        d[c] = getattr(g, c)
                groups.append(d)
        msg = {"p": _fields(p, slice(0, n)), "pairs": (ids[nb.pair_i], ids[nb.pair_j]),
               "groups": groups}
        with self.comm_timer:
            everything = self.comm.gather(msg, root=0)
        if self.rank != 0:
            return None
        g_sim = copy.copy(self)
        g_sim.__class__ = Simulation
        g_sim.comm = None
        parts = [m["p"] for m in everything]
        gp = Particles()
        allids = np.concatenate([q["id"] for q in parts])
        _set_fields(gp, parts, np.argsort(allids, kind="stable"))
        g_sim.particles = gp
        gids = gp.id

        def slots(a):
            return np.searchsorted(gids, a).astype(np.int64)

        a1 = np.concatenate([m["pairs"][0] for m in everything])
        a2 = np.concatenate([m["pairs"][1] for m in everything])
        keys = id_keys(a1, a2)
        _, first = np.unique(keys, return_index=True)
        g_nb = copy.copy(nb)
        g_nb.pair_i, g_nb.pair_j = slots(a1[first]), slots(a2[first])
        g_nb.keys = pair_keys(g_nb.pair_i, g_nb.pair_j, gids)
        g_sim.neighbours = g_nb
        old = self.pair_groups + self.bond_groups + self.wall_groups
        new = {}
        for k, g in enumerate(old):
            c = copy.copy(g)
            rows = [m["groups"][k] for m in everything]
            if isinstance(g, PairGroup):
                keys = np.concatenate([r["keys"] for r in rows])
                _, first = np.unique(keys, return_index=True)
                c.keys = keys[first]
                c.history = np.ascontiguousarray(np.concatenate([r["history"] for r in rows])[
                    first])
                c.pi = slots(np.concatenate([r["pi"] for r in rows])[first])
                c.pj = slots(np.concatenate([r["pj"] for r in rows])[first])
            elif isinstance(g, BondGroup):
                cat = {f: np.concatenate([r[f] for r in rows]) for f in BOND_FIELDS}
                _, first = np.unique(id_keys(cat["id1"], cat["id2"]), return_index=True)
                for f in BOND_FIELDS:
                    setattr(c, f, np.ascontiguousarray(cat[f][first]))
                c.s1, c.s2 = slots(c.id1), slots(c.id2)
                # the broken-bond logs: a bond computed on two ranks broke on both, in the
                # same step; once each, in (step, key) order
                log = {f: np.concatenate([r[f] for r in rows]) for f in BROKEN_FIELDS}
                bkeys = id_keys(log["broken_id1"], log["broken_id2"])
                _, first = np.unique(bkeys, return_index=True)
                first = first[np.lexsort((bkeys[first], log["broken_step"][first]))]
                for f in BROKEN_FIELDS:
                    setattr(c, f, np.ascontiguousarray(log[f][first]))
                c.n_broken = self._broken_offset[g.name] + int(round(
                    broken[self.bond_groups.index(g)]))
            else:
                for f, companions in g.slot_fields.items():
                    pid = np.concatenate([r[f] for r in rows])
                    if companions:   # mesh lists are in (mesh element, particle) order
                        order = np.lexsort((pid, np.concatenate([r[companions[0]]
                                                                 for r in rows])))
                    else:
                        order = np.argsort(pid, kind="stable")
                    setattr(c, f, slots(pid[order]))
                    for comp in companions:
                        setattr(c, comp, np.ascontiguousarray(
                            np.concatenate([r[comp] for r in rows])[order]))
            new[id(g)] = c
        for c in new.values():
            if hasattr(c, "excluders"):
                c.excluders = [new.get(id(e), e) for e in c.excluders]
        g_sim.pair_groups = [new[id(g)] for g in self.pair_groups]
        g_sim.bond_groups = [new[id(g)] for g in self.bond_groups]
        g_sim.wall_groups = [new[id(g)] for g in self.wall_groups]
        for c in g_sim.wall_groups + g_sim.pair_groups:
            if _is_candidate_group(c) and hasattr(c, "on_slots_changed"):
                c.on_slots_changed(g_sim)
        g_sim.decomposition_json = self.decomposition.to_json()
        return g_sim


def make_parallel(sim: Simulation, comm=None, dims=None) -> Simulation:
    """Turn ``sim`` — the same whole state on every rank of ``comm`` (built by the same script,
    or loaded from the same checkpoint) — into this rank's part of a domain decomposition, in
    place (loaders and runnables keep their reference). ``dims``: ESyS's mpiDimList (0 =
    choose). With one rank, or no communicator, ``sim`` is returned unchanged."""
    if comm is None:
        from engine.parallel.comm import world
        comm = world()
    if comm is None or comm.Get_size() == 1:
        return sim
    if isinstance(sim, ParallelSimulation):
        return sim
    for g in sim.pair_groups + sim.bond_groups + sim.wall_groups:
        if _is_candidate_group(g) and not hasattr(g, "slot_fields"):
            raise ValueError(f"interaction group {g.name!r} ({type(g).__name__}) is not "
                             f"supported on more than one rank: its group declares no "
                             f"slot_fields (engine/pairs.py)")
    p = sim.particles
    ref = p.pos_rebuild if sim.started else p.pos
    rmax = float(p.rad.max()) if p.n else 0.0
    halo = halo_width(rmax, sim.neighbours.verlet_dist, _longest_bond(sim, ref))
    dec = None
    saved = getattr(sim, "saved_decomposition_json", None)
    if saved:
        dec = Decomposition.from_json(saved)
        if dec.size != comm.Get_size() or (dims is not None and any(dims) and tuple(
                int(v) for v in dims) != dec.dims):
            dec = None
    if dec is None:
        dec = Decomposition.build(ref, sim.domain, halo, comm.Get_size(), dims)
    sim.__class__ = ParallelSimulation
    sim._init_parallel(comm, dec, halo)
    sim._localize()
    return sim
