"""Saver series in HDF5: one file per run, one group per series with two chunked, extendable
datasets — ``step`` (int64, (n,)) and ``value`` (float64, (n, width)) — appended as the run
goes. Readable with plain h5py: ``f["out_Force.dat/value"][:]``.

On resume the file is cut back to the checkpoint's step before appending (``truncate_after``),
so a crash between checkpoints leaves neither duplicate nor missing rows. Rows are buffered in
memory and written in blocks; ``flush`` (called before every checkpoint) writes them out.
``export_esys`` writes a series in ESyS's ASCII formats (SUM: one value per line, RAW_SERIES:
one row per step).
"""
from __future__ import annotations

import h5py
import numpy as np

from engine.savers import quantity_width

CHUNK = 4096


class SeriesSink:
    def __init__(self, series: "SeriesFile", name: str, width: int, attrs: dict | None = None):
        self.series = series
        self.name = name
        self.width = width
        self.steps: list[int] = []
        self.rows: list = []
        g = series.h5.require_group(name)
        if "step" not in g:
            g.create_dataset("step", shape=(0,), maxshape=(None,), dtype=np.int64,
                             chunks=(CHUNK,))
            g.create_dataset("value", shape=(0, width), maxshape=(None, width),
                             dtype=np.float64, chunks=(CHUNK, width))
        elif g["value"].shape[1] != width:
            raise ValueError(f"{series.path}: series {name!r} has {g['value'].shape[1]} "
                             f"columns, the saver gives {width}")
        for k, v in (attrs or {}).items():
            g.attrs[k] = v

    def write(self, step: int, value) -> None:
        self.steps.append(step)
        self.rows.append(value)
        if len(self.steps) >= CHUNK:
            self.flush()

    def flush(self) -> None:
        if not self.steps:
            return
        g = self.series.h5[self.name]
        n0 = g["step"].shape[0]
        n1 = n0 + len(self.steps)
        g["step"].resize((n1,))
        g["value"].resize((n1, self.width))
        g["step"][n0:n1] = np.asarray(self.steps, dtype=np.int64)
        g["value"][n0:n1] = np.asarray(self.rows, dtype=np.float64).reshape(-1, self.width)
        self.steps.clear()
        self.rows.clear()


class SeriesFile:
    """The run's series.h5."""

    def __init__(self, path: str):
        self.path = str(path)
        self.h5 = h5py.File(self.path, "a")
        self.sinks: dict[str, SeriesSink] = {}

    def sink(self, name: str, width: int, attrs: dict | None = None) -> SeriesSink:
        """The sink of series ``name``; ``attrs`` are stored on its HDF5 group."""
        if name not in self.sinks:
            self.sinks[name] = SeriesSink(self, name, width, attrs)
        return self.sinks[name]

    def truncate_after(self, step: int) -> None:
        """Drop every row saved after ``step`` (rows of the lost part of a run)."""
        for s in self.sinks.values():
            s.flush()
        for name in self.h5:
            g = self.h5[name]
            if "step" not in g:
                continue
            steps = g["step"][()]
            keep = int(np.searchsorted(steps, step, side="right"))
            g["step"].resize((keep,))
            g["value"].resize((keep, g["value"].shape[1]))
        self.h5.flush()

    def flush(self) -> None:
        for s in self.sinks.values():
            s.flush()
        self.h5.flush()

    def close(self) -> None:
        if self.h5.id.valid:
            self.flush()
            self.h5.close()

    def read(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        self.flush()
        g = self.h5[name]
        return g["step"][()], g["value"][()]


def attach(sim, series: SeriesFile) -> None:
    """Give every saver of ``sim`` a sink in ``series`` (named after the saver)."""
    for s in sim.savers:
        if hasattr(s, "spec"):
            s.sink = series.sink(s.name, quantity_width(sim, s.spec), s.spec.get("attrs"))


def export_esys(series_path: str, name: str, out_path: str, fmt: str = "SUM") -> None:
    """Write series ``name`` in ESyS's ASCII format: SUM (one %.10e per line) or RAW_SERIES
    (each row's values, three per wall followed by a blank, %.10e)."""
    with h5py.File(series_path, "r") as f:
        values = f[name]["value"][()]
    with open(out_path, "w") as out:
        for row in values:
            if fmt == "SUM":
                out.write("%.10e\n" % row[0])
            elif fmt == "RAW_SERIES":
                out.write("".join("".join("%.10e " % c for c in row[k:k + 3]) + " "
                                  for k in range(0, len(row), 3)) + "\n")
            else:
                raise ValueError(f"export format must be SUM or RAW_SERIES, got {fmt!r}")
