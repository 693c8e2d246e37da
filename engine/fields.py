"""Per-particle and per-triangle fields under ESyS-Particle 2.3.5's field names.

The values ESyS's particle field savers read (Model/Particle.cpp and Model/RotParticle.cpp:
getScalarFieldFunction / getVectorFieldFunction) and its triangle field savers
(Geometry/Triangle.cpp), computed with numpy over the particles (savers run between steps, not
inside one). Which particles: those ESyS's neighbour table holds in an inner cell
(``Simulation.inner_mask``), optionally only those whose tag matches ``(tag & mask) ==
(wanted & mask)``, always in ascending id order (ESyS's masters keep them in a std::map by id).
On several MPI ranks ``particle_field`` gathers the owned particles to every rank (one
allgather), and ``particle_sum`` sums per rank then over the ranks (as ESyS sums per worker).

Particle scalar fields (NRotSphere and RotSphere unless marked)
  id, tag        the particle's id and tag, as doubles
  radius         r
  v_abs          |v|
  e_kin          NRotSphere: 1/2 m v.v; RotSphere: 1/2 m v.v + 1/2 I w.w
  e_kin_linear   1/2 m v.v               (RotSphere)
  e_kin_rot      1/2 I w.w               (RotSphere)
Particle vector fields
  displacement   x - x_initial           position, velocity, force (the step's force pass)
  ang_velocity   w                       (RotSphere)
RotThermalSphere (ESyS CRotThermParticle's own table: no tag, v_abs, e_kin_linear, e_kin_rot)
  scalars id, radius, temperature (T, sim.particles.temperature) and
  e_kin          1/2 m v.v + 0.2 m r^2 w_t.w_t  (w_t: the integrator's angvel_t, engine/thermal.py)
  vectors displacement, position, force, velocity, and
  ang_velocity   w_t (ESyS getAngVelNR; zero at step 0 whatever setAngularVelocity gave)
  anglevector    (r cos a, r sin a, 0) with cos a = w^2 - z^2, sin a = 2 w z of the orientation
                 quaternion (w, x, y, z): ESyS's 2D rotation angle about z
Triangle fields (a mesh of readMesh / createTriMesh)
  force          Triangle::getForce, the force on the triangle (engine.mesh.TriMesh)
  pressure       (F . n) / A with ESyS's A = 1/2 (e1 . e2), e1 = v1 - v0, e2 = v2 - v0: a DOT
                 product where the area needs the cross product's norm (ESyS 2.3.5's formula,
                 kept; a right angle at v0 gives F.n / 0 = inf or nan).

Recording per-particle values into a series (spec "reduce": "none", engine/savers.py) gives
one column per selected particle (three for vectors): meant for small fixed sets, e.g. a tag;
an HDF5 series (engine/series.py) has a fixed width and chunks of 4096 rows.

Particle stress (engine/stress.py): ESyS's matrix s = -sum F (x) (c - x) over the forces of
the step's force pass and their application points c;
  sigma_xx_2d, sigma_xy_2d, sigma_yy_2d   s_00, s_01, s_11 / (pi r^2)
  sigma_d        sum_ij (s_ij - tr(s) delta_ij)^2 (ESyS 2.3.5: the trace is not divided by 3,
                 Matrix3::norm is the *squared* Frobenius norm and no area scaling is applied)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.stress import STRESS_FIELDS, particle_stress, stress_values

ROT = ("RotSphere",)
BOTH = ("NRotSphere", "RotSphere")

#: scalar field -> particle types that have it
SCALAR_FIELDS = {"id": BOTH, "tag": BOTH, "radius": BOTH, "v_abs": BOTH, "e_kin": BOTH,
                 "e_kin_linear": ROT, "e_kin_rot": ROT, "sigma_xx_2d": BOTH, "sigma_xy_2d": BOTH,
                 "sigma_yy_2d": BOTH, "sigma_d": BOTH}
#: vector field -> particle types that have it
VECTOR_FIELDS = {"displacement": BOTH, "position": BOTH, "force": BOTH, "velocity": BOTH,
                 "ang_velocity": ROT}
#: ESyS fields dembatch does not compute, with the reason
MISSING_FIELDS: dict[str, str] = {}

#: the thermal particle's fields (ESyS CRotThermParticle: the module docstring)
THERMAL = "RotThermalSphere"
SCALAR_FIELDS["temperature"] = ()
VECTOR_FIELDS["anglevector"] = ()
for _n in ("id", "radius", "e_kin", "temperature", *STRESS_FIELDS):
    SCALAR_FIELDS[_n] += (THERMAL,)
for _n in ("displacement", "position", "force", "velocity", "ang_velocity", "anglevector"):
    VECTOR_FIELDS[_n] += (THERMAL,)

TRIANGLE_SCALAR_FIELDS = ("pressure",)
TRIANGLE_VECTOR_FIELDS = ("force",)

#: particle arrays each field needs
_NEEDS = {"id": ("id",), "tag": ("tag",), "radius": ("rad",), "v_abs": ("vel",),
          "e_kin": ("mass", "vel", "inertia", "angvel"), "e_kin_linear": ("mass", "vel"),
          "e_kin_rot": ("inertia", "angvel"), "displacement": ("pos", "pos0"),
          "position": ("pos",), "force": ("force",), "velocity": ("vel",),
          "ang_velocity": ("angvel",), "temperature": ("temperature",),
          "anglevector": ("quat", "rad"), **{n: ("rad", "stress") for n in STRESS_FIELDS}}
#: what a thermal particle's fields read instead
_THERMAL_NEEDS = {"e_kin": ("mass", "vel", "rad", "angvel_t"), "ang_velocity": ("angvel_t",)}


def _needs(sim, field: str) -> tuple:
    if sim.particle_type == THERMAL and field in _THERMAL_NEEDS:
        return _THERMAL_NEEDS[field]
    return _NEEDS[field]


def particle_type(sim) -> str:
    if sim.particle_type == THERMAL:
        return THERMAL
    return "RotSphere" if sim.rotational else "NRotSphere"


def field_error(field, vector: bool, ptype: str, who: str = "particle field") -> str | None:
    """None if ``field`` is a (scalar or vector) field of ``ptype`` particles, else the
    one-line reason."""
    table = VECTOR_FIELDS if vector else SCALAR_FIELDS
    kind = "vector" if vector else "scalar"
    valid = [n for n, types in table.items() if ptype in types]
    if field in MISSING_FIELDS and not vector:
        return f"{who}: fieldName {field!r} is not provided by dembatch ({MISSING_FIELDS[field]})"
    if field not in table or ptype not in table[field]:
        other = f" (a {ptype} has no {field!r})" if field in table else ""
        return (f"{who}: fieldName {field!r} is not a {kind} field of {ptype} particles{other}; "
                f"valid: {', '.join(valid)}")
    return None


def _values(field: str, a: dict, rotational: bool) -> np.ndarray:
    """The field of the particles whose arrays are ``a`` (rows of equal length)."""
    if field == "id":
        return a["id"].astype(np.float64)
    if field == "tag":
        return a["tag"].astype(np.float64)
    if field == "radius":
        return a["rad"].astype(np.float64)
    if field == "v_abs":
        return np.sqrt((a["vel"] ** 2).sum(axis=1))
    if field == "e_kin_linear":
        return 0.5 * a["mass"] * (a["vel"] ** 2).sum(axis=1)
    if field == "e_kin_rot":
        return 0.5 * a["inertia"] * (a["angvel"] ** 2).sum(axis=1)
    if field == "temperature":
        return a["temperature"].astype(np.float64)
    if field == "anglevector":
        w, z = a["quat"][:, 0], a["quat"][:, 3]
        return np.stack([a["rad"] * (w * w - z * z), a["rad"] * (2.0 * w * z),
                         np.zeros_like(w)], axis=1)
    if field == "e_kin" and "angvel_t" in a:
        # CRotParticleVi: (0.5 m)(v.v) + (0.2 m r^2)(w_t.w_t)
        wt = a["angvel_t"]
        return ((0.5 * a["mass"]) * (a["vel"] ** 2).sum(axis=1)
                + (0.2 * a["mass"] * a["rad"] * a["rad"]) * (wt * wt).sum(axis=1))
    if field == "ang_velocity" and "angvel_t" in a:
        return a["angvel_t"].copy()
    if field == "e_kin":
        if rotational:
            return (0.5 * a["mass"] * (a["vel"] ** 2).sum(axis=1)
                    + 0.5 * a["inertia"] * (a["angvel"] ** 2).sum(axis=1))
        # CParticle: (0.5 m v) . v
        return ((0.5 * a["mass"])[:, None] * a["vel"] * a["vel"]).sum(axis=1)
    if field == "displacement":
        return a["pos"] - a["pos0"]
    if field == "position":
        return a["pos"].copy()
    if field == "force":
        return a["force"].copy()
    if field == "velocity":
        return a["vel"].copy()
    if field == "ang_velocity":
        return a["angvel"].copy()
    if field in STRESS_FIELDS:
        return stress_values(field, a["stress"], a["rad"])
    raise ValueError(f"unknown particle field {field!r}")


def _check(sim, field: str) -> bool:
    """True for a vector field; raises the one-line error for an unknown one."""
    vector = field in VECTOR_FIELDS
    msg = field_error(field, vector, particle_type(sim))
    if msg is not None:
        raise ValueError(msg)
    return vector


def _stress_of(sim) -> np.ndarray:
    """ESyS's stress matrices of the particle slots (engine/stress.py); from now on the
    simulation records its force passes and the pair groups' force records for them. A pair
    group that kept no force records in the last force pass (no sigma_* saver asked before it)
    is a one-line error."""
    if not sim.record_force_pass:
        sim.record_force_pass = True
        sim.sync_saver_fields()
    lean = [g.name for g in sim.pair_groups if sim.step > 0 and (
        not getattr(g, "fields_on", True) or getattr(g, "fields_from", 0) > sim.step)]
    if lean:
        raise ValueError(f"particle stress (sigma_*) needs the force records of interaction "
                         f"groups {', '.join(lean)}, kept from the step after a sigma_* saver "
                         f"is added: add it (sim.savers) before the steps it reads")
    return particle_stress(sim)


def _local(sim, f: str) -> np.ndarray:
    return _stress_of(sim) if f == "stress" else getattr(sim.particles, f)


def _gather(sim, names):
    """sim.gather_particles(names), with the computed "stress" among them."""
    if "stress" not in names:
        return sim.gather_particles(names)
    p = sim.particles
    p.stress = _stress_of(sim)
    try:
        return sim.gather_particles(names)
    finally:
        del p.stress


def _selected(tags: np.ndarray, tag, mask) -> np.ndarray:
    if tag is None:
        return np.ones(tags.shape[0], dtype=bool)
    mask = -1 if mask is None else int(mask)
    return (tags & mask) == (int(tag) & mask)


@dataclass(frozen=True)
class ParticleField:
    """One field of the selected particles, in id order: ids (n,), pos (n,3), rad (n,),
    values (n,) or (n,3)."""

    ids: np.ndarray
    pos: np.ndarray
    rad: np.ndarray
    values: np.ndarray


def particle_field(sim, field: str, tag=None, mask=None) -> ParticleField:
    """The field of the inner particles [with matching tags] in id order, on every rank
    (collective on ranks)."""
    _check(sim, field)
    names = sorted({"id", "tag", "pos", "rad", *_needs(sim, field)})
    whole, inner = _gather(sim, names)
    keep = inner & _selected(whole["tag"], tag, mask)
    order = np.argsort(whole["id"][keep], kind="stable")
    a = {f: whole[f][keep][order] for f in names}
    return ParticleField(a["id"], a["pos"], a["rad"], _values(field, a, sim.rotational))


def sequential_sum(values: np.ndarray):
    """Sum of the rows one after another from zero (ESyS's master loop over its id-ordered
    map; numpy's own sum is pairwise and rounds differently)."""
    if values.shape[0] == 0:
        return np.zeros(values.shape[1:])
    return np.cumsum(values, axis=0)[-1]


def particle_sum(sim, field: str, tag=None, mask=None):
    """Sum of the field over the inner particles [with matching tags]: a float, or a (3,)
    array. Scalars as ESyS's workers sum them: per rank, then over the ranks; vectors as ESyS's
    master does: gathered, then one after another in id order (collective on ranks)."""
    vector = _check(sim, field)
    if vector:
        return sequential_sum(particle_field(sim, field, tag, mask).values)
    p, n = sim.particles, sim.n_owned
    keep = sim.inner_mask()[:n] & _selected(p.tag[:n], tag, mask)
    a = {f: _local(sim, f)[:n][keep] for f in _needs(sim, field)}
    local = _values(field, a, sim.rotational)
    return float(sim.reduce_sum(float(sequential_sum(local))))


def reduce_max(values: np.ndarray):
    """ESyS's MAX: the largest scalar; for vectors the row of largest squared norm (the first
    such row on ties). NaN for no particles (ESyS reads past an empty map there)."""
    if values.shape[0] == 0:
        return np.full(3, np.nan) if values.ndim == 2 else float("nan")
    if values.ndim == 2:
        return values[int(np.argmax((values ** 2).sum(axis=1)))].copy()
    return float(values.max())


def particle_max(sim, field: str, tag=None, mask=None):
    """ESyS's MAX of the field (see ``reduce_max``; collective on ranks)."""
    return reduce_max(particle_field(sim, field, tag, mask).values)


def count_selected(sim, tag=None, mask=None) -> int:
    """How many inner particles [with matching tags] there are (collective on ranks)."""
    p, n = sim.particles, sim.n_owned
    keep = sim.inner_mask()[:n] & _selected(p.tag[:n], tag, mask)
    return int(sim.reduce_sum(int(keep.sum())))


# ---------------------------------------------------------------------------- triangles
def mesh_of(sim, name: str):
    m = sim.meshes.get(name)
    if m is None:
        names = ", ".join(sim.meshes) or "none"
        raise ValueError(f"no triangle mesh named {name!r} (meshes: {names})")
    return m


def triangle_field(sim, mesh: str, field: str):
    """(triangle ids ascending, values (m,) or (m,3)) of a triangle mesh. The forces are the
    last force pass's, summed over the ranks already (engine.parallel)."""
    m = mesh_of(sim, mesh)
    order = np.argsort(m.tri_ids, kind="stable")
    if field == "force":
        return m.tri_ids[order], m.triangle_force[order].copy()
    if field == "pressure":
        v = m.nodes[m.triangles]
        e1, e2 = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
        fn = (m.triangle_force * m.normals).sum(axis=1)
        area = 0.5 * (e1 * e2).sum(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            return m.tri_ids[order], (fn / area)[order]
    valid = TRIANGLE_VECTOR_FIELDS + TRIANGLE_SCALAR_FIELDS
    raise ValueError(f"triangle field must be one of {', '.join(valid)}, got {field!r}")
