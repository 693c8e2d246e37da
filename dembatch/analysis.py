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


def _check_window(window) -> tuple[float, float]:
    lo, hi = (float(w) for w in window)
    if not (0.0 <= lo < hi <= 1.0):
        raise ValueError(f"window must satisfy 0 <= lo < hi <= 1 (fractions of the UCS), "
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


# --------------------------------------------------------------------------- one job

def _read_json(path: Path) -> dict:
    with open(path) as f:
        return json.load(f)


def analyse_job(job_dir: str | os.PathLike, window=DEFAULT_WINDOW) -> dict:
    """One job directory -> one result row.

    Keys: ``job_id``, ``experiment``, ``scenario``, ``hash``, ``status``, ``varied`` (dict),
    ``metrics`` (the :func:`ucs_metrics` dict, only when status is ``"done"`` and the analysis
    succeeded, else None), ``note`` (None, or why there are no metrics / why a metric is NaN,
    e.g. ``"not done: running at step 1200 of 250000"``), ``curve`` ((strain, stress, steps)
    of a done job, else None) and ``provenance`` (dembatch_version, git_commit, steps - the
    steps run per state.json -, total_steps, ranks, window).
    """
    lo, hi = _check_window(window)
    job_dir = Path(job_dir)
    spec = _read_json(job_dir / "spec.json")
    state_path = job_dir / "state.json"
    state = _read_json(state_path) if state_path.exists() else {}
    status = state.get("status", "unknown")
    step = state.get("step")
    total = state.get("total_steps", spec.get("params", {}).get("time.steps"))
    run = spec.get("run") or {}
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
            "window": (lo, hi),
        },
    }
    if status != "done":
        where = "no state.json" if not state else f"at step {step} of {total}"
        row["note"] = f"not done: {status} {where}" if state else f"not done: {where}"
        return row
    if spec.get("scenario") not in (None, "ucs"):
        row["note"] = f"no analysis for scenario {spec.get('scenario')!r} (only ucs)"
        return row
    try:
        series = read_series(job_dir / "series.h5")
        strain, stress, steps = ucs_curve(series, spec["params"])
        bsteps, bvals = _get(series, "bond_count", 1)
        common, ic, ib = _align(steps, bsteps)
        if len(common) != len(steps):
            raise ValueError(f"bond_count lacks {len(steps) - len(common)} of the curve's steps")
        metrics = ucs_metrics(strain, stress, bvals[ib, 0], (lo, hi))
    except (OSError, KeyError, ValueError) as exc:
        row["note"] = f"analysis failed: {exc}"
        return row
    row["metrics"] = metrics
    row["curve"] = (strain, stress, steps)
    notes = [r for r in (metrics["youngs_modulus_reason"], metrics["bonds_reason"]) if r]
    if notes:
        row["note"] = "; ".join(notes)
    return row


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
    return f"{window[0]:g}-{window[1]:g}"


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


def _summarise(rows: list[dict], group_names: list[str]) -> list[dict]:
    out = []
    for key, members in _group_rows(rows, group_names):
        done = [r for r in members if r["metrics"] is not None]
        s = {"key": key, "n": len(done), "n_jobs": len(members),
             "jobs": [r["job_id"] for r in members], "excluded": {}}
        for m in METRICS:
            mean, sd, bad = _stats([r["metrics"][m] for r in done])
            s[m] = (mean, sd)
            if bad:
                s["excluded"][m] = bad
        out.append(s)
    return out


def _g(v: float) -> str:
    return "nan" if not math.isfinite(v) else f"{v:.4g}"


def _summary_md(experiment: str, rows: list[dict], summary: list[dict],
                group_names: list[str], window) -> str:
    n_done = sum(r["metrics"] is not None for r in rows)
    lines = [f"# {experiment}: summary", "",
             f"{len(rows)} job(s), {n_done} analysed; Young's modulus fitted on the pre-peak "
             f"branch between {window[0]:g} and {window[1]:g} x UCS; mean ± sd (sample sd) "
             f"over the analysed jobs of each group"
             + (f", grouped by {', '.join(group_names)}" if group_names else "") + ".", ""]
    header = list(group_names) + ["n"] + list(METRICS)
    lines.append("| " + " | ".join(header) + " |")
    lines.append("|" + "|".join("---" for _ in header) + "|")
    for s in summary:
        cells = [str(v) for v in s["key"]] + [f"{s['n']}/{s['n_jobs']}"]
        cells += [f"{_g(s[m][0])} ± {_g(s[m][1])}" if s["n"] else "-" for m in METRICS]
        lines.append("| " + " | ".join(cells) + " |")
    notes = [f"- {r['job_id']}: {r['note']}" for r in rows if r["note"]]
    for s in summary:
        for m, bad in s["excluded"].items():
            label = ", ".join(f"{n}={v}" for n, v in zip(group_names, s["key"])) or "all"
            notes.append(f"- {label}: {bad} NaN {m} value(s) left out of the mean")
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
            summary = _summarise(members, [x_name])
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


# --------------------------------------------------------------------------- entry points

def analyse(root: str | os.PathLike, experiment: str | None = None,
            job_ids: Iterable[str] | None = None, window=DEFAULT_WINDOW,
            out_dir: str | os.PathLike | None = None) -> Path:
    """Analyse the jobs of ``experiment`` (every ``<root>/<id>/spec.json`` naming it) or the
    given ``job_ids`` and write into ``<root>/analysis/<experiment>/`` (or ``out_dir``):

    - results.csv: one row per job - job_id, the varied parameters (one column each), the
      metrics (empty unless done), status, hash, dembatch_version, git_commit, steps, ranks,
      window, note
    - summary.csv / summary.md: per group of the swept parameters other than packing.seed,
      n (analysed jobs), n_jobs, and mean and sd of each metric over the analysed jobs
    - stress_strain.png: every done job's curve
    - ucs.png, youngs_modulus.png, strain_at_peak.png, bonds_broken_at_peak.png: metric vs
      the first swept non-seed parameter (mean ± sd, one line per combination of the other
      swept non-seed parameters), or vs job id when only seeds are swept

    Returns the output directory.
    """
    lo, hi = _check_window(window)
    window = (lo, hi)
    root = Path(root)
    dirs = _find_jobs(root, experiment, job_ids)
    if not dirs:
        raise FileNotFoundError(f"no jobs of experiment {experiment!r} under {root}")
    rows = [analyse_job(d, window) for d in dirs]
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

    header = ["job_id"] + varied + list(METRICS) + ["status", "hash"] + list(PROVENANCE)
    header.append("note")
    table = []
    for r in rows:
        m = r["metrics"] or {}
        p = r["provenance"]
        table.append([r["job_id"]] + [r["varied"].get(n) for n in varied]
                     + [m.get(k) for k in METRICS] + [r["status"], r["hash"]]
                     + [p["dembatch_version"], p["git_commit"], p["steps"], p["ranks"],
                        _window_str(p["window"]), r["note"]])
    _atomic_write(out / "results.csv", _csv_text(header, table))

    summary = _summarise(rows, group_names)
    s_header = list(group_names) + ["n", "n_jobs"]
    for m in METRICS:
        s_header += [f"{m}_mean", f"{m}_sd"]
    s_header += ["window", "jobs"]
    s_rows = []
    for s in summary:
        cells = list(s["key"]) + [s["n"], s["n_jobs"]]
        for m in METRICS:
            cells += list(s[m])
        cells += [_window_str(window), " ".join(map(str, s["jobs"]))]
        s_rows.append(cells)
    _atomic_write(out / "summary.csv", _csv_text(s_header, s_rows))
    _atomic_write(out / "summary.md",
                  _summary_md(experiment, rows, summary, group_names, window))

    _plot_curves(rows, out / "stress_strain.png", experiment)
    x_name = group_names[0] if group_names else None
    for m in PLOTTED_METRICS:
        _plot_metric(rows, m, x_name, group_names[1:], out / f"{m}.png", experiment)
    return out


def summary_table(out_dir: str | os.PathLike) -> str:
    """The summary.md text of an analysis directory (for the CLI to print)."""
    return (Path(out_dir) / "summary.md").read_text(encoding="utf-8")


__all__ = ["analyse", "analyse_job", "read_series", "summary_table", "ucs_curve",
           "ucs_metrics"]
