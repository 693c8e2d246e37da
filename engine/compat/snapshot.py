"""ESyS's CheckPointer snapshots (createCheckPointer(CheckPointPrms(...))) in its text format.

At each save step t two files are written: ``<prefix>_t=<t>_0.txt`` (header, 6 significant
digits) and ``<prefix>_t=<t>_1.txt`` (data, 9 significant digits): the particle count, one line
per particle (NRotSphere: 22 fields, RotSphere: 29 — seed tutorial section 2.2.2), the number of
bonded interaction groups, each as its type (RotBonded / Bonded), its bond count and one
``id1 id2 tag`` line per bond, and ``TMIG 0``.
Steps: begin <= t <= end with (t - begin) % incr == 0,
and t == end.
"""
from __future__ import annotations

import gzip
import os
from dataclasses import dataclass

import numpy as np

from engine import __version__

VERSION_LINE = f"ESyS-Particle_2.3.5_compatible_dembatch-{__version__} 0"


def _check_step(name: str, v) -> int:
    if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < 0:
        raise ValueError(f"CheckPointPrms: {name} must be an integer >= 0, got {v!r}")
    return int(v)


@dataclass(frozen=True)
class CheckPointPrms:
    """ESyS CheckPointPrms(fileNamePrefix, beginTimeStep, endTimeStep, timeStepIncr)."""

    fileNamePrefix: str
    beginTimeStep: int
    endTimeStep: int
    timeStepIncr: int

    def __post_init__(self):
        if not isinstance(self.fileNamePrefix, str) or not self.fileNamePrefix:
            raise ValueError(f"CheckPointPrms: fileNamePrefix must be a non-empty string, "
                             f"got {self.fileNamePrefix!r}")
        b = _check_step("beginTimeStep", self.beginTimeStep)
        e = _check_step("endTimeStep", self.endTimeStep)
        i = _check_step("timeStepIncr", self.timeStepIncr)
        if i < 1:
            raise ValueError("CheckPointPrms: timeStepIncr must be >= 1, got 0")
        if e < b:
            raise ValueError(f"CheckPointPrms: endTimeStep ({e}) must be >= beginTimeStep ({b})")

    def is_save_step(self, t: int) -> bool:
        b, e, i = self.beginTimeStep, self.endTimeStep, self.timeStepIncr
        return (b <= t <= e and (t - b) % i == 0) or t == e


def _g(v: float, digits: int) -> str:
    return "%.*g" % (digits, v)


class TextSnapshotter:
    """A saver (``on_step``) writing ESyS snapshot text files for one CheckPointPrms."""

    def __init__(self, prms: CheckPointPrms, num_steps_fn):
        self.prms = prms
        self._num_steps = num_steps_fn

    def on_step(self, sim) -> None:
        if self.prms.is_save_step(sim.step):
            sim = sim.global_simulation()     # several ranks: the whole state, on rank 0
            if sim is None:
                return
            write_snapshot(sim, self.prms.fileNamePrefix, sim.step, self._num_steps())


def write_snapshot(sim, prefix: str, t: int, num_steps: int) -> None:
    d = sim.domain
    header = [
        "V 3", str(num_steps), _g(sim.dt, 6), str(t), VERSION_LINE,
        "BoundingBox " + " ".join(_g(v, 6) for v in (*d.lo, *d.hi)),
        "PeriodicBoundaries %d 0 0" % int(d.periodic_x),
        "Dimension 3D",  # ESyS 2.3.5 writes 3D here also under force2dComputations (measured)
        f"{os.path.basename(prefix)}_t={t}_1.txt",
    ]
    _atomic_write(f"{prefix}_t={t}_0.txt", "\n".join(header))
    p = sim.particles
    sel = np.flatnonzero(sim.inner_mask())
    sel = sel[np.argsort(p.id[sel], kind="stable")]
    lines = [str(sel.shape[0])]
    for k in sel:
        f = [_g(v, 9) for v in p.pos[k]]
        f += [_g(p.rad[k], 9), str(int(p.id[k])), str(int(p.tag[k])), _g(p.mass[k], 9)]
        f += [_g(v, 9) for v in p.pos0[k] - p.circ_shift[k]]
        f += [_g(v, 9) for v in p.pos_rebuild[k]]
        f += [_g(v, 9) for v in p.vel[k]]
        f += [_g(v, 9) for v in p.force[k]]
        f += [_g(v, 9) for v in p.circ_shift[k]]
        if sim.rotational:
            f += [_g(v, 9) for v in p.quat[k]]
            f += [_g(v, 9) for v in p.angvel[k]]
        lines.append(" ".join(f))
    lines.append(str(len(sim.bond_groups)))
    for g in sim.bond_groups:
        lines.append(getattr(g.prms, "snapshot_name", None)
                     or ("RotBonded" if getattr(g.prms, "rotational", False) else "Bonded"))
        lines.append(str(g.n))
        order = np.lexsort((g.id2, g.id1))
        tag = int(g.prms.tag)
        lines.extend(f"{int(g.id1[k])} {int(g.id2[k])} {tag}" for k in order)
    lines.append("TMIG 0")
    _atomic_write(f"{prefix}_t={t}_1.txt", "\n".join(lines) + "\n")


def _atomic_write(path: str, text: str) -> None:
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)


def read_snapshot(data_path: str) -> dict[str, np.ndarray]:
    """Read the particles of an ESyS snapshot data file (``<prefix>_t=<t>_<rank>.txt``).

    Returns arrays: pos, rad, id, tag, mass, pos0 (initial position as written), pos_rebuild,
    vel, force, circ_shift, for RotSphere files quat and angvel, and "bonds": a list of
    (group type, (k, 3) array of id1 id2 tag) per bonded group."""
    opener = gzip.open if str(data_path).endswith(".gz") else open
    with opener(data_path, "rt") as fh:
        lines = fh.read().split("\n")
    try:
        n = int(lines[0])
        rows = np.array([[float(v) for v in lines[1 + k].split()] for k in range(n)])
    except (ValueError, IndexError) as exc:
        raise ValueError(f"{data_path}: not an ESyS snapshot data file ({exc})") from None
    if n == 0:
        rows = np.zeros((0, 22))
    if rows.shape[1] not in (22, 29):
        raise ValueError(f"{data_path}: particle lines have {rows.shape[1]} fields, expected 22 "
                         f"(NRotSphere) or 29 (RotSphere)")
    bonds = []
    k = 1 + n
    try:
        n_groups = int(lines[k])
        k += 1
        for _ in range(n_groups):
            kind = lines[k].strip()
            count = int(lines[k + 1])
            arr = np.array([[int(v) for v in lines[k + 2 + b].split()[:3]] for b in range(count)],
                           dtype=np.int64).reshape(count, 3)
            bonds.append((kind, arr))
            k += 2 + count
    except (ValueError, IndexError):
        raise ValueError(f"{data_path}: line {k + 1}: malformed bonded-group section") from None
    out = {"pos": rows[:, 0:3], "rad": rows[:, 3], "id": rows[:, 4].astype(np.int64),
           "tag": rows[:, 5].astype(np.int64), "mass": rows[:, 6], "pos0": rows[:, 7:10],
           "pos_rebuild": rows[:, 10:13], "vel": rows[:, 13:16], "force": rows[:, 16:19],
           "circ_shift": rows[:, 19:22], "bonds": bonds}
    if rows.shape[1] == 29:
        out["quat"] = rows[:, 22:26]
        out["angvel"] = rows[:, 26:29]
    return out
