"""Analysis of UCS, shear-cell and hopper experiments.

UCS: stress-strain curves, UCS, Young's modulus, bond breakage. Shear cell: bulk friction
mu_bulk(t), its steady mean and sd, dilation. Hopper: discharge curves, steady discharge rate,
t50/t90 and Beverloo's law over an outlet-size sweep.

A job directory ``<root>/<job_id>/`` (written by the jobs layer) holds ``spec.json`` (job_id,
experiment, scenario, params, varied, hash, run, dembatch_version, git_commit), ``state.json``
(status, step, total_steps) and ``series.h5`` (one group per series, datasets ``step`` (n,)
and ``value`` (n, width); see engine/series.py). Only jobs whose status is ``"done"`` are
analysed; any other job is reported as ``not done: <status> at step k of n`` with no metrics.

Functions:

- :func:`read_series` - series.h5 as ``{name: (steps, values)}``
- :func:`ucs_curve` - strain, stress and step of each saved row (tutorial eqs 3.2 and 3.4)
- :func:`ucs_metrics` - UCS, strain at peak, Young's modulus, fractions of bonds broken
- :func:`shear_curve`, :func:`shear_window`, :func:`shear_metrics` - shear cell (tutorial 3.4)
- :func:`hopper_curve`, :func:`hopper_metrics`, :func:`bulk_density`, :func:`beverloo_fit`,
  :func:`beverloo_law` - hopper (tutorial 3.1)
- :func:`read_series_attrs` - the attributes of each series group of a series.h5
- :func:`analyse_job` - one job directory -> one row (dict); branches on spec["scenario"]
- :func:`analyse` - an experiment (or a list of jobs) -> results.csv, summary.csv, summary.md
  and PNG plots in ``<root>/analysis/<experiment>/`` (plus beverloo.csv/.md/.png for a hopper
  sweep of outlet.size); the jobs of one call must share a scenario
- :func:`summary_table` - the summary.md text of an analysis directory

Units are whatever the inputs use (the tutorial's are unit-free). Every file is written
atomically (temporary file in the same directory, then ``os.replace``).
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np

SEED_PARAM = "packing.seed"

#: metrics of one job, in the order of the CSV columns
METRICS = ("ucs", "youngs_modulus", "strain_at_peak", "bonds_broken_at_peak", "bonds_broken_end")

#: metrics that get a PNG of their own (metric vs the first swept non-seed parameter)
PLOTTED_METRICS = ("ucs", "youngs_modulus", "strain_at_peak", "bonds_broken_at_peak")

METRIC_LABELS = {
    "ucs": "UCS (peak stress)",
    "youngs_modulus": "Young's modulus",
    "strain_at_peak": "strain at peak",
    "bonds_broken_at_peak": "fraction of bonds broken at peak",
    "bonds_broken_end": "fraction of bonds broken at end",
}

PROVENANCE = ("dembatch_version", "git_commit", "steps", "ranks", "window")

DEFAULT_WINDOW = (0.1, 0.5)

#: shear cell: metrics of one job, in the order of the CSV columns
SHEAR_METRICS = ("mu_mean", "mu_sd", "dilation", "shear_strain_end", "mu_points")
SHEAR_SUMMARY = ("mu_mean", "mu_sd", "dilation", "shear_strain_end")
SHEAR_PLOTTED = ("mu_mean", "dilation")
DEFAULT_SETTLE_STEPS = 10000

#: hopper: metrics of one job, in the order of the CSV columns
HOPPER_METRICS = ("discharge_rate", "t50", "t90", "discharged_mass", "discharged_count",
                  "bulk_density", "symmetry", "fit_t_start", "fit_t_end", "fit_points")
HOPPER_SUMMARY = ("discharge_rate", "t50", "t90", "discharged_mass")
HOPPER_PLOTTED = ("discharge_rate",)
DEFAULT_FIT_WINDOW = (0.2, 0.8)
DEFAULT_GRAVITY = 9.81
BEVERLOO_PARAM = "outlet.size"
#: swept parameters that enter Beverloo's law itself (not a reason for a separate fit)
BEVERLOO_LAW_PARAMS = (BEVERLOO_PARAM, SEED_PARAM, "packing.min_radius", "packing.max_radius",
                       "gravity", "packing.bulk_density", "symmetry")

METRIC_LABELS.update({
    "mu_mean": "bulk friction mu (steady mean)",
    "mu_sd": "bulk friction mu (steady sd)",
    "dilation": "dilation (top-wall rise)",
    "shear_strain_end": "shear strain at the end of the window",
    "mu_points": "rows in the steady window",
    "discharge_rate": "discharge rate (mass / time)",
    "t50": "t50 (50 % discharged)",
    "t90": "t90 (90 % discharged)",
    "discharged_mass": "discharged mass",
    "discharged_count": "discharged particles",
    "bulk_density": "bulk density",
    "symmetry": "symmetry factor",
    "fit_t_start": "rate fit start time",
    "fit_t_end": "rate fit end time",
    "fit_points": "rate fit rows",
})

#: per scenario: the results.csv metric columns, the metrics averaged in summary.csv/.md,
#: the metrics with a metric-vs-parameter PNG
SCENARIOS = {
    "ucs": {"columns": METRICS, "summary": METRICS, "plotted": PLOTTED_METRICS},
    "shearcell": {"columns": SHEAR_METRICS, "summary": SHEAR_SUMMARY, "plotted": SHEAR_PLOTTED},
    "hopper": {"columns": HOPPER_METRICS, "summary": HOPPER_SUMMARY, "plotted": HOPPER_PLOTTED},
}


# --------------------------------------------------------------------------- curve and metrics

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


def _as_series(series) -> Mapping[str, tuple[np.ndarray, np.ndarray]]:
    if isinstance(series, (str, os.PathLike)):
        return read_series(series)
    return series


def _get(series: Mapping, name: str, width: int) -> tuple[np.ndarray, np.ndarray]:
    if name not in series:
        raise KeyError(f"series {name!r} missing (have: {', '.join(sorted(series)) or 'none'})")
    steps, values = series[name]
    steps = np.asarray(steps, dtype=np.int64).reshape(-1)
    values = np.asarray(values, dtype=np.float64).reshape(len(steps), -1)
    if values.shape[1] != width:
        raise ValueError(f"series {name!r} has {values.shape[1]} columns, expected {width}")
    return steps, values


def _align(steps_a: np.ndarray, steps_b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Common steps of two series and the row indices of each."""
    common, ia, ib = np.intersect1d(steps_a, steps_b, assume_unique=False, return_indices=True)
    return common, ia, ib


def ucs_curve(series, params: Mapping) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Axial strain and stress of a UCS run at every saved step.

    ``series``: a series.h5 path or ``{name: (steps, values)}`` with ``wall_position`` and
    ``wall_force`` (6 columns each: bottom x y z, top x y z; the force is the one the walls
    exert on the particles, so under compression the bottom wall's y is positive and the top
    wall's negative). ``params``: the job's resolved parameters; ``sample.width`` and
    ``sample.depth`` give the cross-section A_c = width * depth.

    Stress, tutorial eq. 3.2 (mean of the two walls' normal forces over the initial
    cross-section)::

        sigma_yy(t) = 0.5 * (F_bottom_y(t) - F_top_y(t)) / (width * depth)

    The tutorial's own make_stress_strain.py computes ``(F_bottom - F_top) / 100.0`` - the sum
    of the two forces over the area, without eq. 3.2's factor 1/2 - so its stresses are twice
    these. Strain, tutorial eq. 3.4::

        eps_yy(t) = 1 - (y_top(t) - y_bottom(t)) / height0

    with height0 = y_top(0) - y_bottom(0), the wall separation of the first saved row
    (make_stress_strain.py divides by the nominal sample height, 20.0; in the ucs scenario the
    walls start at y = 0 and y = sample.height, so the two agree when the first row is step 0).

    Rows are matched on their step numbers (only steps present in both series are used).
    Returns ``(strain, stress, steps)``, float64, float64, int64 arrays of equal length.
    """
    series = _as_series(series)
    ps, pos = _get(series, "wall_position", 6)
    fs, force = _get(series, "wall_force", 6)
    steps, ip, iforce = _align(ps, fs)
    if len(steps) == 0:
        raise ValueError("wall_position and wall_force have no step in common (empty series?)")
    pos, force = pos[ip], force[iforce]
    area = float(params["sample.width"]) * float(params["sample.depth"])
    if not area > 0:
        raise ValueError(f"cross-section width*depth must be > 0, got {area}")
    separation = pos[:, 4] - pos[:, 1]
    height0 = separation[0]
    if not height0 > 0:
        raise ValueError(f"initial wall separation must be > 0, got {height0}")
    strain = 1.0 - separation / height0
    stress = 0.5 * (force[:, 1] - force[:, 4]) / area
    return strain, stress, steps


def _check_window(window, of: str = "the UCS") -> tuple[float, float]:
    lo, hi = (float(w) for w in window)
    if not (0.0 <= lo < hi <= 1.0):
        raise ValueError(f"window must satisfy 0 <= lo < hi <= 1 (fractions of {of}), "
                         f"got {window!r}")
    return lo, hi


def ucs_metrics(strain, stress, bond_counts, window=DEFAULT_WINDOW) -> dict:
    """UCS metrics of one stress-strain curve.

    ``strain``, ``stress`` (from :func:`ucs_curve`) and ``bond_counts`` (bonds left at each of
    the same rows) are 1-d arrays of equal length. Returns a dict with

    - ``ucs``: peak stress; ``peak_index`` its row (first one if repeated);
      ``strain_at_peak``
    - ``youngs_modulus``: least-squares slope (with intercept) of stress against strain over
      the pre-peak rows (0..peak) whose stress lies in [window[0]*ucs, window[1]*ucs];
      ``youngs_modulus_points``: how many rows that was. Fewer than 3 rows (or no strain
      spread, or no positive peak) gives NaN and ``youngs_modulus_reason`` says why (None
      otherwise)
    - ``bonds_initial``; ``bonds_broken_at_peak`` and ``bonds_broken_end``: (initial - left) /
      initial at the peak and at the last row (NaN with ``bonds_reason`` if there were no
      bonds)
    - ``window``: the window used, as a tuple
    """
    lo, hi = _check_window(window)
    strain = np.asarray(strain, dtype=np.float64).reshape(-1)
    stress = np.asarray(stress, dtype=np.float64).reshape(-1)
    bonds = np.asarray(bond_counts, dtype=np.float64).reshape(-1)
    if not (len(strain) == len(stress) == len(bonds)):
        raise ValueError(f"strain, stress and bond_counts differ in length "
                         f"({len(strain)}, {len(stress)}, {len(bonds)})")
    if len(stress) == 0:
        raise ValueError("empty stress-strain curve")
    if not np.all(np.isfinite(stress)) or not np.all(np.isfinite(strain)):
        raise ValueError("stress-strain curve has non-finite values")

    peak = int(np.argmax(stress))
    ucs = float(stress[peak])
    out = {"ucs": ucs, "peak_index": peak, "strain_at_peak": float(strain[peak]),
           "youngs_modulus": math.nan, "youngs_modulus_points": 0,
           "youngs_modulus_reason": None}

    if not ucs > 0:
        out["youngs_modulus_reason"] = f"no compressive peak (peak stress {ucs:.6g} <= 0)"
    else:
        pre_x, pre_y = strain[:peak + 1], stress[:peak + 1]
        sel = (pre_y >= lo * ucs) & (pre_y <= hi * ucs)
        x, y = pre_x[sel], pre_y[sel]
        out["youngs_modulus_points"] = int(len(x))
        if len(x) < 3:
            out["youngs_modulus_reason"] = (
                f"only {len(x)} pre-peak point(s) with stress in [{lo:g}, {hi:g}] x UCS "
                f"(need >= 3; save more often or widen the window)")
        elif np.ptp(x) == 0:
            out["youngs_modulus_reason"] = "no strain change in the fit window"
        else:
            xm, ym = x.mean(), y.mean()
            dx = x - xm
            out["youngs_modulus"] = float(np.dot(dx, y - ym) / np.dot(dx, dx))

    b0 = float(bonds[0])
    out["bonds_initial"] = b0
    if b0 > 0:
        out["bonds_broken_at_peak"] = float((b0 - bonds[peak]) / b0)
        out["bonds_broken_end"] = float((b0 - bonds[-1]) / b0)
        out["bonds_reason"] = None
    else:
        out["bonds_broken_at_peak"] = math.nan
        out["bonds_broken_end"] = math.nan
        out["bonds_reason"] = "no bonds at the first row"
    out["window"] = (lo, hi)
    return out


# --------------------------------------------------------------------------- shear cell

def _param(params: Mapping, name: str, default=None):
    """A parameter as a float (``default`` if absent; KeyError if absent without default)."""
    if name in params and params[name] is not None:
        return float(params[name])
    if default is None:
        raise KeyError(f"parameter {name!r} missing")
    return float(default)


def shear_curve(series, params: Mapping) -> dict:
    """Bulk friction and shear strain of a shear-cell run at every saved step.

    ``series``: a series.h5 path or ``{name: (steps, values)}`` with ``wall_position`` and
    ``wall_force`` (6 columns each: bottom x y z, top x y z; the force each wall exerts on the
    particles). ``params``: ``time.dt``, ``shear.start_steps``, ``cell.height`` (and
    ``cell.width``, the periodic length, used only to undo wraps of the bottom wall's x).

    Tutorial section 3.4 averages the normal and shear forces of the two walls::

        F_shear(t)  = 0.5 * (|Fx_bottom(t)| + |Fx_top(t)|)
        F_normal(t) = 0.5 * (|Fy_bottom(t)| + |Fy_top(t)|)
        mu(t)       = F_shear(t) / F_normal(t)          (NaN where F_normal is 0)

    Shear strain: ``(x_bottom(t) - x_bottom(shear start)) / cell.height`` (x at the shear start
    interpolated linearly in step; jumps of more than cell.width/2 between rows are taken as
    periodic wraps and undone).

    Rows are matched on their step numbers. Returns a dict of equal-length arrays: ``steps``
    (int64), ``time`` (step * dt), ``mu``, ``f_shear``, ``f_normal``, ``shear_strain``,
    ``top_y``, ``bottom_x`` (unwrapped).
    """
    series = _as_series(series)
    ps, pos = _get(series, "wall_position", 6)
    fs, force = _get(series, "wall_force", 6)
    steps, ip, iforce = _align(ps, fs)
    if len(steps) == 0:
        raise ValueError("wall_position and wall_force have no step in common (empty series?)")
    pos, force = pos[ip], force[iforce]
    dt = _param(params, "time.dt")
    height = _param(params, "cell.height")
    if not height > 0:
        raise ValueError(f"cell.height must be > 0, got {height}")
    start = _param(params, "shear.start_steps", 0)
    f_shear = 0.5 * (np.abs(force[:, 0]) + np.abs(force[:, 3]))
    f_normal = 0.5 * (np.abs(force[:, 1]) + np.abs(force[:, 4]))
    with np.errstate(divide="ignore", invalid="ignore"):
        mu = np.where(f_normal > 0, f_shear / np.where(f_normal > 0, f_normal, 1.0), math.nan)
    bottom_x = pos[:, 0].copy()
    width = float(params.get("cell.width") or 0.0)
    if width > 0 and len(bottom_x) > 1:
        dx = np.diff(bottom_x)
        bottom_x[1:] = bottom_x[0] + np.cumsum(dx - width * np.round(dx / width))
    x0 = float(np.interp(start, steps, bottom_x))
    return {"steps": steps, "time": steps * dt, "mu": mu, "f_shear": f_shear,
            "f_normal": f_normal, "shear_strain": (bottom_x - x0) / height,
            "top_y": pos[:, 4].copy(), "bottom_x": bottom_x}


def shear_window(params: Mapping, window_steps=None) -> tuple[int, int | None]:
    """The steady window ``(first, last)`` in steps (``last`` None: to the end of the run).

    Default: from ``shear.start_steps + shear.ramp_steps + analysis.settle_steps`` (settle
    default 10000) to the end; ``window_steps=(first, last)`` overrides it (``last`` may be
    None). ValueError unless 0 <= first < last.
    """
    if window_steps is None:
        first = (_param(params, "shear.start_steps", 0) + _param(params, "shear.ramp_steps", 0)
                 + _param(params, "analysis.settle_steps", DEFAULT_SETTLE_STEPS))
        return int(round(first)), None
    first, last = window_steps
    first = int(first)
    last = None if last is None else int(last)
    if first < 0 or (last is not None and last <= first):
        raise ValueError(f"window_steps must be (first, last) steps with 0 <= first < last, "
                         f"got {window_steps!r}")
    return first, last


def shear_metrics(curve: Mapping, params: Mapping, window_steps=None) -> dict:
    """Steady-state metrics of one :func:`shear_curve`.

    - ``mu_mean``, ``mu_sd``: mean and sample sd (ddof=1) of mu(t) over the rows of the
      window (finite values only); ``mu_points``: how many rows that was; NaN with
      ``mu_reason`` if the window holds no row (e.g. the run is shorter than the start, ramp
      and settling margin) or, for the sd, only one
    - ``window``: ``(first, last)`` steps actually used (``last`` clipped to the last saved
      step; :func:`shear_window`)
    - ``dilation``: top-wall y at the end of the window minus top-wall y at shear.start_steps
      (interpolated in step; positive = the sample dilated); NaN if the window is empty
    - ``shear_strain_end``: shear strain at the end of the window
    """
    first, last = shear_window(params, window_steps)
    steps = np.asarray(curve["steps"], dtype=np.int64)
    end = int(steps[-1]) if last is None else min(int(last), int(steps[-1]))
    out = {"mu_mean": math.nan, "mu_sd": math.nan, "mu_points": 0, "dilation": math.nan,
           "shear_strain_end": math.nan, "mu_reason": None, "window": (first, end)}
    sel = (steps >= first) & (steps <= end)
    mu = np.asarray(curve["mu"], dtype=np.float64)[sel]
    fin = mu[np.isfinite(mu)]
    out["mu_points"] = int(len(fin))
    reasons = []
    if not sel.any():
        out["mu_reason"] = (f"no saved row in the steady window from step {first} "
                            f"(the run ends at step {int(steps[-1])}; shorten "
                            f"analysis.settle_steps or give window_steps)")
        return out
    if len(fin) < int(sel.sum()):
        reasons.append(f"{int(sel.sum()) - len(fin)} row(s) of the steady window with zero "
                       f"normal force left out of mu")
    if len(fin):
        out["mu_mean"] = float(fin.mean())
        if len(fin) >= 2:
            out["mu_sd"] = float(fin.std(ddof=1))
        else:
            reasons.append("only 1 row in the steady window (no sd)")
    out["mu_reason"] = "; ".join(reasons) or None
    start = _param(params, "shear.start_steps", 0)
    top_y = np.asarray(curve["top_y"], dtype=np.float64)
    out["dilation"] = float(np.interp(end, steps, top_y) - np.interp(start, steps, top_y))
    out["shear_strain_end"] = float(np.interp(end, steps, curve["shear_strain"]))
    return out


# --------------------------------------------------------------------------- hopper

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


def hopper_curve(series, params: Mapping) -> dict:
    """Discharged count and mass against time: ``{"steps", "time", "count", "mass"}`` from
    the ``discharge`` series (2 columns: number and mass of the particles below the floor,
    cumulative); time = step * time.dt."""
    series = _as_series(series)
    steps, values = _get(series, "discharge", 2)
    if len(steps) == 0:
        raise ValueError("series 'discharge' is empty")
    dt = _param(params, "time.dt")
    return {"steps": steps, "time": steps * dt, "count": values[:, 0].copy(),
            "mass": values[:, 1].copy()}


def _first_crossing(time: np.ndarray, y: np.ndarray, target: float) -> float:
    """First time y reaches target (linear interpolation between rows); NaN if never."""
    idx = np.nonzero(y >= target)[0]
    if len(idx) == 0:
        return math.nan
    i = int(idx[0])
    if i == 0 or y[i] == y[i - 1]:
        return float(time[i])
    return float(time[i - 1] + (target - y[i - 1]) * (time[i] - time[i - 1]) / (y[i] - y[i - 1]))


def hopper_metrics(curve: Mapping, fit_window=DEFAULT_FIT_WINDOW,
                   initial_mass: float | None = None) -> dict:
    """Discharge metrics of one :func:`hopper_curve`.

    - ``discharge_rate``: least-squares slope (with intercept) of mass against time over the
      rows whose discharged mass lies in [fit_window[0], fit_window[1]] x the final discharged
      mass; ``fit_points`` how many rows, ``fit_t_start``/``fit_t_end`` their first and last
      time; fewer than 3 rows (or no time spread, or nothing discharged) gives NaN and
      ``rate_reason``
    - ``t50``, ``t90``: first times at which 50 % / 90 % of the reference mass have passed
      (linear interpolation between rows); the reference is ``initial_mass`` if given (> 0),
      else the final discharged mass; NaN with ``t_reason`` if not reached
    - ``discharged_mass``, ``discharged_count``: final values; ``reference_mass``, its
      ``reference`` ("initial mass" / "final discharged mass"); ``window``: the fit fractions
    """
    lo, hi = _check_window(fit_window, "the final discharged mass")
    time = np.asarray(curve["time"], dtype=np.float64)
    mass = np.asarray(curve["mass"], dtype=np.float64)
    count = np.asarray(curve["count"], dtype=np.float64)
    if not np.all(np.isfinite(mass)) or not np.all(np.isfinite(time)):
        raise ValueError("discharge series has non-finite values")
    final = float(mass[-1])
    out = {"discharge_rate": math.nan, "fit_points": 0, "fit_t_start": math.nan,
           "fit_t_end": math.nan, "rate_reason": None, "t50": math.nan, "t90": math.nan,
           "t_reason": None, "discharged_mass": final, "discharged_count": float(count[-1]),
           "window": (lo, hi)}
    use_initial = initial_mass is not None and math.isfinite(initial_mass) and initial_mass > 0
    ref = float(initial_mass) if use_initial else final
    out["reference_mass"] = ref
    out["reference"] = "initial mass" if use_initial else "final discharged mass"
    if not final > 0:
        out["rate_reason"] = "nothing discharged"
    else:
        sel = (mass >= lo * final) & (mass <= hi * final)
        x, y = time[sel], mass[sel]
        out["fit_points"] = int(len(x))
        if len(x):
            out["fit_t_start"], out["fit_t_end"] = float(x[0]), float(x[-1])
        if len(x) < 3:
            out["rate_reason"] = (f"only {len(x)} row(s) with discharged mass in [{lo:g}, "
                                  f"{hi:g}] x final (need >= 3; save more often)")
        elif np.ptp(x) == 0:
            out["rate_reason"] = "no time spread in the rate fit window"
        else:
            dx = x - x.mean()
            out["discharge_rate"] = float(np.dot(dx, y - y.mean()) / np.dot(dx, dx))
    reasons = []
    for frac, key in ((0.5, "t50"), (0.9, "t90")):
        if ref > 0:
            out[key] = _first_crossing(time, mass, frac * ref)
        if not math.isfinite(out[key]):
            reasons.append(f"{key}: {frac:.0%} of the {out['reference']} ({ref:.6g}) not "
                           f"reached by t = {time[-1]:.6g} (discharged {final:.6g})")
    out["t_reason"] = "; ".join(reasons) or None
    return out


def bulk_density(attrs: Mapping | None, params: Mapping) -> tuple[float, str | None]:
    """Bulk density and where it came from: the ``discharge`` series group's attributes
    ``initial_mass`` / ``initial_volume`` if present (``attrs`` is that group's attrs),
    else the parameter ``packing.bulk_density``; ``(nan, None)`` if neither."""
    attrs = attrs or {}
    m, v = attrs.get("initial_mass"), attrs.get("initial_volume")
    if m is not None and v is not None and float(v) > 0:
        return float(m) / float(v), "series attrs initial_mass/initial_volume"
    if params.get("packing.bulk_density") is not None:
        return float(params["packing.bulk_density"]), "param packing.bulk_density"
    return math.nan, None


def _symmetry(params: Mapping) -> float:
    return float(params.get("symmetry") or 1)


def _gravity(params: Mapping) -> float:
    g = params.get("gravity", DEFAULT_GRAVITY)
    if isinstance(g, (list, tuple)):
        return float(np.linalg.norm(np.asarray(g, dtype=np.float64)))
    return abs(float(g))


def beverloo_law(D, d, rho_b, g, C: float, k: float) -> np.ndarray:
    """Beverloo's law ``W = C * rho_b * sqrt(g) * (D - k d)^(5/2)`` (0 where D <= k d)."""
    D, d, rho_b, g = (np.asarray(a, dtype=np.float64) for a in (D, d, rho_b, g))
    return C * rho_b * np.sqrt(g) * np.clip(D - k * d, 0.0, None) ** 2.5


def beverloo_fit(D, d, W, rho_b, g) -> dict:
    """Least-squares fit of Beverloo's law to mass discharge rates ``W`` (full hopper) at
    outlet sizes ``D``, mean particle diameters ``d``, bulk densities ``rho_b`` and gravities
    ``g`` (arrays of one length, or scalars for the last three).

    For fixed k the law is linear in C, so C(k) = sum(a W) / sum(a^2) with
    a = rho_b sqrt(g) (D - k d)^2.5 and the residual is a function of k alone; k is scanned
    over [0, min(D/d)) and refined by golden-section search (numpy only). Returns ``C``,
    ``k``, ``C_se``/``k_se`` (standard errors from the Jacobian at the optimum; NaN with 2
    points), ``rss`` (sum of squared residuals), ``rms_rel`` (rms of residual / W),
    ``n_points``, ``n_sizes``, ``k_max`` and ``reason`` (None, or why the fit is suspect /
    missing: fewer than 3 outlet sizes, k at a bound of the scan).
    """
    D = np.asarray(D, dtype=np.float64).reshape(-1)
    n = len(D)
    d, W, rho_b, g = (np.broadcast_to(np.asarray(a, dtype=np.float64), (n,)).astype(np.float64)
                      for a in (d, W, rho_b, g))
    out = {"C": math.nan, "k": math.nan, "C_se": math.nan, "k_se": math.nan, "rss": math.nan,
           "rms_rel": math.nan, "n_points": n, "n_sizes": int(len(np.unique(D))),
           "k_max": math.nan, "reason": None}
    ok = np.isfinite(D) & np.isfinite(d) & np.isfinite(W) & np.isfinite(rho_b) & np.isfinite(g)
    if not ok.all():
        raise ValueError("beverloo_fit: non-finite input")
    if out["n_sizes"] < 3:
        out["reason"] = f"only {out['n_sizes']} outlet size(s) (need >= 3)"
        return out
    if not (np.all(d > 0) and np.all(D > 0) and np.all(rho_b > 0) and np.all(g > 0)):
        raise ValueError("beverloo_fit: D, d, rho_b and g must be > 0")
    pre = rho_b * np.sqrt(g)
    k_max = float(np.min(D / d))
    out["k_max"] = k_max

    def fit(k):
        a = pre * np.clip(D - k * d, 0.0, None) ** 2.5
        aa = float(np.dot(a, a))
        C = float(np.dot(a, W) / aa) if aa > 0 else 0.0
        r = W - C * a
        return float(np.dot(r, r)), C

    hi = k_max * (1.0 - 1e-12)
    grid = np.linspace(0.0, hi, 4001)
    rss = np.array([fit(k)[0] for k in grid])
    j = int(np.argmin(rss))
    a, b = grid[max(j - 1, 0)], grid[min(j + 1, len(grid) - 1)]
    phi = (math.sqrt(5.0) - 1.0) / 2.0
    x1, x2 = b - phi * (b - a), a + phi * (b - a)
    f1, f2 = fit(x1)[0], fit(x2)[0]
    for _ in range(200):
        if b - a <= 1e-15 * max(1.0, abs(b)):
            break
        if f1 <= f2:
            b, x2, f2 = x2, x1, f1
            x1 = b - phi * (b - a)
            f1 = fit(x1)[0]
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + phi * (b - a)
            f2 = fit(x2)[0]
    cands = [(fit(x)[0], x) for x in (x1, x2, a, b, grid[j])]
    best_rss, k = min(cands)
    best_rss, C = fit(k)
    out.update(C=C, k=float(k), rss=best_rss,
               rms_rel=float(np.sqrt(np.mean(((W - beverloo_law(D, d, rho_b, g, C, k)) / W)
                                             ** 2))))
    if j == 0 or j == len(grid) - 1:
        out["reason"] = (f"k at the bound of the scan [0, {k_max:.6g}) (law may not fit "
                         f"these points)")
    if n > 2:
        base = np.clip(D - k * d, 0.0, None)
        jac = np.column_stack([pre * base ** 2.5, -2.5 * C * pre * base ** 1.5 * d])
        try:
            cov = np.linalg.inv(jac.T @ jac) * best_rss / (n - 2)
            out["C_se"], out["k_se"] = (float(math.sqrt(max(v, 0.0))) for v in np.diag(cov))
        except np.linalg.LinAlgError:
            pass
    return out


# --------------------------------------------------------------------------- one job

def _read_json(path: Path) -> dict:
    with open(path) as f:
        return json.load(f)


def _scenario(spec: Mapping) -> str:
    """The job's scenario (``"ucs"`` for specs without one, as written before scenarios)."""
    return spec.get("scenario") or "ucs"


def _job_window(scenario: str, params: Mapping, ucs_window, window_steps, fit_window):
    """The window a job of ``scenario`` is analysed with (None if its parameters are
    missing): UCS fractions, shear-cell steps, hopper fit fractions."""
    if scenario == "shearcell":
        first, last = shear_window(params, window_steps)   # bad overrides raise here
        return first, last if last is not None else params.get("time.steps")
    if scenario == "hopper":
        if fit_window is not None:
            return _check_window(fit_window, "the final discharged mass")
        lo = params.get("analysis.fit_start", DEFAULT_FIT_WINDOW[0])
        hi = params.get("analysis.fit_end", DEFAULT_FIT_WINDOW[1])
        return _check_window((lo, hi), "the final discharged mass")
    return ucs_window


def analyse_job(job_dir: str | os.PathLike, window=DEFAULT_WINDOW, *, window_steps=None,
                fit_window=None) -> dict:
    """One job directory -> one result row; the analysis follows ``spec["scenario"]``.

    Keys: ``job_id``, ``experiment``, ``scenario``, ``hash``, ``status``, ``varied`` (dict),
    ``metrics`` (only when status is ``"done"`` and the analysis succeeded, else None: the
    :func:`ucs_metrics`, :func:`shear_metrics` or :func:`hopper_metrics` dict - the hopper one
    with ``bulk_density`` (+ ``bulk_density_source``), ``symmetry``, ``outlet_size``,
    ``mean_diameter`` and ``gravity`` added), ``note`` (None, or why there are no metrics / why
    a metric is NaN, e.g. ``"not done: running at step 1200 of 250000"``), ``curve`` (of a done
    job, else None: (strain, stress, steps) for ucs, the :func:`shear_curve` /
    :func:`hopper_curve` dict otherwise) and ``provenance`` (dembatch_version, git_commit,
    steps - the steps run per state.json -, total_steps, ranks, window).

    Windows: ``window`` - UCS fractions of the peak stress for the modulus fit;
    ``window_steps`` - shear cell steady window ``(first, last)`` in steps (default
    :func:`shear_window` from the params); ``fit_window`` - hopper fractions of the final
    discharged mass for the rate fit (default analysis.fit_start/fit_end, else 0.2/0.8). The
    provenance ``window`` is the one of the job's scenario (for a done shear-cell job the
    steps actually used).
    """
    lo, hi = _check_window(window)
    job_dir = Path(job_dir)
    spec = _read_json(job_dir / "spec.json")
    scenario = _scenario(spec)
    params = spec.get("params") or {}
    state_path = job_dir / "state.json"
    state = _read_json(state_path) if state_path.exists() else {}
    status = state.get("status", "unknown")
    step = state.get("step")
    total = state.get("total_steps", params.get("time.steps"))
    run = spec.get("run") or {}
    try:
        job_window = _job_window(scenario, params, (lo, hi), window_steps, fit_window)
    except (KeyError, TypeError):
        job_window = None
    row = {
        "job_id": spec.get("job_id", job_dir.name),
        "experiment": spec.get("experiment"),
        "scenario": spec.get("scenario"),
        "hash": spec.get("hash"),
        "status": status,
        "varied": dict(spec.get("varied") or {}),
        "metrics": None,
        "note": None,
        "curve": None,
        "provenance": {
            "dembatch_version": spec.get("dembatch_version"),
            "git_commit": spec.get("git_commit"),
            "steps": step,
            "total_steps": total,
            "ranks": run.get("ranks"),
            "window": job_window,
        },
    }
    if status != "done":
        where = "no state.json" if not state else f"at step {step} of {total}"
        row["note"] = f"not done: {status} {where}" if state else f"not done: {where}"
        return row
    if scenario not in SCENARIOS:
        row["note"] = (f"no analysis for scenario {spec.get('scenario')!r} "
                       f"(only {', '.join(SCENARIOS)})")
        return row
    try:
        if scenario == "ucs":
            notes = _ucs_job(row, job_dir, params, (lo, hi))
        elif scenario == "shearcell":
            notes = _shear_job(row, job_dir, params, window_steps)
        else:
            notes = _hopper_job(row, job_dir, params, job_window)
    except (OSError, KeyError, ValueError, TypeError) as exc:
        row["metrics"] = row["curve"] = None
        row["note"] = f"analysis failed: {exc}"
        return row
    notes = [r for r in notes if r]
    if notes:
        row["note"] = "; ".join(notes)
    return row


def _ucs_job(row: dict, job_dir: Path, params: Mapping, window) -> list:
    series = read_series(job_dir / "series.h5")
    strain, stress, steps = ucs_curve(series, params)
    bsteps, bvals = _get(series, "bond_count", 1)
    common, ic, ib = _align(steps, bsteps)
    if len(common) != len(steps):
        raise ValueError(f"bond_count lacks {len(steps) - len(common)} of the curve's steps")
    metrics = ucs_metrics(strain, stress, bvals[ib, 0], window)
    row["metrics"] = metrics
    row["curve"] = (strain, stress, steps)
    return [metrics["youngs_modulus_reason"], metrics["bonds_reason"]]


def _shear_job(row: dict, job_dir: Path, params: Mapping, window_steps) -> list:
    curve = shear_curve(read_series(job_dir / "series.h5"), params)
    metrics = shear_metrics(curve, params, window_steps)
    row["metrics"] = metrics
    row["curve"] = curve
    row["provenance"]["window"] = metrics["window"]
    return [metrics["mu_reason"]]


def _hopper_job(row: dict, job_dir: Path, params: Mapping, fit_window) -> list:
    path = job_dir / "series.h5"
    curve = hopper_curve(read_series(path), params)
    attrs = read_series_attrs(path).get("discharge", {})
    initial = attrs.get("initial_mass")
    metrics = hopper_metrics(curve, fit_window if fit_window is not None else
                             DEFAULT_FIT_WINDOW, None if initial is None else float(initial))
    rho, source = bulk_density(attrs, params)
    metrics["bulk_density"], metrics["bulk_density_source"] = rho, source
    metrics["symmetry"] = _symmetry(params)
    metrics["outlet_size"] = float(params[BEVERLOO_PARAM]) if BEVERLOO_PARAM in params \
        else math.nan
    if "packing.min_radius" in params and "packing.max_radius" in params:
        metrics["mean_diameter"] = (float(params["packing.min_radius"])
                                    + float(params["packing.max_radius"]))
    else:
        metrics["mean_diameter"] = math.nan
    metrics["gravity"] = _gravity(params)
    row["metrics"] = metrics
    row["curve"] = curve
    return [metrics["rate_reason"], metrics["t_reason"]]


# --------------------------------------------------------------------------- many jobs

def _natural_key(s: str):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", str(s))]


def _find_jobs(root: Path, experiment: str | None, job_ids: Iterable[str] | None) -> list[Path]:
    if job_ids is not None:
        dirs = [root / str(j) for j in job_ids]
        for d in dirs:
            if not (d / "spec.json").is_file():
                raise FileNotFoundError(f"no job {d.name!r}: {d / 'spec.json'} missing")
        if experiment is not None:
            for d in dirs:
                exp = _read_json(d / "spec.json").get("experiment")
                if exp != experiment:
                    raise ValueError(f"job {d.name!r} belongs to experiment {exp!r}, "
                                     f"not {experiment!r}")
        return dirs
    if experiment is None:
        raise ValueError("give an experiment or job ids")
    dirs = []
    for d in root.iterdir() if root.is_dir() else ():
        spec = d / "spec.json"
        if d.name != "analysis" and spec.is_file():
            try:
                exp = _read_json(spec).get("experiment")
            except (OSError, ValueError):
                continue
            if exp == experiment:
                dirs.append(d)
    return sorted(dirs, key=lambda d: _natural_key(d.name))


def _atomic_write(path: Path, data: bytes | str) -> None:
    if isinstance(data, str):
        data = data.encode("utf-8")
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)  # mkstemp makes 0600; results are meant to be shared
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def _fmt(v) -> str:
    """A CSV cell: '' for None, repr for floats (full precision, 'nan'), str otherwise."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (np.floating, np.integer)):
        return repr(v.item())
    return str(v)


def _window_str(window) -> str:
    """``lo-hi`` of a window: fractions as %g, steps as integers, an open end as "end"."""
    if window is None:
        return ""

    def one(v):
        if v is None:
            return "end"
        if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
            return str(int(v))
        return f"{v:g}"
    return f"{one(window[0])}-{one(window[1])}"


def _csv_text(header: Sequence[str], rows: Iterable[Sequence]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow([_fmt(v) for v in r])
    return buf.getvalue()


def _varied_names(rows: list[dict]) -> list[str]:
    names: list[str] = []
    for r in rows:
        for k in r["varied"]:
            if k not in names:
                names.append(k)
    return names


def _sort_value(v):
    """Sort key mixing numbers and other values (numbers first)."""
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return (0, float(v), "")
    return (1, 0.0, str(v))


def _group_rows(rows: list[dict], group_names: list[str]) -> list[tuple[tuple, list[dict]]]:
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        key = tuple(r["varied"].get(n) for n in group_names)
        groups.setdefault(key, []).append(r)
    return sorted(groups.items(), key=lambda kv: [_sort_value(v) for v in kv[0]])


def _stats(values: list[float]) -> tuple[float, float, int]:
    """Mean and sample sd (ddof=1; NaN for fewer than 2) of the finite values, and how many
    values were not finite."""
    arr = np.asarray(values, dtype=np.float64)
    fin = arr[np.isfinite(arr)]
    mean = float(fin.mean()) if len(fin) else math.nan
    sd = float(fin.std(ddof=1)) if len(fin) >= 2 else math.nan
    return mean, sd, int(len(arr) - len(fin))


def _summarise(rows: list[dict], group_names: list[str],
               metrics: Sequence[str] = METRICS) -> list[dict]:
    out = []
    for key, members in _group_rows(rows, group_names):
        done = [r for r in members if r["metrics"] is not None]
        s = {"key": key, "n": len(done), "n_jobs": len(members),
             "jobs": [r["job_id"] for r in members], "excluded": {},
             "windows": list(dict.fromkeys(_window_str(r["provenance"]["window"])
                                           for r in members))}
        for m in metrics:
            mean, sd, bad = _stats([r["metrics"][m] for r in done])
            s[m] = (mean, sd)
            if bad:
                s["excluded"][m] = bad
        out.append(s)
    return out


def _g(v: float) -> str:
    return "nan" if not math.isfinite(v) else f"{v:.4g}"


def _summary_md(experiment: str, rows: list[dict], summary: list[dict],
                group_names: list[str], window, metrics: Sequence[str] = METRICS,
                method: str | None = None, extra: Sequence[str] = ()) -> str:
    n_done = sum(r["metrics"] is not None for r in rows)
    if method is None:
        method = (f"Young's modulus fitted on the pre-peak branch between {window[0]:g} and "
                  f"{window[1]:g} x UCS")
    lines = [f"# {experiment}: summary", "",
             f"{len(rows)} job(s), {n_done} analysed; {method}; mean ± sd (sample sd) "
             f"over the analysed jobs of each group"
             + (f", grouped by {', '.join(group_names)}" if group_names else "") + ".", ""]
    header = list(group_names) + ["n"] + list(metrics)
    lines.append("| " + " | ".join(header) + " |")
    lines.append("|" + "|".join("---" for _ in header) + "|")
    for s in summary:
        cells = [str(v) for v in s["key"]] + [f"{s['n']}/{s['n_jobs']}"]
        cells += [f"{_g(s[m][0])} ± {_g(s[m][1])}" if s["n"] else "-" for m in metrics]
        lines.append("| " + " | ".join(cells) + " |")
    notes = [f"- {r['job_id']}: {r['note']}" for r in rows if r["note"]]
    for s in summary:
        for m, bad in s["excluded"].items():
            label = ", ".join(f"{n}={v}" for n, v in zip(group_names, s["key"])) or "all"
            notes.append(f"- {label}: {bad} NaN {m} value(s) left out of the mean")
    if extra:
        lines += [""] + list(extra)
    if notes:
        lines += ["", "Notes:", ""] + notes
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- plots

def _new_figure(width=7.0, height=5.0):
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - matplotlib is a dependency
        raise ImportError("dembatch analysis plots need matplotlib "
                          "(pip install matplotlib)") from exc
    fig = Figure(figsize=(width, height), dpi=100)
    FigureCanvasAgg(fig)  # Agg canvas: no display, no pyplot state
    return fig


def _save_png(fig, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    _atomic_write(path, buf.getvalue())


def _job_label(r: dict) -> str:
    if not r["varied"]:
        return str(r["job_id"])
    return f"{r['job_id']} (" + ", ".join(f"{k}={v}" for k, v in r["varied"].items()) + ")"


def _plot_curves(rows: list[dict], path: Path, experiment: str) -> None:
    fig = _new_figure()
    ax = fig.add_subplot()
    done = [r for r in rows if r["curve"] is not None]
    for r in done:
        strain, stress, _ = r["curve"]
        ax.plot(strain, stress, lw=1.0, label=_job_label(r))
    if done:
        ax.legend(fontsize="x-small", ncol=1 if len(done) <= 12 else 2)
    else:
        ax.text(0.5, 0.5, "no done jobs", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("axial strain (eq. 3.4)")
    ax.set_ylabel("axial stress (eq. 3.2)")
    ax.set_title(f"{experiment}: stress-strain")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    _save_png(fig, path)


def _plot_metric(rows: list[dict], metric: str, x_name: str | None, other_names: list[str],
                 path: Path, experiment: str) -> None:
    fig = _new_figure()
    ax = fig.add_subplot()
    done = [r for r in rows if r["metrics"] is not None]
    label = METRIC_LABELS[metric]
    if not done:
        ax.text(0.5, 0.5, "no done jobs", ha="center", va="center", transform=ax.transAxes)
    elif x_name is None:
        # nothing but seeds swept: one point per job, mean and sd as lines
        ids = [str(r["job_id"]) for r in done]
        vals = np.array([r["metrics"][metric] for r in done], dtype=np.float64)
        ax.plot(range(len(ids)), vals, "o")
        mean, sd, _ = _stats(list(vals))
        if math.isfinite(mean):
            ax.axhline(mean, color="k", lw=1, label=f"mean {_g(mean)}")
            if math.isfinite(sd):
                ax.axhspan(mean - sd, mean + sd, color="k", alpha=0.1, label=f"± sd {_g(sd)}")
            ax.legend(fontsize="small")
        ax.set_xticks(range(len(ids)))
        ax.set_xticklabels(ids, rotation=45 if len(ids) > 6 else 0, ha="right"
                           if len(ids) > 6 else "center")
        ax.set_xlabel("job")
    else:
        xs_all = sorted({r["varied"].get(x_name) for r in done}, key=_sort_value)
        numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in xs_all)
        pos = {v: (float(v) if numeric else i) for i, v in enumerate(xs_all)}
        for key, members in _group_rows(done, other_names):
            pts_x = [pos[r["varied"].get(x_name)] for r in members]
            pts_y = [r["metrics"][metric] for r in members]
            summary = _summarise(members, [x_name], (metric,))
            mx = [pos[s["key"][0]] for s in summary]
            my = [s[metric][0] for s in summary]
            sd = [s[metric][1] if math.isfinite(s[metric][1]) else 0.0 for s in summary]
            name = ", ".join(f"{n}={v}" for n, v in zip(other_names, key)) or "mean ± sd"
            line = ax.errorbar(mx, my, yerr=sd, marker="o", capsize=4, label=name)
            ax.plot(pts_x, pts_y, ".", alpha=0.4, color=line[0].get_color())
        if not numeric:
            ax.set_xticks(list(pos.values()))
            ax.set_xticklabels([str(v) for v in xs_all])
        ax.set_xlabel(x_name)
        ax.legend(fontsize="small")
    ax.set_ylabel(label)
    ax.set_title(f"{experiment}: {label}")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    _save_png(fig, path)


def _outline():
    from matplotlib import patheffects
    return [patheffects.withStroke(linewidth=3.5, foreground="k")]


def _plot_mu(rows: list[dict], path: Path, experiment: str) -> None:
    """mu_bulk against shear strain (against time if no job has sheared yet)."""
    fig = _new_figure()
    ax = fig.add_subplot()
    done = [r for r in rows if r["curve"] is not None]
    by_strain = any(np.nanmax(np.abs(r["curve"]["shear_strain"]), initial=0.0) > 0
                    for r in done)
    for r in done:
        c = r["curve"]
        x = c["shear_strain"] if by_strain else c["time"]
        line = ax.plot(x, c["mu"], lw=1.0, label=_job_label(r))
        m = r["metrics"]
        if m is not None and math.isfinite(m["mu_mean"]):
            sel = (c["steps"] >= m["window"][0]) & (c["steps"] <= m["window"][1])
            if sel.any():
                ax.plot([x[sel][0], x[sel][-1]], [m["mu_mean"]] * 2, "--", lw=2.0,
                        color=line[0].get_color(), zorder=3, path_effects=_outline())
    if done:
        ax.legend(fontsize="x-small", ncol=1 if len(done) <= 12 else 2)
    else:
        ax.text(0.5, 0.5, "no done jobs", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("shear strain (bottom-wall x displacement / cell height)" if by_strain
                  else "time")
    ax.set_ylabel("mu_bulk = mean |Fx| / mean |Fy| (two walls)")
    ax.set_title(f"{experiment}: bulk friction (dashed: steady mean over the window)")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    _save_png(fig, path)


def _plot_discharge(rows: list[dict], path: Path, experiment: str) -> None:
    """Discharged mass (top) and count (bottom) against time, one line per job."""
    fig = _new_figure(7.0, 7.0)
    ax, ax2 = fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2)
    done = [r for r in rows if r["curve"] is not None]
    for r in done:
        c, m = r["curve"], r["metrics"]
        line = ax.plot(c["time"], c["mass"], lw=1.0, label=_job_label(r))
        ax2.plot(c["time"], c["count"], lw=1.0, color=line[0].get_color())
        if m is not None and math.isfinite(m["discharge_rate"]):
            t = np.array([m["fit_t_start"], m["fit_t_end"]])
            sel = (c["time"] >= t[0]) & (c["time"] <= t[1])
            y0 = float(np.mean(c["mass"][sel]) - m["discharge_rate"] * np.mean(c["time"][sel]))
            ax.plot(t, y0 + m["discharge_rate"] * t, "--", lw=2.0, color=line[0].get_color())
    if done:
        ax.legend(fontsize="x-small", ncol=1 if len(done) <= 12 else 2)
    else:
        ax.text(0.5, 0.5, "no done jobs", ha="center", va="center", transform=ax.transAxes)
    ax.set_ylabel("discharged mass")
    ax.set_title(f"{experiment}: discharge (dashed: rate fit)")
    ax2.set_xlabel("time")
    ax2.set_ylabel("discharged particles")
    for a in (ax, ax2):
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    _save_png(fig, path)


def _plot_beverloo(fits: list[dict], group_names: list[str], path: Path,
                   experiment: str) -> None:
    fig = _new_figure()
    ax = fig.add_subplot()
    for f in fits:
        pts = f["points"]
        D = np.array([p["D"] for p in pts])
        W = np.array([p["W"] for p in pts])
        name = ", ".join(f"{n}={v}" for n, v in zip(group_names, f["key"])) or "jobs"
        line = ax.plot(D, W, "o", label=f"{name} (W = {f['symmetry_str']} x measured)")
        fit = f["fit"]
        if math.isfinite(fit["C"]):
            d = np.mean([p["d"] for p in pts])
            rho = np.mean([p["rho_b"] for p in pts])
            g = np.mean([p["g"] for p in pts])
            xs = np.linspace(max(fit["k"] * d, 0.0), D.max() * 1.05, 200)
            ax.plot(xs, beverloo_law(xs, d, rho, g, fit["C"], fit["k"]), "-",
                    color=line[0].get_color(),
                    label=f"fit C={fit['C']:.4g}, k={fit['k']:.4g}")
    if not fits:
        ax.text(0.5, 0.5, "no points", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("outlet size D")
    ax.set_ylabel("mass discharge rate W (full hopper)")
    ax.set_title(f"{experiment}: Beverloo W = C rho_b sqrt(g) (D - k d)^(5/2)")
    ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    _save_png(fig, path)


# --------------------------------------------------------------------------- Beverloo

def _beverloo_fits(rows: list[dict], varied: list[str]) -> tuple[list[dict], list[str]]:
    """Beverloo fits of a hopper sweep, one per combination of the swept parameters that do
    not enter the law; the group names."""
    group_names = [n for n in varied if n not in BEVERLOO_LAW_PARAMS]
    fits = []
    for key, members in _group_rows(rows, group_names):
        points, skipped = [], []
        for r in members:
            m = r["metrics"]
            if m is None:
                continue
            vals = {"D": m["outlet_size"], "d": m["mean_diameter"], "rho_b": m["bulk_density"],
                    "g": m["gravity"], "W_measured": m["discharge_rate"]}
            bad = [k for k, v in vals.items() if not (math.isfinite(v) and v > 0)]
            if bad:
                skipped.append(f"{r['job_id']}: no valid {', '.join(bad)}")
                continue
            vals["symmetry"] = m["symmetry"]
            vals["W"] = vals["W_measured"] * m["symmetry"]
            vals["job_id"] = r["job_id"]
            points.append(vals)
        if points:
            fit = beverloo_fit([p["D"] for p in points], [p["d"] for p in points],
                               [p["W"] for p in points], [p["rho_b"] for p in points],
                               [p["g"] for p in points])
        else:
            fit = beverloo_fit([], [], [], [], [])
        if math.isfinite(fit["C"]):
            for p in points:
                p["W_fit"] = float(beverloo_law(p["D"], p["d"], p["rho_b"], p["g"], fit["C"],
                                                fit["k"]))
        syms = sorted({p["symmetry"] for p in points})
        fits.append({"key": key, "points": points, "fit": fit, "skipped": skipped,
                     "symmetry_str": "/".join(f"{v:g}" for v in syms) or "1"})
    return fits, group_names


def _write_beverloo(out: Path, experiment: str, fits: list[dict], group_names: list[str]):
    header = list(group_names) + ["C", "k", "C_se", "k_se", "rss", "rms_rel_residual",
                                  "n_points", "n_sizes", "job_id", BEVERLOO_PARAM,
                                  "mean_diameter", "bulk_density", "gravity", "symmetry",
                                  "W_measured", "W", "W_fit", "residual", "note"]
    table = []
    lines = [f"# {experiment}: Beverloo's law", "",
             "W = C * rho_b * sqrt(g) * (D - k*d)^(5/2), W the mass discharge rate of the full "
             "hopper (the measured rate x symmetry), rho_b the bulk density, d the mean "
             "particle diameter (packing.min_radius + packing.max_radius), D = outlet.size; "
             "least squares in W (C linear for fixed k, k by scan and golden-section search "
             "over [0, min D/d)).", ""]
    fh = list(group_names) + ["C", "k", "C_se", "k_se", "rss", "rms rel. residual", "points",
                              "sizes", "symmetry", "note"]
    lines += ["| " + " | ".join(fh) + " |", "|" + "|".join("---" for _ in fh) + "|"]
    for f in fits:
        fit = f["fit"]
        common = [fit["C"], fit["k"], fit["C_se"], fit["k_se"], fit["rss"], fit["rms_rel"],
                  fit["n_points"], fit["n_sizes"]]
        for p in f["points"]:
            w_fit = p.get("W_fit", math.nan)
            table.append(list(f["key"]) + common
                         + [p["job_id"], p["D"], p["d"], p["rho_b"], p["g"], p["symmetry"],
                            p["W_measured"], p["W"], w_fit, p["W"] - w_fit, fit["reason"]])
        lines.append("| " + " | ".join([str(v) for v in f["key"]]
                                       + [_g(v) for v in common[:6]]
                                       + [str(fit["n_points"]), str(fit["n_sizes"]),
                                          f["symmetry_str"], fit["reason"] or ""]) + " |")
    lines += ["", "Points:", "",
              "| " + " | ".join(list(group_names) + ["job", "D", "d", "rho_b", "g", "symmetry",
                                                     "W measured", "W", "W fit"]) + " |",
              "|" + "|".join("---" for _ in range(len(group_names) + 9)) + "|"]
    for f in fits:
        for p in f["points"]:
            lines.append("| " + " | ".join(
                [str(v) for v in f["key"]] + [str(p["job_id"])]
                + [_g(p[k]) for k in ("D", "d", "rho_b", "g", "symmetry", "W_measured", "W")]
                + [_g(p.get("W_fit", math.nan))]) + " |")
    skipped = [s for f in fits for s in f["skipped"]]
    if skipped:
        lines += ["", "Left out:", ""] + [f"- {s}" for s in skipped]
    _atomic_write(out / "beverloo.csv", _csv_text(header, table))
    _atomic_write(out / "beverloo.md", "\n".join(lines) + "\n")
    _plot_beverloo(fits, group_names, out / "beverloo.png", experiment)


def _beverloo_lines(fits: list[dict], group_names: list[str]) -> list[str]:
    lines = ["Beverloo (beverloo.md): "]
    parts = []
    for f in fits:
        fit = f["fit"]
        name = ", ".join(f"{n}={v}" for n, v in zip(group_names, f["key"])) or "all"
        if math.isfinite(fit["C"]):
            parts.append(f"{name}: C = {_g(fit['C'])}, k = {_g(fit['k'])} "
                         f"({fit['n_points']} points, {fit['n_sizes']} sizes, rms rel. residual "
                         f"{_g(fit['rms_rel'])})" + (f" - {fit['reason']}" if fit["reason"]
                                                     else ""))
        else:
            parts.append(f"{name}: not fitted ({fit['reason'] or 'no points'})")
    return [lines[0] + "; ".join(parts) + "."]


# --------------------------------------------------------------------------- entry points

def analyse(root: str | os.PathLike, experiment: str | None = None,
            job_ids: Iterable[str] | None = None, window=DEFAULT_WINDOW,
            out_dir: str | os.PathLike | None = None, *, window_steps=None,
            fit_window=None) -> Path:
    """Analyse the jobs of ``experiment`` (every ``<root>/<id>/spec.json`` naming it) or the
    given ``job_ids`` and write into ``<root>/analysis/<experiment>/`` (or ``out_dir``).

    The jobs must share a scenario (``spec["scenario"]``: ucs - the default -, shearcell or
    hopper); jobs of several scenarios raise ValueError (analyse each scenario's jobs in a
    call of its own). ``window`` (UCS modulus fit fractions), ``window_steps`` (shear-cell
    steady window in steps) and ``fit_window`` (hopper rate-fit fractions): see
    :func:`analyse_job`. Files:

    - results.csv: one row per job - job_id, the varied parameters (one column each), the
      scenario's metrics (empty unless done), status, hash, dembatch_version, git_commit,
      steps, ranks, window (UCS/hopper: fractions ``lo-hi``; shear cell: steps
      ``first-last``), note. Metrics: ucs - ucs, youngs_modulus, strain_at_peak,
      bonds_broken_at_peak, bonds_broken_end; shearcell - mu_mean, mu_sd, dilation,
      shear_strain_end, mu_points; hopper - discharge_rate, t50, t90, discharged_mass,
      discharged_count, bulk_density, symmetry, fit_t_start, fit_t_end, fit_points
    - summary.csv / summary.md: per group of the swept parameters other than packing.seed,
      n (analysed jobs), n_jobs, and mean and sd of each summarised metric over the analysed
      jobs (shearcell: mu_mean, mu_sd, dilation, shear_strain_end; hopper: discharge_rate,
      t50, t90, discharged_mass)
    - curves: stress_strain.png (ucs), mu_t.png (shearcell: mu_bulk against shear strain, or
      time if nothing has sheared yet), discharge.png (hopper: mass and count against time)
    - metric vs the first swept non-seed parameter (mean ± sd, one line per combination of
      the other swept non-seed parameters, or vs job id when only seeds are swept):
      ucs.png, youngs_modulus.png, strain_at_peak.png, bonds_broken_at_peak.png (ucs);
      mu_mean.png, dilation.png (shearcell); discharge_rate.png (hopper)
    - hopper sweeps of outlet.size: beverloo.csv, beverloo.md, beverloo.png - Beverloo's law
      fitted (:func:`beverloo_fit`) to the done jobs, one fit per combination of the swept
      parameters that are not in the law (outlet size, radii, gravity, bulk density,
      symmetry, seed); fitted when >= 3 distinct outlet sizes have a valid rate

    Returns the output directory.
    """
    lo, hi = _check_window(window)
    window = (lo, hi)
    root = Path(root)
    dirs = _find_jobs(root, experiment, job_ids)
    if not dirs:
        raise FileNotFoundError(f"no jobs of experiment {experiment!r} under {root}")
    scenarios: dict[str, list[str]] = {}
    for d in dirs:
        scenarios.setdefault(_scenario(_read_json(d / "spec.json")), []).append(d.name)
    if len(scenarios) > 1:
        listing = "; ".join(f"{sc}: {', '.join(ids)}" for sc, ids in scenarios.items())
        raise ValueError(f"jobs of several scenarios ({listing}); analyse each scenario's "
                         f"jobs separately")
    scenario = next(iter(scenarios))
    conf = SCENARIOS.get(scenario, SCENARIOS["ucs"])
    columns, summarised = conf["columns"], conf["summary"]
    rows = [analyse_job(d, window, window_steps=window_steps, fit_window=fit_window)
            for d in dirs]
    if experiment is None:
        exps = {r["experiment"] for r in rows}
        if len(exps) == 1 and None not in exps:
            experiment = exps.pop()
        elif out_dir is None:
            raise ValueError(f"jobs of several experiments ({sorted(map(str, exps))}): "
                             f"give out_dir")
        else:
            experiment = "jobs"
    out = Path(out_dir) if out_dir is not None else root / "analysis" / experiment
    out.mkdir(parents=True, exist_ok=True)

    varied = _varied_names(rows)
    group_names = [n for n in varied if n != SEED_PARAM]

    header = ["job_id"] + varied + list(columns) + ["status", "hash"] + list(PROVENANCE)
    header.append("note")
    table = []
    for r in rows:
        m = r["metrics"] or {}
        p = r["provenance"]
        table.append([r["job_id"]] + [r["varied"].get(n) for n in varied]
                     + [m.get(k) for k in columns] + [r["status"], r["hash"]]
                     + [p["dembatch_version"], p["git_commit"], p["steps"], p["ranks"],
                        _window_str(p["window"]), r["note"]])
    _atomic_write(out / "results.csv", _csv_text(header, table))

    summary = _summarise(rows, group_names, summarised)
    s_header = list(group_names) + ["n", "n_jobs"]
    for m in summarised:
        s_header += [f"{m}_mean", f"{m}_sd"]
    s_header += ["window", "jobs"]
    s_rows = []
    for s in summary:
        cells = list(s["key"]) + [s["n"], s["n_jobs"]]
        for m in summarised:
            cells += list(s[m])
        cells += [" ".join(s["windows"]), " ".join(map(str, s["jobs"]))]
        s_rows.append(cells)
    _atomic_write(out / "summary.csv", _csv_text(s_header, s_rows))

    method, extra = None, []
    if scenario == "shearcell":
        method = ("mu_bulk = mean |Fx| / mean |Fy| of the two walls, mean and sd over the "
                  "steady window (steps in results.csv), dilation = top-wall rise from the "
                  "shear start to the end of the window")
    elif scenario == "hopper":
        fracs = sorted({_window_str(r["provenance"]["window"]) for r in rows})
        method = (f"discharge rate = slope of discharged mass against time where the mass "
                  f"lies within the fractions {' / '.join(fracs)} of its final value; t50/t90 "
                  f"when 50 %/90 % "
                  f"of the initial mass (if recorded, else the final discharged mass) had "
                  f"passed")
        if BEVERLOO_PARAM in varied:
            fits, b_groups = _beverloo_fits(rows, varied)
            _write_beverloo(out, experiment, fits, b_groups)
            extra = _beverloo_lines(fits, b_groups)
    _atomic_write(out / "summary.md",
                  _summary_md(experiment, rows, summary, group_names, window, summarised,
                              method, extra))

    if scenario == "shearcell":
        _plot_mu(rows, out / "mu_t.png", experiment)
    elif scenario == "hopper":
        _plot_discharge(rows, out / "discharge.png", experiment)
    else:
        _plot_curves(rows, out / "stress_strain.png", experiment)
    x_name = group_names[0] if group_names else None
    for m in conf["plotted"]:
        _plot_metric(rows, m, x_name, group_names[1:], out / f"{m}.png", experiment)
    return out


def summary_table(out_dir: str | os.PathLike) -> str:
    """The summary.md text of an analysis directory (for the CLI to print)."""
    return (Path(out_dir) / "summary.md").read_text(encoding="utf-8")


__all__ = ["analyse", "analyse_job", "beverloo_fit", "beverloo_law", "bulk_density",
           "hopper_curve", "hopper_metrics", "read_series", "read_series_attrs", "shear_curve",
           "shear_metrics", "shear_window", "summary_table", "ucs_curve", "ucs_metrics"]
