"""Savers: quantities recorded during a run, on ESyS's schedule (beginTimeStep, endTimeStep,
timeStepIncr). A saver pairs a quantity (a function of the simulation returning a float or a
1-D array) with a sink that stores it (ESyS ASCII files in engine.compat, HDF5 series later).

A quantity is named by a spec dict; ``make_quantity(spec)`` gives the function sim -> value and
``quantity_width(sim, spec)`` the number of floats it returns (at that moment: a per-particle
field changes width when particles leave the domain). On several MPI ranks every rank must
evaluate a quantity (they are collective); the values are the same on every rank. Kinds:

  {"kind": "particle_scalar", "field": f, "reduce": "sum" | "max" | "none",
   "tag": t, "mask": m}
        a particle scalar field of engine/fields.py (id, tag, radius, v_abs, e_kin,
        e_kin_linear, e_kin_rot) over the particles inside the domain [whose tag matches:
        (tag & m) == (t & m); "mask" defaults to -1, all bits]. "reduce" (default "sum"):
        "sum" a float, "max" the largest value, "none" one float per particle in id order.
        (Untagged sums of e_kin, e_kin_linear, e_kin_rot are ``kinetic_energy``: e_kin_rot of
        NRotSphere particles is 0 there, while tagged ones follow ESyS's per-type tables.)
  {"kind": "particle_vector", "field": f, "reduce": ..., "tag": t, "mask": m}
        a particle vector field (displacement, position, force, velocity, ang_velocity):
        "sum" 3 floats, "max" the vector of largest norm, "none" 3 floats per particle
        (x, y, z of each particle in id order).
  {"kind": "triangle_scalar" | "triangle_vector", "mesh": name, "field": f}
        per triangle of a mesh in triangle-id order: "pressure" (1 float each), "force"
        (3 floats each); see engine/fields.py for ESyS's pressure formula.
  {"kind": "interaction_scalar", "group": name, "field": f, "tag": [t, m]}
        the sum (ESyS SUM) of a scalar field of the group's law over its interactions, each
        once over the ranks [with "tag": those with a particle whose tag & m == t & m, as
        ESyS's hasTag]. The fields are those the law declares (engine/laws/fields.py,
        ``@law(..., fields=...)``) with ESyS's names (count, potential_energy, strain,
        breaking_criterion, sticking, slipping, force_deficit, dissipated_energy,
        e_pot_normal, ...); a law without declared fields has "count" (as its registry
        ``count`` says) and, for bond laws, "potential_energy".
  {"kind": "interaction_checked", "group", "field", "tag"}
        the sum of a checked scalar field (ESyS CheckedInteractionScalarFieldSaverPrms) over
        the interactions where it is valid (f_fric, f_normal, v_slip, ...)
  {"kind": "interaction_vector", "group", "field"}
        the sum of a vector field (force, normal_force, ...): 3 floats
  {"kind": "interaction_raw", "group", "field", "value": "scalar" | "checked" | "vector",
   "tag"}
        one record per interaction (quantity_width None): a dict of arrays id1, id2 (ESyS's
        first and second particle), pos1, rad1, pos2, rad2, ipos (the interaction's position,
        ESyS getPos), value ((n,) or (n, 3)); every rank's interactions in rank order, on
        every rank
  {"kind": "wall_vector", "walls": [names], "field": "Position" | "Force"}
        the origin or the force on the particles, 3 floats per wall
  {"kind": "discharge", "y": level}
        (number, mass) of particles below y = level plus those removed from the domain

Scalar sums (ESyS SUM of e_kin):
  e_kin (= e_kin_linear + e_kin_rot), e_kin_linear = sum 1/2 m v^2,
  e_kin_rot = sum 1/2 I w^2 (RotSphere)
"""
from __future__ import annotations

import types
from dataclasses import dataclass

import numpy as np
from numba import njit

from engine import fields
from engine.laws import law_of
from engine.laws.fields import InteractionView, count_one
from engine.neighbours import min_image_rows
from engine.pairs import prms_of


@dataclass(frozen=True)
class Schedule:
    """Steps t with begin <= t <= end and (t - begin) % incr == 0."""

    begin: int
    end: int
    incr: int

    def __post_init__(self):
        for name in ("begin", "end", "incr"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
                raise ValueError(f"saver {name}TimeStep must be an integer >= 0, got {v!r}")
        if self.incr < 1:
            raise ValueError("saver timeStepIncr must be >= 1, got 0")
        if self.end < self.begin:
            raise ValueError(f"saver endTimeStep ({self.end}) must be >= beginTimeStep "
                             f"({self.begin})")

    def due(self, t: int) -> bool:
        return self.begin <= t <= self.end and (t - self.begin) % self.incr == 0


@njit(cache=True, error_model="numpy")
def _kinetic(pos, vel, mass, angvel, inertia, lo, hi, check, rotational):
    lin = 0.0
    rot = 0.0
    for p in range(pos.shape[0]):
        inside = True
        for k in range(3):
            if check[k] and (pos[p, k] < lo[k] or pos[p, k] >= hi[k]):
                inside = False
        if not inside:
            continue
        lin += mass[p] * (vel[p, 0] * vel[p, 0] + vel[p, 1] * vel[p, 1] + vel[p, 2] * vel[p, 2])
        if rotational:
            rot += inertia[p] * (angvel[p, 0] * angvel[p, 0] + angvel[p, 1] * angvel[p, 1]
                                 + angvel[p, 2] * angvel[p, 2])
    return 0.5 * lin, 0.5 * rot


def kinetic_energy(sim, part: str = "total") -> float:
    """Kinetic energy of the particles inside the domain (those ESyS counts)."""
    p, n = sim.particles, sim.n_owned
    lo, hi, check = sim.inner_bounds()
    lin, rot = _kinetic(p.pos[:n], p.vel[:n], p.mass[:n], p.angvel[:n], p.inertia[:n], lo, hi,
                        check, sim.rotational and part != "linear")
    lin, rot = sim.reduce_sum(np.array([lin, rot]))
    if part == "linear":
        return lin
    if part == "rot":
        return rot
    return lin + rot


PARTICLE_SCALARS = {
    # a RotThermalSphere's e_kin is its own (engine/fields.py)
    "e_kin": lambda sim: (fields.particle_sum(sim, "e_kin") if sim.particle_type == fields.THERMAL
                          else kinetic_energy(sim, "total")),
    "e_kin_linear": lambda sim: kinetic_energy(sim, "linear"),
    "e_kin_rot": lambda sim: kinetic_energy(sim, "rot"),
}


def _count(sim, s1, s2, where=None) -> float:
    """How many of the pairs (slots s1, s2) there are [where ``where``], each counted once over
    the ranks."""
    mine = sim.counted_here(s1, s2)
    n = s1[mine].shape[0] if where is None else int(where[mine].sum())
    return float(sim.reduce_sum(n))


def interaction_count(sim, group) -> float:
    """ESyS "count", as the group's law declares it (engine/laws/registry.py): bonds left in a
    bond group, the interactions of an elastic group (its Verlet pairs), the touching pairs of
    a frictional one."""
    what = law_of(prms_of(group)).count
    if what == "bonds":
        return _count(sim, group.s1, group.s2)
    if what == "interactions":
        return _count(sim, group.pi, group.pj)
    if what == "touching":
        p = sim.particles
        d = min_image_rows(p.pos[group.pi] - p.pos[group.pj], sim.domain)
        rs = p.rad[group.pi] + p.rad[group.pj]
        return _count(sim, group.pi, group.pj, (d ** 2).sum(axis=1) < rs * rs)
    raise ValueError(f"interaction group {group.name!r} has no field 'count'")


def interaction_potential_energy(sim, group) -> float:
    """ESyS "potential_energy" of a bonded group: the law's, over the bonds counted here."""
    if group.category != "bond":
        raise ValueError(f"interaction group {group.name!r}: field 'potential_energy' is only "
                         f"available for bonded groups")
    mine = sim.counted_here(group.s1, group.s2)
    counted = types.SimpleNamespace(n=group.s1[mine].shape[0], const=group.const[mine],
                                    state=group.state[mine])
    return float(sim.reduce_sum(group.prms.potential_energy(counted)))


INTERACTION_SCALARS = {
    "count": interaction_count,
    "potential_energy": interaction_potential_energy,
}


INTERACTION_KINDS = {"interaction_scalar": "scalar", "interaction_checked": "checked",
                     "interaction_vector": "vector"}


def law_fields(group):
    """The Fields the law of ``group`` declares (engine/laws/fields.py), or None."""
    return law_of(prms_of(group)).fields


def field_names(group, kind: str) -> list[str]:
    """The names of the fields of ``kind`` ("scalar", "checked", "vector") of a group."""
    fields = law_fields(group)
    if fields is not None:
        return list(fields.table(kind))
    if kind != "scalar" or law_of(prms_of(group)).count is None:
        return []
    return ["count", "potential_energy"] if group.category == "bond" else ["count"]


def interaction_field_table() -> dict[str, dict[str, list[str]]]:
    """{ESyS law name: {"scalar" / "checked" / "vector": field names}} of every registered law
    that has interaction fields (for catalogues and one-line errors of the jobs layer)."""
    from engine.laws import LAWS
    out = {}
    for name, rec in LAWS.items():
        if rec.fields is not None:
            out[name] = {k: list(rec.fields.table(k)) for k in ("scalar", "checked", "vector")}
        elif rec.count is not None:
            out[name] = {"scalar": ["count"] + (["potential_energy"]
                                                if rec.category == "bond" else []),
                         "checked": [], "vector": []}
    return out


def check_field(group, kind: str, field: str) -> None:
    """ValueError (one line) unless ``group`` has the field."""
    if field not in field_names(group, kind):
        names = field_names(group, kind)
        what = {"scalar": "scalar", "checked": "checked scalar", "vector": "vector"}[kind]
        why = ""
        if not any(field_names(group, k) for k in ("scalar", "checked", "vector")):
            # measured: ESyS 2.3.5's createFieldSaver raises "No interaction named '<name>' has
            # been created in this model" for wall, mesh, damping and body-force groups
            why = (" (ESyS 2.3.5 has interaction field savers only for particle-pair and bond "
                   "groups; walls: WallVectorFieldSaverPrms, meshes: TriangleVectorFieldSaverPrms)")
        raise ValueError(f"interaction group {group.name!r} ({type(prms_of(group)).__name__}) "
                         f"has no {what} field {field!r}; its {what} fields: "
                         f"{', '.join(names) or 'none'}{why}")


def _view(sim, group, tag=None) -> InteractionView:
    """The interactions of ``group`` counted on this rank (all of them on one process),
    optionally only those with a particle whose tag fits (ESyS hasTag)."""
    s1, s2 = (group.s1, group.s2) if group.category == "bond" else (group.pi, group.pj)
    rows = np.arange(s1.shape[0])[sim.counted_here(s1, s2)]
    if (group.category == "pair" and sim.step == 0
            and not getattr(group, "esys_listed_before_start", False)):
        # ESyS saves step 0 before its first neighbour search: an unbonded group has no
        # interactions yet unless createExclusion updated it (measured, tests/data/
        # esys_isavers/friction2d, rot3d)
        rows = rows[:0]
    if tag is not None:
        t, m = int(tag[0]), int(tag[1])
        tags = sim.particles.tag
        rows = rows[((tags[s1[rows]] & m) == (t & m)) | ((tags[s2[rows]] & m) == (t & m))]
    return InteractionView(sim, group, rows)


def interaction_values(sim, group, kind: str, field: str, tag=None):
    """(view, values) of a declared field over the interactions counted here: values (n,),
    (n, 3), or for "checked" the values where valid (and the view cut to those)."""
    check_field(group, kind, field)
    if not getattr(group, "fields_on", True):
        raise ValueError(f"interaction group {group.name!r}: its per-interaction fields are kept "
                         f"only while a saver asks for them (Simulation.sync_saver_fields); "
                         f"add the saver to sim.savers before the steps it reads")
    v = _view(sim, group, tag)
    fn = law_fields(group).table(kind)[field]
    if kind != "checked":
        return v, np.asarray(fn(v), float)
    valid, values = fn(v)
    valid = np.asarray(valid, np.bool_)
    return InteractionView(sim, group, v.rows[valid]), np.asarray(values, float)[valid]


def _sequential_sum(values: np.ndarray):
    """The sum in order, one addition after another, from 0 (as ESyS sums a field: so a sum of
    negative zeros is +0)."""
    if values.shape[0] == 0:
        return np.zeros(values.shape[1:]) if values.ndim > 1 else 0.0
    return 0.0 + np.cumsum(values, axis=0)[-1]


def interaction_sum(sim, group, kind: str, field: str, tag=None):
    """ESyS's SUM of an interaction field: float (scalar, checked) or (3,) (vector)."""
    fields_ = law_fields(group)
    if fields_ is None and kind == "scalar":
        check_field(group, kind, field)
        return INTERACTION_SCALARS[field](sim, group)
    if kind == "scalar" and fields_.scalar.get(field) is count_one:
        # a sum of ones: the number of interactions counted (exact in floating point)
        n = _view(sim, group, tag).n
        return float(sim.reduce_sum(np.asarray(float(n))))
    _, values = interaction_values(sim, group, kind, field, tag)
    total = sim.reduce_sum(np.asarray(_sequential_sum(values), float))
    return float(total) if kind != "vector" else np.asarray(total, float)


def interaction_records(sim, group, kind: str, field: str, tag=None) -> dict:
    """Every interaction's ids, positions, radii, position and value (the "interaction_raw"
    spec), gathered over the ranks in rank order (each interaction once)."""
    if law_fields(group) is None:
        raise ValueError(f"interaction group {group.name!r} ({type(prms_of(group)).__name__}) "
                         f"declares no per-interaction fields (only SUM of "
                         f"{', '.join(field_names(group, kind)) or 'nothing'})")
    v, values = interaction_values(sim, group, kind, field, tag)
    p = sim.particles
    pos_fn = law_fields(group).position
    rec = {"id1": p.id[v.s1].astype(np.int64), "id2": p.id[v.s2].astype(np.int64),
           "pos1": v.pos1(), "rad1": v.rad1(), "pos2": v.pos2(), "rad2": v.rad2(),
           "ipos": np.asarray(pos_fn(v), float) if pos_fn is not None else v.pos1(),
           "value": values}
    if sim.n_ranks > 1:
        parts = sim.comm.allgather(rec)
        rec = {k: np.concatenate([q[k] for q in parts]) for k in rec}
    return rec


def wall_vector(sim, walls: list[str], field: str) -> np.ndarray:
    if field not in ("Position", "Force"):
        raise ValueError(f"wall field must be Position or Force, got {field!r}")
    out = []
    for name in walls:
        w = sim.wall(name)
        out.append(w.origin.copy() if field == "Position" else w.force.copy())
    return np.concatenate(out)


REDUCTIONS = ("sum", "max", "none")


def _particle_quantity(spec: dict, vector: bool):
    field = spec.get("field")
    how = spec.get("reduce", "sum")
    tag, mask = spec.get("tag"), spec.get("mask")
    if how not in REDUCTIONS:
        raise ValueError(f"{spec['kind']} reduce must be one of {', '.join(REDUCTIONS)}, "
                         f"got {how!r}")
    table = fields.VECTOR_FIELDS if vector else fields.SCALAR_FIELDS
    if field not in table:
        msg = fields.field_error(field, vector, "RotSphere", spec["kind"])
        raise ValueError(msg)
    if not vector and how == "sum" and tag is None and field in PARTICLE_SCALARS:
        return PARTICLE_SCALARS[field]
    if how == "sum":
        return lambda sim: fields.particle_sum(sim, field, tag, mask)
    if how == "max":
        return lambda sim: fields.particle_max(sim, field, tag, mask)
    return lambda sim: fields.particle_field(sim, field, tag, mask).values.ravel()


def make_quantity(spec: dict):
    """The function sim -> value of a saver spec (the kinds are in the module docstring)."""
    kind, field = spec.get("kind"), spec.get("field")
    if kind in ("particle_scalar", "particle_vector"):
        return _particle_quantity(spec, kind == "particle_vector")
    if kind in ("triangle_scalar", "triangle_vector"):
        valid = (fields.TRIANGLE_SCALAR_FIELDS if kind == "triangle_scalar"
                 else fields.TRIANGLE_VECTOR_FIELDS)
        if field not in valid:
            raise ValueError(f"{kind} field must be one of {', '.join(valid)}, got {field!r}")
        mesh = spec["mesh"]
        return lambda sim: fields.triangle_field(sim, mesh, field)[1].ravel()
    if kind in INTERACTION_KINDS:
        what, name, tag = INTERACTION_KINDS[kind], spec["group"], spec.get("tag")
        return lambda sim: interaction_sum(sim, sim.group(name), what, field, tag)
    if kind == "interaction_raw":
        what, name, tag = spec.get("value", "scalar"), spec["group"], spec.get("tag")
        if what not in ("scalar", "checked", "vector"):
            raise ValueError(f"interaction_raw value must be scalar, checked or vector, "
                             f"got {what!r}")
        return lambda sim: interaction_records(sim, sim.group(name), what, field, tag)
    if kind == "wall_vector":
        walls = list(spec["walls"])
        return lambda sim: wall_vector(sim, walls, field)
    if kind == "discharge":
        level = float(spec["y"])
        return lambda sim: discharge(sim, level)
    raise ValueError(f"unknown saver kind {kind!r} (kinds: particle_scalar, particle_vector, "
                     f"triangle_scalar, triangle_vector, interaction_scalar, "
                     f"interaction_checked, interaction_vector, interaction_raw, wall_vector, "
                     f"discharge)")


def discharge(sim, level: float) -> np.ndarray:
    """(number, mass) of particles below y = level, plus those removed from the domain."""
    p, n = sim.particles, sim.n_owned
    below = p.pos[:n, 1] < level
    local = sim.reduce_sum(np.array([float(below.sum()), float(p.mass[:n][below].sum())]))
    return np.array([local[0] + sim.n_removed, local[1] + sim.removed_mass])


def quantity_width(sim, spec: dict) -> int | None:
    """How many floats the quantity of ``spec`` returns now (collective on ranks for
    per-particle fields); None for "interaction_raw" (a record per interaction)."""
    kind = spec["kind"]
    if kind == "wall_vector":
        return 3 * len(spec["walls"])
    if kind == "interaction_vector":
        return 3
    if kind == "interaction_raw":
        return None
    if kind in ("particle_scalar", "particle_vector"):
        k = 3 if kind == "particle_vector" else 1
        if spec.get("reduce", "sum") != "none":
            return k
        return k * fields.count_selected(sim, spec.get("tag"), spec.get("mask"))
    if kind in ("triangle_scalar", "triangle_vector"):
        k = 3 if kind == "triangle_vector" else 1
        return k * fields.mesh_of(sim, spec["mesh"]).n_triangles
    return 2 if kind == "discharge" else 1


class Saver:
    """Evaluates the quantity of ``spec`` at the scheduled steps and hands it to
    ``sink.write(step, value)``. ``name`` names the series (e.g. the ESyS file name)."""

    def __init__(self, name: str, spec: dict, schedule: Schedule, sink):
        self.name = name
        self.spec = dict(spec)
        self.quantity = make_quantity(spec)
        self.schedule = schedule
        self.sink = sink

    def on_step(self, sim) -> None:
        # on several ranks every rank evaluates (the sums are collective), the root writes
        if (self.sink is not None or sim.n_ranks > 1) and self.schedule.due(sim.step):
            value = self.quantity(sim)
            if self.sink is not None and sim.is_root:
                self.sink.write(sim.step, value)

    def close(self) -> None:
        if hasattr(self.sink, "close"):
            self.sink.close()
