"""Analysis of scenario shearcell (the 2D annular shear cell, tutorial section 3.4): bulk
friction mu_bulk(t), its mean and sd over the steady window, dilation, shear strain.

Settings (an experiment's ``[analysis]`` table, or ``dembatch analyse --settle N`` /
``--window-steps FIRST,LAST``):

- ``settle_steps = 10000``: the steady window starts this many steps after the shear ramp
  ends (``shear.start_steps + shear.ramp_steps + settle_steps``) and runs to the end of the
  run. Jobs made before it became a setting kept it as the job parameter
  ``analysis.settle_steps``; that value is used when neither the command line nor the
  experiment's ``[analysis]`` table gives one.
- ``window_steps = [first, last]``: the steady window in steps, overriding the one from
  settle_steps (``last`` may be ``"end"``); not set by default.

results.csv columns: mu_mean, mu_sd, dilation, shear_strain_end, mu_points (all but the last
summarised; mu_mean and dilation plotted); curves: mu_t.png. The window column holds the steps
actually used.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from dembatch.analysis.plots import job_label, new_figure, no_jobs, outline, save_png
from dembatch.analysis.registry import (
    Analysis,
    Setting,
    nonnegative_int,
    register,
    step_window,
)
from dembatch.analysis.series import param, read_series, wall_rows

__all__ = ["DEFAULT_SETTLE_STEPS", "shear_curve", "shear_metrics", "shear_window"]

DEFAULT_SETTLE_STEPS = 10000

SETTLE_STEPS = Setting(
    name="settle_steps", default=DEFAULT_SETTLE_STEPS,
    check=nonnegative_int("steps after the shear ramp before the steady window"),
    flag="--settle", metavar="STEPS",
    help="shearcell: steps after the shear ramp before the steady window of mu_bulk "
         "[default: 10000].",
    legacy_keys=("analysis.settle_steps",),
    from_legacy=lambda params: params["analysis.settle_steps"])

WINDOW_STEPS = Setting(
    name="window_steps", default=None, check=step_window,
    flag="--window-steps", metavar="FIRST,LAST",
    help="shearcell: the steady window in steps (LAST may be 'end'); overrides --settle.")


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
    steps, pos, force = wall_rows(series)
    dt = param(params, "time.dt")
    height = param(params, "cell.height")
    if not height > 0:
        raise ValueError(f"cell.height must be > 0, got {height}")
    start = param(params, "shear.start_steps", 0)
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


def shear_window(params: Mapping, window_steps=None,
                 settle_steps: int = DEFAULT_SETTLE_STEPS) -> tuple[int, int | None]:
    """The steady window ``(first, last)`` in steps (``last`` None: to the end of the run).

    Default: from ``shear.start_steps + shear.ramp_steps + settle_steps`` to the end;
    ``window_steps=(first, last)`` overrides it (``last`` may be None). ValueError naming the
    setting unless 0 <= first < last, or settle_steps >= 0.
    """
    if window_steps is None:
        try:
            settle = SETTLE_STEPS.check(settle_steps)
        except ValueError as exc:
            raise ValueError(f"settle_steps {exc}") from None
        first = (param(params, "shear.start_steps", 0) + param(params, "shear.ramp_steps", 0)
                 + settle)
        return int(round(first)), None
    try:
        return WINDOW_STEPS.check(window_steps)
    except ValueError as exc:
        raise ValueError(f"window_steps {exc}") from None


def shear_metrics(curve: Mapping, params: Mapping, window_steps=None,
                  settle_steps: int = DEFAULT_SETTLE_STEPS) -> dict:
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
    first, last = shear_window(params, window_steps, settle_steps)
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
                            f"(the run ends at step {int(steps[-1])}; lower the analysis "
                            f"setting settle_steps or give window_steps)")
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
    start = param(params, "shear.start_steps", 0)
    top_y = np.asarray(curve["top_y"], dtype=np.float64)
    out["dilation"] = float(np.interp(end, steps, top_y) - np.interp(start, steps, top_y))
    out["shear_strain_end"] = float(np.interp(end, steps, curve["shear_strain"]))
    return out


# --------------------------------------------------------------------------- registration

def _window(params: Mapping, settings: Mapping) -> tuple:
    first, last = shear_window(params, settings["window_steps"], settings["settle_steps"])
    return first, last if last is not None else params.get("time.steps")


def _job(row: dict, job_dir: Path, params: Mapping, settings: Mapping) -> list:
    curve = shear_curve(read_series(job_dir / "series.h5"), params)
    metrics = shear_metrics(curve, params, settings["window_steps"], settings["settle_steps"])
    row["metrics"] = metrics
    row["curve"] = curve
    row["provenance"]["window"] = metrics["window"]
    return [metrics["mu_reason"]]


def _plot_mu(rows: list[dict], path: Path, experiment: str) -> None:
    """mu_bulk against shear strain (against time if no job has sheared yet)."""
    fig = new_figure()
    ax = fig.add_subplot()
    done = [r for r in rows if r["curve"] is not None]
    by_strain = any(np.nanmax(np.abs(r["curve"]["shear_strain"]), initial=0.0) > 0
                    for r in done)
    for r in done:
        c = r["curve"]
        x = c["shear_strain"] if by_strain else c["time"]
        line = ax.plot(x, c["mu"], lw=1.0, label=job_label(r))
        m = r["metrics"]
        if m is not None and math.isfinite(m["mu_mean"]):
            sel = (c["steps"] >= m["window"][0]) & (c["steps"] <= m["window"][1])
            if sel.any():
                ax.plot([x[sel][0], x[sel][-1]], [m["mu_mean"]] * 2, "--", lw=2.0,
                        color=line[0].get_color(), zorder=3, path_effects=outline())
    if done:
        ax.legend(fontsize="x-small", ncol=1 if len(done) <= 12 else 2)
    else:
        no_jobs(ax)
    ax.set_xlabel("shear strain (bottom-wall x displacement / cell height)" if by_strain
                  else "time")
    ax.set_ylabel("mu_bulk = mean |Fx| / mean |Fy| (two walls)")
    ax.set_title(f"{experiment}: bulk friction (dashed: steady mean over the window)")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save_png(fig, path)


def _steps_strain(curve: dict):
    return curve["steps"], curve["shear_strain"]


ANALYSIS = register(Analysis(
    scenario="shearcell",
    columns=("mu_mean", "mu_sd", "dilation", "shear_strain_end", "mu_points"),
    summary=("mu_mean", "mu_sd", "dilation", "shear_strain_end"),
    plotted=("mu_mean", "dilation"),
    labels={
        "mu_mean": "bulk friction mu (steady mean)",
        "mu_sd": "bulk friction mu (steady sd)",
        "dilation": "dilation (top-wall rise)",
        "shear_strain_end": "shear strain at the end of the window",
        "mu_points": "rows in the steady window",
    },
    settings=(SETTLE_STEPS, WINDOW_STEPS),
    job=_job,
    window=_window,
    method=lambda rows: (
        "mu_bulk = mean |Fx| / mean |Fy| of the two walls, mean and sd over the steady window "
        "(steps in results.csv), dilation = top-wall rise from the shear start to the end of "
        "the window"),
    curve_file="mu_t.png",
    plot_curves=_plot_mu,
    strain=lambda series, params: _steps_strain(shear_curve(series, params)),
    strain_label="shear strain (bottom wall displacement / cell height)",
))
