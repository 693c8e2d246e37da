"""ESyS-Particle 2.3.5's post-processing tools grainextract and fracextract on CheckPointer files.

Input: the text snapshots of ``createCheckPointer(CheckPointPrms(prefix, ...))`` (written by
ESyS-Particle or by ``dembatch esys``, engine/compat/snapshot.py): per saved step t a header
``<prefix>_t=<t>_0.txt`` naming the data files (one per worker) that hold the particles and
the bonded groups. The algorithms are engine/fragments.py's; this module reads the files the
way the tools read them and writes the tools' output formats (C++ stream output: 6
significant digits, ``%g``).

Differences from the 2.3.5 tools, on purpose:

- Headers written by ESyS-Particle 2.3.5 itself (the Debian binary) have an empty revision on
  their version line (``ESyS-Particle_2.3.4_bzr_rev.`` and nothing after it); the tools expect
  a number there, stop parsing and find no data files (measured: "nr. of filenames: 0", empty
  output). Here the data-file names are the tokens after ``Dimension 3D`` whatever the version
  line holds.
- Data-file names are taken relative to the header's directory (the tools open them relative
  to the working directory).
- A missing header or data file is an error naming the step (the tools read nothing and write
  empty output).
- fracextract without ``-rot`` on RotSphere files (29 fields a particle) misreads them
  (measured: 1 particle, no bonds, empty output); here that is an error saying to give
  ``-rot`` (and ``-rot`` on NRotSphere files likewise).
- grainextract reads every particle line as a RotSphere line and so misreads NRotSphere
  snapshots (measured: 4 particles of 126, no bonds); here both are read.

Kept as the tools do: grainextract reads every ``Bonded``/``RotBonded`` group; fracextract
without ``-rot`` only the first group and only if it is ``Bonded``, with ``-rot`` every
``Bonded``/``RotBonded`` group, with ``-rot -tag T`` only the first group and only bonds with a
particle of tag T (and positions of tag-T particles only); ``-tag`` without ``-rot`` filters
nothing (the tool's readFileTagged ignores the tag); ``-ip`` (initial positions) acts only with
``-rot``. fracextract keeps radii in single precision (float32) and compares bonds as
(id1, id2, tag) triples between consecutive snapshots: a bond in the earlier and not in the
later one is broken at the later step, evaluated on the later snapshot's particles, and left
out if one of its particles is gone.
"""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from engine.compat.snapshot import read_snapshot
from engine.fragments import Cracks, Fragments, find_cracks, find_fragments

__all__ = ["Frame", "fracextract", "grainextract_fragments", "header_path", "prob_dist",
           "read_frame", "write_atomic"]


def write_atomic(path, text: str) -> None:
    """Write ``text`` to ``path`` through ``path.tmp`` and a rename (never half-written)."""
    path = str(path)
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)


def g6(v) -> str:
    """A double as a C++ stream writes it by default (precision 6)."""
    return "%g" % v


def _vec(v) -> str:
    return " ".join(g6(c) for c in v)


def header_path(prefix: str, step: int) -> str:
    return f"{prefix}_t={int(step)}_0.txt"


@dataclass
class Frame:
    """One snapshot, every data file merged: arrays in file order."""

    step: int | None
    id: np.ndarray
    tag: np.ndarray
    pos: np.ndarray
    pos0: np.ndarray
    rad: np.ndarray
    mass: np.ndarray
    rot: bool
    groups: list  # [(type, (k, 3) int array of id1 id2 tag)], in file order, per data file


def _data_files(header: str) -> tuple[int, list[str]]:
    try:
        tokens = Path(header).read_text().split()
    except OSError as exc:
        raise FileNotFoundError(f"{header}: cannot read ({exc.strerror})") from None
    version = int(tokens[1]) if len(tokens) > 1 and tokens[0] == "V" else 0
    try:
        k = tokens.index("Dimension") + 2
    except ValueError:
        raise ValueError(f"{header}: not an ESyS snapshot header (no 'Dimension' line)") from None
    base = Path(header).parent
    return version, [str(base / t) for t in tokens[k:]]


def read_frame(header: str, step: int | None = None) -> Frame:
    """Read the header ``header`` (``<prefix>_t=<t>_0.txt``) and every data file it names."""
    if step is None:
        m = re.search(r"_t=(\d+)_0\.txt$", str(header))
        step = int(m.group(1)) if m else None
    version, files = _data_files(header)
    if version not in (2, 3):
        raise ValueError(f"{header}: checkpoint version {version} not supported (ESyS 2.3.5 "
                         f"writes V 3)")
    if not files:
        raise ValueError(f"{header}: names no data files")
    parts, groups = [], []
    for f in files:
        if not os.path.exists(f):
            where = f" of step {step}" if step is not None else ""
            raise FileNotFoundError(f"{f}: data file{where} missing (named by {header})")
        s = read_snapshot(f)
        parts.append(s)
        groups.append(s["bonds"])
    rots = {("quat" in s) for s in parts if s["id"].shape[0]}

    def cat(k):
        return np.concatenate([s[k] for s in parts])
    return Frame(step=step, id=cat("id"), tag=cat("tag"), pos=cat("pos").reshape(-1, 3),
                 pos0=cat("pos0").reshape(-1, 3), rad=cat("rad"), mass=cat("mass"),
                 rot=(True in rots), groups=groups)


# --------------------------------------------------------------------------- grainextract

def grainextract_fragments(frame: Frame, mintag: int = -1, maxtag: int = 2**31 - 1,
                           btag: int = -1) -> tuple[Fragments, np.ndarray]:
    """grainextract's graph: particles with mintag <= tag <= maxtag, the bonds of every
    Bonded/RotBonded group (only bond tag ``btag`` unless it is -1) between two of them.
    Returns the fragments and the positions of their particles (rows as ``Fragments.ids``)."""
    sel = (frame.tag >= mintag) & (frame.tag <= maxtag)
    bonds = [b for per_file in frame.groups for kind, b in per_file
             if kind in ("Bonded", "RotBonded")]
    b = np.concatenate(bonds) if bonds else np.zeros((0, 3), dtype=np.int64)
    if btag != -1:
        b = b[b[:, 2] == btag]
    ids = frame.id[sel]
    # a particle listed twice (two data files) counts once, with its last values (a std::map)
    uniq, last = np.unique(ids[::-1], return_index=True)
    keep = np.flatnonzero(sel)[::-1][last]
    fr = find_fragments(frame.id[keep], b, masses=frame.mass[keep], radii=frame.rad[keep])
    return fr, frame.pos[keep]


def selected_radii(frame: Frame, mintag: int = -1, maxtag: int = 2**31 - 1) -> np.ndarray:
    """The radii of grainextract_fragments' particles (same rows)."""
    sel = (frame.tag >= mintag) & (frame.tag <= maxtag)
    ids = frame.id[sel]
    _, last = np.unique(ids[::-1], return_index=True)
    return frame.rad[np.flatnonzero(sel)[::-1][last]]


def counts_text(fr: Fragments) -> str:
    return "".join(f"{i} {c}\n" for i, c in enumerate(fr.count))


def masses_text(fr: Fragments) -> str:
    return "".join(f"{i} {g6(m)}\n" for i, m in enumerate(fr.mass))


def list_text(fr: Fragments) -> str:
    order = np.argsort(fr.ids, kind="stable")
    return "".join(f"{fr.ids[k]} {fr.label[k] + 1} {g6(fr.mass[fr.label[k]])}\n" for k in order)


def centres_text(fr: Fragments, pos: np.ndarray) -> str:
    c = fr.centre(pos)
    return "".join(f"{i} {_vec(c[i])}\n" for i in range(fr.n) if fr.mass[i] > 0)


_VTU_HEAD = ('<VTKFile type="UnstructuredGrid" version="0.1">\n<UnstructuredGrid>\n'
             '<Piece NumberOfPoints="{n}" NumberOfCells="0">\n<Points>\n'
             '<DataArray NumberOfComponents="3" type="Float64" format="ascii">\n')
_VTU_TAIL = ('</DataArray>\n</PointData>\n<Cells>\n<DataArray type="Int32" '
             'NumberOfComponents="1" Name="connectivity" format="ascii">\n</DataArray>\n'
             '<DataArray type="UInt8" NumberOfComponents="1" Name="types" format="ascii">\n'
             '</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n')


def _grain_vtu(pos, rad, grainmass=None) -> str:
    out = [_VTU_HEAD.format(n=len(rad))]
    out += [_vec(p) + "\n" for p in pos]
    out.append('</DataArray>\n</Points>\n<PointData Scalars="radius">\n'
               '<DataArray type="Float64" Name="radius" NumberOfComponents="1" '
               'format="ascii">\n')
    out += [g6(r) + "\n" for r in rad]
    if grainmass is not None:
        out.append('</DataArray>\n<DataArray type="Float64" Name="grainmass" '
                   'NumberOfComponents="1" format="ascii">\n')
        out += [g6(m) + "\n" for m in grainmass]
    out.append(_VTU_TAIL)
    return "".join(out)


def all_grains_vtu(fr: Fragments, pos, rad) -> str:
    """grainextract -avtk: every particle (ids ascending) as a point with its radius and its
    grain's mass (``grainmass``), no cells (ASCII VTK XML, the tool's layout)."""
    order = np.argsort(fr.ids, kind="stable")
    return _grain_vtu(np.asarray(pos)[order], np.asarray(rad)[order],
                      fr.mass[fr.label[order]])


def grains_vtu(fr: Fragments, pos, rad, min_mass: float) -> list[str]:
    """grainextract -vtk BASE MINMASS: one file (``BASE.<k>.xml``, k = 0, 1, ...) per grain of
    mass > MINMASS, in grain order: its particles (ids ascending) with their radii."""
    order = np.argsort(fr.ids, kind="stable")
    pos, rad = np.asarray(pos)[order], np.asarray(rad)[order]
    lab = fr.label[order]
    return [_grain_vtu(pos[lab == g], rad[lab == g]) for g in range(fr.n)
            if fr.mass[g] > min_mass]


def _powf(base: float, i: int) -> float:
    return float(np.float32(math.pow(float(np.float32(base)), float(i))))


def prob_dist(samples, minsize: float, maxsize: float, base: float, kind: int,
              weights=None) -> str:
    """grainextract's logarithmic histogram (its ProbDist class) as the text of its ``.p`` file.

    Bins i = 0 .. n-1, n = floor(log(max/min) / log(base)) + 1, bin of a sample s:
    floor(log(s/min) / log(base)). Per non-empty bin, midbin = min (b^i + b^(i+1)) / 2 (b^i in
    single precision, as powf) and: kind 0 (density) ``midbin p midbin p log(midbin) log(p)
    sum count`` with p = count / N / (min b^i (b - 1)); kind 1 (cumulative: a sample counts in
    every bin up to its own) ``midbin c midbin c log(midbin) log(c)``; kind 2 (sieve: a sample
    counts in its bin and all above, with its weight summed) ``midbin count weight
    log(midbin) log(count) log(weight)``."""
    nbins = int(math.log(maxsize / minsize) / math.log(base)) + 1
    edist = [0] * nbins
    vdist = [0.0] * nbins
    nev = 0
    for k, s in enumerate(samples):
        idx = math.log(s / minsize) / math.log(base)
        idx = int(idx)  # C's (long) truncates toward zero
        if kind == 0:
            if 0 <= idx < nbins:
                edist[idx] += 1
                vdist[idx] += s
                nev += 1
        elif kind == 1:
            for i in range(min(idx, nbins - 1) + 1):
                edist[i] += 1
                nev += 1
        else:
            for i in range(max(idx, 0), nbins):
                edist[i] += 1
                vdist[i] += weights[k]
                nev += 1
    out = []
    for i in range(nbins):
        if edist[i] <= 0:
            continue
        bi, bi1 = _powf(base, i), _powf(base, i + 1)
        sizebin = minsize * bi * (base - 1.0)
        midbin = minsize * float(np.float32(np.float32(bi) + np.float32(bi1))) / 2.0
        if kind == 0:
            p = edist[i] / nev / sizebin
            out.append("%8.6e %8.6e %8.6e %8.6e %8.6e %8.6e %8.6e %7d\n" % (
                midbin, p, midbin, p, math.log(midbin), _log(p), vdist[i], edist[i]))
        elif kind == 1:
            p = float(edist[i])
            out.append("%8.6e %8.6e %8.6e %8.6e %8.6e %8.6e\n" % (
                midbin, p, midbin, p, math.log(midbin), _log(p)))
        else:
            out.append("%8.6e %7d %8.6e %8.6e %8.6e %8.6e \n" % (
                midbin, edist[i], vdist[i], math.log(midbin), _log(edist[i]), _log(vdist[i])))
    return "".join(out)


def _log(v: float) -> float:
    return math.log(v) if v > 0 else (-math.inf if v == 0 else math.nan)


def count_dist_text(fr: Fragments) -> str:
    c = np.sort(fr.count)
    return prob_dist([float(v) for v in c], float(c[0]), float(c[-1]), 2.5, 0)


def mass_dist_text(fr: Fragments, base: float, cum: int) -> str:
    m = np.sort(fr.mass)
    return prob_dist(list(m), float(m[0]), float(m[-1]), base, cum)


def diam_dist_text(fr: Fragments, base: float, cum: int) -> str:
    d = np.cbrt(np.sort(fr.mass))
    return prob_dist(list(d), float(d[0]), float(d[-1]), base, cum)


def sieve_dist_text(fr: Fragments, base: float) -> str:
    m = np.sort(fr.mass)
    d = np.cbrt(m)
    return prob_dist(list(d), float(d[0]), float(d[-1]), base, 2, weights=list(m))


def percentile_diameter(fr: Fragments, perc: float) -> float:
    """grainextract -p: cbrt of the mass of the fragment at which the ascending cumulative mass
    first reaches perc % of the total mass."""
    m = np.sort(fr.mass)
    target = perc / 100.0 * float(fr.particle_mass.sum())
    acc, res = 0.0, 0.0
    for v in m:
        if not acc < target:
            break
        acc += v
        res = float(np.cbrt(v))
    return res


# --------------------------------------------------------------------------- fracextract

def _frac_state(frame: Frame, rot: bool, ip: bool, tag: int | None):
    """(ids, pos, rad (float32-rounded), set of bond triples) as fracextract reads a file."""
    header = f"step {frame.step}" if frame.step is not None else "snapshot"
    if frame.id.shape[0] and frame.rot != rot:
        what = "RotSphere" if frame.rot else "NRotSphere"
        fix = "give -rot" if frame.rot else "leave out -rot"
        raise ValueError(f"{header}: the particles are {what}s: {fix}")
    sel = np.ones(frame.id.shape[0], dtype=bool)
    if rot and tag is not None:
        sel = frame.tag == tag
    pos = frame.pos0 if (rot and ip) else frame.pos
    ids, p, r = frame.id[sel], pos[sel], frame.rad[sel].astype(np.float32).astype(np.float64)
    # std::map: the last line of an id wins
    uniq, last = np.unique(ids[::-1], return_index=True)
    k = np.arange(ids.shape[0])[::-1][last]
    ids, p, r = ids[k], p[k], r[k]
    idset = set(ids.tolist())
    bonds = set()
    for per_file in frame.groups:
        groups = per_file if (rot and tag is None) else per_file[:1]
        for kind, b in groups:
            ok = kind in ("Bonded", "RotBonded") if rot else kind == "Bonded"
            if not ok:
                continue
            for id1, id2, t in b.tolist():
                if rot and tag is not None and id1 not in idset and id2 not in idset:
                    continue
                bonds.add((id1, id2, t))
    return ids, p, r, bonds


def fracextract(prefix: str, tstart: int, nt: int, dt: int, rot: bool = False,
                ip: bool = False, tag: int | None = None, on_frame=None) -> Cracks:
    """The broken bonds of the snapshots ``<prefix>_t=<tstart + i dt>_0.txt``, i < nt (nt >= 2):
    a bond in snapshot i-1 and not in snapshot i is a crack at step tstart + i dt, in the order
    of the snapshots and, within one, of (id1, id2, tag). ``on_frame(step, cracks_so_far)``
    is called after each snapshot (fracextract -list)."""
    if nt < 2:
        raise ValueError(f"-t needs N >= 2 snapshots, got {nt}")
    steps = [tstart + i * dt for i in range(nt)]
    missing = [s for s in steps if not os.path.exists(header_path(prefix, s))]
    if missing:
        more = f" (and {len(missing) - 1} more)" if len(missing) > 1 else ""
        raise FileNotFoundError(f"snapshot prefix {prefix!r}: step {missing[0]} missing "
                                f"({header_path(prefix, missing[0])}){more}")
    prev = _frac_state(read_frame(header_path(prefix, steps[0]), steps[0]), rot, ip, tag)
    chunks = []
    for s in steps[1:]:
        cur = _frac_state(read_frame(header_path(prefix, s), s), rot, ip, tag)
        gone = sorted(prev[3] - cur[3])
        b = np.array(gone, dtype=np.int64).reshape(-1, 3)
        c = find_cracks(cur[0], cur[1], cur[2], b[:, :2], np.full(b.shape[0], s), b[:, 2])
        chunks.append(c)
        if on_frame is not None:
            on_frame(s, _concat(chunks))
        prev = cur
    return _concat(chunks)


def select_step(c: Cracks, step: int) -> Cracks:
    """The cracks of ``c`` that broke at ``step``."""
    k = c.step == step
    return Cracks(*(getattr(c, f)[k] for f in
                    ("position", "normal", "size", "distance", "step", "id1", "id2", "tag")))


def _concat(chunks: list[Cracks]) -> Cracks:
    if not chunks:
        z = np.zeros(0)
        zi = np.zeros(0, dtype=np.int64)
        return Cracks(np.zeros((0, 3)), np.zeros((0, 3)), z, z, zi, zi, zi, zi)
    return Cracks(*(np.concatenate([getattr(c, f) for c in chunks]) for f in
                    ("position", "normal", "size", "distance", "step", "id1", "id2", "tag")))


def cracks_text(c: Cracks) -> str:
    """fracextract's text output: ``x y z size step nx ny nz id1 id2`` per crack."""
    return "".join(f"{_vec(c.position[k])} {g6(c.size[k])} {c.step[k]} {_vec(c.normal[k])} "
                   f"{c.id1[k]} {c.id2[k]}\n" for k in range(c.n))


def particle_list_text(c: Cracks) -> str:
    """fracextract -list: ``id count`` - broken bonds per particle so far, ids ascending."""
    ids, counts = np.unique(np.concatenate([c.id1, c.id2]), return_counts=True)
    return "".join(f"{i} {n}\n" for i, n in zip(ids, counts))


def profile_text(c: Cracks, ymin: float, ymax: float, nbin: int) -> str:
    """fracextract -prof: per y bin (centre) the sum of size^2 of its cracks."""
    prof = [0.0] * nbin
    for k in range(c.n):
        b = int(math.floor(nbin * ((c.position[k, 1] - ymin) / (ymax - ymin))))
        if 0 <= b < nbin:
            prof[b] += c.size[k] * c.size[k]
    w = (ymax - ymin) / nbin
    return "".join(f"{g6(ymin + (i + 0.5) * w)} {g6(prof[i])}\n" for i in range(nbin))


def distance_dist_text(c: Cracks, dmin: float, dmax: float, nbin: int) -> str:
    """fracextract -dist: the distribution of the distances between every two cracks of
    ``c`` (the tool writes it for each snapshot over the same file, so what remains is that of
    the last snapshot's new cracks): ``bin_centre fraction`` per bin, fraction of all pairs
    (``-nan`` without a pair, as the tool's 0/0 prints)."""
    dx = (dmax - dmin) / nbin
    hist = [0] * nbin
    total = 0
    p = c.position
    for i in range(c.n):
        for j in range(i + 1, c.n):
            d = p[j] - p[i]
            idx = int(math.floor((math.sqrt(float(d @ d)) - dmin) / dx))
            total += 1
            if 0 <= idx < nbin:
                hist[idx] += 1
    frac = [g6(h / total) if total else "-nan" for h in hist]
    return "".join(f"{g6(dmin + (i + 0.5) * dx)} {frac[i]}\n" for i in range(nbin))


def cracks_vtu(c: Cracks) -> str:
    """fracextract -vtk: an ASCII VTK XML unstructured grid of points (no cells), laid out as
    the tool writes it: point data time (Int32), radius (= size, Float32), distance (Float32),
    normal (Float32, 3) and tag (Int32, the bond tag)."""
    rows = lambda vals: "".join(v + "\n" for v in vals)  # noqa: E731
    out = ['<VTKFile type="UnstructuredGrid" version="0.1">\n', "<UnstructuredGrid>\n",
           f'<Piece NumberOfPoints="{c.n}" NumberOfCells="0">\n', "<Points>\n",
           '<DataArray NumberOfComponents="3" type="Float64" format="ascii">\n',
           rows(_vec(p) for p in c.position), "</DataArray>\n", "</Points>\n",
           '<PointData Scalars="time">\n',
           '<DataArray type="Int32" Name="time" NumberOfComponents="1" format="ascii">\n',
           rows(str(s) for s in c.step), "</DataArray>\n",
           '<DataArray type="Float32" Name="radius" NumberOfComponents="1" format="ascii">\n',
           rows(g6(s) for s in c.size), "</DataArray>\n",
           '<DataArray type="Float32" Name="distance" NumberOfComponents="1" format="ascii">\n',
           rows(g6(s) for s in c.distance), "</DataArray>\n",
           '<DataArray type="Float32" Name="normal" NumberOfComponents="3" format="ascii">\n',
           rows(_vec(n) for n in c.normal), "</DataArray>\n",
           '<DataArray type="Int32" Name="tag" NumberOfComponents="1" format="ascii">\n',
           rows(str(t) for t in c.tag), "</DataArray>\n", "</PointData>\n", "<Cells>\n",
           '<DataArray type="Int32" NumberOfComponents="1" Name="connectivity" '
           'format="ascii">\n', "</DataArray>",
           '<DataArray type="Int32" NumberOfComponents="1" Name="offsets" format="ascii">\n',
           "</DataArray>\n",
           '<DataArray type="UInt8" NumberOfComponents="1" Name="types" format="ascii">\n',
           "</DataArray>\n", "</Cells>\n", "</Piece>\n", "</UnstructuredGrid>\n",
           "</VTKFile>\n"]
    return "".join(out)
