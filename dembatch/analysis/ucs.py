"""Analysis of scenario ucs (uniaxial compression, tutorial section 3.2): stress-strain curve,
UCS, strain at the peak, Young's modulus, fractions of bonds broken.

Setting (an experiment's ``[analysis]`` table, or ``dembatch analyse --window lo,hi``):

- ``window = [0.1, 0.5]``: the stress range of the pre-peak rows the Young's modulus is fitted
  on, as fractions of the UCS (0 <= lo < hi <= 1)

results.csv columns: ucs, youngs_modulus, strain_at_peak, bonds_broken_at_peak,
bonds_broken_end (all summarised; all but the last plotted); curves: stress_strain.png.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from dembatch.analysis.plots import job_label, new_figure, no_jobs, save_png
from dembatch.analysis.registry import Analysis, Setting, fraction_window, register
from dembatch.analysis.series import align, get_series, read_series, wall_rows

__all__ = ["DEFAULT_WINDOW", "ucs_curve", "ucs_metrics"]

DEFAULT_WINDOW = (0.1, 0.5)

WINDOW = Setting(
    name="window", default=DEFAULT_WINDOW, check=fraction_window("the UCS"), flag="--window",
    metavar="LO,HI",
    help="ucs: fractions of the UCS bounding the pre-peak fit of Young's modulus "
         "[default: 0.1,0.5].")


def check_window(window) -> tuple[float, float]:
    """``window`` as ``(lo, hi)``; ValueError naming ``window`` unless 0 <= lo < hi <= 1."""
    try:
        return WINDOW.check(window)
    except ValueError as exc:
        raise ValueError(f"window {exc}") from None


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
    steps, pos, force = wall_rows(series)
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
    lo, hi = check_window(window)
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


# --------------------------------------------------------------------------- registration

def _job(row: dict, job_dir: Path, params: Mapping, settings: Mapping) -> list:
    series = read_series(job_dir / "series.h5")
    strain, stress, steps = ucs_curve(series, params)
    bsteps, bvals = get_series(series, "bond_count", 1)
    common, ic, ib = align(steps, bsteps)
    if len(common) != len(steps):
        raise ValueError(f"bond_count lacks {len(steps) - len(common)} of the curve's steps")
    metrics = ucs_metrics(strain, stress, bvals[ib, 0], settings["window"])
    row["metrics"] = metrics
    row["curve"] = (strain, stress, steps)
    return [metrics["youngs_modulus_reason"], metrics["bonds_reason"]]


def _method(rows: list[dict]) -> str:
    windows = dict.fromkeys(tuple(r["provenance"]["window"]) for r in rows
                            if r["provenance"]["window"] is not None) or {DEFAULT_WINDOW: None}
    between = " / ".join(f"{lo:g} and {hi:g}" for lo, hi in windows)
    return f"Young's modulus fitted on the pre-peak branch between {between} x UCS"


def _plot_curves(rows: list[dict], path: Path, experiment: str) -> None:
    fig = new_figure()
    ax = fig.add_subplot()
    done = [r for r in rows if r["curve"] is not None]
    for r in done:
        strain, stress, _ = r["curve"]
        ax.plot(strain, stress, lw=1.0, label=job_label(r))
    if done:
        ax.legend(fontsize="x-small", ncol=1 if len(done) <= 12 else 2)
    else:
        no_jobs(ax)
    ax.set_xlabel("axial strain (eq. 3.4)")
    ax.set_ylabel("axial stress (eq. 3.2)")
    ax.set_title(f"{experiment}: stress-strain")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save_png(fig, path)


def _steps_strain(strain, stress, steps):
    return steps, strain


METRICS = ("ucs", "youngs_modulus", "strain_at_peak", "bonds_broken_at_peak", "bonds_broken_end")

ANALYSIS = register(Analysis(
    scenario="ucs",
    columns=METRICS,
    summary=METRICS,
    plotted=("ucs", "youngs_modulus", "strain_at_peak", "bonds_broken_at_peak"),
    labels={
        "ucs": "UCS (peak stress)",
        "youngs_modulus": "Young's modulus",
        "strain_at_peak": "strain at peak",
        "bonds_broken_at_peak": "fraction of bonds broken at peak",
        "bonds_broken_end": "fraction of bonds broken at end",
    },
    settings=(WINDOW,),
    job=_job,
    window=lambda params, settings: settings["window"],
    method=_method,
    curve_file="stress_strain.png",
    plot_curves=_plot_curves,
    strain=lambda series, params: _steps_strain(*ucs_curve(series, params)),
    strain_label="axial strain (eq. 3.4)",
))
