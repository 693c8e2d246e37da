"""Reader/writer for GenGeo / ESyS-Particle ``.geo`` geometry files ("LSMGeometry 1.2").

Format, as written by GenGeo 1.4 ``MNTable3D.write(name, 1)`` (checked against files produced
by Debian's python3-gengeo, see tests/data/geo/) and read by ESyS-Particle
(Geometry/GeometryInfo.cpp ``GeometryInfo::Impl::read``, Parallel/GeometryReader.{h,cpp})::

    LSMGeometry 1.2
    BoundingBox xmin ymin zmin xmax ymax zmax
    PeriodicBoundaries px py pz                  (0/1 flags)
    Dimension 3D                                 (or 2D)
    BeginParticles
    Simple
    <number of particles>
    x y z r id tag                               (one line per particle)
    EndParticles
    BeginConnect
    <number of bonds>
    id1 id2 tag                                  (one line per bond)
    EndConnect

Numbers are C++ ``ostream`` output with ``setprecision(10)``, i.e. ``"%.10g"``.  GenGeo's 2D
table (MNTable2D) writes the bounding box as ``BoundingBox xmin ymin 0.0 xmax ymax 0.0 `` (z
as the literal ``0.0`` and a trailing blank), which :func:`write_geo` reproduces for
``dim="2D"``.  GenGeo writes bonds with ``id1 < id2`` sorted by ``(id1, id2)``; particle ids need
not be contiguous.

Reading follows ESyS: the header may be ``LSMGeometry`` version 1.1 (no ``Dimension`` line,
treated as 2D), 1.2, or 1.3 (followed by a ``GengeoVersion <version> <revision>`` line);
``Dimension`` accepts ``2D``/``2d``/``3D``/``3d``.  ESyS computes the particle mass from such a
file as ``pi r^2`` (2D) or ``4/3 pi r^3`` (3D) (GeometryReader.h ``ParticleIterator``).
The reader is line-based (blank lines are ignored) and strict: any structural or numeric
problem raises a one-line ``ValueError("<path>:<line>: ...")`` and nothing is returned.
"""

from __future__ import annotations

import gc
import math
import os

import numpy as np

__all__ = ["read_geo", "write_geo"]

_VERSIONS = (1.1, 1.2, 1.3)


class _Lines:
    """Cursor over the non-blank lines of a file, remembering 1-based line numbers."""

    def __init__(self, path: str, text: str):
        self.path = path
        raw = text.splitlines()
        self.items = [(k + 1, tok) for k, ln in enumerate(raw) if (tok := ln.split())]
        self.pos = 0
        self.last_line = len(raw)

    def error(self, lineno: int, msg: str) -> ValueError:
        return ValueError(f"{self.path}:{lineno}: {msg}")

    def next(self, what: str) -> tuple[int, list[str]]:
        if self.pos >= len(self.items):
            raise self.error(self.last_line + 1, f"unexpected end of file, expected {what}")
        item = self.items[self.pos]
        self.pos += 1
        return item

    def keyword(self, word: str, nargs: int) -> tuple[int, list[str]]:
        """Next line must be ``word`` followed by exactly ``nargs`` tokens."""
        lineno, tok = self.next(f"'{word}'")
        if tok[0] != word:
            raise self.error(lineno, f"expected '{word}', got '{tok[0]}'")
        if len(tok) != nargs + 1:
            raise self.error(lineno, f"'{word}' needs {nargs} value(s), got {len(tok) - 1}")
        return lineno, tok[1:]

    def count(self, what: str) -> int:
        lineno, tok = self.next(f"the number of {what}")
        if len(tok) != 1:
            raise self.error(lineno, f"expected the number of {what}, got '{' '.join(tok)}'")
        try:
            val = int(tok[0])
        except ValueError:
            raise self.error(lineno, f"number of {what} is not an integer: '{tok[0]}'") from None
        if val < 0:
            raise self.error(lineno, f"number of {what} must be >= 0, got {val}")
        return val


def _float(lines: _Lines, lineno: int, s: str, what: str) -> float:
    try:
        v = float(s)
    except ValueError:
        raise lines.error(lineno, f"{what} is not a number: '{s}'") from None
    if not math.isfinite(v):
        raise lines.error(lineno, f"{what} is not finite: '{s}'")
    return v


def _table(lines: _Lines, count: int, ncol: int, what: str, end_word: str) -> tuple[list, list]:
    """Read ``count`` rows of ``ncol`` tokens; returns (linenos, rows)."""
    block = lines.items[lines.pos:lines.pos + count]
    bad = [k for k, (_, tok) in enumerate(block) if len(tok) != ncol]
    if bad:
        lineno, tok = block[bad[0]]
        if tok[0] == end_word:
            raise lines.error(lineno, f"found '{end_word}' after {bad[0]} {what} lines, "
                                      f"header says {count}")
        raise lines.error(lineno, f"{what} line needs {ncol} values, got {len(tok)}")
    if len(block) < count:
        raise lines.error(lines.last_line + 1, f"unexpected end of file, expected {what} line "
                                               f"({count} expected, got {len(block)})")
    lines.pos += count
    return [ln for ln, _ in block], [tok for _, tok in block]


def _convert(lines: _Lines, linenos, rows, cols, dtype, names):
    """Convert the given columns of ``rows`` to ``dtype``; error names the first bad line."""
    if not rows:
        return np.zeros((0, len(cols)), dtype=dtype)
    arr = np.array(rows)[:, cols]
    try:
        out = arr.astype(dtype)
        if dtype is np.float64 and not np.all(np.isfinite(out)):
            raise ValueError
        return out
    except (ValueError, OverflowError):
        pass
    # slow path: locate the offending value
    for lineno, row in zip(linenos, arr.tolist()):
        for name, v in zip(names, row):
            if dtype is np.int64:
                try:
                    val = int(v)
                except ValueError:
                    raise lines.error(lineno, f"{name} is not an integer: '{v}'") from None
                if not -(2**63) <= val < 2**63:
                    raise lines.error(lineno, f"{name} is out of range: '{v}'")
            else:
                _float(lines, lineno, v, name)
    raise lines.error(linenos[0], "unreadable values")  # pragma: no cover


def read_geo(path) -> dict:
    """Read a GenGeo/ESyS ``.geo`` file.

    Returns a dict with ``pos`` (n, 3) float64, ``rad`` (n,) float64, ``id`` (n,) int64,
    ``tag`` (n,) int64, ``bond_id1``/``bond_id2``/``bond_tag`` (m,) int64 (file order),
    ``bbox_min``/``bbox_max`` (3,) float64, ``periodic`` (3-tuple of bool), ``dim`` ('2D' or
    '3D') and ``version`` (float, e.g. 1.2).  Raises ``ValueError`` (one line, naming the file
    and line number) for a missing/unreadable file or any malformed content.
    """
    spath = os.fspath(path)
    try:
        with open(spath, encoding="utf-8") as fh:
            text = fh.read()
    except OSError as exc:
        raise ValueError(f"{spath}: cannot read geometry file: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise ValueError(f"{spath}:1: not a text (UTF-8) geometry file") from None

    gc_was_enabled = gc.isenabled()
    gc.disable()  # many small lists: keep the cyclic GC from rescanning them (big files)
    try:
        return _parse(spath, text)
    finally:
        if gc_was_enabled:
            gc.enable()


def _parse(spath: str, text: str) -> dict:
    lines = _Lines(spath, text)

    # --- header -------------------------------------------------------------------------------
    lineno, tok = lines.next("'LSMGeometry <version>' header")
    if tok[0] != "LSMGeometry":
        raise lines.error(lineno, f"unrecognised file type '{tok[0]}', expected 'LSMGeometry'")
    if len(tok) != 2:
        raise lines.error(lineno, "header must be 'LSMGeometry <version>'")
    try:
        version = float(tok[1])
    except ValueError:
        raise lines.error(lineno, f"geometry file version is not a number: '{tok[1]}'") from None
    match = [v for v in _VERSIONS if abs(version - v) < 1e-6]
    if not match:
        raise lines.error(lineno, f"unsupported LSMGeometry version {tok[1]} "
                                  "(only 1.1, 1.2, 1.3 can be read)")
    version = match[0]

    lineno, vals = lines.keyword("BoundingBox", 6)
    bb = np.array([_float(lines, lineno, v, "BoundingBox value") for v in vals])
    bbox_min, bbox_max = bb[:3].copy(), bb[3:].copy()

    lineno, vals = lines.keyword("PeriodicBoundaries", 3)
    periodic = []
    for v in vals:
        if v not in ("0", "1"):
            raise lines.error(lineno, f"PeriodicBoundaries flags must be 0 or 1, got '{v}'")
        periodic.append(v == "1")

    if version >= 1.2:
        lineno, vals = lines.keyword("Dimension", 1)
        if vals[0] in ("2D", "2d"):
            dim = "2D"
        elif vals[0] in ("3D", "3d"):
            dim = "3D"
        else:
            raise lines.error(lineno, f"Dimension must be 2D or 3D, got '{vals[0]}'")
    else:
        dim = "2D"  # ESyS treats version 1.1 files as 2D
    if version == 1.3:
        lines.keyword("GengeoVersion", 2)

    # --- particles ----------------------------------------------------------------------------
    lines.keyword("BeginParticles", 0)
    lineno, tok = lines.next("particle type 'Simple'")
    if tok != ["Simple"]:
        raise lines.error(lineno, f"unsupported particle type '{' '.join(tok)}', "
                                  "expected 'Simple'")
    n = lines.count("particles")
    plines, prows = _table(lines, n, 6, "particle", "EndParticles")
    lines.keyword("EndParticles", 0)

    # --- connections --------------------------------------------------------------------------
    lines.keyword("BeginConnect", 0)
    m = lines.count("bonds")
    blines, brows = _table(lines, m, 3, "bond", "EndConnect")
    lines.keyword("EndConnect", 0)
    if lines.pos < len(lines.items):
        lineno, tok = lines.items[lines.pos]
        raise lines.error(lineno, f"unexpected content after 'EndConnect': '{' '.join(tok)}'")

    # --- conversion and consistency -----------------------------------------------------------
    fl = _convert(lines, plines, prows, [0, 1, 2, 3], np.float64,
                  ["x", "y", "z", "radius"]).reshape(n, 4)
    it = _convert(lines, plines, prows, [4, 5], np.int64, ["particle id", "tag"]).reshape(n, 2)
    pos = np.ascontiguousarray(fl[:, :3])
    rad = np.ascontiguousarray(fl[:, 3])
    pid = np.ascontiguousarray(it[:, 0])
    tag = np.ascontiguousarray(it[:, 1])
    if n:
        bad = np.flatnonzero(rad < 0.0)
        if bad.size:
            raise lines.error(plines[bad[0]], f"negative radius {rad[bad[0]]!r}")
        srt = np.argsort(pid, kind="stable")
        dup = np.flatnonzero(pid[srt][1:] == pid[srt][:-1])
        if dup.size:
            second = srt[dup + 1].min()
            raise lines.error(plines[second], f"duplicate particle id {pid[second]}")

    bd = _convert(lines, blines, brows, [0, 1, 2], np.int64,
                  ["bond id1", "bond id2", "bond tag"]).reshape(m, 3)
    b1 = np.ascontiguousarray(bd[:, 0])
    b2 = np.ascontiguousarray(bd[:, 1])
    btag = np.ascontiguousarray(bd[:, 2])
    if m:
        known = np.isin(b1, pid) & np.isin(b2, pid)
        bad = np.flatnonzero(~known)
        if bad.size:
            k = bad[0]
            missing = b1[k] if not np.isin(b1[k], pid) else b2[k]
            raise lines.error(blines[k], f"bond refers to missing particle id {missing}")
        self_b = np.flatnonzero(b1 == b2)
        if self_b.size:
            raise lines.error(blines[self_b[0]], f"bond connects particle {b1[self_b[0]]} "
                                                 "to itself")

    return {
        "pos": pos,
        "rad": rad,
        "id": pid,
        "tag": tag,
        "bond_id1": b1,
        "bond_id2": b2,
        "bond_tag": btag,
        "bbox_min": bbox_min,
        "bbox_max": bbox_max,
        "periodic": tuple(periodic),
        "dim": dim,
        "version": version,
    }


# ----------------------------------------------------------------------------------------------
# writer
# ----------------------------------------------------------------------------------------------
def _int_array(value, n, name):
    arr = np.asarray(value)
    if arr.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {arr.shape}")
    if n and not np.issubdtype(arr.dtype, np.integer):
        raise ValueError(f"{name} must be integers, got dtype {arr.dtype}")
    return arr.astype(np.int64)


def write_geo(path, pos, rad, ids=None, tags=None, bond_id1=None, bond_id2=None, bond_tag=None,
              bbox_min=None, bbox_max=None, periodic=(False, False, False), dim="3D",
              precision=10) -> None:
    """Write a ``LSMGeometry 1.2`` file exactly as GenGeo's ``MNTable3D.write(name, 1)`` does.

    ``ids`` default to ``0..n-1``, ``tags`` to 0, no bonds; ``bbox_min``/``bbox_max`` default
    to the particles' bounding box (``min(pos - r)``, ``max(pos + r)``).  Particles and bonds
    are written in the given order (GenGeo itself writes bonds sorted with ``id1 < id2``, which
    is what :func:`~engine.geometry.connections.find_connections` returns).  ``dim="2D"``
    writes GenGeo's MNTable2D bounding-box line.  Numbers use ``"%.{precision}g"`` (GenGeo:
    10 significant digits; use 17 for a bit-exact round trip of arbitrary doubles).
    """
    spath = os.fspath(path)
    try:
        p = np.asarray(pos, dtype=np.float64)
        r = np.asarray(rad, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError("pos and rad must be numeric arrays") from None
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"pos must have shape (n, 3), got {p.shape}")
    n = p.shape[0]
    if r.shape != (n,):
        raise ValueError(f"rad must have shape ({n},), got {r.shape}")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(r))):
        raise ValueError("pos and rad must be finite")
    if np.any(r < 0.0):
        raise ValueError("rad must be >= 0")
    pid = np.arange(n, dtype=np.int64) if ids is None else _int_array(ids, n, "ids")
    if np.unique(pid).size != n:
        raise ValueError("ids must be unique")
    tg = np.zeros(n, dtype=np.int64) if tags is None else _int_array(tags, n, "tags")

    if bond_id1 is None and bond_id2 is None:
        if bond_tag is not None and np.size(bond_tag) != 0:
            raise ValueError("bond_tag given without bond_id1/bond_id2")
        b1 = b2 = bt = np.zeros(0, dtype=np.int64)
    else:
        if bond_id1 is None or bond_id2 is None:
            raise ValueError("bond_id1 and bond_id2 must be given together")
        m = np.asarray(bond_id1).reshape(-1).size
        b1 = _int_array(np.asarray(bond_id1).reshape(-1), m, "bond_id1")
        b2 = _int_array(np.asarray(bond_id2).reshape(-1), m, "bond_id2")
        if bond_tag is None:
            bt = np.zeros(m, dtype=np.int64)
        elif np.ndim(bond_tag) == 0:
            bt = np.full(m, int(bond_tag), dtype=np.int64)
        else:
            bt = _int_array(np.asarray(bond_tag).reshape(-1), m, "bond_tag")
        if m and not (np.all(np.isin(b1, pid)) and np.all(np.isin(b2, pid))):
            raise ValueError("bond_id1/bond_id2 refer to particle ids that are not in ids")

    if n:
        lo_default = (p - r[:, None]).min(axis=0)
        hi_default = (p + r[:, None]).max(axis=0)
    else:
        lo_default = hi_default = np.zeros(3)
    lo = lo_default if bbox_min is None else np.asarray(bbox_min, dtype=np.float64).reshape(-1)
    hi = hi_default if bbox_max is None else np.asarray(bbox_max, dtype=np.float64).reshape(-1)
    if lo.size != 3 or not np.all(np.isfinite(lo)):
        raise ValueError(f"bbox_min must be 3 finite numbers, got {bbox_min!r}")
    if hi.size != 3 or not np.all(np.isfinite(hi)):
        raise ValueError(f"bbox_max must be 3 finite numbers, got {bbox_max!r}")
    per = tuple(periodic)
    if len(per) != 3 or not all(isinstance(v, (bool, np.bool_)) or v in (0, 1) for v in per):
        raise ValueError(f"periodic must be 3 booleans, got {periodic!r}")
    if dim not in ("2D", "3D"):
        raise ValueError(f"dim must be '2D' or '3D', got {dim!r}")
    if isinstance(precision, bool) or not isinstance(precision, int) or not 1 <= precision <= 17:
        raise ValueError(f"precision must be an integer in [1, 17], got {precision!r}")

    f = f"%.{precision}g"

    def num(v):
        return f % v

    if dim == "2D":  # GenGeo MNTable2D: z written as the literal 0.0, trailing blank
        def z2(v):
            return "0.0" if v == 0.0 else num(v)
        bbox = f"BoundingBox {num(lo[0])} {num(lo[1])} {z2(lo[2])} " \
               f"{num(hi[0])} {num(hi[1])} {z2(hi[2])} "
    else:
        bbox = "BoundingBox " + " ".join(num(v) for v in (*lo, *hi))

    out = [
        "LSMGeometry 1.2",
        bbox,
        "PeriodicBoundaries " + " ".join("1" if v else "0" for v in per),
        f"Dimension {dim}",
        "BeginParticles",
        "Simple",
        str(n),
    ]
    pfmt = f"{f} {f} {f} {f} %d %d"
    out.extend(pfmt % (p[k, 0], p[k, 1], p[k, 2], r[k], pid[k], tg[k]) for k in range(n))
    out.append("EndParticles")
    out.append("BeginConnect")
    out.append(str(b1.size))
    out.extend(f"{b1[k]} {b2[k]} {bt[k]}" for k in range(b1.size))
    out.append("EndConnect")
    text = "\n".join(out) + "\n"
    try:
        with open(spath, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
    except OSError as exc:
        raise ValueError(f"{spath}: cannot write geometry file: {exc.strerror or exc}") from None
