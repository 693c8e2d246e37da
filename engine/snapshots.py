"""Particle snapshots of a run in one HDF5 file (a job's ``snapshots.h5``), for viewing
(``dembatch vtk``: ParaView) and post-processing (fragments, cracks).

Layout (format "dembatch-snapshots", version 1; plain HDF5, read it with h5py; full reference
in docs/snapshot-format.md)::

    /                       attrs format, format_version, engine_version, particle_type
                            ("NRotSphere" | "RotSphere"), dt, domain_lo, domain_hi,
                            periodic_x, two_d, every (steps between snapshots), meta (JSON),
                            bond_groups (JSON list of {"name", "law", "tag"}: the index used
                            by bond_group below)
    /step                   int64 (s,)   steps of the snapshots, ascending: the index — a
                            snapshot exists when its step is listed here
    /time                   float64 (s,) their times (step * dt)
    /snap/<step:010d>/      one group per snapshot, attrs step, time, n_particles, n_bonds,
                            n_broken; datasets (rows of particles in id order):
        id, tag             int64 (n,)
        rad, mass           float64 (n,)
        pos, vel            float64 (n, 3)
        disp                float64 (n, 3)  displacement since the start (pos - initial
                                            position, unwrapped across a periodic x boundary)
        angvel              float64 (n, 3)  RotSphere only
        quat                float64 (n, 4)  RotSphere only, (w, x, y, z)
        bond_id1, bond_id2  int64 (k,)      every bond of the run still known: the intact ones
                                            and the broken ones, in pair-key (min id, max id)
                                            order
        bond_group          int16 (k,)      index into the root attribute bond_groups
        bond_broken         int64 (k,)      the step in which the bond broke (was removed at the
                                            start of that step, ESyS updateInteractions), or -1
                                            for a bond intact at this snapshot

Every dataset with 64 or more rows is chunked (at most 65536 rows a chunk) and compressed
(HDF5 shuffle + deflate level 4: the standard filters, readable by any HDF5 reader); smaller
ones are contiguous.

Writing (``SnapshotFile``, used by jobs/runner.py on rank 0): ``take(sim)`` copies the state
into memory; ``commit()`` — called before each checkpoint — writes the snapshots taken since
into a copy of the file and renames it over the file (engine/atomic.py), so a reader sees the
file as it was at one checkpoint or the next, never half of a snapshot, and a kill -9 loses
only snapshots after the newest checkpoint, which the resume takes again.
``truncate_after(step)`` (on resume, like series.h5) drops the snapshots after the checkpoint's
step, again by writing a new file. A resumed run therefore leaves the same file content as an
uninterrupted one. ``read_snapshots(path)`` / ``SnapshotReader`` read it back.
"""
from __future__ import annotations

import json
import os
import shutil

import h5py
import numpy as np

from engine import __version__
from engine.atomic import atomic_path
from engine.neighbours import id_keys

FORMAT = "dembatch-snapshots"
FORMAT_VERSION = 1
FILENAME = "snapshots.h5"
CHUNK_ROWS = 65536
COMPRESS_MIN_ROWS = 64
#: snapshots held in memory before commit() writes them anyway (between checkpoints)
MAX_PENDING_BYTES = 256 * 2 ** 20
#: HDF5 file format 1.10 (compact chunk indexes: ~10x less overhead per dataset than 1.8's
#: B-trees); read by any HDF5 >= 1.10, e.g. every h5py wheel since 2.10
LIBVER = ("v110", "v110")

PARTICLE_FIELDS = ("id", "tag", "rad", "mass", "pos", "vel", "disp")
ROT_FIELDS = ("angvel", "quat")
BOND_FIELDS = ("bond_id1", "bond_id2", "bond_group", "bond_broken")


#: snapshots per run when a scenario sets no SNAPSHOTS constant
DEFAULT_SNAPSHOTS = 20


def default_every(scenario_module, total_steps: int) -> int:
    """Steps between snapshots when the experiment's ``[run]`` gives no ``snapshot_every``:
    ``max(1, total_steps // scenario.SNAPSHOTS)`` (the scenario's constant, else 20)."""
    n = int(getattr(scenario_module, "SNAPSHOTS", DEFAULT_SNAPSHOTS))
    return max(1, int(total_steps) // max(1, n))


class SnapshotError(ValueError):
    """A snapshot file that cannot be read; the message names the file and the problem."""


def group_name(step: int) -> str:
    return f"snap/{int(step):010d}"


def capture(sim) -> dict:
    """The snapshot of a whole (serial or gathered) Simulation now: {field: array} with the
    layout's names, copied; attrs under "step", "time"."""
    p = sim.particles
    order = np.argsort(p.id, kind="stable")
    out = {"step": int(sim.step), "time": float(sim.time),
           "id": p.id[order].copy(), "tag": p.tag[order].copy(), "rad": p.rad[order].copy(),
           "mass": p.mass[order].copy(), "pos": p.pos[order].copy(),
           "vel": p.vel[order].copy(), "disp": (p.pos[order] - p.pos0[order])}
    if sim.rotational:
        out["angvel"] = p.angvel[order].copy()
        out["quat"] = p.quat[order].copy()
    id1, id2, grp, brk = [], [], [], []
    none = np.zeros(0, np.int64)
    for k, g in enumerate(sim.bond_groups):
        # (a plug-in bond group without a broken-bond log lists its intact bonds only)
        b1, b2, bs = (getattr(g, f, none) for f in ("broken_id1", "broken_id2", "broken_step"))
        id1 += [g.id1, b1]
        id2 += [g.id2, b2]
        grp += [np.full(g.id1.shape[0] + bs.shape[0], k, np.int16)]
        brk += [np.full(g.id1.shape[0], -1, np.int64), bs]
    if id1:
        a1, a2 = np.concatenate(id1), np.concatenate(id2)
        g_, b_ = np.concatenate(grp), np.concatenate(brk)
        order = np.lexsort((g_, id_keys(a1, a2)))
        out.update(bond_id1=a1[order], bond_id2=a2[order], bond_group=g_[order],
                   bond_broken=b_[order])
    else:
        out.update(bond_id1=np.zeros(0, np.int64), bond_id2=np.zeros(0, np.int64),
                   bond_group=np.zeros(0, np.int16), bond_broken=np.zeros(0, np.int64))
    return out


def _bond_groups_json(sim) -> str:
    return json.dumps([{"name": g.name, "law": type(g.prms).__name__,
                        "tag": int(getattr(g.prms, "tag", -1))} for g in sim.bond_groups])


def _write_array(group, name, data) -> None:
    data = np.ascontiguousarray(data)
    if data.shape[0] >= COMPRESS_MIN_ROWS:
        chunks = (min(data.shape[0], CHUNK_ROWS),) + data.shape[1:]
        group.create_dataset(name, data=data, chunks=chunks, shuffle=True,
                             compression="gzip", compression_opts=4, track_times=False)
    else:
        group.create_dataset(name, data=data, track_times=False)


def _write_snap(f, snap: dict) -> None:
    g = f.create_group(group_name(snap["step"]), track_order=False)
    g.attrs["step"] = snap["step"]
    g.attrs["time"] = snap["time"]
    g.attrs["n_particles"] = snap["id"].shape[0]
    g.attrs["n_bonds"] = int((snap["bond_broken"] < 0).sum())
    g.attrs["n_broken"] = int((snap["bond_broken"] >= 0).sum())
    for name in PARTICLE_FIELDS + ROT_FIELDS + BOND_FIELDS:
        if name in snap:
            _write_array(g, name, snap[name])


def _write_index(f) -> None:
    steps = sorted(int(k) for k in f["snap"]) if "snap" in f else []
    times = [float(f[group_name(s)].attrs["time"]) for s in steps]
    for name, data, dtype in (("step", steps, np.int64), ("time", times, np.float64)):
        data = np.asarray(data, dtype)
        if name in f:                   # resized in place (a deleted dataset's space is lost)
            f[name].resize(data.shape)
            f[name][...] = data
        else:
            f.create_dataset(name, data=data, maxshape=(None,), chunks=(1024,),
                             track_times=False)


class SnapshotFile:
    """The snapshots of one run (``path``, usually ``<job>/snapshots.h5``): ``take`` /
    ``commit`` / ``truncate_after`` (module docstring)."""

    def __init__(self, path, every: int, meta: dict | None = None):
        self.path = str(path)
        self.every = int(every)
        self.meta = meta or {}
        self.pending: list[dict] = []
        self._pending_bytes = 0
        self._attrs = None

    def due(self, step: int, total: int) -> bool:
        """A snapshot is taken at step 0, every ``every`` steps and at the last step."""
        return self.every > 0 and (step % self.every == 0 or step == total)

    def take(self, sim) -> None:
        """Keep a copy of the (whole) simulation's state, written at the next commit."""
        if self._attrs is None:
            d = sim.domain
            self._attrs = {"format": FORMAT, "format_version": FORMAT_VERSION,
                           "engine_version": __version__, "particle_type": sim.particle_type,
                           "dt": float(sim.dt), "domain_lo": np.asarray(d.lo, np.float64),
                           "domain_hi": np.asarray(d.hi, np.float64),
                           "periodic_x": bool(d.periodic_x), "two_d": bool(d.two_d),
                           "every": self.every, "meta": json.dumps(self.meta, sort_keys=True),
                           "bond_groups": _bond_groups_json(sim)}
        if self.pending and self.pending[-1]["step"] == sim.step:
            return
        snap = capture(sim)
        self.pending.append(snap)
        self._pending_bytes += sum(v.nbytes for v in snap.values()
                                   if isinstance(v, np.ndarray))
        if self._pending_bytes > MAX_PENDING_BYTES:
            self.commit()

    def commit(self) -> None:
        """Write the pending snapshots: a copy of the file plus them, renamed over it."""
        if not self.pending:
            return
        with atomic_path(self.path) as tmp:
            if os.path.exists(self.path):
                shutil.copyfile(self.path, tmp)
                mode = "r+"
            else:
                mode = "w"
            with h5py.File(tmp, mode, libver=LIBVER, track_order=False) as f:
                if mode == "w":
                    f.attrs.update(self._attrs)
                for snap in self.pending:
                    if group_name(snap["step"]) in f:      # (taken again after a resume)
                        del f[group_name(snap["step"])]
                    _write_snap(f, snap)
                _write_index(f)
        self.pending.clear()
        self._pending_bytes = 0

    def truncate_after(self, step: int) -> None:
        """Drop the snapshots after ``step`` (those of the lost part of a run), pending or
        written; the file is rewritten (atomically) only if it holds any."""
        self.pending = [s for s in self.pending if s["step"] <= step]
        if not os.path.exists(self.path):
            return
        try:
            with h5py.File(self.path, "r") as f:
                steps = f["step"][()] if "step" in f else np.zeros(0, np.int64)
        except OSError as exc:
            raise SnapshotError(f"{self.path}: not a readable snapshot file ({exc})") from None
        if not (steps > step).any():
            return
        keep = steps[steps <= step]
        with atomic_path(self.path) as tmp:
            with h5py.File(self.path, "r") as src, h5py.File(tmp, "w", libver=LIBVER,
                                                           track_order=False) as f:
                f.attrs.update(dict(src.attrs))
                if keep.shape[0]:
                    f.create_group("snap", track_order=False)
                for s in keep:
                    src.copy(src[group_name(s)], f["snap"], name=f"{int(s):010d}")
                _write_index(f)


class SnapshotReader:
    """Read a snapshot file: ``steps``, ``times``, ``attrs``, ``bond_groups`` and
    ``snapshot(step) -> {field: array}``. Raises SnapshotError (one line) for a file that is
    not one."""

    def __init__(self, path):
        self.path = str(path)
        try:
            f = h5py.File(self.path, "r")
        except (OSError, ValueError) as exc:
            raise SnapshotError(f"{self.path}: not a readable snapshot file ({exc})") from None
        with f:
            if f.attrs.get("format") != FORMAT:
                raise SnapshotError(f"{self.path}: not a dembatch snapshot file (format "
                                    f"{f.attrs.get('format')!r})")
            if int(f.attrs.get("format_version", -1)) > FORMAT_VERSION:
                raise SnapshotError(f"{self.path}: snapshot format version "
                                    f"{int(f.attrs['format_version'])} is newer than this "
                                    f"dembatch reads ({FORMAT_VERSION}); upgrade dembatch")
            self.attrs = dict(f.attrs)
            self.steps = f["step"][()] if "step" in f else np.zeros(0, np.int64)
            self.times = f["time"][()] if "time" in f else np.zeros(0)
        self.bond_groups = json.loads(self.attrs.get("bond_groups", "[]"))
        self.rotational = self.attrs.get("particle_type") == "RotSphere"

    def snapshot(self, step: int) -> dict:
        if int(step) not in set(self.steps.tolist()):
            raise SnapshotError(f"{self.path}: no snapshot at step {step}")
        with h5py.File(self.path, "r") as f:
            g = f[group_name(step)]
            out = {k: g[k][()] for k in g}
            out.update(step=int(g.attrs["step"]), time=float(g.attrs["time"]))
        return out


def read_snapshots(path) -> list[dict]:
    """Every snapshot of a file, in step order (small files; see SnapshotReader)."""
    r = SnapshotReader(path)
    return [r.snapshot(s) for s in r.steps]
