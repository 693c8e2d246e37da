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
  4. integration (integrate.py; RotThermalSphere: engine/thermal.py, and its heat step when
     ``heat_step`` is set);
  5. savers, then post-step runnables.
"""
from __future__ import annotations

import numpy as np

from engine.bonds import BondGroup
from engine.domain import Domain
from engine.integrate import integrate_rotation, integrate_translation, zero_rows
from engine.laws import CATEGORIES, Context, law_of
from engine.neighbours import ID_LIMIT, NeighbourList, wrap_periodic_x
from engine.pairs import PairGroup, prms_of
from engine.particles import PARTICLE_TYPES, Particles
from engine.thermal import heat_step, integrate_vi


def _itself(prms, sim):
    """Body and damping laws are their own interaction group."""
    return prms


#: how a law's group is built when its registration does not say (engine/laws/registry.py)
DEFAULT_GROUPS = {"pair": PairGroup, "bond": BondGroup, "body": _itself, "damping": _itself}


class Simulation:
    """A DEM simulation in one process (ESyS LsmMpi's engine side).

    ``engine.parallel.make_parallel(sim, comm)`` turns one into a rank of an MPI run; the
    attributes below that mention ranks are then overridden (``comm``, ``n_owned``,
    ``reduce_sum``)."""

    #: the MPI communicator of a parallel run; None on one process
    comm = None
    #: pair lists are kept in key order (on MPI ranks, so that a rank's order depends only on
    #: the set of pairs); on one process admitted pairs are appended
    pairs_in_key_order = False

    def __init__(self, domain: Domain, grid_spacing: float, verlet_dist: float, dt: float,
                 particle_type: str = "NRotSphere"):
        if particle_type not in PARTICLE_TYPES:
            raise ValueError(f"particleType must be one of {', '.join(PARTICLE_TYPES)}, "
                             f"got {particle_type!r}")
        if not isinstance(dt, (int, float)) or not dt > 0:
            raise ValueError(f"time step size dt must be > 0, got {dt!r}")
        self.domain = domain
        self.particle_type = particle_type
        self.rotational = particle_type in ("RotSphere", "RotThermalSphere")
        #: RotThermalSphere: run the heat step of ESyS's source after each integration
        #: (engine/thermal.py; ESyS 2.3.5's binary never runs it, so False follows it)
        self.heat_step = False
        self.dt = float(dt)
        self.particles = Particles()
        if domain.periodic_x and grid_spacing > 0:
            # ESyS makes the periodic length a whole number of cells
            cells = domain.length_x / grid_spacing
            if abs(cells - round(cells)) > 1e-6 and cells >= 1:
                grid_spacing = domain.length_x / np.floor(cells)
        self.neighbours = NeighbourList(grid_spacing, verlet_dist)
        self.walls: dict[str, object] = {}
        #: ESyS createSphereBody: engine.walls.SphereBody by name
        self.sphere_bodies: dict[str, object] = {}
        self.pair_groups: list[PairGroup] = []
        self.wall_groups: list = []
        self.bond_groups: list = []
        self.meshes: dict[str, object] = {}
        #: 2D line meshes (ESyS readMesh2D; engine/laws/linmesh.py, bonded_linmesh.py)
        self.meshes2d: dict[str, object] = {}
        # bonds made by ESyS createConnections / readGeometry: (id1, id2, tag) arrays
        self.connections = (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64))
        self.body_groups: list = []
        self.damping_groups: list = []
        self.pre_step: list = []
        self.post_step: list = []
        self.savers: list = []
        #: (step, positions, {id(wall or sphere body): origin or centre}) of the last force
        #: pass, kept only while a saver needs ESyS's particle stress (engine/stress.py)
        self.force_pass = None
        self.record_force_pass = False
        self.step = 0
        self.n_removed = 0
        self.removed_mass = 0.0
        self._needs_rebuild = True
        self._started = False
        self._ctx = None
        self._inner_bounds = None
        # ESyS getInitMinMaxPt: the extent (r included) of every particle ever added, along
        # the non-periodic axes (z too unless 2D); NaN until a particle is added
        self.init_min_pt = np.full(3, np.nan)
        self.init_max_pt = np.full(3, np.nan)
        #: optional per-step phase timer (ESyS setTimingFileName): ``begin()``, ``mark(phase)``
        #: after each phase of ``step_once``, ``end(sim)``; None (the default) times nothing
        self.timer = None

    # ---------------------------------------------------------------- ranks
    @property
    def n_owned(self) -> int:
        """Particles this process owns: slots [0, n_owned) (the rest are other ranks' ghosts)."""
        return self.particles.n

    @property
    def is_root(self) -> bool:
        return True

    @property
    def n_ranks(self) -> int:
        """MPI ranks this simulation is split over (1: one process)."""
        return 1

    def reduce_sum(self, value):
        """Sum of ``value`` over the ranks (identity on one process)."""
        return value

    def counted_here(self, s1: np.ndarray, s2: np.ndarray):
        """Index of the pairs (slots s1, s2) this process counts in totals, so that every pair
        is counted once over the ranks: all of them on one process."""
        return slice(None)

    def global_simulation(self):
        """The whole state as one serial Simulation (on rank 0; None on the other ranks):
        this simulation itself on one process. Collective on ranks."""
        return self

    def gather_particles(self, fields) -> tuple[dict, np.ndarray]:
        """``{field: array}`` of the whole simulation in id order and the mask of the
        particles inside the domain, on every rank (collective on ranks)."""
        p = self.particles
        return {f: getattr(p, f) for f in fields}, self.inner_mask()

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
        """A new time step size (ESyS setTimeStepSize); groups with ``on_dt_changed(dt)``
        hear of it (ESyS's VWFriction and thermal friction keep the one set after they
        were made)."""
        if not isinstance(dt, (int, float)) or not dt > 0:
            raise ValueError(f"time step size dt must be > 0, got {dt!r}")
        self.dt = float(dt)
        for g in self.all_groups():
            hook = getattr(g, "on_dt_changed", None)
            if hook is not None:
                hook(self.dt)

    def add_particles(self, pos, rad, mass=None, ids=None, tags=None, vel=None, angvel=None,
                      inertia=None, quat=None, pos0=None, thermal=None) -> None:
        """Add particles. mass defaults to r^3 (ESyS's SimpleSphere); inertia to 0.4 m r^2
        (0.5 m r^2 for RotThermalSphere); quat to the identity; pos0 (initial positions) to pos;
        ``thermal``: {field: values} of the thermal fields (Particles.append). Added once the
        run has started, they take part after the next neighbour rebuild (``refresh()`` makes
        it now)."""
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
        if inertia is None and self.particle_type == "RotThermalSphere":
            inertia = 0.5 * np.asarray(mass, np.float64) * rad * rad
        self.particles.append(ids, pos, rad, mass, tag=tags, vel=vel, angvel=angvel,
                              inertia=inertia, quat=quat, pos0=pos0, thermal=thermal)
        self._grow_init_extent(pos, rad)
        ids_now = self.particles.id
        if ids_now.shape[0] > 1 and np.any(ids_now[1:] < ids_now[:-1]):
            # slots are kept in id order: summation orders, and so results, then depend only on
            # the particles, not on the order they were created in (checkpoints rely on it)
            self.particles.keep(np.argsort(ids_now, kind="stable"))
        self._needs_rebuild = True

    def extent_axes(self) -> list[int]:
        """The axes along which ESyS measures particle extents (getInitMinMaxPt /
        getCurMinMaxPt): not the periodic x, not z in 2D."""
        return [k for k in range(3) if not ((k == 0 and self.domain.periodic_x)
                                            or (k == 2 and self.domain.two_d))]

    def _grow_init_extent(self, pos, rad) -> None:
        if pos.shape[0] == 0:
            return
        for k in self.extent_axes():
            lo = float((pos[:, k] - rad).min())
            hi = float((pos[:, k] + rad).max())
            if not lo >= self.init_min_pt[k]:     # NaN (nothing yet) or smaller
                self.init_min_pt[k] = lo
            if not hi <= self.init_max_pt[k]:
                self.init_max_pt[k] = hi

    def refresh(self) -> None:
        """Once the run has started, make a due neighbour rebuild now (ESyS does one at once
        when particles are added during a run; collective on MPI ranks)."""
        if self._started and self._needs_rebuild:
            self._rebuild()

    def remove_group(self, name: str):
        """Remove the interaction group ``name`` (ESyS removeInteractionGroup); pair groups
        that it excluded from stop excluding it. Returns the removed group."""
        g = self.group(name)
        self.groups_of(getattr(g, "category", law_of(prms_of(g)).category)).remove(g)
        for other in self.all_groups():
            ex = getattr(other, "excluders", None)
            if ex and any(e is g for e in ex):
                other.excluders = [e for e in ex if e is not g]
                if self._started and isinstance(other, PairGroup):
                    other.on_rebuild(self, None)
        return g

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

    def add_sphere_body(self, name: str, centre, radius: float):
        """ESyS createSphereBody(name, posn, radius); returns the SphereBody."""
        from engine.walls import SphereBody
        if name in self.sphere_bodies:
            raise ValueError(f"a sphere body named {name!r} already exists")
        b = SphereBody(name, centre, radius)
        self.sphere_bodies[name] = b
        return b

    def sphere_body(self, name: str):
        try:
            return self.sphere_bodies[name]
        except KeyError:
            raise ValueError(f"no sphere body named {name!r} (sphere bodies: "
                             f"{', '.join(self.sphere_bodies) or 'none'})") from None

    def groups_of(self, category: str) -> list:
        """The groups of one force-pass category ("wall", "body", "pair", "bond", "damping"),
        in the order they act."""
        return getattr(self, f"{category}_groups")

    def all_groups(self) -> list:
        """Every interaction group, in force-pass order."""
        return [g for c in CATEGORIES for g in self.groups_of(c)]

    def _group_names(self):
        return [g.name for g in self.all_groups()]

    def group(self, name: str):
        """The interaction group called ``name``."""
        for g in self.all_groups():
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
        """Create an interaction group from a *Prms record (any law registered in
        engine/laws/registry.py); returns the group."""
        rec = law_of(prms)
        if prms.name in set(self._group_names()):
            raise ValueError(f"an interaction group named {prms.name!r} already exists")
        if rec.particle_type is not None and rec.particle_type != self.particle_type:
            raise ValueError(f"{rec.name} needs particleType={rec.particle_type!r}, "
                             f"this simulation has {self.particle_type!r}")
        if rec.rotational_only and not self.rotational:
            raise ValueError(f"{rec.name} needs particleType='RotSphere' (or "
                             f"'RotThermalSphere'), "
                             f"this simulation has {self.particle_type!r}")
        groups = self.groups_of(rec.category)
        if rec.single:
            for other in groups:
                if type(prms_of(other)) is type(prms):
                    raise ValueError(f"only one {rec.name} group is allowed (ESyS would "
                                     f"silently ignore {prms.name!r}); {other.name!r} exists")
        g = (rec.group or DEFAULT_GROUPS[rec.category])(prms, self)
        if getattr(g, "category", rec.category) != rec.category:
            raise ValueError(f"{rec.name}: its group says category {g.category!r}, its "
                             f"registration {rec.category!r}")
        groups.append(g)
        if rec.category == "wall":
            g.on_rebuild(self, None)  # as ESyS, wall groups find their candidates at once
        groups.sort(key=lambda grp: (law_of(prms_of(grp)).order, grp.name))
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
        if not hasattr(g1, "pair_keys"):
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
        if not hasattr(g, "servo"):
            raise ValueError(f"applyForceToWall: {prms_of(g).__class__.__name__} group "
                             f"{group_name!r} cannot be servoed")
        if self._needs_rebuild:
            self._rebuild()
        before = g.wall.origin.copy()
        g.servo(self, np.asarray(force, np.float64).reshape(3))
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
                self._bonds_broken(g, keys)
                for pg in self.pair_groups:
                    if isinstance(pg, PairGroup) and g in pg.excluders:
                        pg.admit(self, keys)

    def _bonds_broken(self, group, keys) -> None:
        """Hook after ``group`` lost the bonds of ``keys`` (ranks count them)."""

    def compute_forces(self) -> None:
        p = self.particles
        ctx = self.ctx
        if self.record_force_pass:
            self.force_pass = (self.step, p.pos.copy(),
                               {**{id(w): w.origin.copy() for w in self.walls.values()},
                                **{id(b): b.centre.copy() for b in self.sphere_bodies.values()}})
        zero_rows(p.force)
        if self.rotational:
            zero_rows(p.torque)
        for w in self.walls.values():     # every wall, also one whose group was removed
            w.force[:] = 0.0
        for b in self.sphere_bodies.values():
            b.force[:] = 0.0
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
        self.sync_saver_fields()
        self._rebuild()
        self._started = True
        for s in self.savers:
            s.on_step(self)

    def sync_saver_fields(self) -> None:
        """Groups that a saver reads interaction fields of keep them from now on
        (PairGroup.enable_fields; without such a saver a group's history holds only what its
        law needs, so the step does not pay for the fields); a particle stress saver (sigma_*,
        engine/stress.py) needs every pair group's and the force pass's positions
        (``record_force_pass``). Cheap when nothing changed; called before every step's
        neighbour rebuild and force pass."""
        from engine.stress import needs_stress
        key = (len(self.savers), len(self.pair_groups), self.record_force_pass)
        if key == getattr(self, "_saver_key", None):
            return
        if any(map(needs_stress, self.savers)):
            self.record_force_pass = True
        wanted = list(self.pair_groups) if self.record_force_pass else []
        for s in self.savers:
            spec = getattr(s, "spec", None) or {}
            if str(spec.get("kind", "")).startswith("interaction_") and "group" in spec:
                wanted.append(self.group(spec["group"]))
        for g in wanted:
            if hasattr(g, "enable_fields"):
                g.enable_fields(self)
        self._saver_key = (len(self.savers), len(self.pair_groups), self.record_force_pass)

    def inner_bounds(self):
        """(lo, hi, which axes to test) of the grid-aligned domain; cached."""
        if self._inner_bounds is None:
            lo, hi = self.domain.grid_bounds(self.neighbours.grid_spacing)
            check = np.array([not self.domain.periodic_x, True, not self.domain.two_d])
            self._inner_bounds = (lo, hi, check)
        return self._inner_bounds

    def inner_mask(self) -> np.ndarray:
        """Particles ESyS reports and snapshots: those its neighbour table holds in an inner
        cell, i.e. whose position at the last neighbour rebuild (or at their creation since)
        is inside the grid-aligned domain. (Measured: a particle that has just crossed the
        domain's edge is still reported until the next rebuild removes it;
        tests/data/esys_api/cases/group_mid_run.)"""
        return self.domain.inner(self.particles.pos_rebuild, self.neighbours.grid_spacing)

    def step_once(self) -> None:
        if not self._started:
            self.start()
        self.sync_saver_fields()
        t = self.timer
        if t is not None:
            t.begin()
        self.step += 1
        for r in self.pre_step:
            r.run()
        if t is not None:
            t.mark("LoadingMechanism")
        if self._rebuild_due():
            self._rebuild()
        if t is not None:
            t.mark("NeighbourSearch")
        self._update_bonds()
        if t is not None:
            t.mark("UpdateInteractions")
        self.compute_forces()
        if t is not None:
            t.mark("ForceCalculation")
        self._integrate()
        if self.heat_step and self.particle_type == "RotThermalSphere":
            self._heat_step()
        if t is not None:
            t.mark("Integration")
        for s in self.savers:
            s.on_step(self)
        if t is not None:
            t.mark("SavingData")
        for r in self.post_step:
            r.run()
        if t is not None:
            t.mark("PostStepRunnables")
            t.end(self)

    def _rebuild_due(self) -> bool:
        """A neighbour rebuild is due: forced, or a particle moved more than verletDist / 2."""
        p, n = self.particles, self.n_owned
        return self._needs_rebuild or self.neighbours.needs_rebuild(p.pos[:n],
                                                                    p.pos_rebuild[:n])

    def _heat_step(self) -> None:
        """The heat step of ESyS's source (engine/thermal.py)."""
        heat_step(self)

    def _integrate(self) -> None:
        """Integration of the particles this process owns (integrate.py; engine/thermal.py
        for RotThermalSphere)."""
        p, n = self.particles, self.n_owned
        if self.particle_type == "RotThermalSphere":
            integrate_vi(p.pos[:n], p.vel[:n], p.force[:n], p.inv_mass[:n], p.quat[:n],
                         p.angvel[:n], p.angvel_t[:n], p.torque[:n], p.inv_inertia[:n],
                         p.rotates[:n], self.dt, self.domain.two_d)
            return
        if self.rotational:
            integrate_rotation(p.quat[:n], p.angvel[:n], p.torque[:n], p.inv_inertia[:n],
                               p.rotates[:n], self.dt, self.domain.two_d)
        integrate_translation(p.pos[:n], p.vel[:n], p.force[:n], p.inv_mass[:n], p.dynamic[:n],
                              self.dt, self.domain.two_d)

    def run(self, n_steps: int) -> None:
        for _ in range(int(n_steps)):
            self.step_once()
