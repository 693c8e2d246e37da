"""Plots of any recorded series (a scenario's own, or one of the experiment's ``[record]``
entries) against time, step or the scenario's strain, one line per job::

    dembatch analyse ucs_sweep --plot bond_count --plot wall_force:4 --against strain

``NAME`` plots every column of series NAME (one panel per column, up to 12); ``NAME:K`` only
its column K (0-based). The x axis: ``time`` (step * time.dt), ``step``, or ``strain`` (the
scenario's, from its analysis: ucs axial strain, shearcell shear strain; interpolated in step
onto the series' steps). Written as ``series_<NAME>[_<K>]_vs_<against>.png`` next to the
experiment's other results; jobs that have not saved the series yet are left out.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from dembatch.analysis.plots import new_figure, no_jobs, save_png
from dembatch.analysis.registry import ANALYSES
from dembatch.analysis.series import read_series, read_series_attrs

__all__ = ["AGAINST", "parse_plot", "plot_recorded"]

AGAINST = ("time", "step", "strain")
MAX_PANELS = 12


def parse_plot(text: str) -> tuple[str, int | None]:
    """``NAME`` or ``NAME:K`` -> (name, column or None); ValueError saying what is valid."""
    name, sep, col = str(text).partition(":")
    if not name:
        raise ValueError(f"--plot takes NAME or NAME:COLUMN (a series of series.h5), got "
                         f"{text!r}")
    if not sep:
        return name, None
    if not col.isdigit():
        raise ValueError(f"--plot {text}: the column must be an integer >= 0 (0-based)")
    return name, int(col)


def _x(against: str, steps, series, spec) -> np.ndarray:
    params = spec.get("params") or {}
    if against == "step":
        return steps.astype(float)
    if against == "time":
        return steps * float(params.get("time.dt", math.nan))
    analysis = ANALYSES.get(spec.get("scenario"))
    s_steps, strain = analysis.strain(series, params)
    return np.interp(steps, s_steps, strain)


def plot_recorded(jobs, name: str, column: int | None, against: str, out_dir,
                  experiment: str) -> Path:
    """The figure of series ``name`` (column ``column``, or all) of ``jobs`` (JobDirs) against
    ``against``; returns its path. ValueError (one line) when no job has the series, the
    column does not exist, or the scenario has no strain."""
    if against not in AGAINST:
        raise ValueError(f"--against must be one of {', '.join(AGAINST)}, got {against!r}")
    lines, seen, names = [], set(), []
    for j in jobs:
        path = Path(j.path) / "series.h5"
        if not path.exists():
            continue
        series = read_series(path)
        seen.update(series)
        if name not in series or len(series[name][0]) == 0:
            continue
        spec = j.spec
        if against == "strain":
            analysis = ANALYSES.get(spec.get("scenario"))
            if analysis is None or analysis.strain is None:
                raise ValueError(f"scenario {spec.get('scenario')!r} has no strain to plot "
                                 f"against; use --against time or step")
        steps, values = series[name]
        lines.append((j.id, _x(against, steps, series, spec), values, spec))
        if not names:
            names = [str(c) for c in read_series_attrs(path).get(name, {}).get("columns", [])]
    if not lines:
        known = ", ".join(sorted(seen)) or "none yet"
        raise ValueError(f"--plot {name}: no job of {experiment} has saved a series {name!r} "
                         f"(series: {known})")
    width = lines[0][2].shape[1]
    if column is not None and column >= width:
        raise ValueError(f"--plot {name}:{column}: series {name!r} has {width} column(s) "
                         f"(0..{width - 1})")
    cols = [column] if column is not None else list(range(min(width, MAX_PANELS)))
    n = len(cols)
    ncol = 1 if n == 1 else 2 if n <= 4 else 3
    nrow = math.ceil(n / ncol)
    fig = new_figure(5.0 * ncol, 3.6 * nrow)
    scenario = lines[0][3].get("scenario")
    xlabel = {"time": "time (step x time.dt)", "step": "step"}.get(
        against, getattr(ANALYSES.get(scenario), "strain_label", "strain"))
    for k, c in enumerate(cols):
        ax = fig.add_subplot(nrow, ncol, k + 1)
        drawn = 0
        for job_id, x, values, _ in lines:
            if c < values.shape[1]:
                ax.plot(x, values[:, c], lw=1.0, label=job_id)
                drawn += 1
        if not drawn:
            no_jobs(ax, "no values")
        ax.set_xlabel(xlabel)
        if len(names) == width:
            ax.set_ylabel(names[c])
        else:
            ax.set_ylabel(f"{name}[{c}]" if width > 1 else name)
        ax.grid(True, alpha=0.3)
        if k == 0 and drawn:
            ax.legend(fontsize="x-small", ncol=1 if len(lines) <= 12 else 2)
    fig.suptitle(f"{experiment}: {name}" + (f" column {column}" if column is not None else "")
                 + f" against {against}")
    fig.tight_layout()
    out = Path(out_dir) / (f"series_{name}" + (f"_{column}" if column is not None else "")
                           + f"_vs_{against}.png")
    out.parent.mkdir(parents=True, exist_ok=True)
    save_png(fig, out)
    return out
