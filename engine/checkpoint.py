"""HDF5 restart checkpoints: the complete state of a Simulation in one file, global and ordered
by particle id (so it does not depend on how work was split), written atomically.

``save_checkpoint(sim, path)`` writes a temporary file beside ``path``, flushes and fsyncs it,
then renames it over ``path`` (engine/atomic.py). ``load_checkpoint(path)`` rebuilds a
Simulation that continues bit for bit as the original would have. What is saved (layout in
docs/checkpoint-format.md): particles (every field), the Verlet list and its schedule
(positions at the last rebuild), every interaction group with its parameters, per-pair
histories keyed by particle ids, bonds with their constants and last forces, exclusions,
walls, sphere bodies, meshes (triangle and 2D line meshes), native loaders (WallLoader,
ServoWallLoader) with their counters, saver specifications and schedules, step, time, dt and
the initial particle extent (ESyS getInitMinMaxPt).
Python runnables (user callbacks) are not saved: the caller adds them again after loading.
"""
from __future__ import annotations

import dataclasses
import json

import h5py
import numpy as np

from engine import __version__
from engine.atomic import atomic_path
from engine.domain import Domain
from engine.laws import prms_classes
from engine.loaders import ServoWallLoader, WallLoader
from engine.neighbours import pair_keys, slots_of_ids
from engine.pairs import prms_of
from engine.particles import THERMAL_DEFAULTS
from engine.savers import Saver, Schedule
from engine.simulation import Simulation

FORMAT = "dembatch-checkpoint"
FORMAT_VERSION = 1

#: group attributes that are references or derived, not state (the arrays of particle slots a
#: group names in its ``slot_fields`` are stored as particle ids)
SKIP_FIELDS = {"prms", "name", "wall", "mesh", "mesh_name", "excluders", "quantity"}


class CheckpointError(ValueError):
    """A checkpoint file that cannot be loaded; the message names the file and the problem."""


def _check_widths(path, grp) -> None:
    """A group's per-pair history / per-bond state must have the columns its law has now (a
    checkpoint of an engine whose law kept fewer cannot continue)."""
    from engine.laws import law_of
    prms = prms_of(grp)
    if isinstance(getattr(grp, "history", None), np.ndarray):
        rec = law_of(prms)
        have, what = grp.history.shape[1], "per-pair history"
        # lean (the law's own columns) or with the field savers' columns (PairGroup)
        want = rec.lean_width if have != rec.history_width else have
    elif isinstance(getattr(grp, "state", None), np.ndarray) and hasattr(prms, "state_width"):
        want, have, what = prms.state_width, grp.state.shape[1], "per-bond state"
    else:
        return
    if have != want:
        raise CheckpointError(f"{path}: group {grp.name!r} ({type(prms).__name__}) has a {what} "
                              f"of {have} columns, this engine's has {want} (the checkpoint was "
                              f"written by another engine version)")


def _prms_json(prms) -> str:
    return json.dumps({"class": type(prms).__name__, "fields": dataclasses.asdict(prms)})


def save_checkpoint(sim: Simulation, path: str, scenario: str = "", meta: dict | None = None):
    """Write the whole state of ``sim`` to ``path`` (HDF5), atomically."""
    path = str(path)
    p = sim.particles
    order = np.argsort(p.id, kind="stable")
    if not np.array_equal(order, np.arange(p.n)):
        raise RuntimeError("internal: particle slots are not in id order")
    ids = p.id
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        f.attrs.update({"format": FORMAT, "format_version": FORMAT_VERSION,
                        "engine_version": __version__, "scenario": scenario,
                        "step": sim.step, "time": sim.time, "dt": sim.dt,
                        "particle_type": sim.particle_type, "started": sim.started,
                        "heat_step": bool(getattr(sim, "heat_step", False)),
                        "needs_rebuild": sim._needs_rebuild, "n_removed": sim.n_removed,
                        "removed_mass": sim.removed_mass,
                        "meta": json.dumps(meta or {}), "rng": "none (the engine draws no "
                        "random numbers during a run)",
                        "decomposition": getattr(sim, "decomposition_json", None) or "",
                        "init_min_pt": sim.init_min_pt, "init_max_pt": sim.init_max_pt})
        d = f.create_group("domain")
        d.attrs.update({"lo": sim.domain.lo, "hi": sim.domain.hi,
                        "periodic_x": sim.domain.periodic_x, "two_d": sim.domain.two_d})
        nb = f.create_group("neighbours")
        nb.attrs.update({"grid_spacing": sim.neighbours.grid_spacing,
                         "verlet_dist": sim.neighbours.verlet_dist,
                         "n_builds": sim.neighbours.n_builds})
        _dataset(nb, "pair_id1", ids[sim.neighbours.pair_i])
        _dataset(nb, "pair_id2", ids[sim.neighbours.pair_j])
        pg = f.create_group("particles")
        for field in p.all_fields():
            _dataset(pg, field, getattr(p, field))
        wg = f.create_group("walls")
        for k, (name, w) in enumerate(sim.walls.items()):
            g = wg.create_group(f"{k:03d}")
            g.attrs["name"] = name
            for a in ("origin", "origin0", "normal", "force", "velocity"):
                g.create_dataset(a, data=getattr(w, a))
        bg = f.create_group("sphere_bodies")
        for k, (name, b) in enumerate(sim.sphere_bodies.items()):
            g = bg.create_group(f"{k:03d}")
            g.attrs["name"] = name
            g.attrs["radius"] = b.radius
            for a in ("centre", "centre0", "force"):
                g.create_dataset(a, data=getattr(b, a))
        mg = f.create_group("meshes")
        for k, (name, m) in enumerate(sim.meshes.items()):
            g = mg.create_group(f"{k:03d}")
            g.attrs["name"] = name
            for a, v in vars(m).items():
                if isinstance(v, np.ndarray):
                    g.create_dataset(a, data=v)
        m2 = f.create_group("meshes2d")
        for k, (name, m) in enumerate(sim.meshes2d.items()):
            g = m2.create_group(f"{k:03d}")
            g.attrs["name"] = name
            for a, v in vars(m).items():
                if isinstance(v, np.ndarray):
                    g.create_dataset(a, data=v)
        c = f.create_group("connections")
        for a, v in zip(("id1", "id2", "tag"), sim.connections):
            c.create_dataset(a, data=v)
        gg = f.create_group("groups")
        for k, grp in enumerate(sim.all_groups()):
            prms = prms_of(grp)
            g = gg.create_group(f"{k:03d}")
            g.attrs["prms"] = _prms_json(prms)
            g.attrs["excluders"] = json.dumps([e.name for e in getattr(grp, "excluders", [])])
            if grp is prms:
                continue
            scalars = {}
            slot_fields = getattr(grp, "slot_fields", {})
            for a, v in vars(grp).items():
                if a in SKIP_FIELDS:
                    continue
                if isinstance(v, np.ndarray):
                    data = np.where(v >= 0, ids[np.clip(v, 0, max(p.n - 1, 0))], -1) \
                        if a in slot_fields and p.n else v
                    _dataset(g, a, data)
                elif v is None or isinstance(v, (bool, int, float, str)):
                    scalars[a] = v
            g.attrs["scalars"] = json.dumps(scalars)
        lg = f.create_group("loaders")
        for where, items in (("pre", sim.pre_step), ("post", sim.post_step)):
            for k, r in enumerate(items):
                g = lg.create_group(f"{where}_{k:03d}")
                if isinstance(r, WallLoader):
                    spec = {"type": "WallLoader", "wall": r.wall.name,
                            "velocity": r.velocity.tolist(), "start": r.start_time,
                            "ramp": r.ramp_time, "calls": r.calls}
                elif isinstance(r, ServoWallLoader):
                    spec = {"type": "ServoWallLoader", "group": r.group_name,
                            "force": r.force.tolist(), "start": r.start_time,
                            "ramp": r.ramp_time, "calls": r.calls}
                else:
                    spec = {"type": "python", "repr": repr(r)[:200]}
                g.attrs["spec"] = json.dumps(spec)
        sg = f.create_group("savers")
        for k, s in enumerate(sim.savers):
            g = sg.create_group(f"{k:03d}")
            if isinstance(s, Saver):
                sch = s.schedule
                g.attrs["spec"] = json.dumps({"name": s.name, "spec": s.spec, "schedule": [
                    sch.begin, sch.end, sch.incr]})
            else:
                g.attrs["spec"] = json.dumps({"name": type(s).__name__, "spec": None})
        f.flush()


def _dataset(group, name, data) -> None:
    """Large arrays are stored with HDF5's shuffle + lzf filters (fast, lossless)."""
    data = np.asarray(data)
    if data.size >= 4096:
        group.create_dataset(name, data=data, shuffle=True, compression="lzf")
    else:
        group.create_dataset(name, data=data)


def _need(f, path, key):
    if key not in f:
        raise CheckpointError(f"{path}: checkpoint is missing {key!r} (truncated or not a "
                              f"dembatch checkpoint)")
    return f[key]


def load_checkpoint(path: str, scenario: str | None = None) -> Simulation:
    """Rebuild the Simulation saved in ``path``. Raises CheckpointError (one line naming the
    file) for a corrupt or truncated file, a newer format version, missing datasets or, when
    ``scenario`` is given, a checkpoint of another scenario. Savers come back without sinks
    (``sim.savers[k].sink is None``): attach them, e.g. with engine.series.attach."""
    path = str(path)
    try:
        f = h5py.File(path, "r")
    except (OSError, ValueError) as exc:
        raise CheckpointError(f"{path}: not a readable HDF5 checkpoint ({exc})") from None
    try:
        with f:
            return _load(f, path, scenario)
    except CheckpointError:
        raise
    except (KeyError, ValueError, TypeError, OSError) as exc:
        raise CheckpointError(f"{path}: damaged checkpoint ({type(exc).__name__}: {exc})") \
            from None


def _load(f, path, scenario):
    if f.attrs.get("format") != FORMAT:
        raise CheckpointError(f"{path}: not a dembatch checkpoint (format "
                              f"{f.attrs.get('format')!r})")
    version = int(f.attrs.get("format_version", -1))
    if version > FORMAT_VERSION:
        raise CheckpointError(f"{path}: checkpoint format version {version} is newer than this "
                              f"dembatch reads ({FORMAT_VERSION}); upgrade dembatch")
    if version < 1:
        raise CheckpointError(f"{path}: unknown checkpoint format version {version}")
    if scenario is not None and f.attrs.get("scenario") != scenario:
        raise CheckpointError(f"{path}: checkpoint of scenario {f.attrs.get('scenario')!r}, "
                              f"expected {scenario!r}")
    for key in ("domain", "neighbours", "particles", "walls", "meshes", "connections",
                "groups", "loaders", "savers"):
        _need(f, path, key)
    d = f["domain"].attrs
    domain = Domain(tuple(d["lo"]), tuple(d["hi"]), periodic_x=bool(d["periodic_x"]),
                    two_d=bool(d["two_d"]))
    nba = f["neighbours"].attrs
    sim = Simulation(domain, float(nba["grid_spacing"]), float(nba["verlet_dist"]),
                     float(f.attrs["dt"]), str(f.attrs["particle_type"]))
    p = sim.particles
    thermal = (*THERMAL_DEFAULTS, "expansion", "angvel_t")
    for field in p.all_fields():
        if field in thermal and f"particles/{field}" not in f:
            continue            # a checkpoint from before the thermal fields: filled below
        arr = _need(f, path, f"particles/{field}")[()]
        setattr(p, field, np.ascontiguousarray(arr))
    n = p.n
    for field in thermal:
        if f"particles/{field}" not in f:
            default = THERMAL_DEFAULTS.get(field, 0.0)
            setattr(p, field, p.rad.copy() if field == "rad_ini" else
                    np.full((n, 3) if field in ("expansion", "angvel_t") else n, default))
    for field in p.all_fields():
        if getattr(p, field).shape[0] != n:
            raise CheckpointError(f"{path}: particles/{field} has {getattr(p, field).shape[0]} "
                                  f"rows, expected {n}")

    def to_slots(a):
        return slots_of_ids(p.id, a)

    for k in sorted(f["walls"]):
        g = f["walls"][k]
        w = sim.add_wall(str(g.attrs["name"]), g["origin"][()], g["normal"][()])
        for a in ("origin", "origin0", "normal", "force", "velocity"):
            setattr(w, a, np.array(g[a][()], dtype=np.float64))
    for k in sorted(f["sphere_bodies"]) if "sphere_bodies" in f else []:  # (before issue 14)
        g = f["sphere_bodies"][k]
        sb = sim.add_sphere_body(str(g.attrs["name"]), g["centre"][()], float(g.attrs["radius"]))
        for a in ("centre", "centre0", "force"):
            setattr(sb, a, np.array(g[a][()], dtype=np.float64))
    from engine.mesh import TriMesh, add_mesh
    for k in sorted(f["meshes"]):
        g = f["meshes"][k]
        m = TriMesh(str(g.attrs["name"]), g["nodes"][()], g["triangles"][()],
                    node_ids=g["node_ids"][()], tri_ids=g["tri_ids"][()])
        for a in g:
            setattr(m, a, np.array(g[a][()]))
        add_mesh(sim, m)
    from engine.mesh import Mesh2D
    for k in sorted(f["meshes2d"]) if "meshes2d" in f else []:     # (absent before issue 13)
        g = f["meshes2d"][k]
        m2d = Mesh2D(str(g.attrs["name"]), *(g[a][()] for a in (
            "nodes", "edges", "node_ids", "node_tags", "edge_ids", "edge_tags")))
        for a in g:                      # the edges' own end points and normals, as saved
            setattr(m2d, a, np.array(g[a][()]))
        sim.meshes2d[m2d.name] = m2d
    conn = (f["connections/id1"][()], f["connections/id2"][()], f["connections/tag"][()])
    classes = prms_classes()
    sim.connections = tuple(np.zeros(0, np.int64) for _ in range(3))  # bond groups: see below
    saved_groups = []
    for k in sorted(f["groups"]):
        g = f["groups"][k]
        spec = json.loads(g.attrs["prms"])
        cls = classes.get(spec["class"])
        if cls is None:
            raise CheckpointError(f"{path}: unknown interaction law {spec['class']!r}")
        prms = cls(**spec["fields"])
        grp = sim.add_interaction(prms)
        saved_groups.append((grp, g))
    sim.connections = tuple(np.asarray(a, np.int64) for a in conn)
    for grp, g in saved_groups:
        for name in json.loads(g.attrs["excluders"]):
            grp.excluders.append(sim.group(name))
        if grp is getattr(grp, "prms", None) or not hasattr(grp, "prms"):
            continue
        slot_fields = getattr(grp, "slot_fields", {})
        for a in g:
            v = g[a][()]
            setattr(grp, a, to_slots(v) if a in slot_fields else np.ascontiguousarray(v))
        for a, v in json.loads(g.attrs.get("scalars", "{}")).items():
            setattr(grp, a, v)
        _check_widths(path, grp)
    nb = sim.neighbours
    nb.pair_i = to_slots(f["neighbours/pair_id1"][()])
    nb.pair_j = to_slots(f["neighbours/pair_id2"][()])
    nb.keys = pair_keys(nb.pair_i, nb.pair_j, p.id)
    nb.n_builds = int(nba["n_builds"])
    for k in sorted(f["loaders"]):
        spec = json.loads(f["loaders"][k].attrs["spec"])
        target = sim.pre_step if k.startswith("pre") else sim.post_step
        if spec["type"] == "WallLoader":
            r = WallLoader(sim, spec["wall"], spec["velocity"], spec["start"], spec["ramp"])
        elif spec["type"] == "ServoWallLoader":
            r = ServoWallLoader(sim, spec["group"], spec["force"], spec["start"], spec["ramp"])
        else:
            continue
        r.calls = int(spec["calls"])
        target.append(r)
    for k in sorted(f["savers"]):
        spec = json.loads(f["savers"][k].attrs["spec"])
        if spec.get("spec"):
            b, e, i = spec["schedule"]
            sim.savers.append(Saver(spec["name"], spec["spec"], Schedule(b, e, i), None))
    sim.heat_step = bool(f.attrs.get("heat_step", False))
    sim.step = int(f.attrs["step"])
    sim.n_removed = int(f.attrs["n_removed"])
    sim.removed_mass = float(f.attrs.get("removed_mass", 0.0))
    sim._started = bool(f.attrs["started"])
    sim._needs_rebuild = bool(f.attrs["needs_rebuild"])
    sim.checkpoint_meta = json.loads(f.attrs.get("meta", "{}"))
    if "init_min_pt" in f.attrs:
        sim.init_min_pt = np.array(f.attrs["init_min_pt"], np.float64)
        sim.init_max_pt = np.array(f.attrs["init_max_pt"], np.float64)
    # the MPI decomposition of the run that wrote it ("" for one process): a resume on the same
    # number of ranks reuses it, so it continues bit for bit
    sim.saved_decomposition_json = str(f.attrs.get("decomposition", "")) or None
    return sim


def load_newest_valid(paths, scenario: str | None = None):
    """Load the newest loadable checkpoint among ``paths`` (newest = highest saved step);
    damaged ones are skipped. Returns (simulation, path, [(skipped path, reason), ...]);
    raises CheckpointError if none loads."""
    candidates = []
    skipped = []
    for p in paths:
        try:
            with h5py.File(str(p), "r") as f:
                candidates.append((int(f.attrs["step"]), str(p)))
        except (OSError, KeyError, ValueError) as exc:
            skipped.append((str(p), f"unreadable ({exc.__class__.__name__})"))
    for _, p in sorted(candidates, reverse=True):
        try:
            return load_checkpoint(p, scenario), p, skipped
        except CheckpointError as exc:
            skipped.append((p, str(exc)))
    raise CheckpointError("no valid checkpoint among " + ", ".join(str(p) for p in paths)
                          + (" (" + "; ".join(r for _, r in skipped) + ")" if skipped else ""))
