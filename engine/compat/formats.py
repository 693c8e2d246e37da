"""ESyS-Particle 2.3.5's field-saver file formats (seed Appendix C), as text.

Every function here turns one saved step's data into the text ESyS writes for it, byte for
byte; the savers (engine/compat/fieldsavers.py, and the interaction savers) own the files.
Measured on ESyS 2.3.5 (tests/data/esys_savers/) and read from its Fields/*Master.cpp.

Numbers
  ``num(x)``   a double through a default C++ ostream: 6 significant digits, ``%g``
               ("0.1", "1e-05", "-0", "1e+06", "inf", "-nan"). Particle, triangle and
               interaction values.
  ``sci10(x)`` ``%.10e``: wall fields (WallFieldMaster sets scientific, precision 10) and the
               interaction SUM/MAX.
  ``vec(v)``   a Vec3: its three components joined by one blank (no trailing blank).
  Particle ids in RAW_WITH_ID / RAW_WITH_POS_ID / triangle RAW are ints (``%d``); the *field*
  "id" is a double and goes through ``num`` ("1e+06" for id 1000000).

Formats (one line per saved step appended to ``fileName``, or one file per saved step named
``numbered_name(fileName, n, fmt)`` = ``<fileName>.<n><suffix>``, n = 0, 1, ... counting this
saver's files, suffix ".dat" for RAW*, ".dx", ".pov")
  SUM          one line: the sum (``line``). Particle scalars are summed per worker, then over
               workers; vectors component-wise in id order.
  MAX          one line: the largest scalar; for vectors the vector of largest norm (the first
               one in id order on ties).
  RAW_SERIES   one line: every value (``num`` or a Vec3) followed by two blanks, in id order
               (``raw_series``); walls with ``sci10``.
  RAW2         vectors: ``px py pz vx vy vz`` per particle, id order (``raw2``).
  RAW_WITH_ID  vectors: ``id px py pz vx vy vz`` (``raw_with_id``).
  RAW_WITH_POS_ID  scalars: ``id px py pz r v`` — the radius sits before the value, which
               Appendix C does not say (``raw_with_pos_id``).
  RAW          triangles: ``id v`` or ``id vx vy vz`` per triangle, id order (``raw_id_value``).
               (Particle savers have no RAW in 2.3.5: it prints "writeAsRAW NOT IMPLEMENTED"
               and writes nothing.)
  DX           OpenDX: a 10-line header naming the field and "points = <n>", then
               ``px py pz v`` (or ``... vx vy vz``) per particle (``dx``).
  POV          scalar particle fields: a POV-Ray scene, one sphere per particle (``pov``).
               ESyS 2.3.5 never clears the POV saver's maps and std::map::insert keeps the first
               entry of a key, so every POV file repeats the positions and radii of the first
               saved step (plus particles new since); the value itself is never written.
               Vector savers' POV writes nothing and creates no file.
"""
from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

#: file-name suffix of the formats that write one file per saved step
SUFFIX = {"RAW": ".dat", "RAW2": ".dat", "RAW_WITH_ID": ".dat", "RAW_WITH_POS_ID": ".dat",
          "DX": ".dx", "POV": ".pov"}

#: the formats ESyS 2.3.5 knows (AFieldMaster); SILO is not built into Debian's binary
ALL_FORMATS = ("DX", "POV", "SILO", "SUM", "MAX", "RAW_SERIES", "RAW2", "RAW", "RAW_WITH_ID",
               "RAW_WITH_POS_ID")


def num(x) -> str:
    """A double as a default C++ ostream writes it (precision 6, %g; a NaN with its sign bit
    set, as x86's 0/0 gives, is "-nan" as glibc writes it)."""
    if x != x:
        return "-nan" if math.copysign(1.0, x) < 0 else "nan"
    return "%g" % x


def sci10(x) -> str:
    """A double in scientific notation with 10 digits after the point."""
    return "%.10e" % x


def vec(v, f=num) -> str:
    """A Vec3: three numbers, one blank between them."""
    return f"{f(v[0])} {f(v[1])} {f(v[2])}"


def numbered_name(base: str, n: int, fmt: str) -> str:
    """ESyS's name of a saver's n-th per-step file (n from 0): ``<base>.<n><suffix>``."""
    return f"{base}.{n}{SUFFIX[fmt]}"


def is_vector(values: np.ndarray) -> bool:
    return np.ndim(values) == 2


def line(value, f=num) -> str:
    """SUM / MAX: one value (a float or a Vec3) and a newline."""
    if np.ndim(value) == 1:
        return vec(value, f) + "\n"
    return f(value) + "\n"


def raw_series(values, f=num) -> str:
    """RAW_SERIES: each value (a float, or a row of 3) followed by two blanks; one newline."""
    values = np.asarray(values)
    if values.ndim == 2:
        return "".join(vec(v, f) + "  " for v in values) + "\n"
    return "".join(f(v) + "  " for v in values) + "\n"


def raw2(pos, values) -> str:
    """RAW2 (vector fields): ``px py pz vx vy vz`` per row."""
    return "".join(f"{vec(p)} {vec(v)}\n" for p, v in zip(pos, values))


def raw_with_id(ids, pos, values) -> str:
    """RAW_WITH_ID (vector fields): ``id px py pz vx vy vz`` per row."""
    return "".join(f"{int(i)} {vec(p)} {vec(v)}\n" for i, p, v in zip(ids, pos, values))


def raw_with_pos_id(ids, pos, rad, values) -> str:
    """RAW_WITH_POS_ID (particle scalar fields): ``id px py pz r v`` per row."""
    return "".join(f"{int(i)} {vec(p)} {num(r)} {num(v)}\n"
                   for i, p, r, v in zip(ids, pos, rad, values))


def raw_id_value(ids, values) -> str:
    """RAW of triangle fields: ``id v`` or ``id vx vy vz`` per triangle."""
    values = np.asarray(values)
    if values.ndim == 2:
        return "".join(f"{int(i)} {vec(v)}\n" for i, v in zip(ids, values))
    return "".join(f"{int(i)} {num(v)}\n" for i, v in zip(ids, values))


def dx(field: str, pos, values) -> str:
    """OpenDX: header, then ``px py pz`` and the value(s) per row."""
    values = np.asarray(values)
    kind = "3-vector" if values.ndim == 2 else "scalar"
    head = (f"points = {len(values)}\nformat = ascii\ndependency = positions, positions\n"
            f"interleaving = field\nfield = locations, {field}\n"
            f"structure = 3-vector, {kind}\ntype = float, float  \n"
            f"header =  marker \"Start\\n\"\n\nend\nStart\n")
    if values.ndim == 2:
        rows = (f"{vec(p)} {vec(v)}\n" for p, v in zip(pos, values))
    else:
        rows = (f"{vec(p)} {num(v)}\n" for p, v in zip(pos, values))
    return head + "".join(rows)


def pov(pos: Iterable, rad: Iterable) -> str:
    """POV-Ray scene of spheres (ESyS's fixed camera and light; the value is not written)."""
    head = ("#include \"colors.inc\"\nbackground { color Black }\n camera {\n"
            "location <0, 2, -3>\nlook_at  <0, 1,  2>\n}\n\n"
            "light_source { <2, 4, -3> color White}\n")
    return head + "".join(
        f"sphere {{ <{num(p[0])} , {num(p[1])} , {num(p[2])} > , {num(r)}\n"
        f" texture {{ rgb < 1.0,0.5,0.5 > }} }}\n" for p, r in zip(pos, rad))


# ------------------------------------------------------------ interaction field savers
# (Fields/InteractionFieldMaster.cpp, VectorInteractionFieldMaster.cpp). A saved step is a
# record of arrays (engine.savers.interaction_records): id1, id2, pos1, rad1, pos2, rad2, ipos
# (the interaction's position, ESyS getPos) and value ((n,) or (n, 3)), one row per interaction
# in the order the workers keep them. Every number through ``num``, ids as ints.

def _value(v) -> str:
    return vec(v) if np.ndim(v) == 1 else num(v)


def interaction_raw(rec) -> str:
    """RAW: ``ipx ipy ipz v`` (or ``... vx vy vz``) per interaction."""
    return "".join(f"{vec(p)} {_value(v)}\n" for p, v in zip(rec["ipos"], rec["value"]))


def interaction_raw2(rec) -> str:
    """RAW2: ``p1x p1y p1z r1 p2x p2y p2z r2 ipx ipy ipz v`` per interaction."""
    return "".join(f"{vec(a)} {num(ra)} {vec(b)} {num(rb)} {vec(p)} {_value(v)}\n"
                   for a, ra, b, rb, p, v in zip(rec["pos1"], rec["rad1"], rec["pos2"],
                                                 rec["rad2"], rec["ipos"], rec["value"]))


def interaction_raw_with_id(rec) -> str:
    """RAW_WITH_ID: ``id1 id2 ipx ipy ipz v`` per interaction."""
    return "".join(f"{int(i)} {int(j)} {vec(p)} {_value(v)}\n"
                   for i, j, p, v in zip(rec["id1"], rec["id2"], rec["ipos"], rec["value"]))


def interaction_raw_with_pos_id(rec) -> str:
    """RAW_WITH_POS_ID: ``id1 id2 p1x p1y p1z p2x p2y p2z ipx ipy ipz v`` per interaction."""
    return "".join(f"{int(i)} {int(j)} {vec(a)} {vec(b)} {vec(p)} {_value(v)}\n"
                   for i, j, a, b, p, v in zip(rec["id1"], rec["id2"], rec["pos1"], rec["pos2"],
                                               rec["ipos"], rec["value"]))


INTERACTION_WRITERS = {"RAW": interaction_raw, "RAW2": interaction_raw2,
                       "RAW_WITH_ID": interaction_raw_with_id,
                       "RAW_WITH_POS_ID": interaction_raw_with_pos_id}
