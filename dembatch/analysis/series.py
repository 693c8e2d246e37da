"""Reading a job's saver series (``series.h5``, written by engine/series.py).

One HDF5 group per series, with datasets ``step`` (n,) and ``value`` (n, width) and optional
attributes (e.g. the hopper's ``initial_mass``).

- :func:`read_series` - every series as ``{name: (steps, values)}``
- :func:`read_series_attrs` - the attributes of every series group
- :func:`as_series` - a path or an already read mapping, as a mapping
- :func:`get_series` - one series, checked for its column count
- :func:`align` - the common steps of two series and the rows of each
- :func:`param` - a job parameter as a float, with an optional default
"""
from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np

__all__ = ["align", "as_series", "get_series", "param", "read_series", "read_series_attrs"]


def read_series(path: str | os.PathLike) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every series of a series.h5 as ``{name: (steps int64 (n,), values float64 (n, width))}``."""
    import h5py

    out = {}
    with h5py.File(path, "r") as f:
        for name in f:
            g = f[name]
            if isinstance(g, h5py.Group) and "step" in g and "value" in g:
                steps = np.asarray(g["step"][()], dtype=np.int64)
                values = np.asarray(g["value"][()], dtype=np.float64)
                out[name] = (steps, values.reshape(len(steps), -1))
    return out


def read_series_attrs(path: str | os.PathLike) -> dict[str, dict]:
    """The attributes of every series group of a series.h5, as ``{name: {attr: value}}``."""
    import h5py

    out = {}
    with h5py.File(path, "r") as f:
        for name in f:
            g = f[name]
            if isinstance(g, h5py.Group):
                out[name] = {k: (v.item() if isinstance(v, np.generic) else v)
                             for k, v in g.attrs.items()}
    return out


def as_series(series) -> Mapping[str, tuple[np.ndarray, np.ndarray]]:
    """``series`` itself, or :func:`read_series` of it when it is a path."""
    if isinstance(series, (str, os.PathLike)):
        return read_series(series)
    return series


def get_series(series: Mapping, name: str, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Series ``name`` as (steps int64 (n,), values float64 (n, width)); KeyError if it is
    missing, ValueError if it has another number of columns."""
    if name not in series:
        raise KeyError(f"series {name!r} missing (have: {', '.join(sorted(series)) or 'none'})")
    steps, values = series[name]
    steps = np.asarray(steps, dtype=np.int64).reshape(-1)
    values = np.asarray(values, dtype=np.float64).reshape(len(steps), -1)
    if values.shape[1] != width:
        raise ValueError(f"series {name!r} has {values.shape[1]} columns, expected {width}")
    return steps, values


def align(steps_a: np.ndarray, steps_b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Common steps of two series and the row indices of each."""
    common, ia, ib = np.intersect1d(steps_a, steps_b, assume_unique=False, return_indices=True)
    return common, ia, ib


def wall_rows(series) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(steps, wall positions, wall forces) at the steps both ``wall_position`` and
    ``wall_force`` recorded (6 columns each: bottom x y z, top x y z); ValueError if none."""
    series = as_series(series)
    ps, pos = get_series(series, "wall_position", 6)
    fs, force = get_series(series, "wall_force", 6)
    steps, ip, iforce = align(ps, fs)
    if len(steps) == 0:
        raise ValueError("wall_position and wall_force have no step in common (empty series?)")
    return steps, pos[ip], force[iforce]


def param(params: Mapping, name: str, default=None) -> float:
    """A parameter as a float (``default`` if absent; KeyError if absent without default)."""
    if name in params and params[name] is not None:
        return float(params[name])
    if default is None:
        raise KeyError(f"parameter {name!r} missing")
    return float(default)
