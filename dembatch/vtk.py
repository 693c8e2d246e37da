"""VTK XML files for ParaView: a job's snapshots (``dembatch vtk``) and ESyS CheckPointer files
(``dembatch dump2vtk``, ESyS-Particle's tool of the same name, seed tutorial section 3.3.1).

``write_vtu(path, points, point_data, cells, cell_data)`` writes one VTK XML UnstructuredGrid
(.vtu, version 1.0, little-endian, UInt64 headers) with every array in one appended block,
zlib-compressed (vtkZLibDataCompressor) — what ParaView and VisIt read; ``write_pvd`` a
collection of them with their times, so ParaView plays the sequence. Hand-written: the ``vtk``
library is not needed to write them (the tests read them back with it). Every file is written to
a temporary file and renamed into place (engine/atomic.py).

A job's snapshot (``job_frame``): points are the particles in id order, with the point fields
ESyS's dump2vtk writes — radius, particleTag, particleMass, Id, velocity, angular velocity
(RotSphere), displacement (since the start), initial position — and orientation (RotSphere,
quaternion w x y z) and broken bonds (the particle's bonds broken by then); cells are the
particles as vertices (so that a model without bonds shows), then the intact bonds as lines,
with the cell fields bondStrain ((|x1 - x2| - (r1 + r2)) / (r1 + r2), 0 on vertices) and
bondTag (the bond group's tag, -1 on vertices).

ESyS CheckPointer files (``dump2vtk``): the same fields as ESyS's own dump2vtk (no vertices:
cells are the bonds, as there; proc_id: the data file a particle was read from, 1-based),
the same file names (``OUT<frame>.vtu``, frame = i + t0) and, by default, the same values:
ESyS's tool prints every value with 6 significant digits (C++ stream default, measured), and
so do we (``digits``; 17 keeps all the snapshot's 9). Also written: ``OUT.pvd`` with the times
(step x the header's dt).
"""
from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from engine.atomic import atomic_path

VTK_VERTEX = 1
VTK_LINE = 3
BLOCK = 1 << 16          # uncompressed bytes per zlib block
_TYPES = {np.dtype(np.float64): "Float64", np.dtype(np.float32): "Float32",
          np.dtype(np.int32): "Int32", np.dtype(np.int64): "Int64", np.dtype(np.uint8): "UInt8",
          np.dtype(np.int16): "Int16"}


class VtkError(ValueError):
    """Bad input for a VTK conversion; the message is one line."""


# ----------------------------------------------------------------------------- writing
def _compressed(raw: bytes) -> bytes:
    """One array as vtkZLibDataCompressor stores it: header [blocks, block size, size of the
    last block (0 = full)], compressed sizes (UInt64), then the blocks."""
    blocks = [raw[k:k + BLOCK] for k in range(0, len(raw), BLOCK)]
    last = len(raw) % BLOCK
    packed = [zlib.compress(b, 6) for b in blocks]
    header = struct.pack(f"<{3 + len(packed)}Q", len(blocks), BLOCK, last,
                         *(len(p) for p in packed))
    return header + b"".join(packed)


class _Appended:
    def __init__(self):
        self.parts: list[bytes] = []
        self.offset = 0

    def add(self, arr: np.ndarray) -> int:
        data = _compressed(np.ascontiguousarray(arr).astype(arr.dtype.newbyteorder("<"),
                                                            copy=False).tobytes())
        at = self.offset
        self.parts.append(data)
        self.offset += len(data)
        return at


def _array_xml(app: _Appended, name: str | None, arr: np.ndarray) -> str:
    arr = np.asarray(arr)
    comps = 1 if arr.ndim == 1 else arr.shape[1]
    kind = _TYPES.get(arr.dtype)
    if kind is None:
        raise TypeError(f"write_vtu: no VTK type for {arr.dtype} ({name})")
    nm = f" Name={quoteattr(name)}" if name else ""
    return (f'<DataArray type="{kind}"{nm} NumberOfComponents="{comps}" format="appended" '
            f'offset="{app.add(arr)}"/>')


def vtu_bytes(points, point_data: dict, cells: list[np.ndarray], cell_types: np.ndarray,
              cell_data: dict, scalars: str | None = "radius") -> bytes:
    """The bytes of a .vtu file: ``points`` (n, 3); ``point_data`` {name: (n,) or (n, c)};
    ``cells`` the point indices of each cell as a list of arrays, ``cell_types`` (VTK cell
    type per cell); ``cell_data`` {name: array per cell}."""
    points = np.asarray(points, np.float64).reshape(-1, 3)
    n, nc = points.shape[0], len(cell_types)
    conn = np.concatenate(cells).astype(np.int64) if nc else np.zeros(0, np.int64)
    offsets = np.cumsum([len(c) for c in cells], dtype=np.int64) if nc else np.zeros(0, np.int64)
    app = _Appended()
    xml = ['<?xml version="1.0"?>',
           '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
           'header_type="UInt64" compressor="vtkZLibDataCompressor">',
           "<UnstructuredGrid>", f'<Piece NumberOfPoints="{n}" NumberOfCells="{nc}">']
    sc = f" Scalars={quoteattr(scalars)}" if scalars and scalars in point_data else ""
    xml.append(f"<PointData{sc}>")
    for name, arr in point_data.items():
        arr = np.asarray(arr)
        if arr.shape[0] != n:
            raise ValueError(f"write_vtu: point field {name!r} has {arr.shape[0]} rows, "
                             f"expected {n}")
        xml.append(_array_xml(app, name, arr))
    xml.append("</PointData>")
    xml.append("<CellData>")
    for name, arr in cell_data.items():
        if np.asarray(arr).shape[0] != nc:
            raise ValueError(f"write_vtu: cell field {name!r} has {np.asarray(arr).shape[0]} "
                             f"rows, expected {nc}")
        xml.append(_array_xml(app, name, np.asarray(arr)))
    xml.append("</CellData>")
    xml += ["<Points>", _array_xml(app, "Points", points), "</Points>", "<Cells>",
            _array_xml(app, "connectivity", conn), _array_xml(app, "offsets", offsets),
            _array_xml(app, "types", np.asarray(cell_types, np.uint8)), "</Cells>",
            "</Piece>", "</UnstructuredGrid>", '<AppendedData encoding="raw">']
    head = ("\n".join(xml) + "\n_").encode()
    return head + b"".join(app.parts) + b"\n</AppendedData>\n</VTKFile>\n"


def write_vtu(path, points, point_data, cells, cell_types, cell_data,
              scalars: str | None = "radius") -> None:
    data = vtu_bytes(points, point_data, cells, cell_types, cell_data, scalars)
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        fh.write(data)


def write_pvd(path, entries: list[tuple[float, str]]) -> None:
    """A ParaView collection: ``entries`` (time, file name relative to the .pvd)."""
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "<Collection>"]
    lines += [f'<DataSet timestep="{t!r}" group="" part="0" file={quoteattr(f)}/>'
              for t, f in entries]
    lines += ["</Collection>", "</VTKFile>", ""]
    with atomic_path(path) as tmp, open(tmp, "w") as fh:
        fh.write("\n".join(lines))


def _line_cells(i1: np.ndarray, i2: np.ndarray) -> list[np.ndarray]:
    return list(np.stack([i1, i2], axis=1)) if i1.shape[0] else []


def _strain(pos, rad, i1, i2) -> np.ndarray:
    r = rad[i1] + rad[i2]
    return (np.sqrt(((pos[i1] - pos[i2]) ** 2).sum(axis=1)) - r) / r


# ----------------------------------------------------------------------------- jobs
def job_frame(snap: dict, bond_groups: list[dict], rotational: bool) -> tuple:
    """(points, point_data, cells, cell_types, cell_data) of one job snapshot
    (engine/snapshots.py)."""
    ids = snap["id"]
    n = ids.shape[0]
    pos, rad = snap["pos"], snap["rad"]
    pd = {"radius": rad, "particleTag": snap["tag"].astype(np.int32),
          "particleMass": snap["mass"], "Id": ids.astype(np.int32), "velocity": snap["vel"]}
    if rotational:
        pd["angular velocity"] = snap["angvel"]
    pd["displacement"] = snap["disp"]
    pd["initial position"] = pos - snap["disp"]
    if rotational:
        pd["orientation"] = snap["quat"]
    broken = snap["bond_broken"] >= 0
    count = np.zeros(n, np.int32)
    if broken.any():
        for col in ("bond_id1", "bond_id2"):
            k = np.searchsorted(ids, snap[col][broken])
            ok = (k < n) & (ids[np.minimum(k, n - 1)] == snap[col][broken])
            np.add.at(count, k[ok], 1)
    pd["broken bonds"] = count
    intact = ~broken
    k1 = np.searchsorted(ids, snap["bond_id1"][intact])
    k2 = np.searchsorted(ids, snap["bond_id2"][intact])
    ok = (k1 < n) & (k2 < n)
    ok[ok] &= (ids[k1[ok]] == snap["bond_id1"][intact][ok]) & \
        (ids[k2[ok]] == snap["bond_id2"][intact][ok])
    k1, k2 = k1[ok], k2[ok]
    tags = np.array([g["tag"] for g in bond_groups] or [0], np.int32)
    btag = tags[snap["bond_group"][intact][ok].astype(np.int64)] if k1.shape[0] else \
        np.zeros(0, np.int32)
    cells = [np.array([k]) for k in range(n)] + _line_cells(k1, k2)
    types = np.r_[np.full(n, VTK_VERTEX, np.uint8), np.full(k1.shape[0], VTK_LINE, np.uint8)]
    cd = {"bondStrain": np.r_[np.zeros(n), _strain(pos, rad, k1, k2)],
          "bondTag": np.r_[np.full(n, -1, np.int32), btag].astype(np.int32)}
    return pos, pd, cells, types, cd


def job_to_vtk(job, out_dir=None, every: int = 1, echo=None) -> Path:
    """Write the .vtu files of a job's snapshots (every ``every``-th) and ``<job id>.pvd``
    into ``out_dir`` (default ``<job>/vtk``); returns the .pvd's path. VtkError (one line)
    for a job without snapshots."""
    from engine.snapshots import SnapshotError, SnapshotReader
    path = Path(job.snapshots_path)
    if not path.exists():
        raise VtkError(f"{job.id}: no snapshots ({path} does not exist); set snapshot_every "
                       f"= N (steps) in the experiment's [run] table and run the job "
                       f"(new jobs take snapshots by default)")
    try:
        reader = SnapshotReader(path)
    except SnapshotError as exc:
        raise VtkError(str(exc)) from None
    if not reader.steps.shape[0]:
        raise VtkError(f"{job.id}: {path} holds no snapshot yet (they are written at each "
                       f"checkpoint)")
    out = Path(out_dir) if out_dir is not None else job.path / "vtk"
    out.mkdir(parents=True, exist_ok=True)
    entries = []
    for k, (step, t) in enumerate(zip(reader.steps, reader.times)):
        if k % every:
            continue
        snap = reader.snapshot(int(step))
        name = f"{job.id}_{int(step):010d}.vtu"
        write_vtu(out / name, *job_frame(snap, reader.bond_groups, reader.rotational))
        entries.append((float(t), name))
    pvd = out / f"{job.id}.pvd"
    write_pvd(pvd, entries)
    if echo is not None:
        echo(f"{job.id}: {len(entries)} snapshots -> {out}/ ; open {pvd} in ParaView")
    return pvd


# ----------------------------------------------------------------------------- ESyS files
def _header(path: str) -> dict:
    """An ESyS snapshot header file (``<prefix>_t=<t>_0.txt``): version, dt, step and the
    data file names. (ESyS 2.3.5's Debian binary writes its version line without the revision
    number, which its own dump2vtk then fails to read — it writes empty files; we do not need
    that field.)"""
    words = Path(path).read_text().split()
    try:
        if words[0] != "V":
            raise VtkError(f"{path}: a snapshot header without a version (pre-V1 snapshots "
                           f"are not supported)")
        version = int(words[1])
        dt, step = float(words[3]), int(words[4])
        k = words.index("BoundingBox")
        k += 7 + 4          # the box, then PeriodicBoundaries and its three flags
        if k < len(words) and words[k] == "Dimension":      # (geometry version > 1.1)
            k += 2
        files = words[k:]
    except (IndexError, ValueError):
        raise VtkError(f"{path}: not an ESyS snapshot header file") from None
    return {"version": version, "dt": dt, "step": step, "files": files}


def _g(values: np.ndarray, digits: int) -> np.ndarray:
    """``values`` as a C++ stream with precision ``digits`` prints and reads them back."""
    if digits >= 17:
        return np.asarray(values, np.float64)
    flat = np.asarray(values, np.float64).ravel()
    return np.array(["%.*g" % (digits, v) for v in flat.tolist()],
                    dtype=np.float64).reshape(np.shape(values))


def _read_data_files(header_path: str, header: dict, relative: bool) -> tuple[dict, list]:
    from engine.compat.snapshot import read_snapshot
    where = os.path.dirname(header_path)
    parts, bonds = [], []
    for k, name in enumerate(header["files"], start=1):
        path = os.path.join(where, os.path.basename(name)) if relative else name
        if not os.path.exists(path) and not relative:
            alt = os.path.join(where, os.path.basename(name))
            path = alt if os.path.exists(alt) else path
        if not os.path.exists(path):
            raise VtkError(f"snapshot step {header['step']}: data file {path} (named in "
                           f"{header_path}) not found")
        try:
            d = read_snapshot(path)
        except ValueError as exc:
            raise VtkError(str(exc)) from None
        d["proc_id"] = np.full(d["id"].shape[0], k, np.int32)
        parts.append(d)
        for kind, arr in d["bonds"]:
            if kind in ("Bonded", "RotBonded"):
                bonds.append(arr)
    keys = ("pos", "rad", "id", "tag", "mass", "pos0", "vel", "circ_shift", "proc_id",
            "quat", "angvel")
    merged = {}
    for key in keys:
        if all(key in d for d in parts):
            merged[key] = np.concatenate([d[key] for d in parts])
    # ESyS keys its particles by id (a later file's particle replaces an earlier one)
    ids = merged["id"]
    _, last = np.unique(ids[::-1], return_index=True)
    keep = ids.shape[0] - 1 - last
    merged = {k: v[keep] for k, v in merged.items()}
    return merged, bonds


def esys_frame(header_path: str, rot: bool, digits: int = 6, unwrap: bool = False,
               relative: bool = False, xbond_dist: float | None = None) -> tuple:
    """(points, point_data, cells, cell_types, cell_data, time) of one ESyS snapshot, as
    ESyS's dump2vtk (``-rot``: RotSphere files) makes them."""
    header = _header(header_path)
    p, bond_lists = _read_data_files(header_path, header, relative)
    if rot and "quat" not in p:
        raise VtkError(f"{header_path}: -rot given but the snapshot holds NRotSphere "
                       f"particles (no orientation); leave out -rot")
    ids = p["id"]
    pos = p["pos"]
    shown = pos - p["circ_shift"] if unwrap else pos
    pd = {"radius": _g(p["rad"], digits), "particleTag": p["tag"].astype(np.int32),
          "particleMass": _g(p["mass"], digits), "Id": ids.astype(np.int32),
          "velocity": _g(p["vel"], digits)}
    if rot:
        pd["angular velocity"] = _g(p["angvel"], digits)
    pd["displacement"] = _g((pos - p["circ_shift"]) - p["pos0"], digits)
    pd["initial position"] = _g(p["pos0"], digits)
    pd["proc_id"] = p["proc_id"]
    bonds = np.concatenate(bond_lists) if bond_lists else np.zeros((0, 3), np.int64)
    if xbond_dist is not None and bonds.shape[0]:
        k1, k2 = np.searchsorted(ids, bonds[:, 0]), np.searchsorted(ids, bonds[:, 1])
        d = np.sqrt(((pos[k1] - pos[k2]) ** 2).sum(axis=1))
        bonds = bonds[d < xbond_dist]
    k1 = np.searchsorted(ids, bonds[:, 0])
    k2 = np.searchsorted(ids, bonds[:, 1])
    bad = (k1 >= ids.shape[0]) | (k2 >= ids.shape[0])
    bad[~bad] |= (ids[k1[~bad]] != bonds[~bad, 0]) | (ids[k2[~bad]] != bonds[~bad, 1])
    if bad.any():
        b = bonds[int(np.argmax(bad))]
        raise VtkError(f"{header_path}: bond {int(b[0])}-{int(b[1])} refers to a particle "
                       f"that is not in the snapshot")
    cd = {"bondStrain": _g(_strain(pos, p["rad"], k1, k2), digits),
          "bondTag": bonds[:, 2].astype(np.int32)}
    types = np.full(k1.shape[0], VTK_LINE, np.uint8)
    return (_g(shown, digits), pd, _line_cells(k1, k2), types, cd,
            header["step"] * header["dt"])


def dump2vtk(prefix: str, out: str, first: int, count: int, incr: int, rot: bool = False,
             t0: int = 0, digits: int = 6, unwrap: bool = False, relative: bool = False,
             xbond_dist: float | None = None, echo=None) -> list[str]:
    """ESyS dump2vtk -i PREFIX -o OUT [-rot] -t FIRST COUNT INCR: the snapshots at steps
    FIRST + i INCR (i < COUNT) to ``OUT<i + t0>.vtu``, and ``OUT.pvd``. Every header file is
    checked first: a missing one is named (VtkError) before anything is written."""
    if count < 1:
        raise VtkError(f"-t: the number of snapshots must be >= 1, got {count}")
    if incr < 1 and count > 1:
        raise VtkError(f"-t: the step increment must be >= 1, got {incr}")
    steps = [first + i * incr for i in range(count)]
    for s in steps:
        h = f"{prefix}_t={s}_0.txt"
        if not os.path.exists(h):
            raise VtkError(f"snapshot step {s} is missing: {h} not found (-i {prefix} -t "
                           f"{first} {count} {incr} asks for steps {steps[0]} .. {steps[-1]})")
    written, entries = [], []
    for i, s in enumerate(steps):
        *frame, t = esys_frame(f"{prefix}_t={s}_0.txt", rot, digits, unwrap, relative,
                               xbond_dist)
        name = f"{out}{i + t0}.vtu"
        write_vtu(name, *frame)
        written.append(name)
        entries.append((t, os.path.basename(name)))
    write_pvd(f"{out}.pvd" if not out.endswith(("/", os.sep)) else f"{out}frames.pvd",
              entries)
    if echo is not None:
        echo(f"dump2vtk: {len(written)} files {written[0]} .. {written[-1]}")
    return written
