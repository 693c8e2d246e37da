"""The Simulation: particles, walls, interaction groups and the time step, in ESyS's order.

One step (``step_once``), as ESyS-Particle 2.3.5 does it:
  0. before the very first step only: a forced neighbour rebuild, then the savers see step 0;
  1. the step counter advances; pre-step runnables run (loaders, servos, Python Runnables);
  2. if any particle moved more than verletDist/2 since the last rebuild: periodic wrap, removal
     of particles that left the domain, new pair list, histories carried over by particle ids,
     wall candidates refreshed;
  3. forces and torques are zeroed, then computed by category — wall groups, body forces, pair
     laws, damping (LinDamping before RotDamping) — and within a category in the ASCII order of
     the groups' names (ESyS keeps each category in a name-keyed map);
  4. integration (integrate.py);
  5. savers, then post-step runnables.
"""
from __future__ import annotations

import numpy as np

from engine.bonds import BondGroup
from engine.domain import Domain
from engine.integrate import integrate_rotation, integrate_translation, zero_rows
from engine.laws.base import Context
from engine.laws.bonded_wall import BondedWallGroup, NRotBondedWallPrms
from engine.laws.brittle_beam import BrittleBeamPrms
from engine.laws.damping import LinDampingPrms, RotDampingPrms
from engine.laws.elastic_wall import ElasticWallGroup, NRotElasticWallPrms
from engine.laws.gravity import GravityPrms
from engine.laws.nrot_bond import NRotBondPrms
from engine.laws.nrot_elastic import NRotElasticPrms
from engine.laws.nrot_friction import NRotFrictionPrms
from engine.laws.rot_elastic import RotElasticPrms
from engine.laws.rot_friction import FrictionPrms, RotFrictionPrms
from engine.neighbours import ID_LIMIT, NeighbourList, remap_rows, wrap_periodic_x
from engine.particles import PARTICLE_TYPES, Particles

PAIR_LAWS = (NRotElasticPrms, NRotFrictionPrms, RotElasticPrms, FrictionPrms, RotFrictionPrms)
ROTATIONAL_ONLY = (RotElasticPrms, FrictionPrms, RotFrictionPrms, RotDampingPrms,
                   BrittleBeamPrms)
BOND_LAWS = (NRotBondPrms, BrittleBeamPrms)
BODY_LAWS = (GravityPrms,)
DAMPING_LAWS = (LinDampingPrms, RotDampingPrms)
WALL_LAWS = (NRotElasticWallPrms, NRotBondedWallPrms)


class PairGroup:
    """A pair law acting on the shared Verlet list, with its per-pair history rows.

    Interaction groups share one protocol: ``name``, ``category`` (the force-order category:
    "wall", "pair" or "bond"), ``on_rebuild(sim, old_keys)`` after every neighbour rebuild and
    ``apply(sim)`` in the force pass. A parameter record with a ``make_group(sim)`` method plugs a
    new kind of group in without touching this file.

    With exclusions (ESyS createExclusion) the group skips the pairs that are bonded in the
    excluding groups; a pair whose bond breaks is admitted at once if it is in the Verlet list.
    """

    category = "pair"

    def __init__(self, prms):
        self.prms = prms
        self.name = prms.name
        self.excluders: list = []
        self.pi = np.zeros(0, np.int64)
        self.pj = np.zeros(0, np.int64)
        self.keys = np.zeros(0, np.int64)
        self.history = np.zeros((0, prms.history_width))

    def _select(self, sim):
        nb = sim.neighbours
        if not self.excluders:
            return nb.pair_i, nb.pair_j, nb.keys
        excluded = np.concatenate([g.keys() for g in self.excluders])
        keep = ~np.isin(nb.keys, excluded)
        return nb.pair_i[keep], nb.pair_j[keep], nb.keys[keep]

    def on_rebuild(self, sim, old_keys) -> None:
        pi, pj, keys = self._select(sim)
        new = np.zeros((keys.shape[0], self.history.shape[1]))
        if self.history.shape[1] and self.keys.shape[0]:
            remap_rows(self.keys, self.history, keys, new)
        self.pi, self.pj, self.keys, self.history = pi, pj, keys, new

    def admit(self, sim, keys: np.ndarray) -> None:
        """Pairs released by broken bonds join the group (those in the Verlet list): appended
        on one process; on several ranks inserted in key order, so that a rank's pair order
        depends only on the set of pairs (what a resume rebuilds)."""
        nb = sim.neighbours
        sel = np.isin(nb.keys, keys) & ~np.isin(nb.keys, self.keys)
        if not sel.any():
            return
        self.pi = np.concatenate([self.pi, nb.pair_i[sel]])
        self.pj = np.concatenate([self.pj, nb.pair_j[sel]])
        self.keys = np.concatenate([self.keys, nb.keys[sel]])
        self.history = np.concatenate(
            [self.history, np.zeros((int(sel.sum()), self.history.shape[1]))])
        if sim.comm is not None:
            order = np.argsort(self.keys, kind="stable")
            self.pi, self.pj, self.keys = self.pi[order], self.pj[order], self.keys[order]
            self.history = np.ascontiguousarray(self.history[order])

    def apply(self, sim) -> None:
        self.prms.apply(sim.particles, self.pi, self.pj, self.history, sim.ctx)


class Simulation:
    """A DEM simulation in one process (ESyS LsmMpi's engine side).

    ``engine.parallel.make_parallel(sim, comm)`` turns one into a rank of an MPI run; the
    attributes below that mention ranks are then overridden (``comm``, ``n_owned``,
    ``reduce_sum``)."""

    #: the MPI communicator of a parallel run; None on one process
    comm = None

    def __init__(self, domain: Domain, grid_spacing: float, verlet_dist: float, dt: float,
                 particle_type: str = "NRotSphere"):
        if particle_type not in PARTICLE_TYPES:
            raise ValueError(f"particleType must be one of {', '.join(PARTICLE_TYPES)}, "
                             f"got {particle_type!r}")
        if not isinstance(dt, (int, float)) or not dt > 0:
            raise ValueError(f"time step size dt must be > 0, got {dt!r}")
        self.domain = domain
        self.particle_type = particle_type
        self.rotational = particle_type == "RotSphere"
        self.dt = float(dt)
        self.particles = Particles()
        if domain.periodic_x and grid_spacing > 0:
            # ESyS makes the periodic length a whole number of cells
            cells = domain.length_x / grid_spacing
            if abs(cells - round(cells)) > 1e-6 and cells >= 1:
                grid_spacing = domain.length_x / np.floor(cells)
        self.neighbours = NeighbourList(grid_spacing, verlet_dist)
        self.walls: dict[str, object] = {}
        self.pair_groups: list[PairGroup] = []
        self.wall_groups: list = []
        self.bond_groups: list = []
        self.meshes: dict[str, object] = {}
        # bonds made by ESyS createConnections / readGeometry: (id1, id2, tag) arrays
        self.connections = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64))
        self.body_groups: list = []
        self.damping_groups: list = []
        self.pre_step: list = []
        self.post_step: list = []
        self.savers: list = []
        self.step = 0
        self.n_removed = 0
        self.removed_mass = 0.0
        self._needs_rebuild = True
        self._started = False
        self._ctx = None
        self._inner_bounds = None

    # ---------------------------------------------------------------- ranks
    @property
    def n_owned(self) -> int:
        """Particles this process owns: slots [0, n_owned) (the rest are other ranks' ghosts)."""
        return self.particles.n

    @property
    def is_root(self) -> bool:
        return True

    def reduce_sum(self, value):
        """Sum of ``value`` over the ranks (identity on one process)."""
        return value

    def owned_first(self, s1: np.ndarray, s2: np.ndarray) -> np.ndarray:
        """Mask of the pairs (slots s1, s2) this process counts: the particle with the smaller
        id is owned here (every pair is counted on exactly one rank)."""
        ids = self.particles.id
        return np.where(ids[s1] < ids[s2], s1, s2) < self.n_owned

    # ---------------------------------------------------------------- building
    @property
    def ctx(self) -> Context:
        c = self._ctx
        if c is None or c.dt != self.dt:
            c = self._ctx = Context(self.dt, self.domain.two_d, self.domain.periodic_x,
                                    self.domain.length_x)
        return c

    @property
    def time(self) -> float:
        return self.step * self.dt

    def set_dt(self, dt: float) -> None:
        if not isinstance(dt, (int, float)) or not dt > 0:
            raise ValueError(f"time step size dt must be > 0, got {dt!r}")
        self.dt = float(dt)

    def add_particles(self, pos, rad, mass=None, ids=None, tags=None, vel=None, angvel=None,
                      inertia=None) -> None:
        """Add particles. mass defaults to r^3 (ESyS's SimpleSphere); inertia to 0.4 m r^2."""
        pos = np.atleast_2d(np.asarray(pos, dtype=np.float64))
        m = pos.shape[0]
        if pos.shape[1] != 3 or not np.all(np.isfinite(pos)):
            raise ValueError("particle positions must be finite (x, y, z) triples")
        rad = np.broadcast_to(np.asarray(rad, dtype=np.float64), (m,))
        if ids is None:
            start = int(self.particles.id.max()) + 1 if self.particles.n else 0
            ids = np.arange(start, start + m)
        ids = np.asarray(ids, dtype=np.int64)
        if np.any((ids < 0) | (ids >= ID_LIMIT)):
            raise ValueError(f"particle id must be in [0, {ID_LIMIT}), got {int(ids.min())}")
        inside = self.domain.contains(pos)
        if not inside.all():
            k = int(np.argmin(inside))
            raise ValueError(f"particle {int(ids[k])} at {pos[k].tolist()} is outside the spatial "
                             f"domain {self.domain.lo} .. {self.domain.hi}")
        if mass is None:
            mass = rad ** 3
        self.particles.append(ids, pos, rad, mass, tag=tags, vel=vel, angvel=angvel,
                              inertia=inertia)
        ids_now = self.particles.id
        if ids_now.shape[0] > 1 and np.any(ids_now[1:] < ids_now[:-1]):
            # slots are kept in id order: summation orders, and so results, then depend only on
            # the particles, not on the order they were created in (checkpoints rely on it)
            self.particles.keep(np.argsort(ids_now, kind="stable"))
        self._needs_rebuild = True

    def add_wall(self, name: str, origin, normal):
        from engine.walls import Wall
        if name in self.walls:
            raise ValueError(f"a wall named {name!r} already exists")
        w = Wall(name, origin, normal)
        self.walls[name] = w
        return w

    def wall(self, name: str):
        try:
            return self.walls[name]
        except KeyError:
            raise ValueError(f"no wall named {name!r} (walls: {', '.join(self.walls) or 'none'})") \
                from None

    def _group_names(self):
        for g in (self.pair_groups + self.wall_groups + self.bond_groups + self.body_groups
                  + self.damping_groups):
            yield g.name

    def group(self, name: str):
        """The interaction group called ``name``."""
        for g in (self.pair_groups + self.wall_groups + self.bond_groups + self.body_groups
                  + self.damping_groups):
            if g.name == name:
                return g
        raise ValueError(f"no interaction group named {name!r} (groups: "
                         f"{', '.join(self._group_names()) or 'none'})")

    def wall_group(self, name: str):
        for g in self.wall_groups:
            if g.name == name:
                return g
        raise ValueError(f"no wall interaction group named {name!r} (wall groups: "
                         f"{', '.join(g.name for g in self.wall_groups) or 'none'})")

    def add_interaction(self, prms):
        """Create an interaction group from a *Prms record; returns the group."""
        if prms.name in set(self._group_names()):
            raise ValueError(f"an interaction group named {prms.name!r} already exists")
        if isinstance(prms, ROTATIONAL_ONLY) and not self.rotational:
            raise ValueError(f"{type(prms).__name__} needs particleType='RotSphere', "
                             f"this simulation has {self.particle_type!r}")
        if isinstance(prms, PAIR_LAWS):
            g = PairGroup(prms)
            g.history = np.zeros((self.neighbours.n_pairs, prms.history_width))
            self.pair_groups.append(g)
        elif isinstance(prms, BOND_LAWS):
            id1, id2, tag = self.connections
            sel = tag == prms.tag
            g = BondGroup(prms, self, id1[sel], id2[sel])
            self.bond_groups.append(g)
        elif isinstance(prms, NRotElasticWallPrms):
            g = ElasticWallGroup(prms, self.wall(prms.wallName))
            g.on_rebuild(self, None)
            self.wall_groups.append(g)
        elif isinstance(prms, NRotBondedWallPrms):
            g = BondedWallGroup(prms, self.wall(prms.wallName), self.particles)
            g.on_rebuild(self, None)
            self.wall_groups.append(g)
        elif hasattr(prms, "make_group"):
            g = prms.make_group(self)
            lists = {"wall": self.wall_groups, "pair": self.pair_groups,
                     "bond": self.bond_groups}
            if g.category not in lists:
                raise ValueError(f"{type(prms).__name__}: unknown group category {g.category!r}")
            lists[g.category].append(g)
            if g.category == "wall":
                g.on_rebuild(self, None)  # as ESyS, wall groups find their candidates at once
        elif isinstance(prms, BODY_LAWS):
            g = prms
            self.body_groups.append(g)
        elif isinstance(prms, DAMPING_LAWS):
            for other in self.damping_groups:
                if type(other) is type(prms):
                    raise ValueError(f"only one {type(prms).__name__} group is allowed (ESyS "
                                     f"would silently ignore {prms.name!r}); "
                                     f"{other.name!r} exists")
            g = prms
            self.damping_groups.append(g)
            self.damping_groups.sort(key=lambda d: 0 if isinstance(d, LinDampingPrms) else 1)
        else:
            raise ValueError(f"unsupported interaction parameters {type(prms).__name__}")
        for groups in (self.pair_groups, self.wall_groups, self.bond_groups, self.body_groups):
            groups.sort(key=lambda grp: grp.name)
        return g

    def add_connections(self, id1, id2, tag) -> int:
        """Record bonds between particle ids (ESyS createConnections / a .geo file's
        connections); bond groups created later with a matching tag use them. Returns the
        number added."""
        id1 = np.atleast_1d(np.asarray(id1, np.int64))
        id2 = np.atleast_1d(np.asarray(id2, np.int64))
        tag = np.broadcast_to(np.asarray(tag, np.int64), id1.shape).copy()
        if id1.shape != id2.shape:
            raise ValueError("connections need as many first as second particle ids")
        known = np.isin(id1, self.particles.id) & np.isin(id2, self.particles.id)
        if not known.all():
            k = int(np.argmin(known))
            raise ValueError(f"connection {int(id1[k])}-{int(id2[k])} refers to a particle id "
                             f"that does not exist")
        if np.any(id1 == id2):
            raise ValueError(f"connection {int(id1[id1 == id2][0])} joins a particle to itself")
        old1, old2, oldt = self.connections
        self.connections = (np.concatenate([old1, id1]), np.concatenate([old2, id2]),
                            np.concatenate([oldt, tag]))
        return int(id1.shape[0])

    def create_exclusion(self, name1: str, name2: str) -> None:
        """ESyS createExclusion(interactionName1, interactionName2): the pair group ``name2``
        skips every pair that is bonded in group ``name1``."""
        g1, g2 = self.group(name1), self.group(name2)
        if not isinstance(g2, PairGroup):
            raise ValueError(f"createExclusion: {name2!r} must be an unbonded pair group "
                             f"(got {type(g2).__name__})")
        if not hasattr(g1, "keys"):
            raise ValueError(f"createExclusion: {name1!r} must be a bonded or pair group")
        g2.excluders.append(g1)
        if self._started:
            g2.on_rebuild(self, None)

    def set_motion(self, tag: int, translate: bool | None = None,
                   rotate: bool | None = None) -> int:
        """ESyS setParticleNonDynamic / NonTranslational / NonRotational: freeze the particles
        whose tag equals ``tag`` exactly. Returns how many matched."""
        sel = self.particles.tag == tag
        if translate is not None:
            self.particles.dynamic[sel] = translate
        if rotate is not None:
            self.particles.rotates[sel] = rotate
        return int(sel.sum())

    def set_density(self, tag: int, mask: int, density: float) -> int:
        return self.particles.set_density(tag, mask, density, self.domain.two_d)

    # ---------------------------------------------------------------- walls
    def move_wall_by(self, name: str, d) -> None:
        w = self.walls.get(name) or self.wall(name)
        dx, dy, dz = (float(c) for c in d)
        o = w.origin
        o[0] += dx
        o[1] += dy
        o[2] += dz
        v = w.velocity
        v[0], v[1], v[2] = dx / self.dt, dy / self.dt, dz / self.dt

    def apply_force_to_wall(self, group_name: str, force) -> None:
        """ESyS applyForceToWall: servo the group's wall so the particles push back ``force``."""
        g = self.wall_group(group_name)
        if self._needs_rebuild:
            self._rebuild()
        before = g.wall.origin.copy()
        g.servo(self.particles, np.asarray(force, np.float64).reshape(3), self.ctx)
        g.wall.velocity = (g.wall.origin - before) / self.dt

    # ---------------------------------------------------------------- stepping
    def _rebuild(self) -> None:
        p = self.particles
        d = self.domain
        if d.periodic_x:
            wrap_periodic_x(p.pos, p.pos0, p.circ_shift, d.lo[0], d.length_x)
        old_keys = self.neighbours.keys
        inside = d.kept(p.pos, self.neighbours.grid_spacing)
        if not inside.all():
            self.n_removed += int((~inside).sum())
            self.removed_mass += float(p.mass[~inside].sum())
            p.keep(inside)
        self.neighbours.build(p.pos, p.rad, p.id, d)
        for g in self.bond_groups + self.pair_groups + self.wall_groups:
            g.on_rebuild(self, old_keys)
        p.pos_rebuild[:] = p.pos
        self._needs_rebuild = False

    def _update_bonds(self) -> None:
        """ESyS updateInteractions: remove the bonds that broke in the last step and let their
        pairs into the unbonded groups that excluded them."""
        for g in self.bond_groups:
            keys = g.update(self)
            if keys.shape[0]:
                for pg in self.pair_groups:
                    if isinstance(pg, PairGroup) and g in pg.excluders:
                        pg.admit(self, keys)

    def compute_forces(self) -> None:
        p = self.particles
        ctx = self.ctx
        zero_rows(p.force)
        if self.rotational:
            zero_rows(p.torque)
        for g in self.wall_groups:
            g.wall.force[:] = 0.0
        for g in self.wall_groups:
            g.apply(self)
        self._walls_done()
        for g in self.body_groups:
            g.apply(p, ctx)
        for g in self.pair_groups:
            g.apply(self)
        for g in self.bond_groups:
            g.apply(self)
        for g in self.damping_groups:
            g.apply(p, ctx)

    def _walls_done(self) -> None:
        """After the wall groups' forces (on several ranks: the wall forces are summed)."""

    @property
    def started(self) -> bool:
        return self._started

    def start(self) -> None:
        """What ESyS does on the first call of runOneStep: a forced rebuild, then step-0 saves."""
        if self._started:
            return
        self._rebuild()
        self._started = True
        for s in self.savers:
            s.on_step(self)

    def inner_bounds(self):
        """(lo, hi, which axes to test) of the grid-aligned domain; cached."""
        if self._inner_bounds is None:
            lo, hi = self.domain.grid_bounds(self.neighbours.grid_spacing)
            check = np.array([not self.domain.periodic_x, True, not self.domain.two_d])
            self._inner_bounds = (lo, hi, check)
        return self._inner_bounds

    def inner_mask(self) -> np.ndarray:
        """Particles inside the grid-aligned domain: those ESyS reports and snapshots."""
        return self.domain.inner(self.particles.pos, self.neighbours.grid_spacing)

    def step_once(self) -> None:
        if not self._started:
            self.start()
        self.step += 1
        for r in self.pre_step:
            r.run()
        if self._rebuild_due():
            self._rebuild()
        self._update_bonds()
        self.compute_forces()
        self._integrate()
        for s in self.savers:
            s.on_step(self)
        for r in self.post_step:
            r.run()

    def _rebuild_due(self) -> bool:
        """A neighbour rebuild is due: forced, or a particle moved more than verletDist / 2."""
        p, n = self.particles, self.n_owned
        return self._needs_rebuild or self.neighbours.needs_rebuild(p.pos[:n],
                                                                    p.pos_rebuild[:n])

    def _integrate(self) -> None:
        """Integration of the particles this process owns (integrate.py)."""
        p, n = self.particles, self.n_owned
        if self.rotational:
            integrate_rotation(p.quat[:n], p.angvel[:n], p.torque[:n], p.inv_inertia[:n],
                               p.rotates[:n], self.dt, self.domain.two_d)
        integrate_translation(p.pos[:n], p.vel[:n], p.force[:n], p.inv_mass[:n], p.dynamic[:n],
                              self.dt, self.domain.two_d)

    def run(self, n_steps: int) -> None:
        for _ in range(int(n_steps)):
            self.step_once()
